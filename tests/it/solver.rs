use dropcal::config::Config;
use dropcal::run::{self, RunOptions, StopReason};
use dropcal::sph::sim::Cause;

fn cfg(dim: usize, sets: &[&str]) -> Config {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Config::resolve(Some(dim), None, &sets).unwrap()
}

fn quiet(_: &run::Progress) {}

#[test]
fn interior_lattice_particles_read_exactly_rho0() {
    // The thesis's particle masses make a full kernel sum on the Δx = h/2 lattice equal ρ₀.
    for dim in [2, 3] {
        let c = cfg(
            dim,
            &[
                "scene.jitter=0.0",
                "wall.enabled=false",
                "scene.mass_mg=30.0",
            ],
        );
        let (interior, worst) = match dim {
            2 => {
                let (sim, _) = run::setup::<2>(&c).unwrap();
                interior_error(&sim.fluid.pos, &sim.fluid.rho, c.sph.h)
            }
            _ => {
                let (sim, _) = run::setup::<3>(&c).unwrap();
                interior_error(&sim.fluid.pos, &sim.fluid.rho, c.sph.h)
            }
        };
        assert!(interior > 10, "{dim}D: only {interior} interior particles");
        assert!(worst < 1e-6, "{dim}D: interior |ρ/ρ0 − 1| = {worst}");
    }
}

/// `wall.pressure = "zero"` leaves every wall particle's pressure at zero (the fluid–wall
/// pressure force is then only the fluid's own Pᵢ/ρᵢ², the gradient of its Tait energy), where
/// the thesis's summation wall under the 3D 10 mg block reads positive pressures; the fluid's
/// densities and pressures are the same after the first pass (the wall's pressure acts in the
/// forces only).
#[test]
fn a_zero_wall_pressure_pushes_only_through_the_fluids_own_pressure() {
    let run = |pressure: &str| {
        let c = cfg(3, &[&format!("wall.pressure={pressure}")]);
        let (mut sim, _) = run::setup::<3>(&c).unwrap();
        let first = sim.fluid.rho.clone();
        for _ in 0..50 {
            sim.step().unwrap();
        }
        // the wall particles the fluid reaches (the step's active wall)
        let h2 = c.sph.h * c.sph.h;
        let near: Vec<usize> = (0..sim.wall.len())
            .filter(|&j| {
                sim.fluid.pos.iter().any(|p| {
                    (0..3)
                        .map(|d| (p[d] - sim.wall.pos[j][d]).powi(2))
                        .sum::<f64>()
                        < h2
                })
            })
            .collect();
        let p: Vec<(f64, f64)> = near
            .iter()
            .map(|&j| (sim.wall.p[j], sim.wall.p_rho2[j]))
            .collect();
        (first, p)
    };
    let (rho_s, p_s) = run("summation");
    let (rho_z, p_z) = run("zero");
    assert_eq!(rho_s, rho_z);
    assert!(
        p_s.iter().filter(|p| p.0 > 0.0).count() > 10,
        "the summation wall pushes"
    );
    assert!(p_z.len() > 100 && p_z.iter().all(|&p| p == (0.0, 0.0)));
    let bad = Config::resolve(Some(3), None, &["wall.pressure=none".into()]);
    assert!(bad.is_err_and(|e| e.to_string().contains("wall.pressure")));
}

/// `wall.in_density = false` leaves the wall out of the fluid's summation density: on the
/// unjittered 2D block the first layer (x = Δx/2) loses the wall's share of its kernel sum,
/// and particles more than h from the wall's face keep their density to the bit.
#[test]
fn a_wall_left_out_of_the_density_leaves_the_first_layer_a_deficit() {
    let rho = |in_density: &str| {
        let c = cfg(
            2,
            &["scene.jitter=0.0", &format!("wall.in_density={in_density}")],
        );
        let (sim, sc) = run::setup::<2>(&c).unwrap();
        (
            sim.fluid.pos.clone(),
            sim.fluid.rho.clone(),
            sc.dx,
            c.sph.h,
            c.fluid.rho0,
        )
    };
    let (pos, with_wall, dx, h, rho0) = rho("true");
    let (_, without, _, _, _) = rho("false");
    let (mut first, mut far) = (0, 0);
    for ((p, a), b) in pos.iter().zip(&with_wall).zip(&without) {
        if p[0] < dx {
            first += 1;
            // the wall's share of a full sum is several percent of ρ₀
            assert!(a - b > 0.05 * rho0, "first layer at {p:?}: {a} vs {b}");
        } else if p[0] > h {
            far += 1;
            assert_eq!(a, b, "beyond the wall's reach at {p:?}");
        }
    }
    assert!(
        first > 10 && far > 10,
        "{first} first-layer and {far} far particles"
    );
    let bad = Config::resolve(
        Some(2),
        None,
        &[
            "wall.in_density=false".into(),
            "sph.density=continuity".into(),
        ],
    );
    assert!(
        bad.is_err_and(|e| e.to_string().contains("wall.in_density")),
        "a continuity density has no wall sum to leave out"
    );
}

