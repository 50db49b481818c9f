//! The library against a hand-tuned C kernel of the same formulation (`benches/ckernel/step.c`,
//! built here with `cc -O3 -march=native -ffast-math -fopenmp-simd`), one thread each, alternating, on the
//! same state: issue 18's "twice the tuned C kernel per core".
//!
//! `cargo bench --bench ckernel [-- MASS_MG ... [--steps N] [--rounds R] [--lane-forces]]`
//! (default: 10 and 30 mg of `data/hand-3d.toml`, 2,000 steps, 5 rounds, the library's stored
//! form of the forces; `--lane-forces` times `sph.lane_forces = true` instead; a filter that is not part of the name
//! `ckernel`, as `cargo bench -- FILTER` passes to every bench, skips it). For each mass: the scene after a
//! 200-step warm-up is dumped; both advance 20 steps from it and must agree (positions to
//! 1e-10 m, accelerations to 1e-6 of the largest: the same formulation, up to the C kernel's
//! fast-math rounding), then each round times the C binary's loop and the library's
//! `Simulation::step` loop (a fresh scene, warmed up the same way, on a one-thread pool) over
//! the same steps. Printed: fluid-particle-steps per second of both and their ratio, per
//! round, and the medians.

use dropcal::config::Config;
use dropcal::run;
use dropcal::sph::density::DensityKind;
use dropcal::sph::kernel::{KernelChoice, alpha_unit};
use dropcal::sph::pairwise::PairProfile;
use dropcal::sph::sim::Simulation;
use dropcal::sph::wall::{WallPressure, WetRule};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const WARM_UP: usize = 200;
const CHECK_STEPS: usize = 20;

fn config(mass: f64, lane_forces: bool) -> Config {
    let hand = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/hand-3d.toml"));
    let sets = vec![
        format!("scene.mass_mg={mass:?}"),
        format!("sph.lane_forces={lane_forces}"),
    ];
    Config::resolve(Some(3), Some(hand), &sets).expect("valid bench config")
}

/// The scene of `mass` after the warm-up, stepped on a one-thread pool.
fn warmed(pool: &rayon::ThreadPool, mass: f64, lane_forces: bool) -> Simulation<3> {
    pool.install(|| {
        let (mut sim, _) = run::setup::<3>(&config(mass, lane_forces)).expect("scene builds");
        for _ in 0..WARM_UP {
            sim.step().expect("stable warm-up");
        }
        sim
    })
}

/// The state and the resolved parameters in the C kernel's text format; panics on a scheme the
/// kernel does not implement (it is the thesis's only).
fn dump(sim: &Simulation<3>) -> String {
    let p = &sim.params;
    let h = p.kernel.h();
    assert!(matches!(p.kernel, KernelChoice::Quintic(_)), "quintic only");
    assert!(matches!(p.ff_profile, PairProfile::Thesis(_)));
    assert!(matches!(p.fw_profile, PairProfile::Thesis(_)));
    assert_eq!(p.density, DensityKind::Summation);
    assert_eq!(p.wall_pressure, WallPressure::Summation);
    assert_eq!(p.wet_rule, WetRule::Distance);
    assert!(!p.adaptive_dt && p.shifting == 0.0 && p.boundary.is_none());
    assert!(!p.wall_slip && !p.fw_fixed_core && !p.fluid_pressure_floor);
    assert!(!p.visc.all_pairs);
    assert!(sim.time() >= p.relax_until && sim.time() >= p.visc_start_until);
    let mut s = String::from("dropcal-ckernel-3d\n");
    let fields: [(&str, f64); 29] = [
        ("n_fluid", sim.fluid.len() as f64),
        ("n_wall", sim.wall.pos.len() as f64),
        ("h", h),
        ("kernel_alpha", alpha_unit(3) / h.powi(3)),
        ("m_fluid", p.m_fluid),
        ("m_wall", p.m_wall),
        ("m_wall_density", p.m_wall_density),
        ("rho0", p.eos.rho0),
        ("tait_b", p.eos.b),
        ("visc_alpha", p.visc.alpha),
        ("visc_beta", p.visc.beta),
        ("visc_c", p.visc.c),
        ("visc_h", p.visc.h),
        ("k_ff", p.k_ff),
        ("k_fw", p.k_fw),
        ("k_fn", p.k_fn),
        ("push_fw", p.push_fw),
        ("push_fn", p.push_fn),
        ("dt", p.dt),
        ("gx", p.gravity[0]),
        ("gy", p.gravity[1]),
        ("gz", p.gravity[2]),
        ("t_gravity", p.t_gravity),
        ("gravity_ramp", p.gravity_ramp),
        ("wet_radius", p.wet_radius),
        ("skin", p.skin),
        ("max_compression", p.limits.max_compression),
        (
            "wall_pressure_floor",
            f64::from(u8::from(p.wall_pressure_floor)),
        ),
        ("step", sim.steps() as f64),
    ];
    assert_eq!(p.eos.gamma, 7, "the kernel's Tait exponent is 7");
    for (k, v) in fields {
        writeln!(s, "{k} {v:e}").unwrap();
    }
    let f = &sim.fluid;
    for i in 0..f.len() {
        let row = [f.pos[i], f.vel_half[i], f.vel[i], f.acc[i]].concat();
        let line: Vec<String> = row.iter().map(|x| format!("{x:e}")).collect();
        writeln!(s, "{}", line.join(" ")).unwrap();
    }
    let w = &sim.wall;
    for j in 0..w.pos.len() {
        let [x, y, z] = w.pos[j];
        let wet = u8::from(w.wet[j]);
        writeln!(s, "{x:e} {y:e} {z:e} {:e} {wet}", w.rho_wall[j]).unwrap();
    }
    s
}

