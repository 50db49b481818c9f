//! The equilibrium angles of [`equilibrium_sizes`] at several lattice spacings and jitter
//! seeds (`dropcal validate --equilibrium --spacings 1,0.6667,0.5 --seeds 3`): whether a finite
//! drop's excess over Young's angle is the resolution's (it shrinks as the drop spans more
//! supports) or the liquid's, and whether the angles converge by the liquid issue's criteria
//! (the two finest spacings' seed means within [`CONVERGED_DEG`], every seed sd there at most
//! [`SEED_SD_DEG`]). Each spacing is the base refined by [`refined`].

use super::*;

/// The two finest spacings' seed means agree within this (degrees).
pub const CONVERGED_DEG: f64 = 2.0;
/// A spacing's seed sd is at most this (degrees).
pub const SEED_SD_DEG: f64 = 3.0;

/// One spacing of the study: the refined set's lattice, sound speed and step, and every seed's
/// drops.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquilibriumLevel {
    /// Δx relative to the base's
    pub spacing_factor: f64,
    pub dx_m: f64,
    pub h_m: f64,
    pub c_m_s: f64,
    pub dt_s: f64,
    /// the drops' masses (mg) and each one's fluid particles
    pub masses_mg: Vec<f64>,
    pub particles: Vec<usize>,
    pub seeds: Vec<u64>,
    /// per seed (in the order of `seeds`), its drops by mass, then by ratio
    pub runs: Vec<Vec<Equilibrium>>,
}

/// One drop (mass and ratio) at one spacing over its seeds.
#[derive(Clone, Debug, Serialize)]
pub struct EquilibriumRow {
    pub spacing_factor: f64,
    pub mass_mg: f64,
    pub ratio: f64,
    pub young_deg: f64,
    /// θ = arccos of the mean cosine of the advancing and receding starts (or the block
    /// start's angle), over the seeds ([`seed_spread`])
    pub theta_deg: SeedSpread,
    pub advancing_deg: SeedSpread,
    pub receding_deg: SeedSpread,
    /// the contact radius over the support h
    pub contact_radius_h: SeedSpread,
    pub first_layer_dx: SeedSpread,
}

/// The study's record (written as JSON beside its table, as [`Validation`] is).
#[derive(Clone, Debug, Serialize)]
pub struct EquilibriumConvergence {
    pub dim: usize,
    pub levels: Vec<EquilibriumLevel>,
    /// by spacing, then by mass, then by ratio
    pub rows: Vec<EquilibriumRow>,
    pub checks: Vec<Check>,
}

/// The seeds' mean drop of one (mass, ratio): each angle the mean over the seeds that read it,
/// stable only if every seed's drop was; the rows [`equilibrium_checks`] and [`size_limits`]
/// judge.
fn seed_mean(drops: &[&Equilibrium]) -> Equilibrium {
    let m = |f: &dyn Fn(&Equilibrium) -> f64| {
        seed_spread("", drops.iter().map(|e| f(e)).collect()).mean
    };
    let opt = |f: &dyn Fn(&Equilibrium) -> Option<f64>| {
        let s = seed_spread("", drops.iter().filter_map(|e| f(e)).collect());
        (s.n > 0).then_some(s.mean)
    };
    let e = drops[0];
    Equilibrium {
        ratio: e.ratio,
        mass_mg: e.mass_mg,
        contact_radius_m: m(&|e| e.contact_radius_m),
        predicted_deg: e.predicted_deg,
        measured_deg: m(&|e| e.measured_deg),
        spread_deg: m(&|e| e.spread_deg),
        stable: drops.iter().all(|e| e.stable),
        from_above_deg: opt(&|e| e.from_above_deg),
        from_below_deg: opt(&|e| e.from_below_deg),
        first_layer_dx: opt(&|e| e.first_layer_dx),
    }
}

