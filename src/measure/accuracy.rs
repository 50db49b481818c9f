//! The readers' accuracy on droplets that physics produces: Young–Laplace droplets with
//! gravity ([`super::synthetic`]) on perfect and jittered lattices, read back and compared with
//! their exact angles. The tests assert the measured accuracy; `docs/measurement.md` prints the
//! table (`cargo test --release --lib reader_comparison -- --ignored --nocapture`).

use super::synthetic::{YoungLaplace, spherical_cap_3d};
use super::{AngleReader, MeasureError};

/// The test droplets' (θA, θR) in degrees: the experiment's five pairs and others over
/// 30°–120° with θA > θR, all with Bond numbers 0.5–4 on the contact length.
pub const SHAPES: [(f64, f64); 17] = [
    (79.683, 68.633),
    (78.317, 47.45),
    (80.933, 41.25),
    (81.35, 38.817),
    (80.867, 36.167),
    (120.0, 60.0),
    (100.0, 70.0),
    (60.0, 30.0),
    (90.0, 50.0),
    (70.0, 40.0),
    (50.0, 30.0),
    (120.0, 100.0),
    (100.0, 40.0),
    (90.0, 75.0),
    (65.0, 45.0),
    (115.0, 45.0),
    (40.0, 30.0),
];

/// One reading of a test droplet.
#[derive(Clone, Debug)]
pub struct Trial {
    pub theta_a: f64,
    pub theta_r: f64,
    pub bond: f64,
    pub seed: u64,
    /// read θA and θR with their uncertainties (degrees), or why not
    pub read: Result<[(f64, f64); 2], MeasureError>,
}

impl Trial {
    /// Signed errors (read − exact) of θA and θR.
    pub fn errors(&self) -> Option<[f64; 2]> {
        self.read
            .as_ref()
            .ok()
            .map(|r| [r[0].0 - self.theta_a, r[1].0 - self.theta_r])
    }
}

/// Accuracy over a set of trials.
#[derive(Clone, Debug, PartialEq)]
pub struct Accuracy {
    /// readings (two angles each) and how many failed
    pub readings: usize,
    pub failed: usize,
    pub mean_abs_deg: f64,
    pub max_abs_deg: f64,
    /// mean signed error of θA and of θR (a bias)
    pub bias_deg: [f64; 2],
    /// fraction of angles with |error| ≤ 2σ
    pub coverage: f64,
    pub mean_sigma_deg: f64,
}

/// Read every shape of [`SHAPES`] with `spacings` particle spacings along the contact length,
/// jitter `jitter` (fraction of Δ) and each of `seeds`, in `dim` dimensions.
pub fn trials<R: AngleReader>(
    reader: &R,
    dim: usize,
    spacings: f64,
    jitter: f64,
    seeds: &[u64],
) -> Vec<Trial> {
    let mut out = Vec::new();
    for &(ta, tr) in &SHAPES {
        let d = YoungLaplace::solve(ta, tr).expect("the test shapes exist");
        for &seed in seeds {
            let read = if dim == 2 {
                reader.read_frame(&d.lattice_2d(spacings, jitter, seed))
            } else {
                reader.read_frame(&d.lattice_3d(spacings, jitter, seed))
            };
            out.push(Trial {
                theta_a: ta,
                theta_r: tr,
                bond: d.bond,
                seed,
                read: read.map(|a| {
                    [
                        (a.advancing.deg, a.advancing.err_deg),
                        (a.receding.deg, a.receding.err_deg),
                    ]
                }),
            });
        }
    }
    out
}

/// Spherical caps (the 3D shape without gravity) of these angles, read like [`trials`].
pub const CAPS: [f64; 7] = [30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0];