/// Build the C kernel into the bench's scratch directory.
fn build_kernel(dir: &Path) -> PathBuf {
    let src = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/ckernel/step.c"
    ));
    let exe = dir.join("ckernel-step");
    let flags = [
        "-O3",
        "-march=native",
        "-ffast-math",
        "-fopenmp-simd",
        "-std=c11",
        "-D_POSIX_C_SOURCE=200809L",
    ];
    let out = Command::new("cc")
        .args(flags)
        .arg("-o")
        .arg(&exe)
        .arg(src)
        .arg("-lm")
        .output()
        .expect("a C compiler `cc` on the PATH");
    assert!(
        out.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// The C kernel's loop: `steps` from `dump`; its own loop time (s), and the final positions and
/// accelerations when `out` is given.
fn run_kernel(exe: &Path, dump: &Path, steps: usize, out: Option<&Path>) -> f64 {
    let mut cmd = Command::new(exe);
    cmd.arg(dump).arg(steps.to_string());
    if let Some(o) = out {
        cmd.arg(o);
    }
    let res = cmd.output().expect("the C kernel runs");
    let text = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "C kernel failed: {}{}",
        text,
        String::from_utf8_lossy(&res.stderr)
    );
    let secs = text
        .split_whitespace()
        .nth(5)
        .expect("the kernel's timing line");
    secs.parse().expect("seconds")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let mut masses = Vec::new();
    let (mut steps, mut rounds, mut lane_forces) = (2000usize, 5usize, false);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--steps" => steps = args.next().and_then(|s| s.parse().ok()).expect("--steps N"),
            "--rounds" => {
                rounds = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .expect("--rounds R")
            }
            "--lane-forces" => lane_forces = true,
            "--bench" => {}
            m => match m.parse::<f64>() {
                Ok(mass) if mass > 0.0 => masses.push(mass),
                // `cargo bench -- FILTER` hands every bench the filter: run only if it names this one
                _ if !m.starts_with('-') && "ckernel".contains(m) => {}
                _ if !m.starts_with('-') => {
                    println!("ckernel: skipped (the filter {m:?} is not this bench's name)");
                    return;
                }
                _ => panic!(
                    "unknown option {m:?}: the options are masses in mg, --steps N, --rounds R, --lane-forces"
                ),
            },
        }
    }
    if masses.is_empty() {
        masses = vec![10.0, 30.0];
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let exe = build_kernel(&dir);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let form = if lane_forces { "lane" } else { "stored" };
    println!(
        "library ({form} forces) against the C kernel, one thread, {steps} steps a round, {rounds} rounds"
    );
    for mass in masses {
        let mut sim = warmed(&pool, mass, lane_forces);
        let n = sim.fluid.len();
        let path = dir.join(format!("ckernel-{mass}mg.txt"));
        std::fs::write(&path, dump(&sim)).expect("dump written");
        // the same formulation: both advance the same steps from the same state
        let out = dir.join(format!("ckernel-{mass}mg-out.txt"));
        run_kernel(&exe, &path, CHECK_STEPS, Some(&out));
        pool.install(|| {
            for _ in 0..CHECK_STEPS {
                sim.step().expect("stable step");
            }
        });
        let text = std::fs::read_to_string(&out).expect("kernel output");
        let amax = sim
            .fluid
            .acc
            .iter()
            .flatten()
            .fold(0.0f64, |m, a| m.max(a.abs()));
        let (mut dx, mut da) = (0.0f64, 0.0f64);
        for (i, line) in text.lines().enumerate() {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            for d in 0..3 {
                dx = dx.max((v[d] - sim.fluid.pos[i][d]).abs());
                da = da.max((v[3 + d] - sim.fluid.acc[i][d]).abs());
            }
        }
        println!(
            "{mass} mg, {n} fluid particles: after {CHECK_STEPS} steps from the same state the \
             C kernel's positions differ by at most {dx:.2e} m, its accelerations by {:.2e} of \
             the largest ({amax:.3e} m/s²)",
            da / amax
        );
        assert!(
            dx < 1e-10 && da < 1e-6 * amax,
            "the C kernel is not the same scheme"
        );
        let (mut lib, mut ck, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
        for round in 1..=rounds {
            let c_secs = run_kernel(&exe, &path, steps, None);
            let mut s = warmed(&pool, mass, lane_forces);
            let t = Instant::now();
            pool.install(|| {
                for _ in 0..steps {
                    s.step().expect("stable step");
                }
            });
            let r_secs = t.elapsed().as_secs_f64();
            let work = (n * steps) as f64 / 1e6;
            let (rl, rc) = (work / r_secs, work / c_secs);
            println!(
                "  round {round}: library {rl:.3} M fluid-particle-steps/s, C kernel {rc:.3} M, \
                 library/C {:.3}",
                rl / rc
            );
            lib.push(rl);
            ck.push(rc);
            ratio.push(rl / rc);
        }
        let lo = ratio.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ratio.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "  median: library {:.3} M/s, C kernel {:.3} M/s, library/C {:.3} (range {lo:.3}–{hi:.3})",
            median(&mut lib),
            median(&mut ck),
            median(&mut ratio),
        );
    }
}