/// Run the plan's equilibrium drops (`plan.equilibrium_masses` × `plan.equilibrium_ratios`,
/// `plan.equilibrium_t`) at each of `spacings` (factors of the base's Δx, coarsest first is the
/// order they run in) and at `seeds` jitter seeds from the base's `scene.seed` on. With
/// `answers`, every run is kept there as it finishes and one kept before is not run again.
pub fn equilibrium_convergence(
    base: &Config,
    plan: &Plan,
    spacings: &[f64],
    seeds: usize,
    answers: Option<&crate::farm::Answers>,
) -> Result<EquilibriumConvergence, String> {
    one_count_per_mass(base)?;
    if spacings.is_empty() || seeds == 0 {
        return Err("the study needs at least one spacing and one seed".into());
    }
    // every spacing refined before any runs: a bad factor is refused up front
    let refined_sets = spacings
        .iter()
        .map(|&f| refined(base, f))
        .collect::<Result<Vec<Config>, String>>()?;
    let mut levels = Vec::new();
    for (&f, c) in spacings.iter().zip(refined_sets) {
        let seed_list: Vec<u64> = (0..seeds as u64).map(|k| base.scene.seed + k).collect();
        let runs = seed_list
            .iter()
            .map(|&seed| {
                let mut c = c.clone();
                c.scene.seed = seed;
                equilibrium_sizes(
                    &c,
                    &plan.equilibrium_masses,
                    &plan.equilibrium_ratios,
                    plan.equilibrium_t,
                    answers,
                )
            })
            .collect();
        levels.push(EquilibriumLevel {
            spacing_factor: f,
            dx_m: c.dx(),
            h_m: c.sph.h,
            c_m_s: c.fluid.c,
            dt_s: c.sph.dt,
            masses_mg: plan.equilibrium_masses.clone(),
            particles: plan
                .equilibrium_masses
                .iter()
                .map(|&m| {
                    let mut c = c.clone();
                    c.scene.mass_mg = m;
                    crate::scene::fluid_count(&c)
                })
                .collect(),
            seeds: seed_list,
            runs,
        });
    }
    let rows = convergence_rows(&levels);
    let mut checks = Vec::new();
    for l in &levels {
        let means = level_means(l);
        let tag = |mut c: Check| {
            c.check = format!(
                "Δx × {}: {}",
                crate::output::short(l.spacing_factor),
                c.check
            );
            if l.seeds.len() > 1 {
                c.note = format!("the mean of {} seeds; {}", l.seeds.len(), c.note);
            }
            c
        };
        checks.extend(equilibrium_checks(&means).into_iter().map(tag));
        checks.extend(size_limit_checks(&size_limits(&means)).into_iter().map(tag));
    }
    checks.extend(convergence_checks(&rows, spacings));
    Ok(EquilibriumConvergence {
        dim: base.scene.dim,
        levels,
        rows,
        checks,
    })
}

/// Each drop of a level as its seeds' mean ([`seed_mean`]), in the runs' order.
fn level_means(l: &EquilibriumLevel) -> Vec<Equilibrium> {
    per_drop(l).map(|drops| seed_mean(&drops)).collect()
}

/// Each drop of a level (mass, ratio) with its seeds' runs, in the runs' order.
fn per_drop(l: &EquilibriumLevel) -> impl Iterator<Item = Vec<&Equilibrium>> {
    let n = l.runs.first().map_or(0, Vec::len);
    (0..n).map(move |i| l.runs.iter().map(|r| &r[i]).collect())
}

/// The study's rows: every drop of every level over its seeds.
pub fn convergence_rows(levels: &[EquilibriumLevel]) -> Vec<EquilibriumRow> {
    let mut rows = Vec::new();
    for l in levels {
        for drops in per_drop(l) {
            let s = |route: &str, f: &dyn Fn(&Equilibrium) -> f64| {
                seed_spread(route, drops.iter().map(|e| f(e)).collect())
            };
            rows.push(EquilibriumRow {
                spacing_factor: l.spacing_factor,
                mass_mg: drops[0].mass_mg,
                ratio: drops[0].ratio,
                young_deg: drops[0].predicted_deg,
                theta_deg: s("θ", &|e| e.measured_deg),
                advancing_deg: s("θ_A", &|e| e.from_above_deg.unwrap_or(f64::NAN)),
                receding_deg: s("θ_R", &|e| e.from_below_deg.unwrap_or(f64::NAN)),
                contact_radius_h: s("a/h", &|e| e.contact_radius_m / l.h_m),
                first_layer_dx: s("first layer", &|e| e.first_layer_dx.unwrap_or(f64::NAN)),
            });
        }
    }
    rows
}

