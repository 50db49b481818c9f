//! One solver step of the droplet scenes, serial and on two threads, and each phase of it.
//! A step's throughput is in fluid particles per second (fluid-particle-steps/s; divide by the
//! particle count for steps/s); the pair phases' in neighbour pairs per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dropcal::config::Config;
use dropcal::run;
use dropcal::sph::sim::Phase;

/// The thesis's table in 2D; in 3D the hand-found set (the thesis's c = 8 m/s blows up at 30 mg).
fn scene_config(dim: usize, mass: f64) -> Config {
    let sets = vec![format!("scene.mass_mg={mass:?}")];
    let hand = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/hand-3d.toml"));
    let file = (dim == 3).then_some(hand);
    Config::resolve(Some(dim), file, &sets).expect("valid bench config")
}

fn bench_dim<const D: usize>(c: &mut Criterion, mass: f64) {
    let cfg = scene_config(D, mass);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (mut sim, _) = pool
            .install(|| run::setup::<D>(&cfg))
            .expect("scene builds");
        // start from a state in motion, not the lattice
        pool.install(|| {
            for _ in 0..200 {
                sim.step().expect("stable warm-up");
            }
        });
        let mut g = c.benchmark_group(format!("step_{D}d_{mass}mg"));
        g.throughput(Throughput::Elements(sim.fluid.len() as u64));
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter_custom(|iters| {
                pool.install(|| timed(iters, || sim.step().expect("stable step")))
            })
        });
        g.finish();
        // each phase on the same state; pairs/s for the pair passes (ff + fw pairs within h)
        let (ff, fw) = sim.pair_counts();
        let mut g = c.benchmark_group(format!("phase_{D}d_{mass}mg_{threads}_threads"));
        for (name, phase, per_pair) in [
            ("neighbours", Phase::Neighbours, false),
            ("pairs", Phase::Pairs, true),
            ("density", Phase::Density, true),
            ("forces", Phase::Forces, true),
            ("integrate", Phase::Integrate, false),
        ] {
            g.throughput(Throughput::Elements(if per_pair {
                (ff + fw) as u64
            } else {
                sim.fluid.len() as u64
            }));
            g.bench_function(name, |b| {
                b.iter_custom(|iters| pool.install(|| timed(iters, || sim.run_phase(phase))))
            });
        }
        g.finish();
    }
}

/// `iters` calls of `f`, timed inside the pool: entering a pool from outside costs tens of
/// microseconds, which a simulation (run wholly inside its pool) never pays per step.
fn timed<R>(iters: u64, mut f: impl FnMut() -> R) -> std::time::Duration {
    let t = std::time::Instant::now();
    for _ in 0..iters {
        std::hint::black_box(f());
    }
    t.elapsed()
}

fn steps(c: &mut Criterion) {
    bench_dim::<2>(c, 10.0);
    bench_dim::<3>(c, 10.0);
    bench_dim::<2>(c, 30.0);
    bench_dim::<3>(c, 30.0);
}

/// What the plan saves: the force phase of a scene without viscosity (α_Π = β_Π = 0) and without
/// cohesion (s_ff = 0), as planned and with those loops forced on. A forced-on term adds
/// exactly zero, so the accelerations must be bitwise the same (checked before timing).
fn savings(c: &mut Criterion) {
    let sets = ["sph.alpha_visc=0", "surface.s_ff=0"].map(String::from);
    let hand = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/hand-3d.toml"));
    let cfg = Config::resolve(Some(3), Some(hand), &sets).expect("valid bench config");
    let (mut sim, _) = run::setup::<3>(&cfg).expect("scene builds");
    for _ in 0..200 {
        sim.step().expect("stable warm-up");
    }
    let planned = sim.plan;
    assert!(!planned.viscosity && !planned.cohesion);
    let (ff, fw) = sim.pair_counts();
    let mut g = c.benchmark_group("savings_3d_10mg_forces");
    g.throughput(Throughput::Elements((ff + fw) as u64));
    let mut reference = None;
    for (name, viscosity, cohesion) in [
        ("as_planned", false, false),
        ("viscosity_loop_on", true, false),
        ("cohesion_loop_on", false, true),
        ("both_on", true, true),
    ] {
        sim.plan.viscosity = viscosity;
        sim.plan.cohesion = cohesion;
        sim.run_phase(Phase::Forces);
        let acc = sim.fluid.acc.clone();
        let same = reference.get_or_insert_with(|| acc.clone()) == &acc;
        assert!(same, "{name}: a zero term changed the accelerations");
        g.bench_function(name, |b| {
            b.iter_custom(|iters| timed(iters, || sim.run_phase(Phase::Forces)))
        });
    }
    g.finish();
    sim.plan = planned;
}