/// (count, max |ρ/ρ₀ − 1|) over particles at least h inside the block.
fn interior_error<const D: usize>(pos: &[[f64; D]], rho: &[f64], h: f64) -> (usize, f64) {
    let (lo, hi) = dropcal::sph::vector::bounds(pos);
    let mut n = 0;
    let mut worst: f64 = 0.0;
    for (p, r) in pos.iter().zip(rho) {
        if (0..D).all(|d| p[d] - lo[d] >= h - 1e-12 && hi[d] - p[d] >= h - 1e-12) {
            n += 1;
            worst = worst.max((r / 1000.0 - 1.0).abs());
        }
    }
    (n, worst)
}

#[test]
fn internal_forces_conserve_momentum_without_wall_and_gravity() {
    for lanes in ["sph.lane_forces=false", "sph.lane_forces=true"] {
        internal_forces_conserve_momentum(lanes);
    }
}

fn internal_forces_conserve_momentum(lanes: &str) {
    let c = cfg(
        2,
        &[
            "wall.enabled=false",
            "run.t_gravity=10.0",
            "sph.alpha_visc=0.5",
            "sph.beta_visc=0.5",
            lanes,
        ],
    );
    let (mut sim, _) = run::setup::<2>(&c).unwrap();
    let mut scale: f64 = 0.0;
    for _ in 0..300 {
        sim.step().unwrap();
        let mut p = [0.0; 2];
        for v in &sim.fluid.vel_half {
            for d in 0..2 {
                p[d] += v[d];
                scale = scale.max(v[d].abs());
            }
        }
        // Σ m a = 0 to round-off: the momentum of the half-step velocities stays at zero
        for (d, pd) in p.iter().enumerate() {
            assert!(
                pd.abs() < 1e-11 * scale * sim.fluid.len() as f64,
                "{lanes}, axis {d}: Σv = {pd}"
            );
        }
    }
    assert!(scale > 1e-4, "the block should move (max |v| = {scale})");
}

fn final_positions(threads: usize, sets: &[&str]) -> Vec<[f64; 2]> {
    let mut all = vec!["scene.mass_mg=10.0"];
    all.extend_from_slice(sets);
    let c = cfg(2, &all);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let opts = RunOptions {
            max_steps: Some(400),
            ..Default::default()
        };
        let r = run::simulate::<2>(&c, &opts, &mut quiet).unwrap();
        r.sim.fluid.pos.clone()
    })
}

#[test]
fn results_do_not_depend_on_thread_count_or_repetition() {
    let a = final_positions(1, &[]);
    let b = final_positions(2, &[]);
    let c = final_positions(2, &[]);
    assert_eq!(a, b, "1 vs 2 threads");
    assert_eq!(b, c, "two runs");
    // the packed cap start, whose packing also runs on the pool, and the start's viscosity
    let packed = [
        "scene.start=cap",
        "scene.jitter=0.45",
        "scene.pack_iterations=50",
        "sph.viscosity=laminar",
        "sph.nu_start=1e-7",
        "sph.nu_start_until_s=0.0002",
    ];
    let p1 = final_positions(1, &packed);
    assert_eq!(p1, final_positions(2, &packed), "packed: 1 vs 2 threads");
    assert_ne!(p1, a, "the packed start is another start");
    // the lane sums of the forces: each particle's sum is its own, whatever the chunking
    let l1 = final_positions(1, &["sph.lane_forces=true"]);
    assert_eq!(
        l1,
        final_positions(2, &["sph.lane_forces=true"]),
        "lanes: 1 vs 2 threads"
    );
    assert_ne!(l1, a, "the lane sums round differently");
    // the thermostat's pair noise is the pair's, whoever evaluates it
    let hot = ["sph.thermostat_v=0.05", "sph.thermostat_rate=200"];
    let t1 = final_positions(1, &hot);
    assert_eq!(t1, final_positions(2, &hot), "thermostat: 1 vs 2 threads");
    assert_eq!(t1, final_positions(2, &hot), "thermostat: two runs");
    assert_ne!(t1, a, "the thermostat moves the particles");
}

