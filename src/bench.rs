//! Run time against error: the same droplet at several resolutions (particle spacing, and the
//! support h/Δx) and time steps (fractions of the acoustic CFL limit, fixed and adaptive), each
//! run's wall time and throughput next to its angles' deviation from experiment and from the
//! finest run, so a user can pick a resolution.
//!
//! Changing the resolution keeps the droplet's mass and its mean-field surface tension: Δx
//! scales by `f` (h with it, h/Δx fixed), the particle mass by f^D, the particle count by
//! f^−D, and the strengths s by the ratio of the Kirkwood–Buff factors
//! ([`crate::validate::kirkwood_buff_sigma`]), which in 3D with h = 2Δx means s ∝ Δx. The
//! particle mass follows the lattice's kernel sum, so every point starts at the base's
//! summation density: for h = 2.5Δx that makes the particles (and the droplet) 2.5 % heavier in
//! 2D and 4.5 % in 3D.

use crate::calibrate::objective::deviation_pct;
use crate::config::Config;
use crate::experiment::Observation;
use crate::output::{short, write_atomic};
use crate::results::nan;
use crate::run;
use crate::sph::integrate;
use crate::validate::at_spacing;
pub use crate::validate::{cohesion_keeping_sound_speed, lattice_kernel_sum};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One benchmark point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub sweep: String,
    /// Δx relative to the base configuration's
    pub spacing_factor: f64,
    /// h/Δx; None: the base's
    pub h_over_dx: Option<f64>,
    /// Δt/(0.25·h/c); None: adaptive
    pub dt_factor: Option<f64>,
    /// the start jitter's seed; None: the base's
    pub seed: Option<u64>,
    /// scale the speed of sound as Δx^−½ ([`cohesion_keeping_sound_speed`]); false: the base's c
    pub keep_compression: bool,
}

/// Its outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchRow {
    pub sweep: String,
    pub spacing_factor: f64,
    pub h_over_dx: f64,
    pub seed: u64,
    pub dt_over_cfl: Option<f64>,
    pub adaptive: bool,
    pub n_fluid: usize,
    pub dx_m: f64,
    pub h_m: f64,
    pub steps: u64,
    /// the simulated time the run reached (s): its end time, or less where the droplet left
    /// the wall's lower end or the run blew up; NaN in records older than it
    #[serde(default = "nan")]
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub steps_per_s: f64,
    pub fluid_particle_steps_per_s: f64,
    pub stable: bool,
    pub status: Option<String>,
    pub receding_deg: Option<f64>,
    pub advancing_deg: Option<f64>,
    pub receding_err_deg: Option<f64>,
    pub advancing_err_deg: Option<f64>,
    /// mean of the θR and θA relative deviations from experiment (%)
    pub dev_experiment_pct: Option<f64>,
    /// mean |Δθ| of θR and θA against the finest run (°)
    pub diff_finest_deg: Option<f64>,
    /// on the Pareto front of (wall time, difference from the finest run)
    pub pareto: bool,
}

/// The sweep: resolution (five spacings, or three with `quick`), a support half a spacing
/// wider than the base's at the base spacing, and Δt at 0.4, 0.8 and 1.2 CFL and adaptive at
/// the base spacing.
pub fn plan(quick: bool, base: &Config) -> Vec<Point> {
    let p = |sweep: &str, spacing_factor, h_over_dx, dt_factor| Point {
        sweep: sweep.to_string(),
        spacing_factor,
        h_over_dx,
        dt_factor,
        seed: None,
        keep_compression: false,
    };
    let spacings: &[f64] = if quick {
        &[1.4, 1.2, 1.0]
    } else {
        &[1.4, 1.2, 1.0, 0.85, 0.7]
    };
    let mut v: Vec<Point> = spacings
        .iter()
        .map(|&f| p("spacing", f, None, Some(0.8)))
        .collect();
    v.push(p(
        "support",
        1.0,
        Some(base_h_over_dx(base) + 0.5),
        Some(0.8),
    ));
    for f in [0.4, 1.2] {
        v.push(p("time step", 1.0, None, Some(f)));
    }
    v.push(p("time step", 1.0, None, None));
    v
}

