//! The calibration job: a typed description in, the saved results and a typed summary out.
//!
//! [`run`] checks the job against the experiment, runs the search ([`super::calibrate`]) through
//! the simulation store, simulates the held-out masses and the seed scatter at the best point,
//! and writes `best.toml`, `evaluations.csv` (after every evaluation), `summary.json`
//! ([`CalibrationSummary`], written and read by the same type), the best parameters' figure
//! data and, if asked, the quick validation. The report is drawn from these files by
//! `dropcal report`, which the command line calls afterwards.

use super::objective;
use super::store::Store;
use super::{
    Evaluation, Method, Params, SeedScatter, Settings, Space, SphSimulator, at_point, average_seeds,
};
use crate::config::Config;
use crate::experiment::Observation;
use crate::output::write_atomic;
pub use crate::results::calibration::{CalibrationSummary, FreshResult, NamedParams};
use crate::results::{BEST_DIR, SimOutcome, VALIDATION_DIR, detail_file};
use std::path::PathBuf;

/// What to calibrate, already parsed and typed.
#[derive(Clone, Debug)]
pub struct CalibrateJob {
    /// the base configuration: the start point and everything not fitted
    pub base: Config,
    /// the masses named (fitted unless held out), and those held out of the fit
    pub masses: Vec<f64>,
    pub holdout: Vec<f64>,
    pub method: Method,
    /// evaluations at most
    pub budget: usize,
    /// the search's seed
    pub seed: u64,
    /// jitter seeds per mass and evaluation (from the base's `scene.seed` on)
    pub seeds: usize,
    pub space: Space,
    /// the experiment, and where it was read from (for messages)
    pub obs: Vec<Observation>,
    pub data_name: String,
    pub out: PathBuf,
    /// run the quick validation of the best parameters
    pub validate: bool,
    /// jitter seeds never used in the search, with which the best is re-simulated for the
    /// reported result (from the base's `scene.seed` + [`FRESH_SEED_OFFSET`] on)
    pub fresh_seeds: usize,
}

/// The fresh seeds start this far above the base seed, past any seed a search replicates with.
pub const FRESH_SEED_OFFSET: u64 = 1000;

/// Where the calibration is after one more evaluation.
pub struct Progress<'a> {
    pub evaluation: &'a Evaluation,
    pub best: &'a Evaluation,
    pub budget: usize,
    pub elapsed_s: f64,
    /// an upper estimate of the time left, from the evaluations that simulated
    pub eta_s: f64,
}

impl CalibrateJob {
    /// The masses fitted: those named and not held out. Errors for a mass without data or a job
    /// with nothing left to fit, a budget or seed count of 0, and a base whose set
    /// `scene.n_particles` would give every mass run one count.
    pub fn fitted(&self) -> Result<Vec<f64>, String> {
        if self.seeds == 0 {
            return Err("--seeds must be at least 1".into());
        }
        if self.budget == 0 {
            return Err("--budget must be at least 1".into());
        }
        let with_data: Vec<String> = self.obs.iter().map(|o| format!("{}", o.mass_mg)).collect();
        for m in &self.masses {
            if !self.obs.iter().any(|o| o.mass_mg == *m) {
                return Err(format!(
                    "{m} mg has no experimental data in {} (masses with data: {})",
                    self.data_name,
                    with_data.join(", ")
                ));
            }
        }
        for m in &self.holdout {
            if crate::experiment::at(&self.obs, *m).is_none() {
                return Err(format!(
                    "held-out {m} mg is outside the masses with data in {} ({}): nothing to interpolate between",
                    self.data_name,
                    with_data.join(", ")
                ));
            }
        }
        if self.fresh_seeds == 0 {
            return Err("--fresh-seeds must be at least 1".into());
        }
        let fit: Vec<f64> = self
            .masses
            .iter()
            .copied()
            .filter(|m| !self.holdout.contains(m))
            .collect();
        if fit.is_empty() {
            return Err("every mass is held out: nothing left to fit".into());
        }
        let runs: Vec<f64> = fit.iter().chain(&self.holdout).copied().collect();
        if crate::scene::several(&runs) {
            crate::scene::one_count_per_mass(
                &self.base,
                &format!(
                    "a calibration runs a drop of each mass ({})",
                    crate::scene::mass_list(&runs)
                ),
            )?;
        }
        self.space.validate()?;
        Ok(fit)
    }

