//! rheolab: a virtual rheometer on the Discrete Multiphysics model of a viscoelastic fluid
//! (SPH for the viscous part, cosine-squared + soft pair potentials for the elastic part),
//! computing what LAMMPS computes for the same inputs.
//!
//! Layout: [`model`] is the physics (no I/O, no async); [`scene`] builds and drives
//! experiments on it; [`analysis`] holds pure functions on measured series and the exact
//! references; [`bench`] and [`validate`] are the speed and accuracy checks of the CLI;
//! [`service`] is the REST service and its workers (`rheolab serve`, `rheolab worker`).

// Loops over the three axes index several arrays at once; `for a in 0..3` says that best.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod bench;
pub mod calibrate;
pub mod lammps;
pub mod model;
pub mod paper;
pub mod plot;
pub mod report;
pub mod scene;
pub mod service;
pub mod spec;
pub mod stability;
pub mod sweep;
pub mod table;
pub mod validate;
pub mod vtk;