/// The base's support in lattice spacings.
pub fn base_h_over_dx(base: &Config) -> f64 {
    base.sph.h / base.dx()
}

/// The spacings of the convergence study: Δx, Δx/1.5 and Δx/2 of the base.
pub const CONVERGENCE_SPACINGS: [f64; 3] = [1.0, 1.0 / 1.5, 0.5];

/// The convergence study: each of [`CONVERGENCE_SPACINGS`] (mass and σ_eff kept, the base's
/// h/Δx) with start-jitter seeds 1..=`seeds`, Δt at 0.8 of the acoustic CFL limit.
pub fn convergence_plan(seeds: u64) -> Vec<Point> {
    CONVERGENCE_SPACINGS
        .iter()
        .flat_map(|&f| {
            (1..=seeds).map(move |seed| Point {
                sweep: "convergence".into(),
                spacing_factor: f,
                h_over_dx: None,
                dt_factor: Some(0.8),
                seed: Some(seed),
                keep_compression: true,
            })
        })
        .collect()
}

/// One resolution of the convergence study: its seeds' angles as mean ± sample sd.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceRow {
    pub spacing_factor: f64,
    pub n_fluid: usize,
    pub seeds: usize,
    /// seeds whose run stayed stable and gave both angles
    pub read: usize,
    pub receding_mean_deg: f64,
    pub receding_sd_deg: f64,
    pub advancing_mean_deg: f64,
    pub advancing_sd_deg: f64,
    /// the statuses of the seeds, e.g. "retent ×3"
    pub statuses: String,
    /// mean wall time of one run (s)
    pub wall_time_s: f64,
    /// wall time per simulated second (s/s): the mean over the seeds of each run's wall time
    /// over the simulated time it reached (a droplet that leaves the wall ends early)
    pub cost_per_sim_s: f64,
    pub fluid_particle_steps_per_s: f64,
}

/// Group the convergence runs by spacing (coarse to fine); `t_end` is the plan's simulated
/// time, the cost's divisor for records that lack the time a run reached.
pub fn convergence_rows(rows: &[BenchRow], t_end: f64) -> Vec<ConvergenceRow> {
    let mut out = Vec::new();
    for &f in &CONVERGENCE_SPACINGS {
        let g: Vec<&BenchRow> = rows
            .iter()
            .filter(|r| r.sweep == "convergence" && r.spacing_factor == f)
            .collect();
        if g.is_empty() {
            continue;
        }
        let ok: Vec<&&BenchRow> = g
            .iter()
            .filter(|r| r.stable && r.receding_deg.is_some() && r.advancing_deg.is_some())
            .collect();
        let ms = |xs: Vec<f64>| {
            crate::stats::mean_and_variance(xs.into_iter())
                .map(|(m, v)| (m, v.sqrt()))
                .unwrap_or((f64::NAN, f64::NAN))
        };
        let (rm, rsd) = ms(ok.iter().map(|r| r.receding_deg.unwrap()).collect());
        let (am, asd) = ms(ok.iter().map(|r| r.advancing_deg.unwrap()).collect());
        let mut counts = std::collections::BTreeMap::<String, usize>::new();
        for r in &g {
            let s = if r.stable {
                r.status.clone().unwrap_or_else(|| "–".into())
            } else {
                "UNSTABLE".into()
            };
            *counts.entry(s).or_default() += 1;
        }
        let statuses = counts
            .iter()
            .map(|(s, n)| format!("{s} ×{n}"))
            .collect::<Vec<_>>()
            .join(", ");
        let wall = g.iter().map(|r| r.wall_time_s).sum::<f64>() / g.len() as f64;
        out.push(ConvergenceRow {
            spacing_factor: f,
            n_fluid: g[0].n_fluid,
            seeds: g.len(),
            read: ok.len(),
            receding_mean_deg: rm,
            receding_sd_deg: rsd,
            advancing_mean_deg: am,
            advancing_sd_deg: asd,
            statuses,
            wall_time_s: wall,
            cost_per_sim_s: g
                .iter()
                .map(|r| {
                    let t = if r.sim_time_s > 0.0 {
                        r.sim_time_s
                    } else {
                        t_end
                    };
                    r.wall_time_s / t
                })
                .sum::<f64>()
                / g.len() as f64,
            fluid_particle_steps_per_s: g.iter().map(|r| r.fluid_particle_steps_per_s).sum::<f64>()
                / g.len() as f64,
        });
    }
    out
}

