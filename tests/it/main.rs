//! Integration tests: one binary, a module per concern. Scenes are small (coarse 2D, short
//! times) and the test profile is optimised, so the whole suite takes seconds.

mod bench;
mod calibrate_job;
mod cli;
#[cfg(feature = "mpi")]
mod mpi;
mod props;
mod records;
mod regress;
mod solver;
mod stress;
mod validate;
