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
    /// each start's rest angle, θ(t) over the run's second half fitted as a relaxation
    /// ([`relaxation`]; NaN where the points lie on a line), and θ_rest, arccos of their
    /// cosines' mean: where the drop was going, against θ where it was
    pub advancing_rest_deg: SeedSpread,
    pub receding_rest_deg: SeedSpread,
    pub rest_deg: SeedSpread,
    /// each start's drift between the last two quarters, the last the window θ is the mean
    /// of ([`drift`])
    pub advancing_drift_deg: SeedSpread,
    pub receding_drift_deg: SeedSpread,
    /// the seed-mean drift's standard error from each run's [`drift`], √(Σ se²)/n; NaN
    /// without a drift
    pub advancing_drift_se_deg: f64,
    pub receding_drift_se_deg: f64,
    /// each start's first half's relaxation at its last quarter minus what the last quarter
    /// read ([`forecast_error`]): how far a rest angle from a run of half the length is off
    pub advancing_forecast_deg: SeedSpread,
    pub receding_forecast_deg: SeedSpread,
}

/// What one start's θ(t) says ([`start_fits`]); NaN where a fit gives nothing.
struct StartFit {
    /// the [`relaxation`] over the second half
    rest_deg: f64,
    /// the [`drift`] between the last two quarters and its standard error
    drift_deg: f64,
    drift_se_deg: f64,
    /// the [`forecast_error`]
    forecast_deg: f64,
}

impl StartFit {
    /// The fits of a drop without a trace for each start.
    const NONE: StartFit = StartFit {
        rest_deg: f64::NAN,
        drift_deg: f64::NAN,
        drift_se_deg: f64::NAN,
        forecast_deg: f64::NAN,
    };
}

/// Each start's [`StartFit`] of a bracketed drop (from above, then from below); all NaN for
/// a drop without two traces.
fn start_fits(e: &Equilibrium) -> [StartFit; 2] {
    let fit = |tr: &AngleTrace| {
        let (drift_deg, drift_se_deg) = drift(tr).unwrap_or((f64::NAN, f64::NAN));
        StartFit {
            rest_deg: relaxation(tr, 0.5 * tr.end()).map_or(f64::NAN, |r| r.rest_deg),
            drift_deg,
            drift_se_deg,
            forecast_deg: forecast_error(tr).unwrap_or(f64::NAN),
        }
    };
    match e.traces.as_slice() {
        [above, below] => [fit(above), fit(below)],
        _ => [StartFit::NONE; 2],
    }
}

/// The standard error of the seeds' mean drift of start `k`: √(Σ se²)/n over the seeds
/// with one.
fn mean_drift_se(fits: &[[StartFit; 2]], k: usize) -> f64 {
    let se: Vec<f64> = fits
        .iter()
        .map(|f| f[k].drift_se_deg)
        .filter(|x| x.is_finite())
        .collect();
    if se.is_empty() {
        return f64::NAN;
    }
    se.iter().map(|x| x * x).sum::<f64>().sqrt() / se.len() as f64
}

/// One ratio's drops of every spacing and mass (seed means, pinned ones left out) on one
/// modified Young's line twice: cos θ = cos θ∞ − κ·h/a, a size correction in supports (the
/// lattice's), and cos θ = cos θ∞ − λ/a with one λ in metres (a line tension of the liquid,
/// [`size_limits`]). Across spacings the two differ: the smaller residual says which the finite
/// drops follow, and θ∞ of the first is the large-drop angle the resolution converges to.
#[derive(Clone, Debug, Serialize)]
pub struct LatticeLimit {
    pub ratio: f64,
    pub young_deg: f64,
    /// in supports: θ∞, κ = λ/h and the largest residual (degrees)
    pub limit_deg: f64,
    pub kappa: f64,
    pub max_residual_deg: f64,
    /// in metres: θ∞, λ (m) and the largest residual (degrees)
    pub metric_limit_deg: f64,
    pub lambda_m: f64,
    pub metric_max_residual_deg: f64,
    /// the drops on the line: (spacing factor, mass in mg)
    pub drops: Vec<(f64, f64)>,
}

/// The study's record (written as JSON beside its table, as [`Validation`] is). Read back
/// ([`equilibrium_of_folders`]), only the runs are taken: the rows, limits and checks are
/// derived from them anew ([`EquilibriumConvergence::judged`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquilibriumConvergence {
    pub dim: usize,
    /// how long each drop ran (s); `None` in a record older than this field
    #[serde(default)]
    pub equilibrium_t_s: Option<f64>,
    pub levels: Vec<EquilibriumLevel>,
    /// by level, then by mass, then by ratio
    #[serde(skip_deserializing)]
    pub rows: Vec<EquilibriumRow>,
    /// per ratio, with two or more spacings ([`lattice_limits`])
    #[serde(skip_deserializing)]
    pub lattice_limits: Vec<LatticeLimit>,
    #[serde(skip_deserializing)]
    pub checks: Vec<Check>,
}