/// The convergence criteria on the two finest resolutions: seed means within 2°
/// and every seed sd at most 3°; each line a criterion with its measured value.
pub fn convergence_verdict(rows: &[ConvergenceRow]) -> Vec<(String, bool)> {
    let mut v = Vec::new();
    if rows.len() < 2 {
        v.push(("fewer than two resolutions read".to_string(), false));
        return v;
    }
    let (a, b) = (&rows[rows.len() - 2], &rows[rows.len() - 1]);
    for (name, x, y) in [
        ("θR", a.receding_mean_deg, b.receding_mean_deg),
        ("θA", a.advancing_mean_deg, b.advancing_mean_deg),
    ] {
        let d = (x - y).abs();
        v.push((
            format!(
                "{name} seed mean Δx×{} → Δx×{}: |Δ| = {d:.1}° (≤ 2°)",
                short(a.spacing_factor),
                short(b.spacing_factor)
            ),
            d <= 2.0,
        ));
    }
    for r in [a, b] {
        let sd = r.receding_sd_deg.max(r.advancing_sd_deg);
        v.push((
            format!(
                "seed sd at Δx×{}: θR {:.1}°, θA {:.1}° (≤ 3°, {} of {} seeds read)",
                short(r.spacing_factor),
                r.receding_sd_deg,
                r.advancing_sd_deg,
                r.read,
                r.seeds
            ),
            sd <= 3.0 && r.read == r.seeds,
        ));
    }
    v
}

/// The convergence table and its verdict as Markdown.
pub fn convergence_markdown(rows: &[ConvergenceRow]) -> String {
    let mut s = String::from(
        "| Δx factor | fluid particles | seeds read | θR seed mean ± sd (°) | θA seed mean ± sd (°) | statuses | wall per run (s) | wall per simulated s | particle-steps/s |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {}/{} | {:.1} ± {:.1} | {:.1} ± {:.1} | {} | {:.1} | {:.0} | {:.3e} |\n",
            short(r.spacing_factor),
            r.n_fluid,
            r.read,
            r.seeds,
            r.receding_mean_deg,
            r.receding_sd_deg,
            r.advancing_mean_deg,
            r.advancing_sd_deg,
            r.statuses,
            r.wall_time_s,
            r.cost_per_sim_s,
            r.fluid_particle_steps_per_s
        );
    }
    s += "\n";
    for (line, ok) in convergence_verdict(rows) {
        s += &format!("- {} {line}\n", if ok { "pass" } else { "FAIL" });
    }
    s
}

/// The configuration of a point, from the base (which must use Δx = h/2 by default or set it).
pub fn configure(base: &Config, pt: &Point) -> Result<Config, String> {
    let h_over_dx = pt.h_over_dx.unwrap_or_else(|| base_h_over_dx(base));
    let mut c = at_spacing(base, pt.spacing_factor, h_over_dx, pt.keep_compression);
    if let Some(seed) = pt.seed {
        c.scene.seed = seed;
    }
    let n0 = crate::scene::mass_count(base);
    let d = base.scene.dim as i32;
    c.scene.n_particles = ((n0 as f64) * pt.spacing_factor.powi(-d)).round() as usize;
    let h = c.sph.h;
    let cfl = integrate::dt_sound(h, c.fluid.c, 0.25);
    match pt.dt_factor {
        Some(f) => {
            c.sph.dt = f * cfl;
            c.sph.adaptive_dt = false;
        }
        None => {
            c.sph.dt = cfl;
            c.sph.adaptive_dt = true;
        }
    }
    c.validate().map_err(|e| e.to_string())?;
    Ok(c)
}

