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

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = steps
}
criterion_main!(benches);
