//! dropcal: an embedded SPH solver of a droplet on a vertical wall (Tartakovsky–Meakin
//! pairwise surface tension and adhesion, Tait EOS, Monaghan viscosity, fixed wall particles
//! with wet detection, leapfrog), built to be calibrated against measured contact angles.
//!
//! Data flows one way: CLI → [`run`] → [`scene`], [`sph`] → results. The library never prints.

pub mod bench;
pub mod calibrate;
pub mod config;
pub mod experiment;
pub mod farm;
pub mod fnv;
pub mod measure;
pub mod output;
pub mod regress;
pub mod report;
pub mod results;
pub mod rng;
pub mod run;
pub mod scene;
pub mod sph;
pub mod stats;
pub mod stress;
pub mod validate;

/// The code version written into every result and part of every stored simulation's key: the
/// package version and the git commit it was built from (`-dirty` with uncommitted changes).
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+", env!("DROPCAL_COMMIT"));

/// A hash of the sources the binary was built from (`src/`, `build.rs`, `Cargo.toml`,
/// `Cargo.lock`; FNV-1a over paths and contents, see `build.rs`): part of every stored
/// simulation's key, so two differently edited trees at one commit never share results.
pub const SOURCE_HASH: &str = env!("DROPCAL_SOURCE");