#[test]
fn lane_forces_are_the_stored_pair_forces_up_to_rounding() {
    // 10 mg at the thesis's numerics (viscosity, cohesion and adhesion), after 30 steps of
    // round-off differences, against the largest acceleration
    for (dim, worst) in [
        (
            2,
            relative_gap(
                &accelerations_after::<2>(false),
                &accelerations_after::<2>(true),
            ),
        ),
        (
            3,
            relative_gap(
                &accelerations_after::<3>(false),
                &accelerations_after::<3>(true),
            ),
        ),
    ] {
        assert!(worst > 0.0, "{dim}D: the lanes round differently");
        assert!(
            worst < 1e-12,
            "{dim}D: lane forces off by {worst:e} of the largest"
        );
    }
}

/// Every acceleration component of the default 10 mg scene after 30 steps, with the lane form of
/// the forces or the stored one.
fn accelerations_after<const D: usize>(lanes: bool) -> Vec<f64> {
    let sets = [
        format!("sph.lane_forces={lanes}"),
        "scene.mass_mg=10.0".into(),
    ];
    let c = Config::resolve(Some(D), None, &sets).unwrap();
    let (mut sim, _) = run::setup::<D>(&c).unwrap();
    for _ in 0..30 {
        sim.step().unwrap();
    }
    sim.fluid.acc.iter().flatten().copied().collect()
}

/// max |aᵢ − bᵢ| / max |aᵢ|
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let gap = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    gap / scale
}

#[test]
fn a_time_step_far_beyond_cfl_is_reported_unstable() {
    let c = cfg(2, &["sph.dt=1e-4", "run.t_end=0.01"]);
    let r = run::simulate::<2>(&c, &RunOptions::default(), &mut quiet).unwrap();
    let s = &r.summary;
    assert!(!s.stable);
    assert_eq!(s.stop_reason, StopReason::Unstable);
    let inst = s.instability.as_ref().unwrap();
    assert!(inst.step < 100, "blew up at step {}", inst.step);
    assert!(!s.warnings.is_empty(), "the CFL warning is missing");
    // nothing non-finite is handed back as a result
    assert!(
        r.samples
            .iter()
            .all(|x| x.com.iter().all(|v| v.is_finite()))
    );
}

#[test]
fn thesis_3d_strengths_read_as_si_forces_blow_up_at_once() {
    // Finding (a): s_ff = 0.0375 N on a 7.65e-9 kg particle is 4.9e6 m/s² per pair.
    let c = cfg(3, &["surface.s_unit=\"si\"", "run.t_end=0.001"]);
    let r = run::simulate::<3>(&c, &RunOptions::default(), &mut quiet).unwrap();
    let inst = r.summary.instability.expect("SI reading must be unstable");
    assert!(inst.step <= 5, "step {}", inst.step);
    assert!(matches!(
        inst.cause,
        Cause::Compression { .. } | Cause::CrossedWall | Cause::NonFinite
    ));
}

#[test]
fn the_thesis_cell_rule_wets_more_wall_than_the_distance_rule() {
    let base = ["run.t_end=0.002"];
    let mut cell = base.to_vec();
    cell.push("wall.wet_rule=\"cell\"");
    let rd = run::simulate::<2>(&cfg(2, &base), &RunOptions::default(), &mut quiet).unwrap();
    let rc = run::simulate::<2>(&cfg(2, &cell), &RunOptions::default(), &mut quiet).unwrap();
    let wet = |r: &run::RunResult<2>| r.sim.wall.wet.iter().filter(|&&w| w).count();
    let (nd, nc) = (wet(&rd), wet(&rc));
    // the block touches the wall along its 22-particle side; the cell rule wets ahead of it
    assert!((20..40).contains(&nd), "distance rule wetted {nd}");
    assert!(nc > nd + 10, "cell rule wetted {nc}, distance rule {nd}");
}

