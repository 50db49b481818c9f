//! The cost of a scheme per simulated second relative to the thesis's, measured so that a shared,
//! noisy machine cancels out: the schemes' steps are timed in short blocks that take turns
//! (round after round, each block about 40 ms), and every round gives one ratio from blocks run
//! within a fraction of a second of each other. Separate benchmark runs seconds or minutes apart
//! do not: on these machines a step's time drifts by 30–50 % between them (docs/physics.md,
//! "Cost of the numerics").
//!
//! `cargo bench --bench ratio [-- ROUNDS]` (default 100 rounds, one thread, 3D 10 mg after 200
//! warm-up steps). Prints per scheme the median step time, the rebuilds of the candidate lists
//! per step, and the ratio's median with its quartiles and extremes over the rounds.

use dropcal::config::Config;
use dropcal::run;
use dropcal::sph::sim::Simulation;
use std::time::{Duration, Instant};

/// The schemes compared: the thesis's first (the reference), each as a file with its sets.
const SCHEMES: [(&str, &str, &[&str]); 3] = [
    ("thesis_hand", "data/hand-3d.toml", &[]),
    (
        "w3_cores40_thermostat_c14",
        "docs/physics/W3-core40-thermostat-c14.toml",
        &[],
    ),
    (
        "w3_cores40_c14_no_thermostat",
        "docs/physics/W3-core40-thermostat-c14.toml",
        &["sph.thermostat_v=0"],
    ),
];

/// A block's target length: long against the clock's resolution, short against the machine's
/// drift.
const BLOCK: Duration = Duration::from_millis(40);

struct Scheme {
    name: &'static str,
    cfg: Config,
    sim: Simulation<3>,
    steps_per_block: usize,
    /// per round: the seconds per step of that round's block
    per_step: Vec<f64>,
    /// per round: the wall seconds per simulated second of that round's block
    per_sim_s: Vec<f64>,
    rebuilds: u64,
    steps: u64,
}

/// The scheme's simulation after its warm-up (outside any timing).
fn fresh(cfg: &Config) -> Simulation<3> {
    let (mut sim, _) = run::setup::<3>(cfg).expect("scene builds");
    for _ in 0..200 {
        sim.step().expect("stable warm-up");
    }
    sim
}

/// `q` quantile of sorted `xs` by the nearest rank.
fn quantile(xs: &[f64], q: f64) -> f64 {
    xs[((xs.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(100);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut schemes: Vec<Scheme> = SCHEMES
            .iter()
            .map(|&(name, file, extra)| {
                let mut sets = vec!["scene.mass_mg=10.0".to_string()];
                sets.extend(extra.iter().map(|s| s.to_string()));
                let cfg = Config::resolve(Some(3), Some(&root.join(file)), &sets)
                    .expect("valid config");
                let mut sim = fresh(&cfg);
                // the block's step count from a first timing
                let t = Instant::now();
                for _ in 0..20 {
                    sim.step().expect("stable warm-up");
                }
                let per = t.elapsed().as_secs_f64() / 20.0;
                let steps_per_block = ((BLOCK.as_secs_f64() / per).round() as usize).max(1);
                Scheme {
                    name,
                    cfg,
                    sim,
                    steps_per_block,
                    per_step: Vec::with_capacity(rounds),
                    per_sim_s: Vec::with_capacity(rounds),
                    rebuilds: 0,
                    steps: 0,
                }
            })
            .collect();
        let n = schemes.len();
        for round in 0..rounds {
            // each round starts with another scheme, so none always runs first
            for k in 0..n {
                let s = &mut schemes[(round + k) % n];
                let (r0, s0) = (s.sim.neighbour_rebuilds(), s.sim.steps());
                let mut elapsed = Duration::ZERO;
                let (mut done, mut simulated) = (0, 0.0);
                while done < s.steps_per_block {
                    let t_sim = s.sim.time();
                    let t = Instant::now();
                    let ok = s.sim.step().is_ok();
                    elapsed += t.elapsed();
                    if ok {
                        done += 1;
                        simulated += s.sim.time() - t_sim;
                    } else {
                        // a scheme that blows up restarts from its warmed-up state, untimed
                        s.sim = fresh(&s.cfg);
                    }
                }
                s.rebuilds += s.sim.neighbour_rebuilds().saturating_sub(r0);
                s.steps += s.sim.steps().saturating_sub(s0);
                s.per_step.push(elapsed.as_secs_f64() / done as f64);
                s.per_sim_s.push(elapsed.as_secs_f64() / simulated);
            }
        }
        let reference = schemes[0].per_sim_s.clone();
        println!(
            "{rounds} rounds, one thread, 3D 10 mg; per simulated second relative to {} (per round)",
            schemes[0].name
        );
        println!(
            "| scheme | fluid | Δt (s) | steps per block | median step | rebuilds per step | ratio median | quartiles | min–max |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        for s in &schemes {
            let mut ratio: Vec<f64> = s
                .per_sim_s
                .iter()
                .zip(&reference)
                .map(|(t, r)| t / r)
                .collect();
            ratio.sort_by(f64::total_cmp);
            let mut per = s.per_step.clone();
            per.sort_by(f64::total_cmp);
            println!(
                "| {} | {} | {:e} | {} | {:.1} µs | {:.3} | {:.3} | {:.3}–{:.3} | {:.3}–{:.3} |",
                s.name,
                s.sim.fluid.len(),
                s.sim.dt(),
                s.steps_per_block,
                1e6 * quantile(&per, 0.5),
                s.rebuilds as f64 / s.steps.max(1) as f64,
                quantile(&ratio, 0.5),
                quantile(&ratio, 0.25),
                quantile(&ratio, 0.75),
                ratio[0],
                ratio[ratio.len() - 1],
            );
        }
    });
}
