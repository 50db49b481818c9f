//! The weakly compressible SPH solver of the thesis's chapter 3. It knows particles and
//! parameters only: no scenes, no measurement, no files.

pub mod density;
pub mod eos;
pub mod integrate;
pub mod kernel;
pub mod lane_forces;
pub mod lanes;
pub mod momentum;
pub mod neighbours;
pub mod pairwise;
pub mod particles;
pub mod shifting;
pub mod sim;
pub mod thermostat;
pub mod vector;
pub mod viscosity;
pub mod wall;
pub mod xsph;
