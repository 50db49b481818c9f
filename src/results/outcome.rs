//! What one simulation of one mass gave, as the calibration, the regression and the report
//! read it.

use crate::results::Readings;
use crate::results::status::Status;
use serde::{Deserialize, Serialize};

/// What one simulation of one mass gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimOutcome {
    pub mass_mg: f64,
    pub stable: bool,
    /// the window's angles (seed means, where seeds were averaged)
    #[serde(flatten)]
    pub angles: Readings,
    pub status: Option<Status>,
    /// where and why it blew up, if it did
    pub instability: Option<String>,
    pub wall_time_s: f64,
}

impl SimOutcome {
    /// A run that produced no result (it could not start, or its results could not be read).
    pub fn failed(mass_mg: f64, reason: String, wall_time_s: f64) -> Self {
        SimOutcome {
            mass_mg,
            stable: false,
            angles: Readings::default(),
            status: None,
            instability: Some(reason),
            wall_time_s,
        }
    }
}
