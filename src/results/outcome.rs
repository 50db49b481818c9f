//! What one simulation of one mass gave, as the calibration, the regression and the report
//! read it.

use crate::results::status::Status;
use crate::results::{Readings, SimulationSummary};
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
    /// What a simulation's summary says of it, with the wall time `wall_time_s` of whoever ran
    /// it (the calibration counts the set-up too).
    pub fn from_summary(s: SimulationSummary, wall_time_s: f64) -> Self {
        SimOutcome {
            mass_mg: s.mass_mg,
            stable: s.stable,
            angles: s.angles,
            status: s.status_detail.map(|d| d.status),
            instability: s.instability.map(|i| i.to_string()),
            wall_time_s,
        }
    }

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