/// With two or more spacings, one row per drop: its seed means at the two finest spacings
/// within [`CONVERGED_DEG`], and the seed sd at both at most [`SEED_SD_DEG`] (with one seed the
/// sd is not judged).
pub fn convergence_checks(rows: &[EquilibriumRow], spacings: &[f64]) -> Vec<Check> {
    let mut finest: Vec<f64> = spacings.to_vec();
    finest.sort_by(f64::total_cmp);
    if finest.len() < 2 {
        return Vec::new();
    }
    let (f0, f1) = (finest[0], finest[1]);
    let at = |f: f64| rows.iter().filter(move |r| r.spacing_factor == f);
    at(f0)
        .filter_map(|fine| {
            let coarse = at(f1).find(|r| r.mass_mg == fine.mass_mg && r.ratio == fine.ratio)?;
            let diff = fine.theta_deg.mean - coarse.theta_deg.mean;
            let sds = [&fine.theta_deg, &coarse.theta_deg];
            let sd_judged = sds.iter().all(|s| s.n >= 2);
            let sd_ok = sds.iter().all(|s| s.sd <= SEED_SD_DEG);
            let mut c = Check::ratio(
                format!(
                    "equilibrium angle converged, Δx × {} against × {}, ratio {}, {} mg",
                    crate::output::short(f0),
                    crate::output::short(f1),
                    fine.ratio,
                    fine.mass_mg
                ),
                fine.theta_deg.mean,
                coarse.theta_deg.mean,
                "°",
                (0.0, 0.0),
                format!(
                    "θ {:.1}° ± {:.1}° and {:.1}° ± {:.1}° (seed mean ± sd over {} and {} \
                     seeds): they differ by {diff:+.1}° (within {CONVERGED_DEG}° passes){}",
                    fine.theta_deg.mean,
                    fine.theta_deg.sd,
                    coarse.theta_deg.mean,
                    coarse.theta_deg.sd,
                    fine.theta_deg.n,
                    coarse.theta_deg.n,
                    if sd_judged {
                        format!(", each sd at most {SEED_SD_DEG}°")
                    } else {
                        "; one seed: the scatter is not judged".into()
                    }
                ),
            );
            c.verdict = Verdict::judge(
                diff.is_finite()
                    .then(|| diff.abs() <= CONVERGED_DEG && (!sd_judged || sd_ok)),
            );
            Some(c)
        })
        .collect()
}

