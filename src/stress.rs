//! Stress tests of numerical stability: sweeps of the time step against the acoustic CFL limit
//! and the speed of sound, of the pairwise strengths over decades (with the thesis's raw 3D
//! values under the SI reading), of the mass, the viscosity, the start perturbation and the run
//! length. Every run is classified stable or unstable with a cause and the step and time it
//! happened: the solver's own checks (non-finite value, density error beyond
//! `run.max_compression`, a particle leaving the domain, a particle crossing the wall), plus
//! kinetic-energy growth in a run without gravity, judged here from the time series.

use crate::config::Config;
use crate::output::write_atomic;
use crate::run::{self, Sample};
use crate::sph::integrate;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One run of a sweep: a label and its `--set` overrides on top of the base configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StressRun {
    pub sweep: String,
    pub label: String,
    pub sets: Vec<String>,
    /// the time step as a multiple of the acoustic CFL limit 0.25·h/c (None: the base Δt)
    pub dt_factor: Option<f64>,
}

/// How a stress run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StressOutcome {
    pub sweep: String,
    pub label: String,
    pub dim: usize,
    pub mass_mg: f64,
    pub c_m_s: f64,
    pub dt_s: f64,
    /// Δt / (0.25·h/c)
    pub dt_over_cfl: f64,
    pub s_ff: f64,
    pub s_fw: f64,
    pub s_fn: f64,
    pub s_unit: String,
    pub alpha_visc: f64,
    pub jitter: f64,
    pub seed: u64,
    pub gravity: bool,
    pub t_end_s: f64,
    pub stable: bool,
    /// `non-finite`, `density`, `left-domain`, `crossed-wall`, `energy-growth` or `setup`
    pub cause: Option<String>,
    pub step: Option<u64>,
    pub time_s: Option<f64>,
    pub detail: Option<String>,
    pub steps: u64,
    pub max_compression: f64,
    /// largest kinetic energy of the last quarter over the largest of the first half (runs
    /// without gravity only)
    pub ke_growth: Option<f64>,
    pub wall_time_s: f64,
}