/// The coverage rule wets only the face, and a shorter band than the distance rule, the
/// shorter the more it asks filled: the 2D W3 cell's 5 mg cap after 10 ms.
#[test]
fn the_coverage_rule_wets_the_covered_face_only() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/physics/W3-core-pack-anneal-2d.toml");
    let run = |sets: &[&str]| {
        let mut all = vec![
            "scene.mass_mg=5",
            "run.t_end=0.01",
            "sph.thermostat_v=0.21",
            "sph.thermostat_rate=100",
        ];
        all.extend_from_slice(sets);
        let all: Vec<String> = all.iter().map(|s| s.to_string()).collect();
        let c = Config::resolve(Some(2), Some(&file), &all).unwrap();
        run::simulate::<2>(&c, &RunOptions::default(), &mut quiet).unwrap()
    };
    let wet = |r: &run::RunResult<2>| -> Vec<[f64; 2]> {
        (0..r.sim.wall.wet.len())
            .filter(|&j| r.sim.wall.wet[j])
            .map(|j| [r.sim.wall.pos[j][0], r.sim.wall.pos[j][1]])
            .collect()
    };
    let rd = run(&[]);
    let half = run(&["wall.wet_rule=\"coverage\""]);
    let full = run(&["wall.wet_rule=\"coverage\"", "wall.wet_coverage=0.9"]);
    let face = half
        .sim
        .wall
        .pos
        .iter()
        .map(|p| p[0])
        .fold(f64::MIN, f64::max);
    let (nd, nh, nf) = (wet(&rd).len(), wet(&half).len(), wet(&full).len());
    assert!(
        wet(&half).iter().all(|p| (p[0] - face).abs() < 1e-12),
        "a layer below the face was wetted"
    );
    // measured 34 / 32 / 30: the wet band ends one wall particle short of the distance
    // rule's at each edge for φ = 0.5, two for φ = 0.9
    assert!(
        nf < nh && nh < nd && nd - nf >= 3,
        "coverage 0.9 {nf}, 0.5 {nh}, distance {nd}"
    );
}

/// The summary's first layer: the thesis's block (unjittered) starts with its first layer at Δx/2 from the
/// wall's face, and its adhesion pulls it in within 200 steps (Δt = 1 µs; 0.436Δx measured
/// at the commit that added this); without a wall there is none.
#[test]
fn the_summary_reads_the_blocks_first_layer_from_the_wall() {
    let c = cfg(2, &["run.t_end=0.0002", "scene.jitter=0"]);
    let (sim, sc) = run::setup::<2>(&c).unwrap();
    let start = dropcal::measure::first_layer::first_layer_dx(&sim.fluid.pos, sc.dx).unwrap();
    assert!(
        (start - 0.5).abs() < 1e-9,
        "first layer at {start}Δx at the start"
    );
    let r = run::simulate::<2>(&c, &RunOptions::default(), &mut quiet).unwrap();
    let pulled = r.summary.first_layer_dx.expect("a block on the wall");
    assert!(
        (pulled - 0.436).abs() < 0.005,
        "first layer at {pulled}Δx after 200 steps"
    );
    let free = ["run.t_end=0.0002", "wall.enabled=false"];
    let r = run::simulate::<2>(&cfg(2, &free), &RunOptions::default(), &mut quiet).unwrap();
    assert_eq!(r.summary.first_layer_dx, None);
}