/// Read every cap of [`CAPS`] with `spacings` spacings across its footprint.
pub fn cap_trials<R: AngleReader>(
    reader: &R,
    spacings: f64,
    jitter: f64,
    seeds: &[u64],
) -> Vec<Trial> {
    let mut out = Vec::new();
    for &th in &CAPS {
        for &seed in seeds {
            let read = reader.read_frame(&spherical_cap_3d(th, spacings, jitter, seed));
            out.push(Trial {
                theta_a: th,
                theta_r: th,
                bond: 0.0,
                seed,
                read: read.map(|a| {
                    [
                        (a.advancing.deg, a.advancing.err_deg),
                        (a.receding.deg, a.receding.err_deg),
                    ]
                }),
            });
        }
    }
    out
}

/// The accuracy of a set of trials.
pub fn accuracy(trials: &[Trial]) -> Accuracy {
    let mut abs = Vec::new();
    let mut bias = [0.0; 2];
    let mut covered = 0;
    let mut sigma = 0.0;
    let mut failed = 0;
    for t in trials {
        let (Some(e), Ok(r)) = (t.errors(), &t.read) else {
            failed += 1;
            continue;
        };
        for k in 0..2 {
            abs.push(e[k].abs());
            bias[k] += e[k];
            sigma += r[k].1;
            if e[k].abs() <= 2.0 * r[k].1 {
                covered += 1;
            }
        }
    }
    let n = abs.len().max(1) as f64;
    Accuracy {
        readings: trials.len(),
        failed,
        mean_abs_deg: abs.iter().sum::<f64>() / n,
        max_abs_deg: abs.iter().cloned().fold(0.0, f64::max),
        bias_deg: [2.0 * bias[0] / n, 2.0 * bias[1] / n],
        coverage: covered as f64 / n,
        mean_sigma_deg: sigma / n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::{CircleWindows, DropShape};

    const SEEDS: [u64; 3] = [1, 3, 5];

    fn row(name: &str, a: &Accuracy) -> String {
        format!(
            "| {name} | {:.2} | {:.2} | {:+.2} / {:+.2} | {:.2} | {:.0} % | {} |",
            a.mean_abs_deg,
            a.max_abs_deg,
            a.bias_deg[0],
            a.bias_deg[1],
            a.mean_sigma_deg,
            100.0 * a.coverage,
            a.failed
        )
    }

    /// One configuration's accuracy must stay within 20 % of what it reads now (the values in
    /// the table of docs/measurement.md), and ±2σ must cover at least 90 % of the errors.
    fn holds(name: &str, a: &Accuracy, mean: f64, max: f64) {
        assert_eq!(a.failed, 0, "{name}: {a:?}");
        assert!(
            a.mean_abs_deg <= 1.2 * mean,
            "{name}: mean {} > 1.2 × {mean}",
            a.mean_abs_deg
        );
        assert!(
            a.max_abs_deg <= 1.2 * max,
            "{name}: max {} > 1.2 × {max}",
            a.max_abs_deg
        );
        assert!(a.coverage >= 0.9, "{name}: coverage {}", a.coverage);
    }

    #[test]
    fn drop_shape_reads_2d_young_laplace_droplets() {
        let r = DropShape::default();
        for (n, mean, max) in [(15.0, 3.21, 10.14), (30.0, 1.50, 4.57), (60.0, 0.48, 1.60)] {
            let a = accuracy(&trials(&r, 2, n, 0.1, &SEEDS));
            holds(&format!("2D {n}"), &a, mean, max);
        }
        let perfect = accuracy(&trials(&r, 2, 15.0, 0.0, &SEEDS));
        holds("2D 15 perfect lattice", &perfect, 3.21, 9.87);
    }

    #[test]
    fn drop_shape_reads_3d_young_laplace_droplets_and_spherical_caps() {
        let r = DropShape::default();
        for (n, mean, max) in [(15.0, 1.99, 7.42), (30.0, 0.47, 1.76)] {
            holds(
                &format!("3D {n}"),
                &accuracy(&trials(&r, 3, n, 0.1, &SEEDS)),
                mean,
                max,
            );
        }
        holds(
            "caps 15",
            &accuracy(&cap_trials(&r, 15.0, 0.1, &SEEDS)),
            2.29,
            5.87,
        );
        holds(
            "caps 30",
            &accuracy(&cap_trials(&r, 30.0, 0.1, &SEEDS)),
            1.01,
            2.63,
        );
    }

    /// The drop-shape reader beats the circle reader on the same droplets, by at least 2.5×
    /// (measured: 2.8× in 2D, 5.2× in 3D at 15 spacings).
    #[test]
    fn drop_shape_beats_the_circle_windows() {
        for dim in [2usize, 3] {
            let ds = accuracy(&trials(&DropShape::default(), dim, 15.0, 0.1, &SEEDS));
            let cw = accuracy(&trials(&CircleWindows::default(), dim, 15.0, 0.1, &SEEDS));
            assert!(
                cw.mean_abs_deg > 2.5 * ds.mean_abs_deg,
                "{dim}D: circle {} vs drop-shape {}",
                cw.mean_abs_deg,
                ds.mean_abs_deg
            );
        }
    }

    /// A one-particle film climbing the wall above the upper contact point (as at s_fw > s_ff)
    /// is reported with its length and leaves the bulk's angles as they were.
    #[test]
    fn a_film_along_the_wall_is_measured_apart_from_the_bulk() {
        let r = DropShape::default();
        let d = YoungLaplace::solve(80.933, 41.25).unwrap();
        let n = 20.0;
        for dim in [2usize, 3] {
            let (clean, filmed) = if dim == 2 {
                let p = d.lattice_2d(n, 0.1, 3);
                let mut f = p.clone();
                f.extend((0..8).map(|k| [0.45, 0.5 * n + 0.5 + k as f64]));
                (r.read_frame(&p).unwrap(), r.read_frame(&f).unwrap())
            } else {
                let p = d.lattice_3d(n, 0.1, 3);
                let mut f = p.clone();
                for j in -1..=1 {
                    f.extend((0..8).map(|k| [0.45, j as f64, 0.5 * n + 0.5 + k as f64]));
                }
                (r.read_frame(&p).unwrap(), r.read_frame(&f).unwrap())
            };
            let film = filmed.film_above_m / filmed.spacing_m;
            assert!((6.5..10.0).contains(&film), "{dim}D: film {film} spacings");
            assert_eq!(clean.film_above_m, 0.0, "{dim}D");
            for (a, b) in [
                (&clean.receding, &filmed.receding),
                (&clean.advancing, &filmed.advancing),
            ] {
                assert!(
                    (a.deg - b.deg).abs() < 3.0,
                    "{dim}D: {} without the film, {} with",
                    a.deg,
                    b.deg
                );
            }
            // the upper contact point stays at the bulk, not at the film's tip
            let top = |x: &crate::measure::Angles| x.receding.contact_m[1] / x.spacing_m;
            assert!(
                (top(&filmed) - top(&clean)).abs() < 1.5,
                "{dim}D: {} vs {}",
                top(&filmed),
                top(&clean)
            );
        }
    }

    /// The table of docs/measurement.md: both readers on Young–Laplace droplets (and spherical
    /// caps in 3D) at 15–60 spacings, perfect and jittered lattices.
    #[test]
    #[ignore = "a measurement: prints the readers' accuracy table (about 3 minutes)"]
    fn reader_comparison() {
        println!(
            "| reader, shapes | mean abs error (°) | max (°) | bias θA / θR (°) | mean σ (°) | |error| ≤ 2σ | failed |"
        );
        println!("|---|---|---|---|---|---|---|");
        for dim in [2usize, 3] {
            let sizes: &[f64] = if dim == 2 {
                &[15.0, 20.0, 30.0, 60.0]
            } else {
                &[15.0, 20.0, 30.0]
            };
            for &n in sizes {
                for jitter in [0.0, 0.1] {
                    let ds = trials(&DropShape::default(), dim, n, jitter, &SEEDS);
                    let cw = trials(&CircleWindows::default(), dim, n, jitter, &SEEDS);
                    println!(
                        "{}",
                        row(
                            &format!("drop-shape, {dim}D YL, {n} spacings, jitter {jitter}"),
                            &accuracy(&ds)
                        )
                    );
                    println!(
                        "{}",
                        row(
                            &format!("circle, {dim}D YL, {n} spacings, jitter {jitter}"),
                            &accuracy(&cw)
                        )
                    );
                    if dim == 3 {
                        let dc = cap_trials(&DropShape::default(), n, jitter, &SEEDS);
                        let cc = cap_trials(&CircleWindows::default(), n, jitter, &SEEDS);
                        println!(
                            "{}",
                            row(
                                &format!(
                                    "drop-shape, spherical caps, {n} spacings, jitter {jitter}"
                                ),
                                &accuracy(&dc)
                            )
                        );
                        println!(
                            "{}",
                            row(
                                &format!("circle, spherical caps, {n} spacings, jitter {jitter}"),
                                &accuracy(&cc)
                            )
                        );
                    }
                }
            }
        }
    }

    /// The design measurements of docs/measurement.md: the drop-shape reader's accuracy with
    /// each setting varied alone (at 15 spacings, jitter 0.1), and the bootstrap's coverage.
    #[test]
    #[ignore = "a measurement: prints the design table (about 2 minutes)"]
    fn design_choices() {
        let base = DropShape::default();
        println!(
            "| variant | 2D mean / max (°) | 3D mean / max (°) | caps mean / max (°) | 2D / 3D mean σ (°) | ±2σ coverage 2D / 3D |"
        );
        println!("|---|---|---|---|---|---|");
        let variants: Vec<(String, DropShape)> = vec![
            (
                "default (support 3 Δ, grid 1 Δ, sections out to 0.2 L: ±3 planes)".into(),
                base.clone(),
            ),
            (
                "support 2 Δ (grid 1 Δ)".into(),
                DropShape {
                    smoothing: 2.0,
                    ..base.clone()
                },
            ),
            (
                "support 2 Δ, grid 0.5 Δ".into(),
                DropShape {
                    smoothing: 2.0,
                    grid: 0.5,
                    ..base.clone()
                },
            ),
            (
                "support 4 Δ".into(),
                DropShape {
                    smoothing: 4.0,
                    ..base.clone()
                },
            ),
            (
                "grid 0.5 Δ".into(),
                DropShape {
                    grid: 0.5,
                    ..base.clone()
                },
            ),
            (
                "quadratic curvature term always".into(),
                DropShape {
                    quadratic: true,
                    ..base.clone()
                },
            ),
            (
                "mid-plane only (planes 0)".into(),
                DropShape {
                    planes: 0,
                    ..base.clone()
                },
            ),
            (
                "planes ±1".into(),
                DropShape {
                    planes: 1,
                    ..base.clone()
                },
            ),
            (
                "sections out to 0.33 L (±5 planes)".into(),
                DropShape {
                    reach: 0.33,
                    ..base.clone()
                },
            ),
            (
                "bootstrap 20".into(),
                DropShape {
                    bootstrap: 20,
                    ..base.clone()
                },
            ),
        ];
        for (name, r) in variants {
            let a2 = accuracy(&trials(&r, 2, 15.0, 0.1, &SEEDS));
            let a3 = accuracy(&trials(&r, 3, 15.0, 0.1, &SEEDS));
            let ac = accuracy(&cap_trials(&r, 15.0, 0.1, &SEEDS));
            println!(
                "| {name} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.0} % / {:.0} % |",
                a2.mean_abs_deg,
                a2.max_abs_deg,
                a3.mean_abs_deg,
                a3.max_abs_deg,
                ac.mean_abs_deg,
                ac.max_abs_deg,
                a2.mean_sigma_deg,
                a3.mean_sigma_deg,
                100.0 * a2.coverage,
                100.0 * a3.coverage
            );
        }
    }

    /// The lattice sites inside a traced profile (the wall at x = 0, rows at z = k + `off`).
    fn occupancy(nodes: &[[f64; 2]], off: f64) -> std::collections::BTreeSet<(i64, i64)> {
        use crate::measure::synthetic::{crossings, inside_crossings};
        let (zmin, zmax, xmax) = nodes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY, 0.0f64), |a, p| {
                (a.0.min(p[1]), a.1.max(p[1]), a.2.max(p[0]))
            });
        let mut set = std::collections::BTreeSet::new();
        for k in (zmin - off).floor() as i64 - 1..=(zmax - off).ceil() as i64 + 1 {
            let xs = crossings(nodes, k as f64 + off);
            for i in 0..=(xmax.ceil() as i64) {
                if inside_crossings(&xs, i as f64 + 0.5) {
                    set.insert((i, k));
                }
            }
        }
        set
    }

    /// The information one perfect lattice frame holds: among Young–Laplace profiles near
    /// the true one (random θA ± 7°, k₀ ± 15 %, k₁ ± 40 %, z_A ± 0.6 Δ), those whose lattice
    /// occupancy at 15 spacings equals the droplet's, and the spread of their angles. No
    /// reader of that frame can tell them apart.
    #[test]
    #[ignore = "a measurement: prints the consistent set's spread (about a minute)"]
    fn consistent_set() {
        let n = 15.0;
        let mut rng = crate::rng::SplitMix64::new(9);
        println!(
            "| θA / θR (°) | lattice offset | consistent profiles | θA error range (°) | θR error range (°) | sd θA / θR (°) |"
        );
        println!("|---|---|---|---|---|---|");
        for &(ta, tr) in &SHAPES[..5] {
            let d = YoungLaplace::solve(ta, tr).unwrap();
            for seed in 0..3u64 {
                let off = (0.5 + seed as f64 * 0.618034).fract();
                let p = d.profile;
                let truth = crate::measure::young_laplace::Profile {
                    wall_x: 0.0,
                    z_a: p.z_a * n,
                    theta_a: p.theta_a,
                    k: [p.k[0] / n, p.k[1] / n, 0.0],
                    ell: n,
                };
                let target = occupancy(&truth.trace(400, 0.05, 200.0).unwrap().nodes, off);
                let (mut a, mut r) = (Vec::new(), Vec::new());
                for _ in 0..40_000 {
                    let q = crate::measure::young_laplace::Profile {
                        z_a: truth.z_a + 1.2 * (rng.uniform() - 0.5),
                        theta_a: truth.theta_a + 0.25 * (rng.uniform() - 0.5),
                        k: [
                            truth.k[0] * (1.0 + 0.3 * (rng.uniform() - 0.5)),
                            truth.k[1] * (1.0 + 0.8 * (rng.uniform() - 0.5))
                                + 0.01 * (rng.uniform() - 0.5),
                            0.0,
                        ],
                        ..truth
                    };
                    let Ok(t) = q.trace(400, 0.05, 200.0) else {
                        continue;
                    };
                    if occupancy(&t.nodes, off) == target {
                        a.push(q.theta_a.to_degrees() - ta);
                        r.push(t.theta_r.to_degrees() - tr);
                    }
                }
                let range = |v: &[f64]| {
                    (
                        v.iter().cloned().fold(f64::INFINITY, f64::min),
                        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                    )
                };
                let sd = |v: &[f64]| {
                    crate::stats::mean_and_variance(v.iter().copied())
                        .map_or(f64::NAN, |x| x.1.sqrt())
                };
                let (ra, rr) = (range(&a), range(&r));
                println!(
                    "| {ta:.1} / {tr:.1} | {off:.2} | {} | {:+.1} … {:+.1} | {:+.1} … {:+.1} | {:.1} / {:.1} |",
                    a.len(),
                    ra.0,
                    ra.1,
                    rr.0,
                    rr.1,
                    sd(&a),
                    sd(&r)
                );
            }
        }
    }
}
