//! The records of one simulation: which terms its step ran, where and why it blew up if it did,
//! why it ended, and `summary.json` itself. The driver (`crate::run`) and the solver
//! (`crate::sph`) fill them; the report, regress and bench read them back with the same types.

use crate::results::Readings;
use crate::results::status::StatusResult;
use serde::{Deserialize, Serialize};

/// Which terms are in the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    pub viscosity: bool,
    pub cohesion: bool,
    pub wall: bool,
    pub adhesion: bool,
    /// the density integrated from the continuity equation (from ρ₀ at the start)
    pub continuity: bool,
    pub shifting: bool,
    /// positions moved with the XSPH velocity ([`crate::sph::xsph`])
    #[serde(default)]
    pub xsph: bool,
    /// the pairwise thermostat on the fluid pairs ([`crate::sph::thermostat`])
    #[serde(default)]
    pub thermostat: bool,
}

/// Why a run was stopped as unstable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Cause {
    /// a position, acceleration or density became NaN or infinite
    NonFinite,
    /// ρ/ρ₀ − 1 exceeded the limit
    Compression { value: f64, limit: f64 },
    /// a fluid particle left the domain box
    LeftDomain,
    /// a fluid particle passed through the wall surface
    CrossedWall,
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cause::NonFinite => write!(f, "non-finite value"),
            Cause::Compression { value, limit } => {
                write!(f, "density error ρ/ρ0 − 1 = {value:.3} beyond {limit}")
            }
            Cause::LeftDomain => write!(f, "particle left the domain"),
            Cause::CrossedWall => write!(f, "particle crossed the wall"),
        }
    }
}

impl Cause {
    /// A short name for tables: `non-finite`, `density`, `left-domain`, `crossed-wall`.
    pub fn short(&self) -> &'static str {
        match self {
            Cause::NonFinite => "non-finite",
            Cause::Compression { .. } => "density",
            Cause::LeftDomain => "left-domain",
            Cause::CrossedWall => "crossed-wall",
        }
    }
}

/// Where and when a run blew up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Instability {
    pub step: u64,
    pub time_s: f64,
    pub cause: Cause,
    pub particle: usize,
    pub position_m: Vec<f64>,
}

impl std::fmt::Display for Instability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "unstable at step {} (t = {:.6} s): {} (fluid particle {} at {:?} m)",
            self.step, self.time_s, self.cause, self.particle, self.position_m
        )
    }
}

/// Why the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    EndTime,
    StepLimit,
    /// the droplet slid off the lower end of the modelled wall
    WallEnd,
    Unstable,
    /// `run.early_stop`: the status was decided and the angles had settled
    Settled,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SimulationSummary {
    pub version: String,
    pub dim: usize,
    pub mass_mg: f64,
    /// n·m in mg (3D only; a 2D particle mass is per unit depth)
    pub particle_mass_total_mg: Option<f64>,
    pub n_fluid: usize,
    pub n_wall: usize,
    /// wall particles within h of fluid at the end (the only ones the step visits)
    pub n_wall_active: usize,
    pub block_sides: Vec<usize>,
    pub plan: Plan,
    pub steps: u64,
    /// how often the Verlet candidate lists were rebuilt (the rest of the steps only filter them)
    pub neighbour_rebuilds: u64,
    pub t_end_s: f64,
    pub stop_reason: StopReason,
    pub wall_time_s: f64,
    pub steps_per_s: f64,
    pub fluid_particle_steps_per_s: f64,
    pub dt_s: f64,
    /// the CFL limits at the start (s)
    pub dt_limit_sound_s: f64,
    pub dt_limit_force_s: f64,
    pub warnings: Vec<String>,
    pub stable: bool,
    pub instability: Option<Instability>,
    /// centre of mass when gravity came on and at the end (m)
    pub com_at_gravity_m: Option<Vec<f64>>,
    pub com_final_m: Vec<f64>,
    /// downward displacement of the centre of mass since gravity came on (mm)
    pub slide_mm: Option<f64>,
    /// downward centre-of-mass speed at the end (mm/s)
    pub final_speed_down_mm_s: f64,
    /// the angle reader (`measure.method`) and how many frames of the window it read
    pub angle_method: String,
    pub window_frames: usize,
    /// the drop-shape reader's rms misfit over the interface (fraction of the bulk level) and
    /// the sections that needed its quadratic curvature term
    pub angle_misfit: Option<f64>,
    pub angle_quadratic_sections: usize,
    /// the window's contact length, and a one-particle film along the wall beyond the upper
    /// and the lower contact point (mm)
    pub contact_length_mm: Option<f64>,
    pub film_above_mm: Option<f64>,
    pub film_below_mm: Option<f64>,
    /// the liquid's first layer at the end: its mean distance from the wall's face under the
    /// footprint's inner half, in Δx ([`crate::measure::first_layer::first_layer_dx`]); none
    /// without a wall or a drop on it
    #[serde(default)]
    pub first_layer_dx: Option<f64>,
    /// the window's angles and their standard uncertainties
    #[serde(flatten)]
    pub angles: Readings,
    /// `retent` or `moving`, and the fit behind it
    pub status: Option<String>,
    pub status_detail: Option<StatusResult>,
}

impl SimulationSummary {
    /// Read a simulation's `summary.json`.
    pub fn read(path: &std::path::Path) -> Result<Self, String> {
        crate::results::read_json(path, "a simulation summary")
    }
}