#[test]
fn gravity_acts_only_after_t_gravity() {
    let c = cfg(
        2,
        &[
            "wall.enabled=false",
            "run.t_gravity=0.001",
            "run.t_end=0.002",
            "sph.alpha_visc=0.0",
        ],
    );
    let (mut sim, _) = run::setup::<2>(&c).unwrap();
    let mut vz_at_switch = None;
    while sim.time() < 0.002 {
        sim.step().unwrap();
        let vz: f64 = sim.fluid.vel_half.iter().map(|v| v[1]).sum::<f64>() / sim.fluid.len() as f64;
        if sim.time() < 0.001 - 1e-12 {
            assert!(vz.abs() < 1e-12, "falling before gravity: {vz}");
        } else if vz_at_switch.is_none() {
            vz_at_switch = Some(sim.time());
        }
    }
    let vz: f64 = sim.fluid.vel_half.iter().map(|v| v[1]).sum::<f64>() / sim.fluid.len() as f64;
    // free fall for about 1 ms after the switch
    assert!((vz + 9.8 * 0.001).abs() < 9.8 * 2e-6 * 2.0, "v = {vz}");
}

#[test]
fn outputs_are_written_with_the_resolved_config() {
    let dir = std::env::temp_dir().join(format!("dropcal-it-out-{}", std::process::id()));
    let c = cfg(2, &["run.t_end=0.001", "sph.alpha_visc=0.25"]);
    let r = run::simulate::<2>(&c, &RunOptions::default(), &mut quiet).unwrap();
    run::write_outputs(&dir, &r).unwrap();
    for f in [
        "config.toml",
        "summary.json",
        "timeseries.csv",
        "particles_final.csv",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0, "{f}");
    }
    let back = Config::resolve(None, Some(&dir.join("config.toml")), &[]).unwrap();
    assert_eq!(back, c);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "dim",
        "mass_mg",
        "n_fluid",
        "n_wall",
        "steps",
        "t_end_s",
        "wall_time_s",
        "steps_per_s",
        "stable",
        "instability",
        "receding_deg",
        "advancing_deg",
        "receding_err_deg",
        "advancing_err_deg",
        "status",
        "slide_mm",
    ] {
        assert!(summary.get(k).is_some(), "summary lacks {k}");
    }
    // a 1 ms old block still has its square corners: no droplet profile describes it, and
    // the summary says its angles are unreliable
    for k in ["receding_deg", "advancing_deg"] {
        let a = summary[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} is not a number"));
        assert!((0.0..180.0).contains(&a), "{k} = {a}");
    }
    assert!(summary["angle_misfit"].as_f64().unwrap() > 0.1, "{summary}");
    assert!(
        summary["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("not droplet-shaped")),
        "{summary}"
    );
    assert_eq!(summary["steps"], 1000);
    // the particle-scale kinetic energy is a part of the whole, and the collapsing block's
    // corners give it some
    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let head: Vec<&str> = ts.lines().next().unwrap().split(',').collect();
    let col = |k: &str| head.iter().position(|h| *h == k).unwrap();
    let (ke, kp) = (col("kinetic_J"), col("kinetic_particle_J"));
    let last: Vec<f64> = ts
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect();
    assert!(
        last[kp] > 0.0 && last[kp] <= last[ke] * (1.0 + 1e-12),
        "{} of {}",
        last[kp],
        last[ke]
    );
    let csv = std::fs::read_to_string(dir.join("particles_final.csv")).unwrap();
    assert!(csv.starts_with("x,y,"));
    assert!(csv.contains(",fluid,") && csv.contains(",wall,"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_adaptive_step_stays_within_both_cfl_limits() {
    let c = cfg(
        2,
        &["sph.adaptive_dt=true", "sph.dt=1e-4", "run.t_end=0.002"],
    );
    let (mut sim, _) = run::setup::<2>(&c).unwrap();
    let h = c.sph.h;
    let mut n = 0;
    while sim.time() < 0.002 {
        let a = sim.max_acceleration();
        sim.step().unwrap();
        let limit = (0.25 * h / c.fluid.c).min(if a > 0.0 {
            0.25 * (h / a).sqrt()
        } else {
            f64::INFINITY
        });
        assert!(
            sim.dt() <= limit * (1.0 + 1e-12),
            "Δt = {} above the limit {limit}",
            sim.dt()
        );
        n += 1;
    }
    // it takes the largest stable step, not the fixed thesis one
    assert!(sim.dt() > 1e-6, "Δt = {}", sim.dt());
    assert!(n < 2000, "{n} steps");
}
