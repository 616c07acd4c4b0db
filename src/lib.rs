//! rheolab: a virtual rheometer on the Discrete Multiphysics model of a viscoelastic fluid
//! (SPH for the viscous part, cosine-squared + soft pair potentials for the elastic part),
//! computing what LAMMPS computes for the same inputs.
//!
//! Layout: [`model`] is the physics (no I/O, no async); [`scene`] builds and drives
//! experiments on it; [`analysis`] holds pure functions on measured series and the exact
//! references; [`bench`] and [`validate`] are the speed and accuracy checks of the CLI.

pub mod analysis;
pub mod bench;
pub mod model;
pub mod scene;
pub mod validate;