/// One benchmark point as a farm task ([`run_point`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchTask {
    pub base: Config,
    pub point: Point,
    pub obs: Vec<Observation>,
}

impl crate::farm::Work for BenchTask {
    type Out = BenchRow;
    const KIND: &'static str = "bench";
    fn label(&self) -> String {
        format!(
            "the bench point {} ×{} Δx, seed {:?}",
            self.point.sweep, self.point.spacing_factor, self.point.seed
        )
    }
    fn run(&self) -> BenchRow {
        run_point(&self.base, &self.point, &self.obs)
    }
}

/// Run every point one after the other, each with all the threads (so wall times compare;
/// over MPI each rank runs one at a time). With `answers`, each finished point is kept there and
/// a point kept before is not run again (its row, wall time included, is the one measured then).
pub fn run_all(
    base: &Config,
    points: &[Point],
    obs: &[Observation],
    answers: Option<&crate::farm::Answers>,
) -> Vec<BenchRow> {
    let tasks: Vec<BenchTask> = points
        .iter()
        .map(|p| BenchTask {
            base: base.clone(),
            point: p.clone(),
            obs: obs.to_vec(),
        })
        .collect();
    let mut rows: Vec<BenchRow> =
        crate::farm::map_one_at_a_time_kept(&tasks, answers, |i, r: &BenchRow| {
            eprintln!(
                "  {}/{}: {} ×{} Δx seed {}: {} steps, {:.0} s{}",
                i + 1,
                tasks.len(),
                r.sweep,
                short(r.spacing_factor),
                r.seed,
                r.steps,
                r.wall_time_s,
                if r.stable { "" } else { ", UNSTABLE" }
            )
        });
    // the finest stable run of the spacing sweep is the reference
    let finest = rows
        .iter()
        .filter(|r| r.sweep == "spacing" && r.stable && r.receding_deg.is_some())
        .min_by(|a, b| a.spacing_factor.total_cmp(&b.spacing_factor))
        .map(|r| (r.receding_deg.unwrap(), r.advancing_deg.unwrap_or(f64::NAN)));
    if let Some((fr, fa)) = finest {
        for r in &mut rows {
            if let (Some(a), Some(b)) = (r.receding_deg, r.advancing_deg) {
                r.diff_finest_deg = Some(0.5 * ((a - fr).abs() + (b - fa).abs()));
            }
        }
    }
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.wall_time_s, r.diff_finest_deg.unwrap_or(f64::INFINITY)))
        .collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (t, e) = pts[i];
        r.pareto = e.is_finite()
            && !pts
                .iter()
                .enumerate()
                .any(|(j, &(t2, e2))| j != i && t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
    rows
}