impl EquilibriumConvergence {
    /// The record of `levels`: every drop's row over its seeds, each level's equilibrium and
    /// large-drop checks on its seed means, each drop's convergence row over its two finest
    /// spacings and each ratio's limit over the spacings.
    pub fn judged(
        dim: usize,
        equilibrium_t_s: Option<f64>,
        levels: Vec<EquilibriumLevel>,
    ) -> EquilibriumConvergence {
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
        checks.extend(convergence_checks(&rows));
        let lattice_limits = lattice_limits(&levels);
        checks.extend(lattice_limit_checks(&lattice_limits));
        EquilibriumConvergence {
            dim,
            equilibrium_t_s,
            levels,
            rows,
            lattice_limits,
            checks,
        }
    }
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
        traces: Vec::new(),
    }
}

/// Run the plan's equilibrium drops (`plan.equilibrium_masses` × `plan.equilibrium_ratios`,
/// `plan.equilibrium_t`) at each of `spacings` (factors of the base's Δx, coarsest first is the
/// order they run in) and at `seeds` jitter seeds from the base's `scene.seed` on. Each seed's
/// drops run and are recorded in order of mass, then ratio, whatever order the plan lists them
/// in, so that studies of the same drops join as more seeds. With `answers`, every run is kept
/// there as it finishes and one kept before is not run again.
pub fn equilibrium_convergence(
    base: &Config,
    plan: &Plan,
    spacings: &[f64],
    seeds: usize,
    answers: Option<&crate::farm::Answers>,
) -> Result<EquilibriumConvergence, String> {
    one_count_per_mass(base)?;
    let mut plan = plan.clone();
    plan.sort_equilibrium_drops();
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
    Ok(EquilibriumConvergence::judged(
        base.scene.dim,
        Some(plan.equilibrium_t),
        levels,
    ))
}

/// One [`LatticeLimit`] per ratio (in the order the ratios first appear) with three or more
/// finite, unpinned seed-mean drops over two or more spacings.
pub fn lattice_limits(levels: &[EquilibriumLevel]) -> Vec<LatticeLimit> {
    // (spacing factor, h, the seeds' mean drop)
    let drops: Vec<(f64, f64, Equilibrium)> = levels
        .iter()
        .flat_map(|l| {
            level_means(l)
                .into_iter()
                .map(move |e| (l.spacing_factor, l.h_m, e))
        })
        .filter(|(_, _, e)| {
            e.measured_deg.is_finite() && e.contact_radius_m.is_finite() && !e.pinned()
        })
        .collect();
    distinct(drops.iter().map(|d| d.2.ratio))
        .into_iter()
        .filter_map(|r| {
            let on: Vec<&(f64, f64, Equilibrium)> =
                drops.iter().filter(|(_, _, e)| e.ratio == r).collect();
            let spacings = distinct(on.iter().map(|d| d.0));
            if on.len() < 3 || spacings.len() < 2 {
                return None;
            }
            let theta: Vec<f64> = on.iter().map(|d| d.2.measured_deg).collect();
            let in_h: Vec<f64> = on.iter().map(|d| d.1 / d.2.contact_radius_m).collect();
            let in_m: Vec<f64> = on.iter().map(|d| 1.0 / d.2.contact_radius_m).collect();
            let h = angle_limit(&in_h, &theta)?;
            let m = angle_limit(&in_m, &theta)?;
            Some(LatticeLimit {
                ratio: r,
                young_deg: on[0].2.predicted_deg,
                limit_deg: h.limit_deg,
                kappa: h.slope,
                max_residual_deg: h.max_residual_deg,
                metric_limit_deg: m.limit_deg,
                lambda_m: m.slope,
                metric_max_residual_deg: m.max_residual_deg,
                drops: on.iter().map(|d| (d.0, d.2.mass_mg)).collect(),
            })
        })
        .collect()
}