    /// The search starts from the base's parameters, each free one clamped into its bounds: a
    /// warning for every one that lies outside them (a base made for another kernel or support
    /// can have strengths far from the default bounds), saying where the search starts instead.
    pub fn start_warnings(&self) -> Vec<String> {
        if self.space.validate().is_err() {
            // the job refuses such bounds with their own message
            return Vec::new();
        }
        let start = self.start();
        // where the search really starts: the start point through the unit cube it searches
        let actual = self.space.to_physical(&self.space.to_unit(&start), &start);
        let keys = ["surface.s_ff", "surface.s_fw", "surface.s_fn", "fluid.c"];
        (0..4)
            .filter_map(|k| {
                let (lo, hi, v) = (self.space.lo[k], self.space.hi[k], start[k]);
                let outside = self.space.fixed[k].is_none() && !(lo <= v && v <= hi);
                let name = super::NAMES[k];
                outside.then(|| format!(
                    "the base's {} = {v} lies outside the search bounds of {name}, [{lo}, {hi}]: the search starts at {} (give --bounds {name}=LO:HI around it, or --fix {name}=V)",
                    keys[k],
                    actual[k]
                ))
            })
            .collect()
    }

    /// The search's start point: the base's `[s_ff, s_fw, s_fn, c]`.
    fn start(&self) -> Params {
        let b = &self.base;
        [b.surface.s_ff, b.surface.s_fw, b.surface.s_fn, b.fluid.c]
    }
}