fn run_point(base: &Config, pt: &Point, obs: &[Observation]) -> BenchRow {
    let cfg = configure(base, pt);
    let blank = |c: &Config, wall: f64| BenchRow {
        sweep: pt.sweep.clone(),
        spacing_factor: pt.spacing_factor,
        h_over_dx: c.sph.h / c.dx(),
        seed: c.scene.seed,
        dt_over_cfl: pt.dt_factor,
        adaptive: pt.dt_factor.is_none(),
        n_fluid: c.scene.n_particles,
        dx_m: c.dx(),
        h_m: c.sph.h,
        steps: 0,
        sim_time_s: f64::NAN,
        wall_time_s: wall,
        steps_per_s: 0.0,
        fluid_particle_steps_per_s: 0.0,
        stable: false,
        status: None,
        receding_deg: None,
        advancing_deg: None,
        receding_err_deg: None,
        advancing_err_deg: None,
        dev_experiment_pct: None,
        diff_finest_deg: None,
        pareto: false,
    };
    let Ok(cfg) = cfg else {
        return blank(base, 0.0);
    };
    let started = std::time::Instant::now();
    let res = run::simulate_any(&cfg, false).map(|r| r.summary);
    let Ok(s) = res else {
        return blank(&cfg, started.elapsed().as_secs_f64());
    };
    let e = obs.iter().find(|o| o.mass_mg == cfg.scene.mass_mg);
    let dev = match (s.angles.receding_deg(), s.angles.advancing_deg(), e) {
        (Some(r), Some(a), Some(e)) => {
            Some(0.5 * (deviation_pct(r, e.receding_deg) + deviation_pct(a, e.advancing_deg)))
        }
        _ => None,
    };
    BenchRow {
        n_fluid: s.n_fluid,
        steps: s.steps,
        sim_time_s: s.t_end_s,
        wall_time_s: s.wall_time_s,
        steps_per_s: s.steps_per_s,
        fluid_particle_steps_per_s: s.fluid_particle_steps_per_s,
        stable: s.stable,
        status: s.status.clone(),
        receding_deg: s.angles.receding_deg(),
        advancing_deg: s.angles.advancing_deg(),
        receding_err_deg: s.angles.receding_err_deg(),
        advancing_err_deg: s.angles.advancing_err_deg(),
        dev_experiment_pct: dev,
        ..blank(&cfg, s.wall_time_s)
    }
}

/// The table as Markdown.
pub fn markdown(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| sweep | Δx factor | h/Δx | Δt/CFL | fluid particles | steps | wall (s) | steps/s | particle-steps/s | status | θR (°) | θA (°) | dev. from experiment (%) | |Δθ| from finest (°) | Pareto |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let o = |x: Option<f64>, p: usize| x.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "–".into());
    let pm = |x: Option<f64>, e: Option<f64>| match (x, e) {
        (Some(x), Some(e)) => format!("{x:.1} ± {e:.1}"),
        _ => "–".into(),
    };
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} | {:.0} | {:.3e} | {} | {} | {} | {} | {} | {} |\n",
            r.sweep,
            short(r.spacing_factor),
            short(r.h_over_dx),
            r.dt_over_cfl
                .map(|f| f.to_string())
                .unwrap_or_else(|| "adaptive".into()),
            r.n_fluid,
            r.steps,
            r.wall_time_s,
            r.steps_per_s,
            r.fluid_particle_steps_per_s,
            if r.stable {
                r.status.clone().unwrap_or_else(|| "–".into())
            } else {
                "UNSTABLE".into()
            },
            pm(r.receding_deg, r.receding_err_deg),
            pm(r.advancing_deg, r.advancing_err_deg),
            o(r.dev_experiment_pct, 2),
            o(r.diff_finest_deg, 1),
            if r.pareto { "●" } else { "" }
        );
    }
    s
}