/// The lattice-limit rows: each ratio's θ∞ in supports within 5° of Young's, the metric
/// line's fit beside it in the note.
pub fn lattice_limit_checks(limits: &[LatticeLimit]) -> Vec<Check> {
    limits
        .iter()
        .map(|l| {
            let drops: Vec<String> = l
                .drops
                .iter()
                .map(|(f, m)| format!("{m} mg at Δx × {}", crate::output::short(*f)))
                .collect();
            let mut c = Check::ratio(
                format!(
                    "large-drop equilibrium angle θ∞ over the spacings, s_fw M_fw = s_fn M_fw = {}·s_ff M_ff",
                    l.ratio
                ),
                l.limit_deg,
                l.young_deg,
                "°",
                (0.0, 0.0),
                format!(
                    "cos θ = cos θ∞ − κ h/a fitted over {} (a the contact radius, h the \
                     support): κ = {:.3}, largest residual {:.1}°; with one λ in metres \
                     (cos θ∞ − λ/a) θ∞ = {:.1}°, λ = {:.3} mm, largest residual {:.1}°",
                    drops.join(", "),
                    l.kappa,
                    l.max_residual_deg,
                    l.metric_limit_deg,
                    l.lambda_m * 1e3,
                    l.metric_max_residual_deg
                ),
            );
            c.verdict = limit_verdict(l.limit_deg, l.young_deg);
            c
        })
        .collect()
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
            // each seed's starts fitted once
            let fits: Vec<[StartFit; 2]> = drops.iter().map(|e| start_fits(e)).collect();
            let f = |route: &str, g: &dyn Fn(&[StartFit; 2]) -> f64| {
                seed_spread(route, fits.iter().map(g).collect())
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
                advancing_rest_deg: f("θ_A at rest", &|f| f[0].rest_deg),
                receding_rest_deg: f("θ_R at rest", &|f| f[1].rest_deg),
                rest_deg: f("θ at rest", &|f| {
                    mean_cosine_angle_deg(f[0].rest_deg, f[1].rest_deg)
                }),
                advancing_drift_deg: f("θ_A drift", &|f| f[0].drift_deg),
                receding_drift_deg: f("θ_R drift", &|f| f[1].drift_deg),
                advancing_drift_se_deg: mean_drift_se(&fits, 0),
                receding_drift_se_deg: mean_drift_se(&fits, 1),
                advancing_forecast_deg: f("θ_A forecast", &|f| f[0].forecast_deg),
                receding_forecast_deg: f("θ_R forecast", &|f| f[1].forecast_deg),
            });
        }
    }
    rows
}

