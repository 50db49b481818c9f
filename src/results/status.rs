//! A droplet's status after gravity came on (thesis tables 4.2 and 4.6) and the fit behind it,
//! as records hold them; `crate::measure::status` classifies.

use serde::{Deserialize, Serialize};

/// The two outcomes of the thesis, and `Undecided` for a speed whose 95 % interval contains
/// the threshold (a droplet at the edge of sliding, which a longer run would decide).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Retent,
    Moving,
    Undecided,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Retent => "retent",
            Status::Moving => "moving",
            Status::Undecided => "undecided",
        })
    }
}

/// The classification and the numbers behind it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StatusResult {
    pub status: Status,
    /// downward speed of the centre of mass over the window (mm/s)
    pub speed_mm_s: f64,
    /// its 95 % confidence interval (mm/s)
    pub speed_ci95_mm_s: [f64; 2],
    /// the time window of the fit (s)
    pub window_s: [f64; 2],
}