/// Write `bench.csv`, `bench.md` and the error-against-time figure into `out`.
/// With convergence runs among the rows, also `convergence.csv` and its table and verdict in
/// `bench.md`; `t_end` is the runs' simulated time (for the cost per simulated second).
pub fn write(out: &Path, rows: &[BenchRow], title: &str, t_end: f64) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    std::fs::create_dir_all(out).map_err(io)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    write_atomic(
        &out.join("bench.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )
    .map_err(io)?;
    let pts: Vec<(String, f64, f64, bool)> = rows
        .iter()
        .filter_map(|r| {
            r.diff_finest_deg.map(|e| {
                let label = match (r.sweep.as_str(), r.dt_over_cfl) {
                    ("spacing", _) => format!("Δx×{}", short(r.spacing_factor)),
                    ("support", _) => format!("h = {}Δx", short(r.h_over_dx)),
                    ("convergence", _) => format!("Δx×{} seed {}", short(r.spacing_factor), r.seed),
                    (_, Some(f)) => format!("Δt = {f} CFL"),
                    _ => "adaptive Δt".into(),
                };
                (label, r.wall_time_s, e, r.pareto)
            })
        })
        .collect();
    let mut md = format!("# {title}\n\n{}", markdown(rows));
    let conv = convergence_rows(rows, t_end);
    if !conv.is_empty() {
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in &conv {
            w.serialize(r).map_err(|e| e.to_string())?;
        }
        write_atomic(
            &out.join("convergence.csv"),
            &w.into_inner().map_err(|e| e.to_string())?,
        )
        .map_err(io)?;
        md += &format!(
            "\n## Convergence with resolution\n\n{}",
            convergence_markdown(&conv)
        );
    }
    if pts.len() >= 2 {
        crate::report::plot::error_vs_time(&out.join("error_vs_time"), title, &pts)?;
        md += "\n![error against run time](error_vs_time.png)\n";
    }
    write_atomic(&out.join("bench.md"), md.as_bytes()).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::{ff_profile, kirkwood_buff_sigma};

    #[test]
    fn a_finer_spacing_keeps_mass_and_mean_field_tension() {
        for dim in [2, 3] {
            let base = Config::defaults(dim).unwrap();
            let pt = Point {
                sweep: "spacing".into(),
                spacing_factor: 0.8,
                h_over_dx: None,
                dt_factor: Some(0.8),
                seed: Some(7),
                keep_compression: false,
            };
            let c = configure(&base, &pt).unwrap();
            assert_eq!(c.scene.seed, 7);
            let n0 = crate::scene::particle_count(dim, 10.0, base.scene.particle_mass_kg);
            let m0 = n0 as f64 * base.scene.particle_mass_kg;
            let m1 = c.scene.n_particles as f64 * c.scene.particle_mass_kg;
            assert!((m1 / m0 - 1.0).abs() < 0.01, "{dim}D mass {m0} → {m1}");
            let s = |c: &Config| {
                kirkwood_buff_sigma(dim, ff_profile(c), c.surface.s_ff, c.sph.h, c.dx())
            };
            assert!((s(&c) / s(&base) - 1.0).abs() < 1e-9);
            assert!((c.sph.h - 0.8 * base.sph.h).abs() < 1e-15);
            let cfl = integrate::dt_sound(c.sph.h, c.fluid.c, 0.25);
            assert!((c.sph.dt / cfl - 0.8).abs() < 1e-12);
            // a wider support keeps the start density: the same kernel sum times mass
            let wide = configure(
                &base,
                &Point {
                    sweep: "support".into(),
                    spacing_factor: 1.0,
                    h_over_dx: Some(2.5),
                    dt_factor: Some(0.8),
                    seed: None,
                    keep_compression: false,
                },
            )
            .unwrap();
            let rho = |c: &Config| {
                lattice_kernel_sum(dim, c.sph.kernel, c.sph.h, c.dx()) * c.scene.particle_mass_kg
            };
            assert!((rho(&wide) / rho(&base) - 1.0).abs() < 1e-12);
            eprintln!(
                "{dim}D: h = 2.5Δx changes the particle mass by {:.4}",
                wide.scene.particle_mass_kg / base.scene.particle_mass_kg
            );
        }
    }

    /// A base already refined (`scene.count_scale`, as `validate::refined` sets it) keeps its
    /// own count: a point scales the base's mass count, not the thesis's.
    #[test]
    fn a_point_scales_the_base_count_of_its_mass() {
        let mut base = Config::defaults(3).unwrap();
        let n0 = crate::scene::particle_count(3, 10.0, base.scene.particle_mass_kg);
        let pt = |f: f64| Point {
            sweep: "spacing".into(),
            spacing_factor: f,
            h_over_dx: None,
            dt_factor: Some(0.8),
            seed: None,
            keep_compression: false,
        };
        assert_eq!(configure(&base, &pt(1.0)).unwrap().scene.n_particles, n0);
        base.scene.count_scale = 8.0;
        assert_eq!(
            configure(&base, &pt(1.0)).unwrap().scene.n_particles,
            8 * n0
        );
        let half = configure(&base, &pt(0.5)).unwrap().scene.n_particles;
        assert_eq!(half, 64 * n0);
    }

    fn conv_row(f: f64, seed: u64, r: f64, a: f64, stable: bool) -> BenchRow {
        BenchRow {
            sweep: "convergence".into(),
            spacing_factor: f,
            h_over_dx: 2.0,
            seed,
            dt_over_cfl: Some(0.8),
            adaptive: false,
            n_fluid: 100,
            dx_m: 1e-4,
            h_m: 2e-4,
            steps: 10,
            sim_time_s: f64::NAN,
            wall_time_s: 2.0,
            steps_per_s: 5.0,
            fluid_particle_steps_per_s: 500.0,
            stable,
            status: Some("retent".into()),
            receding_deg: Some(r),
            advancing_deg: Some(a),
            receding_err_deg: None,
            advancing_err_deg: None,
            dev_experiment_pct: None,
            diff_finest_deg: None,
            pareto: false,
        }
    }

    #[test]
    fn convergence_keeps_the_cohesive_compression() {
        // σ/h over B = c²ρ₀/γ: the same at every spacing of the plan
        let base = Config::defaults(3).unwrap();
        for pt in convergence_plan(1) {
            let c = configure(&base, &pt).unwrap();
            let ratio = |c: &Config| 1.0 / (c.sph.h * c.fluid.c * c.fluid.c);
            assert!((ratio(&c) / ratio(&base) - 1.0).abs() < 1e-12, "{pt:?}");
            let cfl = integrate::dt_sound(c.sph.h, c.fluid.c, 0.25);
            assert!((c.sph.dt / cfl - 0.8).abs() < 1e-12);
        }
        assert_eq!(cohesion_keeping_sound_speed(12.0, 0.25), 24.0);
    }

    #[test]
    fn convergence_groups_seeds_and_judges_the_two_finest() {
        let p = convergence_plan(3);
        assert_eq!(p.len(), 9);
        assert_eq!(p[4].seed, Some(2));
        assert!((p[4].spacing_factor - 1.0 / 1.5).abs() < 1e-15);
        let [f0, f1, f2] = CONVERGENCE_SPACINGS;
        let mut rows = Vec::new();
        for (f, rs) in [
            (f0, [50.0, 60.0, 70.0]),
            (f1, [60.0, 61.0, 62.0]),
            (f2, [61.0, 62.0, 63.0]),
        ] {
            for (k, r) in rs.iter().enumerate() {
                rows.push(conv_row(f, k as u64 + 1, *r, r + 20.0, true));
            }
        }
        let c = convergence_rows(&rows, 0.5);
        assert_eq!(c.len(), 3);
        assert!((c[0].receding_mean_deg - 60.0).abs() < 1e-12);
        assert!((c[0].receding_sd_deg - 10.0).abs() < 1e-12);
        assert!((c[2].advancing_mean_deg - 82.0).abs() < 1e-12);
        assert!((c[1].cost_per_sim_s - 4.0).abs() < 1e-12);
        assert_eq!(c[1].statuses, "retent ×3");
        let v = convergence_verdict(&c);
        assert!(v.iter().all(|(_, ok)| *ok), "{v:?}");
        // a finest mean 3° away fails the mean criterion; an unstable seed fails its sd line
        rows[8] = conv_row(f2, 3, 69.0, 89.0, true);
        let v = convergence_verdict(&convergence_rows(&rows, 0.5));
        assert!(!v[0].1 && !v[1].1, "{v:?}");
        rows[8] = conv_row(f2, 3, 63.0, 83.0, false);
        let c = convergence_rows(&rows, 0.5);
        assert_eq!(c[2].read, 2);
        assert!(c[2].statuses.contains("UNSTABLE ×1"));
        assert!(!convergence_verdict(&c)[3].1);
        // a run that ended early (its droplet left the wall) costs per the time it reached
        rows[3].sim_time_s = 0.25;
        let c = convergence_rows(&rows, 0.5);
        assert!((c[1].cost_per_sim_s - (8.0 + 4.0 + 4.0) / 3.0).abs() < 1e-12);
    }
}
