//! rheolab: a virtual rheometer on the Discrete Multiphysics model of a viscoelastic fluid
//! (SPH for the viscous part, cosine-squared + soft pair potentials for the elastic part),
//! computing what LAMMPS computes for the same inputs.
//!
//! Layout: [`model`] is the physics (no I/O, no async); [`bench`] is the speed check of the CLI.

pub mod bench;
pub mod model;
