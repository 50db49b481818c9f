//! Result records shared by the jobs and the report: the bottom floor beside `config`, so the
//! report draws what a job wrote without importing the job.

pub mod calibration;
pub mod detail;
pub mod outcome;
pub mod reading;
pub mod simulation;
pub mod status;

pub use detail::{AngleSample, Detail, Tangent};
pub use outcome::SimOutcome;
pub use reading::{Reading, Readings};
pub use simulation::{Cause, Instability, Plan, SimulationSummary, StopReason};

/// NaN: the serde default of a record's figure that older files lack
/// (`#[serde(default = "nan")]` with this in scope).
pub fn nan() -> f64 {
    f64::NAN
}

use serde::{Deserialize, Serialize};

/// Where a calibration keeps the validation of its best parameters.
pub const VALIDATION_DIR: &str = "validation";

/// The folder of a calibration that holds the best parameters' figure data.
pub const BEST_DIR: &str = "best";

/// The file name of one mass's figure data.
pub fn detail_file(mass_mg: f64) -> String {
    format!("m{mass_mg}.json")
}

/// Read a JSON record of type `T` (`what` names it in the error: a file that cannot be read,
/// or is not such a record, or is of an older format).
pub fn read_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    what: &str,
) -> Result<T, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}: not {what}, or from an older format ({e})",
            path.display()
        )
    })
}

/// One case of one regress run in `reports/history.csv`, as its figure reads it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryPoint {
    /// the regress run's number in the file (rows of one run share its time and commit)
    pub run: usize,
    pub case: String,
    /// mean relative deviation of θR and θA from experiment (%), if the case was measured
    pub receding_dev_pct: Option<f64>,
    pub advancing_dev_pct: Option<f64>,
    /// the git commit of the run
    pub commit: String,
}