/// One row per drop (mass, ratio) read at two or more spacings: its seed means at its two
/// finest spacings within [`CONVERGED_DEG`], and the seed sd at both at most [`SEED_SD_DEG`]
/// (with one seed the sd is not judged).
pub fn convergence_checks(rows: &[EquilibriumRow]) -> Vec<Check> {
    distinct(rows.iter().map(|r| (r.mass_mg, r.ratio)))
        .into_iter()
        .filter_map(|(mass, ratio)| {
            let mut at: Vec<&EquilibriumRow> = rows
                .iter()
                .filter(|r| r.mass_mg == mass && r.ratio == ratio)
                .collect();
            at.sort_by(|a, b| a.spacing_factor.total_cmp(&b.spacing_factor));
            let (fine, coarse) = (*at.first()?, *at.get(1)?);
            let (f0, f1) = (fine.spacing_factor, coarse.spacing_factor);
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
                    "θ {} and {} (seed mean ± sd over {} and {} seeds): they differ by \
                     {diff:+.1}° (within {CONVERGED_DEG}° passes){}",
                    mean_sd(&fine.theta_deg, "°"),
                    mean_sd(&coarse.theta_deg, "°"),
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

/// A seed mean (in `unit`), with its sd where two or more seeds read it: one seed has no
/// spread to show.
fn mean_sd(x: &SeedSpread, unit: &str) -> String {
    match x.n {
        0 => "–".to_string(),
        1 => format!("{:.1}{unit}", x.mean),
        _ => format!("{:.1}{unit} ± {:.1}{unit}", x.mean, x.sd),
    }
}

/// A seed-mean drift with its sign and its standard error `se`.
fn with_se(x: &SeedSpread, se: f64) -> String {
    match x.n {
        0 => "–".to_string(),
        _ => format!("{:+.1} ± {se:.1}", x.mean),
    }
}

/// A seed-mean figure with its sign ([`mean_sd`] otherwise).
fn signed(x: &SeedSpread) -> String {
    match x.n {
        0 => "–".to_string(),
        1 => format!("{:+.1}", x.mean),
        _ => format!("{:+.1} ± {:.1}", x.mean, x.sd),
    }
}

/// The study as Markdown: the checks, then every drop's row.
pub fn equilibrium_convergence_markdown(s: &EquilibriumConvergence) -> String {
    let mut out = format!(
        "# Equilibrium angles at several resolutions, {}D\n\nEach spacing is the base at Δx × f with h/Δx, the drops' masses and the mean-field σ kept, c ∝ f^−½ (the cohesive compression kept) and Δt at the base's fraction of the sound CFL limit. Drops on a uniformly wetted wall without gravity, started above and below Young's angle (θ_A, θ_R); θ is arccos of their cosines' mean. Means ± sample sd over the seeds.{}\n\n{}\n",
        s.dim,
        s.equilibrium_t_s.map_or(String::new(), |t| format!(
            " Each drop ran {t} s, its angle the mean over the last quarter."
        )) + " Each start's drift is the slope between its θ(t)'s means over the third and the last quarter times a quarter's length (a line's slope × T/4; part of an oscillation longer than a quarter tilts it far less than a line through one quarter), ± its standard error from the scatter about the second half's line, widened for the readings' lag-one autocorrelation; its angle at rest is θ(t) over the second half fitted as θ_rest + A·e^(−t/τ), or its mean where the points lie on a flat line (drift within two standard errors of zero; – where they lie on a sloped one or the record has no θ(t)); its forecast error is the same fit of the run's first half (T/4 to T/2) at the last quarter's samples minus what they read: how far a rest angle from a run of half the length is off.",
        markdown(&s.checks)
    );
    out += "| Δx × | Δx (mm) | h (mm) | c (m/s) | Δt (s) | mass (mg) | particles | ratio | Young (°) | seeds read | θ (°) | θ − Young (°) | θ_A (°) | θ_R (°) | a/h | first layer (Δx) | θ_A / θ_R drift, last two quarters (°) | θ_A / θ_R at rest (°) | θ at rest (°) | θ_A / θ_R forecast error (°) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    let pm = |x: &SeedSpread| mean_sd(x, "");
    for r in &s.rows {
        let l = s
            .levels
            .iter()
            .find(|l| l.spacing_factor == r.spacing_factor && l.masses_mg.contains(&r.mass_mg))
            .expect("a row's level");
        out += &format!(
            "| {} | {:.4} | {:.4} | {:.2} | {:.3e} | {} | {} | {} | {:.1} | {}/{} | {} | {:+.1} | {} | {} | {:.2} | {:.3} | {} / {} | {} / {} | {} | {} / {} |\n",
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
            with_se(&r.advancing_drift_deg, r.advancing_drift_se_deg),
            with_se(&r.receding_drift_deg, r.receding_drift_se_deg),
            pm(&r.advancing_rest_deg),
            pm(&r.receding_rest_deg),
            pm(&r.rest_deg),
            signed(&r.advancing_forecast_deg),
            signed(&r.receding_forecast_deg),
        );
    }
    out
}

/// The saved studies of `dirs` (each a folder with the `equilibrium.json` and `config.toml`
/// that `dropcal validate --equilibrium` writes) as one record, judged anew
/// ([`EquilibriumConvergence::judged`]): their levels in the folders' order, a level of the
/// same spacing and masses as an earlier one joined to it as more seeds (the same drops) or as
/// more drops (the same seeds, other ratios: a study run one ratio at a time). Refused: a
/// missing or malformed file, folders of another dimension, base configuration (but for
/// `scene.seed`) or drop time, a seed twice, a drop twice, and levels that share only some
/// masses.
pub fn equilibrium_of_folders(
    dirs: &[std::path::PathBuf],
) -> Result<(Config, EquilibriumConvergence), String> {
    let mut base: Option<(Config, String, &std::path::Path)> = None;
    let mut dim = 0;
    let mut t: Option<f64> = None;
    let mut levels: Vec<EquilibriumLevel> = Vec::new();
    if dirs.is_empty() {
        return Err("no saved equilibrium study given".into());
    }
    for dir in dirs {
        let cfg_path = dir.join("config.toml");
        let text = std::fs::read_to_string(&cfg_path)
            .map_err(|e| format!("cannot read {}: {e}", cfg_path.display()))?;
        let cfg =
            Config::from_toml_text(&text).map_err(|e| format!("{}: {e}", cfg_path.display()))?;
        let saved: EquilibriumConvergence = crate::results::read_json(
            &dir.join("equilibrium.json"),
            "an equilibrium study (dropcal validate --equilibrium)",
        )?;
        // the seeds are the levels' own: a study run from another `scene.seed` joins
        let toml = |c: &Config, seed: u64| {
            let mut c = c.clone();
            c.scene.seed = seed;
            c.to_toml()
        };
        match &base {
            None => {
                dim = saved.dim;
                base = Some((cfg.clone(), toml(&cfg, cfg.scene.seed), dir));
            }
            Some((first_cfg, first, first_dir)) => {
                if saved.dim != dim {
                    return Err(format!(
                        "{}: a {}D study, {} is {dim}D",
                        dir.display(),
                        saved.dim,
                        first_dir.display()
                    ));
                }
                let this = toml(&cfg, first_cfg.scene.seed);
                if let Some((a, b)) = first.lines().zip(this.lines()).find(|(a, b)| a != b) {
                    return Err(format!(
                        "{}: another base configuration than {}'s (`{b}` against `{a}`)",
                        dir.display(),
                        first_dir.display()
                    ));
                }
            }
        }
        if let Some(s) = saved.equilibrium_t_s {
            match t {
                Some(t0) if t0 != s => {
                    return Err(format!(
                        "{}: drops run for {s} s, the other folders' for {t0} s",
                        dir.display()
                    ));
                }
                _ => t = Some(s),
            }
        }
        for mut l in saved.levels {
            // each seed's drops in order of mass, then ratio: a folder written before the study
            // sorted its plan holds them in the order `--equilibrium-ratios` gave
            for runs in &mut l.runs {
                runs.sort_by(by_drop);
            }
            let at = |what: &str| {
                format!(
                    "{}: the level at Δx × {} {what}",
                    dir.display(),
                    crate::output::short(l.spacing_factor)
                )
            };
            if l.runs.is_empty()
                || l.runs.len() != l.seeds.len()
                || l.runs.iter().any(|r| r.len() != l.runs[0].len())
            {
                return Err(at("does not hold one run list per seed"));
            }
            let same = |o: &EquilibriumLevel| {
                o.spacing_factor == l.spacing_factor && o.masses_mg == l.masses_mg
            };
            if let Some(o) = levels.iter_mut().find(|o| same(o)) {
                let drops = |r: &[Equilibrium]| -> Vec<(f64, f64)> {
                    r.iter().map(|e| (e.mass_mg, e.ratio)).collect()
                };
                let (earlier, these) = (drops(&o.runs[0]), drops(&l.runs[0]));
                if earlier == these {
                    // more seeds of the same drops
                    if let Some(s) = l.seeds.iter().find(|s| o.seeds.contains(s)) {
                        return Err(at(&format!("has seed {s} in an earlier folder too")));
                    }
                    o.seeds.extend(l.seeds);
                    o.runs.extend(l.runs);
                    continue;
                }
                if o.seeds == l.seeds && these.iter().all(|d| !earlier.contains(d)) {
                    // more drops of the same seeds, kept in order of mass, then ratio
                    for (runs, more) in o.runs.iter_mut().zip(l.runs) {
                        runs.extend(more);
                        runs.sort_by(by_drop);
                    }
                    continue;
                }
                return Err(at(&format!(
                    "has seeds {:?} and drops (mg, ratio) {these:?}, an earlier folder's level \
                     seeds {:?} and drops {earlier:?}: a level joins one of the same drops as \
                     more seeds, or one of the same seeds as other drops",
                    l.seeds, o.seeds
                )));
            }
            let overlap = levels.iter().any(|o| {
                o.spacing_factor == l.spacing_factor
                    && o.masses_mg.iter().any(|m| l.masses_mg.contains(m))
            });
            if overlap {
                return Err(at(&format!(
                    "shares some of its masses {:?} mg with an earlier folder's level",
                    l.masses_mg
                )));
            }
            levels.push(l);
        }
    }
    let (cfg, _, _) = base.expect("one folder at least");
    Ok((cfg, EquilibriumConvergence::judged(dim, t, levels)))
}

/// Drops in order of mass, then ratio.
fn by_drop(a: &Equilibrium, b: &Equilibrium) -> std::cmp::Ordering {
    a.mass_mg
        .total_cmp(&b.mass_mg)
        .then(a.ratio.total_cmp(&b.ratio))
}

/// `dropcal report --equilibrium`: [`equilibrium_of_folders`] written into `out` as
/// equilibrium.md/.csv/.json and the base's config.toml, each atomically; returns the
/// Markdown's path.
pub fn write_equilibrium_of_folders(
    out: &std::path::Path,
    dirs: &[std::path::PathBuf],
) -> Result<std::path::PathBuf, String> {
    let (cfg, s) = equilibrium_of_folders(dirs)?;
    crate::output::write_files(out, &equilibrium_files(&s, &cfg))?;
    Ok(out.join("equilibrium.md"))
}

/// The files of a study's folder, by name, the table (equilibrium.md) first: the checks
/// (equilibrium.csv), the record (equilibrium.json), every start's θ(t)
/// (equilibrium_traces.csv, [`traces_csv`]) and the base's config.toml.
pub fn equilibrium_files(
    s: &EquilibriumConvergence,
    base: &Config,
) -> Vec<(&'static str, Vec<u8>)> {
    vec![
        (
            "equilibrium.md",
            equilibrium_convergence_markdown(s).into_bytes(),
        ),
        ("equilibrium.csv", csv(&s.checks)),
        (
            "equilibrium.json",
            serde_json::to_string_pretty(s)
                .expect("serialises")
                .into_bytes(),
        ),
        ("equilibrium_traces.csv", traces_csv(s).into_bytes()),
        ("config.toml", base.to_toml().into_bytes()),
    ]
}

/// Every run's θ(t) as CSV: spacing factor, seed, mass, ratio, start (`above`, `below`, or
/// `block` for a block start), time and angle, one row per sample; only the header for
/// records without traces.
pub fn traces_csv(s: &EquilibriumConvergence) -> String {
    let mut out = String::from("spacing_factor,seed,mass_mg,ratio,start,t_s,theta_deg\n");
    for l in &s.levels {
        for (seed, runs) in l.seeds.iter().zip(&l.runs) {
            for e in runs {
                let starts: &[&str] = if e.traces.len() == 2 {
                    &["above", "below"]
                } else {
                    &["block"]
                };
                for (tr, start) in e.traces.iter().zip(starts) {
                    for (t, th) in tr.t_s.iter().zip(&tr.theta_deg) {
                        out += &format!(
                            "{},{seed},{},{},{start},{t},{th}\n",
                            l.spacing_factor, e.mass_mg, e.ratio
                        );
                    }
                }
            }
        }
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

    /// A row reads each start's θ(t): a relaxation gives its rest angle and foretells its
    /// last quarter, a creeping start its drift and no rest angle; the traces' CSV holds every
    /// sample once, and a drop without traces reads none of it.
    #[test]
    fn the_rows_say_how_far_each_start_had_still_to_go() {
        let trace = |f: &dyn Fn(f64) -> f64| {
            let t_s: Vec<f64> = (0..=160).map(|i| i as f64 * 1e-3).collect();
            let theta_deg = t_s.iter().map(|&t| f(t)).collect();
            AngleTrace { t_s, theta_deg }
        };
        let relaxing = trace(&|t| 77.0 + 20.0 * (-t / 0.02).exp());
        let creeping = trace(&|t| 60.0 + 50.0 * t);
        let mut e = drop(0.7, 77.0, 68.0);
        e.traces = vec![relaxing, creeping];
        let mut l = level(0.5, &[(77.0, 68.0), (77.0, 68.0)]);
        l.runs = vec![vec![e.clone()], vec![e.clone()]];
        let r = &convergence_rows(std::slice::from_ref(&l))[0];
        assert_eq!(r.advancing_rest_deg.n, 2);
        assert!((r.advancing_rest_deg.mean - 77.0).abs() < 1e-6, "{r:?}");
        assert!(r.advancing_forecast_deg.mean.abs() < 1e-6, "{r:?}");
        // 20·e^(−t/0.02)'s mean over the last quarter minus over the third: about
        // 10·(e^−6 − e^−8) − 10·(e^−4 − e^−6)
        let tail = 10.0 * ((-6f64).exp() - (-8f64).exp()) - 10.0 * ((-4f64).exp() - (-6f64).exp());
        assert!(
            (r.advancing_drift_deg.mean / tail - 1.0).abs() < 0.2,
            "{r:?}"
        );
        // the line: 50 °/s over a quarter, 0.04 s, no rest angle, a first half that cannot
        // curve towards one
        assert_eq!(r.receding_rest_deg.n, 0);
        assert_eq!(r.rest_deg.n, 0);
        assert!((r.receding_drift_deg.mean - 2.0).abs() < 1e-9, "{r:?}");
        assert!(r.receding_drift_se_deg < 1e-9);
        assert_eq!(r.receding_forecast_deg.n, 0);
        // two seeds' drifts of one line: the mean's se is each one's over √2
        let one = drift(&e.traces[0]).unwrap().1;
        assert!((r.advancing_drift_se_deg - one / 2f64.sqrt()).abs() < 1e-12);
        let s = EquilibriumConvergence::judged(3, Some(0.16), vec![l.clone()]);
        let csv = traces_csv(&s);
        assert_eq!(csv.lines().count(), 1 + 2 * 2 * 161);
        assert!(csv.contains("\n0.5,2,10,0.7,below,0.16"), "{csv}");
        let md = equilibrium_convergence_markdown(&s);
        assert!(
            md.contains("| -0.1 ± 0.0 / +2.0 ± 0.0 | 77.0 ± 0.0 / – | – |"),
            "{md}"
        );
        // records without traces: a header only, and every new column empty
        l.runs = vec![vec![drop(0.7, 77.0, 68.0)]];
        l.seeds = vec![1];
        let s = EquilibriumConvergence::judged(3, Some(0.16), vec![l]);
        assert_eq!(traces_csv(&s).lines().count(), 1);
        assert!(equilibrium_convergence_markdown(&s).contains("| – / – | – / – | – | – / – |"));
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
        let c = convergence_checks(&rows);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].verdict, Verdict::Pass, "{}", c[0].note);
        assert!(
            c[0].check.contains("× 0.5 against × 0.667"),
            "{}",
            c[0].check
        );
        // a gap of 3° between the two finest fails, as does a seed sd above 3°
        let far = level(2.0 / 3.0, &[(103.5, 93.5), (104.5, 94.5)]);
        let c = convergence_checks(&convergence_rows(&[far, mid.clone()]));
        assert_eq!(c[0].verdict, Verdict::Warn);
        let noisy = level(2.0 / 3.0, &[(96.0, 86.0), (106.0, 96.0)]);
        let c = convergence_checks(&convergence_rows(&[noisy, mid]));
        assert_eq!(c[0].verdict, Verdict::Warn, "{}", c[0].note);
        // one spacing: no convergence row
        assert!(convergence_checks(&convergence_rows(&[coarse])).is_empty());
    }

    /// Drops whose angle follows their size in supports fall on one line in h/a whatever the
    /// spacing, and off the line in metres; a pinned drop stays off both; one spacing gives
    /// no line.
    #[test]
    fn the_lattice_limit_separates_supports_from_metres() {
        let on_line = |limit: f64, kappa: f64, h_over_a: f64| {
            (limit.to_radians().cos() - kappa * h_over_a)
                .acos()
                .to_degrees()
        };
        let lvl = |f: f64| {
            let h = 6e-4 * f;
            let mut runs = Vec::new();
            for (mass, a) in [(10.0, 1.2e-3), (30.0, 1.8e-3)] {
                for (ratio, limit, young) in [(0.3, 110.0, 113.6), (0.5, 97.0, 90.0)] {
                    let t = on_line(limit, 0.3, h / a);
                    runs.push(Equilibrium {
                        mass_mg: mass,
                        contact_radius_m: a,
                        predicted_deg: young,
                        measured_deg: t,
                        ..bracketed(ratio, t + 1.0, t - 1.0)
                    });
                }
            }
            EquilibriumLevel {
                masses_mg: vec![10.0, 30.0],
                particles: vec![1320, 3960],
                runs: vec![runs],
                ..level(f, &[(0.0, 0.0)])
            }
        };
        let mut levels = vec![lvl(1.0), lvl(2.0 / 3.0), lvl(0.5)];
        // a pinned 10 mg drop at 0.3 on the finest spacing is left out of its line
        levels[2].runs[0][0].from_above_deg = Some(150.0);
        levels[2].runs[0][0].from_below_deg = Some(100.0);
        let l = lattice_limits(&levels);
        assert_eq!(l.len(), 2);
        assert_eq!(l[0].drops.len(), 5);
        assert!(!l[0].drops.contains(&(0.5, 10.0)));
        assert_eq!(l[1].drops.len(), 6);
        for (x, limit) in l.iter().zip([110.0, 97.0]) {
            assert!((x.limit_deg - limit).abs() < 1e-9, "{x:?}");
            assert!((x.kappa - 0.3).abs() < 1e-9, "{x:?}");
            assert!(x.max_residual_deg < 1e-9, "{x:?}");
            // the same drops with one λ in metres: each radius reads three angles
            assert!(x.metric_max_residual_deg > 1.0, "{x:?}");
        }
        let c = lattice_limit_checks(&l);
        assert_eq!(c[0].verdict, Verdict::Pass, "{}", c[0].note);
        assert_eq!(c[1].verdict, Verdict::Warn, "{}", c[1].note);
        assert!(c[0].note.contains("30 mg at Δx × 0.5"), "{}", c[0].note);
        assert!(lattice_limits(&levels[..1]).is_empty());
    }

    /// Saved studies join: more seeds of a level's drops are appended to it, other masses
    /// stay their own level, and a seed twice, a partial overlap of masses, another base or
    /// another dimension are refused, naming the folder.
    #[test]
    fn saved_studies_join_by_seed_and_refuse_what_does_not_fit() {
        let root = std::env::temp_dir().join(format!("dropcal-eq-join-{}", std::process::id()));
        let base = Config::defaults(3).unwrap();
        let save = |name: &str, cfg: &Config, levels: Vec<EquilibriumLevel>| {
            let dir = root.join(name);
            let s = EquilibriumConvergence::judged(3, Some(0.08), levels);
            let json = serde_json::to_string_pretty(&s).unwrap();
            let toml = cfg.to_toml();
            let files: [(&str, &[u8]); 2] = [
                ("equilibrium.json", json.as_bytes()),
                ("config.toml", toml.as_bytes()),
            ];
            crate::output::write_files(&dir, &files).unwrap();
            dir
        };
        let seeded = |f: f64, seeds: &[u64], mass: f64| {
            let mut l = level(f, &vec![(100.0, 90.0); seeds.len()]);
            l.seeds = seeds.to_vec();
            l.masses_mg = vec![mass];
            for r in &mut l.runs {
                r[0].mass_mg = mass;
            }
            l
        };
        let a = save(
            "a",
            &base,
            vec![seeded(1.0, &[1, 2], 10.0), seeded(0.5, &[1, 2], 10.0)],
        );
        let mut later = base.clone();
        later.scene.seed = 3;
        let b = save("b", &later, vec![seeded(0.5, &[3], 10.0)]);
        let c = save("c", &base, vec![seeded(0.5, &[1], 30.0)]);
        let (_, s) = equilibrium_of_folders(&[a.clone(), b.clone(), c.clone()]).unwrap();
        assert_eq!(s.levels.len(), 3);
        assert_eq!(s.levels[1].seeds, vec![1, 2, 3]);
        assert_eq!(s.equilibrium_t_s, Some(0.08));
        let fine10 = s
            .rows
            .iter()
            .find(|r| r.spacing_factor == 0.5 && r.mass_mg == 10.0)
            .unwrap();
        assert_eq!(fine10.theta_deg.n, 3);
        // one folder alone reads back as it was judged
        let (_, alone) = equilibrium_of_folders(std::slice::from_ref(&a)).unwrap();
        let saved: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(a.join("equilibrium.json")).unwrap())
                .unwrap();
        assert_eq!(serde_json::to_value(&alone).unwrap(), saved);
        let err = |dirs: &[std::path::PathBuf]| equilibrium_of_folders(dirs).unwrap_err();
        let e = err(&[a.clone(), a.clone()]);
        assert!(e.contains("has seed 1 in an earlier folder too"), "{e}");
        let mixed = save(
            "mixed",
            &base,
            vec![{
                let mut l = seeded(0.5, &[4], 10.0);
                l.masses_mg = vec![10.0, 30.0];
                l
            }],
        );
        let e = err(&[a.clone(), mixed]);
        assert!(e.contains("shares some of its masses"), "{e}");
        // the same seeds at another ratio join as more drops, in order of ratio
        let ratio = |f: f64, seeds: &[u64], r: f64| {
            let mut l = seeded(f, seeds, 10.0);
            for run in &mut l.runs {
                run[0].ratio = r;
            }
            l
        };
        let r03 = save("r03", &base, vec![ratio(1.0, &[1, 2], 0.3)]);
        let (_, s) = equilibrium_of_folders(&[a.clone(), r03.clone()]).unwrap();
        assert_eq!(s.levels.len(), 2);
        assert_eq!(s.levels[0].seeds, vec![1, 2]);
        for run in &s.levels[0].runs {
            let ratios: Vec<f64> = run.iter().map(|e| e.ratio).collect();
            assert_eq!(ratios, vec![0.3, 0.5]);
        }
        assert_eq!(s.rows.iter().filter(|r| r.spacing_factor == 1.0).count(), 2);
        // … but not other seeds of other drops, nor a drop twice with other seeds
        let r07 = save("r07", &later, vec![ratio(1.0, &[3], 0.7)]);
        let e = err(&[a.clone(), r07]);
        assert!(
            e.contains("a level joins one of the same drops as more seeds"),
            "{e}"
        );
        let e = err(&[a.clone(), r03.clone(), r03.clone()]);
        assert!(e.contains("has seeds [1, 2] and drops"), "{e}");
        // a study that ran its ratios in another order joins as more seeds of the same drops
        let mut both = ratio(1.0, &[3], 0.5);
        let mut r03_of_3 = both.runs[0][0].clone();
        r03_of_3.ratio = 0.3;
        both.runs[0].push(r03_of_3);
        let swapped = save("swapped", &later, vec![both]);
        let (_, s) = equilibrium_of_folders(&[a.clone(), r03, swapped]).unwrap();
        assert_eq!(s.levels[0].seeds, vec![1, 2, 3]);
        let ratios: Vec<f64> = s.levels[0].runs[2].iter().map(|e| e.ratio).collect();
        assert_eq!(ratios, vec![0.3, 0.5]);
        let mut other = base.clone();
        other.fluid.c = 20.0;
        let d = save("d", &other, vec![seeded(0.5, &[5], 20.0)]);
        let e = err(&[a.clone(), d.clone()]);
        assert!(
            e.contains("another base configuration") && e.contains("/d"),
            "{e}"
        );
        let e = err(&[a.clone(), root.join("none")]);
        assert!(e.contains("cannot read") && e.contains("none"), "{e}");
        std::fs::write(c.join("equilibrium.json"), "{").unwrap();
        let e = err(&[a, c]);
        assert!(e.contains("not an equilibrium study"), "{e}");
        assert!(err(&[]).contains("no saved equilibrium study"));
        std::fs::remove_dir_all(&root).ok();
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