/// The study as Markdown: the checks, then every drop's row.
pub fn equilibrium_convergence_markdown(s: &EquilibriumConvergence) -> String {
    let mut out = format!(
        "# Equilibrium angles at several resolutions, {}D\n\nEach spacing is the base at Δx × f with h/Δx, the drops' masses and the mean-field σ kept, c ∝ f^−½ (the cohesive compression kept) and Δt at the base's fraction of the sound CFL limit. Drops on a uniformly wetted wall without gravity, started above and below Young's angle (θ_A, θ_R); θ is arccos of their cosines' mean. Means ± sample sd over the seeds.\n\n{}\n",
        s.dim,
        markdown(&s.checks)
    );
    out += "| Δx × | Δx (mm) | h (mm) | c (m/s) | Δt (s) | mass (mg) | particles | ratio | Young (°) | seeds read | θ (°) | θ − Young (°) | θ_A (°) | θ_R (°) | a/h | first layer (Δx) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    // one seed has no spread to show
    let pm = |x: &SeedSpread| match x.n {
        0 => "–".to_string(),
        1 => format!("{:.1}", x.mean),
        _ => format!("{:.1} ± {:.1}", x.mean, x.sd),
    };
    for r in &s.rows {
        let l = s
            .levels
            .iter()
            .find(|l| l.spacing_factor == r.spacing_factor)
            .expect("a row's level");
        out += &format!(
            "| {} | {:.4} | {:.4} | {:.2} | {:.3e} | {} | {} | {} | {:.1} | {}/{} | {} | {:+.1} | {} | {} | {:.2} | {:.3} |\n",
            crate::output::short(r.spacing_factor),
            l.dx_m * 1e3,
            l.h_m * 1e3,
            l.c_m_s,
            l.dt_s,
            r.mass_mg,
            l.masses_mg
                .iter()
                .position(|&m| m == r.mass_mg)
                .and_then(|i| l.particles.get(i))
                .map_or("–".to_string(), |n| n.to_string()),
            r.ratio,
            r.young_deg,
            r.theta_deg.n,
            l.seeds.len(),
            pm(&r.theta_deg),
            r.theta_deg.mean - r.young_deg,
            pm(&r.advancing_deg),
            pm(&r.receding_deg),
            r.contact_radius_h.mean,
            r.first_layer_dx.mean,
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drop(ratio: f64, above: f64, below: f64) -> Equilibrium {
        Equilibrium {
            contact_radius_m: 1e-3,
            first_layer_dx: Some(0.5),
            ..bracketed(ratio, above, below)
        }
    }

    fn level(f: f64, seeds: &[(f64, f64)]) -> EquilibriumLevel {
        EquilibriumLevel {
            spacing_factor: f,
            dx_m: 2e-4 * f,
            h_m: 6e-4 * f,
            c_m_s: 14.0,
            dt_s: 1e-5,
            masses_mg: vec![10.0],
            particles: vec![440],
            seeds: (1..=seeds.len() as u64).collect(),
            runs: seeds.iter().map(|&(a, b)| vec![drop(0.5, a, b)]).collect(),
        }
    }

    /// The rows are the seeds' means and sample sds; the convergence row compares the two
    /// finest spacings whatever order they were given in, and fails on a gap or a scatter.
    #[test]
    fn the_two_finest_spacings_decide_convergence() {
        let coarse = level(1.0, &[(110.0, 100.0), (112.0, 102.0)]);
        let mid = level(0.5, &[(100.0, 90.0), (101.0, 91.0), (102.0, 92.0)]);
        let fine = level(2.0 / 3.0, &[(100.5, 90.5), (101.5, 91.5)]);
        let rows = convergence_rows(&[coarse.clone(), fine.clone(), mid.clone()]);
        assert_eq!(rows.len(), 3);
        let r = &rows[2];
        assert_eq!(r.spacing_factor, 0.5);
        assert_eq!(r.advancing_deg.n, 3);
        assert!((r.advancing_deg.mean - 101.0).abs() < 1e-12);
        assert!((r.advancing_deg.sd - 1.0).abs() < 1e-12);
        assert!((r.contact_radius_h.mean - 1e-3 / 3e-4).abs() < 1e-9);
        let c = convergence_checks(&rows, &[1.0, 2.0 / 3.0, 0.5]);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].verdict, Verdict::Pass, "{}", c[0].note);
        assert!(
            c[0].check.contains("× 0.5 against × 0.667"),
            "{}",
            c[0].check
        );
        // a gap of 3° between the two finest fails, as does a seed sd above 3°
        let far = level(2.0 / 3.0, &[(103.5, 93.5), (104.5, 94.5)]);
        let c = convergence_checks(&convergence_rows(&[far, mid.clone()]), &[2.0 / 3.0, 0.5]);
        assert_eq!(c[0].verdict, Verdict::Warn);
        let noisy = level(2.0 / 3.0, &[(96.0, 86.0), (106.0, 96.0)]);
        let c = convergence_checks(&convergence_rows(&[noisy, mid]), &[2.0 / 3.0, 0.5]);
        assert_eq!(c[0].verdict, Verdict::Warn, "{}", c[0].note);
        // one spacing: no convergence row
        assert!(convergence_checks(&convergence_rows(&[coarse]), &[1.0]).is_empty());
    }

    /// A seed whose drop blew up leaves the mean to the others and makes the mean unstable.
    #[test]
    fn a_seed_mean_skips_what_a_seed_did_not_read() {
        let mut bad = drop(0.5, f64::NAN, f64::NAN);
        bad.stable = false;
        bad.measured_deg = f64::NAN;
        bad.from_above_deg = None;
        bad.from_below_deg = None;
        let good = drop(0.5, 100.0, 80.0);
        let m = seed_mean(&[&good, &bad]);
        assert!(!m.stable);
        assert_eq!(m.from_above_deg, Some(100.0));
        assert!((m.measured_deg - good.measured_deg).abs() < 1e-12);
        let s = seed_spread("", vec![1.0, f64::NAN, 3.0]);
        assert_eq!((s.mean, s.n), (2.0, 2));
        assert!((s.sd - 2f64.sqrt()).abs() < 1e-12);
    }
}