/// The numerics of docs/physics.md on one thread, 3D 10 mg: a step per fluid particle, and
/// the pair filter, the density and the force passes per pair (the wider supports' pair counts
/// are printed), and the candidate lists' rebuild per fluid particle with how often a step
/// needs it (printed).
fn numerics(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (name, file, extra) in [
        ("thesis_hand", "data/hand-3d.toml", &[][..]),
        (
            "thesis_hand_lane_sums",
            "data/hand-3d.toml",
            &["sph.exact_sums=false"][..],
        ),
        (
            "thesis_hand_lane_forces",
            "data/hand-3d.toml",
            &["sph.lane_forces=true"][..],
        ),
        ("thesis_sigma", "docs/physics/Q2-sum-cos.toml", &[]),
        ("w3_continuity_cores", "docs/physics/W3-con-core.toml", &[]),
        ("w4_continuity_cores", "docs/physics/W4-con-core.toml", &[]),
        (
            "w4_continuity_cores_laminar",
            "docs/physics/W4-con-core-lam.toml",
            &[],
        ),
        // the cell of reports/equilibrium-resolution-w3core40-3d
        (
            "w3_cores40_thermostat_c14",
            "docs/physics/W3-core40-thermostat-c14.toml",
            &[],
        ),
        // the same cell without its thermostat: what the thermostat's pair terms and the
        // agitation's rebuilds cost
        (
            "w3_cores40_c14_no_thermostat",
            "docs/physics/W3-core40-thermostat-c14.toml",
            &["sph.thermostat_v=0"],
        ),
    ] {
        let mut sets = vec!["scene.mass_mg=10.0".to_string()];
        sets.extend(extra.iter().map(|s| s.to_string()));
        let cfg = Config::resolve(Some(3), Some(&root.join(file)), &sets).expect("valid config");
        // a scheme that blows up after thousands of steps is restarted from its warmed-up
        // state (outside the timing): the cost per step is what is measured, not its fate
        let fresh = || {
            let (mut sim, _) = pool
                .install(|| run::setup::<3>(&cfg))
                .expect("scene builds");
            pool.install(|| {
                for _ in 0..200 {
                    sim.step().expect("stable warm-up");
                }
            });
            sim
        };
        let mut sim = fresh();
        let (ff, fw) = sim.pair_counts();
        // how often the candidate lists are rebuilt, over 200 steps after the warm-up: a step
        // costs pairs + density + forces + (rebuilds per step) × neighbours + the rest
        let (r0, s0) = (sim.neighbour_rebuilds(), sim.steps());
        pool.install(|| {
            for _ in 0..200 {
                if sim.step().is_err() {
                    break;
                }
            }
        });
        let per_step = (sim.neighbour_rebuilds() - r0) as f64 / (sim.steps() - s0).max(1) as f64;
        eprintln!(
            "numerics {name}: {} fluid, {:.1} ff + {:.1} fw pairs per fluid particle, dt {:e} s, \
             {per_step:.3} neighbour rebuilds per step",
            sim.fluid.len(),
            ff as f64 / sim.fluid.len() as f64,
            fw as f64 / sim.fluid.len() as f64,
            cfg.sph.dt
        );
        let mut g = c.benchmark_group(format!("numerics_3d_10mg_1_thread_{name}"));
        g.throughput(Throughput::Elements(sim.fluid.len() as u64));
        g.bench_function("step", |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    let t = std::time::Instant::now();
                    let ok = pool.install(|| sim.step()).is_ok();
                    total += t.elapsed();
                    if !ok {
                        sim = fresh();
                    }
                }
                total
            })
        });
        g.bench_function("neighbours", |b| {
            b.iter_custom(|iters| {
                pool.install(|| timed(iters, || sim.run_phase(Phase::Neighbours)))
            })
        });
        g.throughput(Throughput::Elements((ff + fw) as u64));
        for (pname, phase) in [
            ("pairs", Phase::Pairs),
            ("density", Phase::Density),
            ("forces", Phase::Forces),
        ] {
            g.bench_function(pname, |b| {
                b.iter_custom(|iters| pool.install(|| timed(iters, || sim.run_phase(phase))))
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = steps, savings, numerics
}
criterion_main!(benches);