/// Kinetic energy growing without gravity: the largest kinetic energy over the last quarter of
/// the run against the largest over its first half. A droplet relaxing under surface tension
/// alone gains its energy early, as it is pulled round, and then only loses energy to
/// viscosity, so a last quarter beyond `ENERGY_GROWTH` times the first half's peak (and above
/// a floor of ½ M (1 mm/s)², below which the motion is noise) is energy the numerics put in.
/// Returns the ratio and the first sample beyond it.
pub fn energy_growth(samples: &[Sample], mass_kg: f64) -> Option<(f64, Option<&Sample>)> {
    let t_end = samples.last()?.t;
    let max_in = |a: f64, b: f64| {
        samples
            .iter()
            .filter(|s| s.t >= a * t_end && s.t <= b * t_end)
            .map(|s| s.kinetic)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (e1, e2) = (max_in(0.0, 0.5), max_in(0.75, 1.0));
    if !(e1.is_finite() && e2.is_finite()) {
        return None;
    }
    let floor = 0.5 * mass_kg * 1e-6;
    let ratio = e2 / e1.max(floor);
    let first = (ratio > ENERGY_GROWTH && e2 > floor)
        .then(|| {
            samples
                .iter()
                .find(|s| s.t > 0.5 * t_end && s.kinetic > ENERGY_GROWTH * e1.max(floor))
        })
        .flatten();
    Some((ratio, first))
}

/// The growth factor of the kinetic energy that counts as unstable.
pub const ENERGY_GROWTH: f64 = 3.0;

/// Runs shorter than this (s) are not judged on energy: the droplet may still be being pulled
/// round (a 2D 10 mg block peaks at about 3 ms and has settled to a tenth of that by 20 ms).
pub const ENERGY_MIN_T_S: f64 = 0.05;

/// The sweeps: `quick` is a small subset with short runs (seconds each in 2D).
pub fn plan(dim: usize, quick: bool) -> Vec<StressRun> {
    let mut runs = Vec::new();
    let r = |sweep: &str, label: String, sets: Vec<String>, dt_factor| StressRun {
        sweep: sweep.to_string(),
        label,
        sets,
        dt_factor,
    };
    let (cs, fs): (&[f64], &[f64]) = if quick {
        (&[4.0, 15.0, 40.0], &[0.5, 1.0, 4.0])
    } else {
        (
            &[2.0, 4.0, 8.0, 12.0, 20.0, 40.0],
            &[0.5, 1.0, 1.5, 2.0, 3.0, 4.0],
        )
    };
    for &c in cs {
        for &f in fs {
            runs.push(r(
                "dt-c",
                format!("c = {c} m/s, Δt = {f}·CFL"),
                vec![format!("fluid.c={c:?}")],
                Some(f),
            ));
        }
    }
    let decades: &[f64] = if quick {
        &[1e-3, 1e-1, 10.0]
    } else {
        &[1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0]
    };
    for name in ["s_ff", "s_fw", "s_fn"] {
        for &s in decades {
            runs.push(r(
                "s",
                format!("{name} = {s:e}"),
                vec![format!("surface.{name}={s:?}")],
                None,
            ));
        }
    }
    if dim == 3 {
        runs.push(r(
            "s",
            "thesis 3D s under the SI reading".into(),
            vec!["surface.s_unit=\"si\"".into()],
            None,
        ));
    }
    let masses: &[f64] = if quick {
        &[10.0, 60.0]
    } else {
        &[10.0, 20.0, 30.0, 45.0, 60.0]
    };
    for &m in masses {
        runs.push(r(
            "mass",
            format!("{m} mg"),
            vec![format!("scene.mass_mg={m:?}")],
            None,
        ));
    }
    let alphas: &[f64] = if quick {
        &[0.0, 1.0]
    } else {
        &[0.0, 0.01, 0.1, 0.3, 1.0]
    };
    for &a in alphas {
        runs.push(r(
            "alpha",
            format!("α_Π = {a}"),
            vec![format!("sph.alpha_visc={a:?}")],
            None,
        ));
    }
    let seeds: &[u64] = if quick { &[2] } else { &[2, 3, 4, 5] };
    for &j in &[0.05, 0.2] {
        for &sd in seeds {
            runs.push(r(
                "jitter",
                format!("jitter {j}·Δx, seed {sd}"),
                vec![format!("scene.jitter={j:?}"), format!("scene.seed={sd}")],
                None,
            ));
        }
    }
    if !quick {
        runs.push(r(
            "long",
            "1 s without gravity".into(),
            vec!["run.t_end=1.0".into(), "fluid.g=0.0".into()],
            None,
        ));
        runs.push(r(
            "long",
            "1 s with gravity".into(),
            vec!["run.t_end=1.0".into()],
            None,
        ));
    } else {
        runs.push(r(
            "long",
            "0.1 s without gravity".into(),
            vec!["run.t_end=0.1".into(), "fluid.g=0.0".into()],
            None,
        ));
    }
    runs
}

/// Run one stress case on top of `base_sets` over the base file `(its name, its text)` (whose
/// `run.t_end` is the sweep's run length).
pub fn run_one(
    base_sets: &[String],
    base_file: Option<(&str, &str)>,
    dim: usize,
    r: &StressRun,
) -> StressOutcome {
    let started = std::time::Instant::now();
    let mut sets: Vec<String> = base_sets.to_vec();
    sets.extend(r.sets.iter().cloned());
    let cfg = Config::resolve_text(Some(dim), base_file, &sets).and_then(|mut c| {
        if let Some(f) = r.dt_factor {
            c.sph.dt = f * integrate::dt_sound(c.sph.h, c.fluid.c, 0.25);
            c.validate()?;
        }
        Ok(c)
    });
    let cfg = match cfg {
        Ok(c) => c,
        Err(e) => {
            // a sweep point the configuration rejects: reported, not run
            let d = Config::defaults(dim).expect("valid dimension");
            return outcome(
                r,
                &d,
                false,
                Some(("setup".into(), None, None, e.to_string())),
                0,
                0.0,
                None,
                started,
            );
        }
    };
    let res = run::simulate_any(&cfg, false).map(|x| (x.summary, x.samples, x.fluid_mass));
    match res {
        Err(e) => {
            let (step, time) = match &e {
                run::RunError::UnstableStart(i) => (Some(i.step), Some(i.time_s)),
                _ => (None, None),
            };
            let cause = match &e {
                run::RunError::UnstableStart(i) => i.cause.short().to_string(),
                _ => "setup".into(),
            };
            outcome(
                r,
                &cfg,
                false,
                Some((cause, step, time, e.to_string())),
                0,
                0.0,
                None,
                started,
            )
        }
        Ok((summary, samples, mass)) => {
            let cmax = samples
                .iter()
                .map(|s| s.max_compression)
                .fold(f64::NEG_INFINITY, f64::max);
            let no_gravity = cfg.fluid.g == 0.0 || cfg.run.t_gravity >= summary.t_end_s;
            let growth = if no_gravity && summary.stable && summary.t_end_s >= ENERGY_MIN_T_S {
                energy_growth(&samples, mass)
            } else {
                None
            };
            let failure = if let Some(i) = &summary.instability {
                Some((
                    i.cause.short().to_string(),
                    Some(i.step),
                    Some(i.time_s),
                    i.to_string(),
                ))
            } else if let Some((ratio, Some(s))) = growth {
                Some((
                    "energy-growth".to_string(),
                    None,
                    Some(s.t),
                    format!(
                        "kinetic energy without gravity grew to {ratio:.1}× its first-half peak (beyond {ENERGY_GROWTH}× at t = {:.4} s)",
                        s.t
                    ),
                ))
            } else {
                None
            };
            let stable = failure.is_none();
            outcome(
                r,
                &cfg,
                stable,
                failure,
                summary.steps,
                cmax,
                growth.map(|g| g.0),
                started,
            )
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn outcome(
    r: &StressRun,
    cfg: &Config,
    stable: bool,
    failure: Option<(String, Option<u64>, Option<f64>, String)>,
    steps: u64,
    max_compression: f64,
    ke_growth: Option<f64>,
    started: std::time::Instant,
) -> StressOutcome {
    let cfl = integrate::dt_sound(cfg.sph.h, cfg.fluid.c, 0.25);
    let (cause, step, time_s, detail) = match failure {
        Some((c, s, t, d)) => (Some(c), s, t, Some(d)),
        None => (None, None, None, None),
    };
    StressOutcome {
        sweep: r.sweep.clone(),
        label: r.label.clone(),
        dim: cfg.scene.dim,
        mass_mg: cfg.scene.mass_mg,
        c_m_s: cfg.fluid.c,
        dt_s: cfg.sph.dt,
        dt_over_cfl: cfg.sph.dt / cfl,
        s_ff: cfg.surface.s_ff,
        s_fw: cfg.surface.s_fw,
        s_fn: cfg.surface.s_fn,
        s_unit: format!("{:?}", cfg.surface.s_unit),
        alpha_visc: cfg.sph.alpha_visc,
        jitter: cfg.scene.jitter,
        seed: cfg.scene.seed,
        gravity: cfg.fluid.g != 0.0 && cfg.run.t_gravity < cfg.run.t_end,
        t_end_s: cfg.run.t_end,
        stable,
        cause,
        step,
        time_s,
        detail,
        steps,
        max_compression: if max_compression.is_finite() {
            max_compression
        } else {
            f64::NAN
        },
        ke_growth,
        wall_time_s: started.elapsed().as_secs_f64(),
    }
}

/// One stress case as a farm task ([`run_one`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StressTask {
    pub base_sets: Vec<String>,
    /// the base configuration file: its name and text
    pub base_file: Option<(String, String)>,
    pub dim: usize,
    pub run: StressRun,
}

impl crate::farm::Work for StressTask {
    type Out = StressOutcome;
    const KIND: &'static str = "stress";
    fn label(&self) -> String {
        format!("the stress run {} / {}", self.run.sweep, self.run.label)
    }
    fn run(&self) -> StressOutcome {
        let file = self
            .base_file
            .as_ref()
            .map(|(n, t)| (n.as_str(), t.as_str()));
        run_one(&self.base_sets, file, self.dim, &self.run)
    }
}

/// The refusal of a base whose set `scene.n_particles` would give every run of the plan's mass
/// sweep ([`plan`]'s "mass" runs, which set `scene.mass_mg`) that one count
/// ([`crate::scene::one_count_per_mass`]).
pub fn one_count_per_mass(base: &Config, runs: &[StressRun]) -> Result<(), String> {
    let masses: Vec<&str> = runs
        .iter()
        .filter(|r| r.sweep == "mass")
        .map(|r| r.label.as_str())
        .collect();
    if masses.len() < 2 {
        return Ok(());
    }
    crate::scene::one_count_per_mass(
        base,
        &format!(
            "the stress map's mass sweep runs a drop of each mass ({})",
            masses.join(", ")
        ),
    )
}

/// Run every planned case on the farm (in parallel), in plan order; the base file is read here
/// once (an error if it cannot be, or if its set `scene.n_particles` would give every run of
/// the mass sweep one count). With `answers`, each finished case is kept there and one kept
/// before is not run again.
pub fn run_all(
    base_sets: &[String],
    base_file: Option<&Path>,
    dim: usize,
    runs: &[StressRun],
    answers: Option<&crate::farm::Answers>,
) -> Result<Vec<StressOutcome>, String> {
    let file = match base_file {
        Some(p) => Some((
            p.display().to_string(),
            std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
        )),
        None => None,
    };
    // a base that does not resolve fails in every task, each reported with its row
    let named = file.as_ref().map(|(n, t)| (n.as_str(), t.as_str()));
    if let Ok(c) = Config::resolve_text(Some(dim), named, base_sets) {
        one_count_per_mass(&c, runs)?;
    }
    let tasks: Vec<StressTask> = runs
        .iter()
        .map(|r| StressTask {
            base_sets: base_sets.to_vec(),
            base_file: file.clone(),
            dim,
            run: r.clone(),
        })
        .collect();
    Ok(crate::farm::map_kept(&tasks, answers, |_, _| {}))
}

/// The table as CSV.
pub fn csv(rows: &[StressOutcome]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// The table as Markdown.
pub fn markdown(rows: &[StressOutcome]) -> String {
    let mut s = String::from(
        "| sweep | run | c (m/s) | Δt (s) | Δt/CFL | outcome | cause | step | t (s) | max ρ/ρ₀−1 | KE growth | wall (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.3e} | {:.2} | {} | {} | {} | {} | {:.3} | {} | {:.1} |\n",
            r.sweep,
            r.label,
            r.c_m_s,
            r.dt_s,
            r.dt_over_cfl,
            if r.stable { "stable" } else { "UNSTABLE" },
            r.cause.as_deref().unwrap_or(""),
            r.step.map(|x| x.to_string()).unwrap_or_default(),
            r.time_s.map(|x| format!("{x:.5}")).unwrap_or_default(),
            r.max_compression,
            r.ke_growth.map(|x| format!("{x:.2}")).unwrap_or_default(),
            r.wall_time_s
        );
    }
    s
}

/// Write `stress.csv`, `stress.md` and the stability map into `out`.
pub fn write(out: &Path, rows: &[StressOutcome], title: &str) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    std::fs::create_dir_all(out).map_err(io)?;
    write_atomic(&out.join("stress.csv"), &csv(rows)).map_err(io)?;
    let map: Vec<(f64, f64, Option<String>)> = rows
        .iter()
        .filter(|r| r.sweep == "dt-c")
        .map(|r| (r.c_m_s, r.dt_over_cfl, r.cause.clone()))
        .collect();
    let mut md = format!("# {title}\n\n{}", markdown(rows));
    if !map.is_empty() {
        crate::report::plot::stability_map(&out.join("stability_map"), title, &map)?;
        md += "\n![stability map](stability_map.png)\n";
    }
    write_atomic(&out.join("stress.md"), md.as_bytes()).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_particle_count_is_refused_where_the_mass_sweep_runs() {
        let mut c = Config::defaults(2).unwrap();
        let runs = plan(2, true);
        assert_eq!(one_count_per_mass(&c, &runs), Ok(()));
        c.scene.n_particles = 500;
        let e = one_count_per_mass(&c, &runs).unwrap_err();
        assert!(
            e.contains("scene.n_particles = 500") && e.contains("(10 mg, 60 mg)"),
            "{e}"
        );
        // without a mass sweep every run is of the base's one mass and keeps its count
        let others: Vec<StressRun> = runs.into_iter().filter(|r| r.sweep != "mass").collect();
        assert_eq!(one_count_per_mass(&c, &others), Ok(()));
        // the library job refuses before it runs anything
        let e = run_all(
            &["scene.n_particles=500".into()],
            None,
            2,
            &plan(2, true),
            None,
        )
        .unwrap_err();
        assert!(e.contains("mass sweep"), "{e}");
    }

    fn samples(ke: &[f64]) -> Vec<Sample> {
        ke.iter()
            .enumerate()
            .map(|(k, &e)| Sample {
                kinetic: e,
                dt: 1.0,
                ..Sample::quiet(k as f64, 2, Default::default())
            })
            .collect()
    }

    #[test]
    fn decaying_energy_is_stable_and_growing_energy_is_flagged() {
        let m = 1.0; // floor 5e-7 J
        let decay: Vec<f64> = (0..=8).map(|k| 1e-3 * 0.7f64.powi(k)).collect();
        let sd = samples(&decay);
        let (ratio, first) = energy_growth(&sd, m).unwrap();
        assert!(ratio < 1.0 && first.is_none());
        let grow: Vec<f64> = (0..=8).map(|k| 1e-3 * 1.5f64.powi(k)).collect();
        let sg = samples(&grow);
        let (ratio, first) = energy_growth(&sg, m).unwrap();
        // max over t ∈ [6, 8] / max over [0, 4] = 1.5⁴
        assert!((ratio - 1.5f64.powi(4)).abs() < 1e-9, "{ratio}");
        assert_eq!(
            first.unwrap().t,
            7.0,
            "first sample past 3× the first half's maximum"
        );
        // growth of noise below the floor is not an instability
        let tiny: Vec<f64> = grow.iter().map(|e| e * 1e-9).collect();
        assert!(energy_growth(&samples(&tiny), m).unwrap().1.is_none());
    }

    #[test]
    fn the_quick_plan_is_a_subset_covering_every_sweep() {
        let q = plan(2, true);
        let f = plan(3, false);
        for sweep in ["dt-c", "s", "mass", "alpha", "jitter", "long"] {
            assert!(q.iter().any(|r| r.sweep == sweep), "{sweep}");
        }
        assert!(f.iter().any(|r| r.label.contains("SI reading")));
        assert!(q.len() < f.len());
    }
}
