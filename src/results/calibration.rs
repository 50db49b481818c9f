//! The records of a calibration, as `summary.json` holds them and the report reads them: the
//! parameters and the search space, the objective's parts, the seeds' scatter, history matching's
//! points and region, the fresh-seed result and the summary itself. The calibration
//! (`crate::calibrate`) computes them; these are only the data.

use crate::experiment::Observation;
use crate::results::SimOutcome;
use serde::{Deserialize, Serialize};

/// The parts of the objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Objective {
    /// mean relative deviation of θR and θA over the measured runs (%)
    pub mean_dev_receding_pct: f64,
    pub mean_dev_advancing_pct: f64,
    pub wrong_status: usize,
    /// simulated statuses that were undecided (scored half wrong)
    #[serde(default)]
    pub undecided_status: usize,
    pub failed: usize,
    pub total: f64,
}

/// Physical parameter values `[s_ff, s_fw, s_fn, c]` (s in the configured unit, c in m/s).
pub type Params = [f64; 4];

/// Bounds and fixed values of the search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Space {
    pub lo: Params,
    pub hi: Params,
    /// parameters held at a value (`--fix c=8`)
    pub fixed: [Option<f64>; 4],
}

/// How much the angles scatter between jitter seeds at one parameter set, and the objective's
/// noise floor that scatter implies (`crate::calibrate::objective::noise_floor`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SeedScatter {
    pub seeds: Vec<u64>,
    pub per_mass: Vec<SeedAngles>,
    /// the seeds' standard deviation, pooled over the masses: √(mean of the per-mass variances)
    pub sd_receding_deg: f64,
    pub sd_advancing_deg: f64,
    /// mean deviations (%) and J a model exactly on the experiment would read with one seed
    pub floor_one_seed: Floor,
    /// the same for the average of all the seeds
    pub floor_all_seeds: Floor,
}

/// One mass's angles and statuses, seed by seed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SeedAngles {
    pub mass_mg: f64,
    pub receding_deg: Vec<f64>,
    pub advancing_deg: Vec<f64>,
    pub status: Vec<Option<crate::results::status::Status>>,
}

/// A noise floor: θR and θA mean deviations (%) and the objective ½(θR + θA).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Floor {
    pub receding_pct: f64,
    pub advancing_pct: f64,
    pub objective: f64,
}

/// The search method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// argmin's Nelder–Mead from the start simplex
    #[value(alias = "nm")]
    NelderMead,
    /// argmin's particle swarm
    #[value(name = "pso", alias = "particle-swarm")]
    ParticleSwarm,
    /// Kriging surrogate with expected improvement
    #[value(alias = "ego")]
    Kriging,
    /// history matching in waves with replicate seeds
    #[value(alias = "history-matching")]
    History,
}

/// One evaluated point: its replicate runs and what they say.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// the evaluation (1-based) that last ran it, and its wave
    pub index: usize,
    pub wave: usize,
    pub params: Params,
    /// unit-cube coordinates of the free parameters
    pub unit: Vec<f64>,
    pub seeds: Vec<u64>,
    /// the seed-mean outcome per fitted mass, and J on them
    pub outcomes: Vec<SimOutcome>,
    pub objective: Objective,
    /// J's standard error over the seeds (J of each seed's runs alone)
    pub objective_se: f64,
    /// the largest implausibility over masses and angles (`None`: a run failed)
    pub implausibility: Option<f64>,
    pub plausible: bool,
}

/// The seeds' scatter of one mass, pooled over the points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseOf {
    pub mass_mg: f64,
    pub sd_receding_deg: f64,
    pub sd_advancing_deg: f64,
}

/// The result of history matching.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryMatch {
    pub cutoff: f64,
    pub sigma_exp_deg: f64,
    pub model_fraction: f64,
    pub waves: usize,
    pub noise: Vec<NoiseOf>,
    pub points: Vec<Point>,
    /// the range of each parameter over the plausible points (over the three least implausible
    /// when none is plausible: then `none_plausible`)
    pub region_lo: Params,
    pub region_hi: Params,
    pub none_plausible: bool,
}

/// The best point re-simulated with fresh seeds: the calibration's reported result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FreshResult {
    pub seeds: Vec<u64>,
    /// seed means per fitted mass (± combines the seeds' scatter and the ruler's), and J on them
    pub outcomes: Vec<SimOutcome>,
    pub objective: Objective,
    /// the same for the held-out masses, against the experiment interpolated between masses
    pub holdout_outcomes: Vec<SimOutcome>,
    pub holdout_objective: Option<Objective>,
    /// every seed's angles at the fitted masses, their scatter and the noise floor it implies
    pub scatter: Option<SeedScatter>,
    pub wall_time_s: f64,
}

/// The best parameters by name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedParams {
    pub s_ff: f64,
    pub s_fw: f64,
    pub s_fn: f64,
    pub c: f64,
}

/// `summary.json` of a calibration. Written through a JSON value, so its keys are sorted at every
/// level.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CalibrationSummary {
    pub version: String,
    pub dim: usize,
    pub method: Method,
    pub budget: usize,
    pub seed: u64,
    #[serde(default)]
    pub jitter_seeds: Vec<u64>,
    pub fitted_masses_mg: Vec<f64>,
    pub holdout_masses_mg: Vec<f64>,
    pub space: Space,
    pub start: Params,
    /// evaluations made, and the 1-based one that first reached the best
    pub evaluations: usize,
    pub evaluations_to_best: usize,
    pub best_params: NamedParams,
    /// the search's reading of the best point (the seeds it was chosen on: biased low)
    pub best_objective: Objective,
    pub best_outcomes: Vec<SimOutcome>,
    /// the best point re-simulated with fresh seeds, at the fitted and the held-out masses:
    /// the result (absent from summaries written before fresh seeds)
    pub fresh: Option<FreshResult>,
    /// the experiment at the held-out masses (interpolated between measured masses)
    #[serde(default)]
    pub holdout_experiment: Vec<Observation>,
    pub holdout_outcomes: Vec<SimOutcome>,
    pub holdout_objective: Option<Objective>,
    /// every evaluated point's implausibility and the plausible region (absent from older
    /// summaries)
    pub plausible: Option<HistoryMatch>,
    /// with two or more seeds: the seeds' angles at the best point and the noise floor
    pub seed_scatter: Option<SeedScatter>,
    pub simulations_run: usize,
    pub simulations_in_store_before: usize,
    /// the search's wall time and the held-out masses' apart (s)
    pub wall_time_s: f64,
    #[serde(default)]
    pub holdout_wall_time_s: f64,
}

impl CalibrationSummary {
    /// Read a calibration's `summary.json`.
    pub fn read(path: &std::path::Path) -> Result<Self, String> {
        crate::results::read_json(path, "a calibration summary")
    }

    /// The JSON text written to `summary.json`.
    pub fn to_json(&self) -> String {
        let v = serde_json::to_value(self).expect("serialises");
        serde_json::to_string_pretty(&v).expect("serialises")
    }
}