/// Run the calibration job in the current thread pool; `progress` is called after every
/// evaluation.
pub fn run(
    job: &CalibrateJob,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<CalibrationSummary, String> {
    let fit = job.fitted()?;
    let base = &job.base;
    let out = &job.out;
    let start = job.start();
    let settings = Settings {
        method: job.method,
        budget: job.budget,
        seed: job.seed,
        space: job.space.clone(),
        start,
        masses: fit.clone(),
        seeds: (0..job.seeds as u64).map(|k| base.scene.seed + k).collect(),
    };
    let store = Store::open(&out.join("store")).map_err(|e| format!("{}: {e}", out.display()))?;
    let stored_before = store.len();
    // over MPI, which simulation each rank is running (for a post-mortem when one dies)
    crate::farm::journal_to(&out.join("farm.txt"));
    let sim = SphSimulator {
        base: base.clone(),
        store,
        ran: Default::default(),
        seeds: (0..job.seeds as u64).map(|k| base.scene.seed + k).collect(),
    };
    let started = std::time::Instant::now();
    let mut log: Vec<Evaluation> = Vec::new();
    let mut observer = |e: &Evaluation, best: &Evaluation| {
        log.push(e.clone());
        let _ = write_atomic(
            &out.join("evaluations.csv"),
            &super::evaluations_csv(&log, &fit),
        );
        // from the evaluations that simulated (those taken from the store cost nothing)
        let ran: Vec<f64> = log
            .iter()
            .map(|x| x.wall_time_s)
            .filter(|t| *t > 1.0)
            .collect();
        let per = if ran.is_empty() {
            0.0
        } else {
            ran.iter().sum::<f64>() / ran.len() as f64
        };
        progress(&Progress {
            evaluation: e,
            best,
            budget: job.budget,
            elapsed_s: started.elapsed().as_secs_f64(),
            eta_s: per * (job.budget - e.index) as f64,
        });
    };
    let cal = super::calibrate(&sim, &job.obs, &settings, &mut observer)?;
    let fresh = fresh_result(job, &sim, &cal.best.params, &fit);
    let plausible = match &cal.history {
        Some(h) => h.clone(),
        None => plausible_from_store(&sim, &cal.evaluations, &settings, &job.obs, &fresh),
    };
    let held = fresh.holdout_outcomes.clone();
    let holdout_experiment = holdout_experiment(job);
    let holdout_objective = fresh.holdout_objective.clone();
    let fresh_seeds = fresh.seeds.clone();
    let holdout_wall_time_s = fresh.wall_time_s;
    let seed_scatter = sim.seed_scatter(&cal.best.params, &fit, &job.obs);
    let p = cal.best.params;
    let summary = CalibrationSummary {
        version: crate::VERSION.to_string(),
        dim: base.scene.dim,
        method: settings.method,
        budget: settings.budget,
        seed: settings.seed,
        jitter_seeds: sim.seeds.clone(),
        fitted_masses_mg: fit.clone(),
        holdout_masses_mg: job.holdout.clone(),
        space: settings.space.clone(),
        start: settings.start,
        evaluations: cal.evaluations.len(),
        evaluations_to_best: cal.evaluations_to_best,
        best_params: NamedParams {
            s_ff: p[0],
            s_fw: p[1],
            s_fn: p[2],
            c: p[3],
        },
        best_objective: cal.best.objective.clone(),
        best_outcomes: cal.best.outcomes.clone(),
        fresh: Some(fresh),
        holdout_experiment,
        holdout_outcomes: held,
        holdout_objective,
        plausible: Some(plausible),
        seed_scatter,
        simulations_run: sim.ran.load(std::sync::atomic::Ordering::Relaxed),
        simulations_in_store_before: stored_before,
        wall_time_s: cal.wall_time_s,
        holdout_wall_time_s,
    };
    write_folder(job, &sim, &cal, &fit, &summary, fresh_seeds[0])?;
    if job.validate {
        validate_best(
            &sim.config(&cal.best.params, 10.0),
            &out.join(VALIDATION_DIR),
        )?;
    }
    Ok(summary)
}

/// The calibration's folder: `best.toml`, `evaluations.csv`, `summary.json` and the best
/// parameters' figure data (`best/m<mass>.json`, from the store's run with the first fresh
/// seed), each written atomically.
fn write_folder(
    job: &CalibrateJob,
    sim: &SphSimulator,
    cal: &super::Calibration,
    fit: &[f64],
    summary: &CalibrationSummary,
    fresh_seed: u64,
) -> Result<(), String> {
    let out = &job.out;
    let best_cfg = {
        let mut c = sim.config(&cal.best.params, job.base.scene.mass_mg);
        c.scene.mass_mg = job.base.scene.mass_mg;
        c
    };
    let w = |name: &str, bytes: &[u8]| {
        write_atomic(&out.join(name), bytes)
            .map_err(|e| format!("{}: {e}", out.join(name).display()))
    };
    w("best.toml", best_cfg.to_toml().as_bytes())?;
    w(
        "evaluations.csv",
        &super::evaluations_csv(&cal.evaluations, fit),
    )?;
    w("summary.json", summary.to_json().as_bytes())?;
    // the best parameters' figure data, which the report draws
    let best_dir = out.join(BEST_DIR);
    for &m in fit.iter().chain(&job.holdout) {
        let mut c = sim.config(&cal.best.params, m);
        c.scene.seed = fresh_seed;
        if let Some(d) = sim.store.get_detail(&c) {
            let bytes = serde_json::to_vec(&d).expect("serialises");
            std::fs::create_dir_all(&best_dir)
                .and_then(|_| write_atomic(&best_dir.join(detail_file(m)), &bytes))
                .map_err(|e| format!("{}: {e}", best_dir.display()))?;
        }
    }
    Ok(())
}

/// `--validate`: the quick validation of the best parameters at 10 mg into `vdir`; a
/// validation that cannot run is a warning, not a failed calibration.
fn validate_best(cfg: &crate::config::Config, vdir: &std::path::Path) -> Result<(), String> {
    eprintln!("validating the best parameters (quick) …");
    let answers = crate::farm::Answers::of_output(vdir).ok();
    match crate::validate::validate(cfg, &crate::validate::Plan::new(true), answers.as_ref()) {
        Ok(v) => {
            let md = crate::validate::document(&v, true);
            std::fs::create_dir_all(vdir)
                .and_then(|_| write_atomic(&vdir.join("validation.md"), md.as_bytes()))
                .and_then(|_| {
                    write_atomic(
                        &vdir.join("validation.csv"),
                        &crate::validate::csv(&v.checks),
                    )
                })
                .map_err(|e| format!("{}: {e}", vdir.display()))?;
        }
        Err(e) => eprintln!("warning: no validation: {e}"),
    }
    Ok(())
}

/// The experiment at the held-out masses (interpolated between measured ones).
fn holdout_experiment(job: &CalibrateJob) -> Vec<Observation> {
    job.holdout
        .iter()
        .map(|&m| crate::experiment::at(&job.obs, m).expect("checked by fitted()"))
        .collect()
}

/// The result: the best point `p` re-simulated with seeds the search never saw, at every fitted
/// and held-out mass at once.
fn fresh_result(job: &CalibrateJob, sim: &SphSimulator, p: &Params, fit: &[f64]) -> FreshResult {
    let started = std::time::Instant::now();
    let seeds: Vec<u64> = (0..job.fresh_seeds as u64)
        .map(|k| job.base.scene.seed + FRESH_SEED_OFFSET + k)
        .collect();
    let all: Vec<f64> = fit.iter().chain(&job.holdout).copied().collect();
    let per_mass = at_point(sim, p, &all, &seeds);
    let averaged: Vec<SimOutcome> = per_mass.iter().map(|(_, o)| average_seeds(o)).collect();
    let (fresh_fit, held) = averaged.split_at(fit.len());
    FreshResult {
        outcomes: fresh_fit.to_vec(),
        objective: objective::evaluate(fresh_fit, &job.obs),
        holdout_outcomes: held.to_vec(),
        holdout_objective: (!held.is_empty())
            .then(|| objective::evaluate(held, &holdout_experiment(job))),
        scatter: SeedScatter::from_outcomes(&seeds, &per_mass[..fit.len()], &job.obs),
        seeds,
        wall_time_s: started.elapsed().as_secs_f64(),
    }
}

/// What history matching concludes from a search without waves: every evaluated point's runs
/// (from the store), with the fresh seeds' scatter as the noise when the search had no
/// replicates.
fn plausible_from_store(
    sim: &SphSimulator,
    evaluations: &[Evaluation],
    settings: &Settings,
    obs: &[Observation],
    fresh: &FreshResult,
) -> super::history::HistoryMatch {
    let mut runs: Vec<super::history::PointRuns> = Vec::new();
    for e in evaluations {
        if runs.iter().any(|r| r.params == e.params) {
            continue;
        }
        let each = at_point(sim, &e.params, &settings.masses, &settings.seeds)
            .into_iter()
            .map(|(_, runs)| runs)
            .collect();
        runs.push(super::history::PointRuns {
            unit: settings.space.to_unit(&e.params),
            params: e.params,
            seeds: settings.seeds.clone(),
            each,
            wave: 1,
            index: e.index,
        });
    }
    let sd = |v: &[f64]| {
        crate::stats::mean_and_variance(v.iter().copied()).map_or(0.0, |(_, var)| var.sqrt())
    };
    let noise = fresh.scatter.as_ref().map(|sc| {
        sc.per_mass
            .iter()
            .map(|m| super::history::NoiseOf {
                mass_mg: m.mass_mg,
                sd_receding_deg: sd(&m.receding_deg),
                sd_advancing_deg: sd(&m.advancing_deg),
            })
            .collect()
    });
    super::history::match_points(&runs, &settings.masses, obs, 1, noise)
}
