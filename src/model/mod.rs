//! The physics of the Discrete Multiphysics model, with no I/O: SPH (Lucy kernel, Tait EOS,
//! Morris or artificial viscosity, continuity, internal energy) plus the elastic
//! cosine-squared + soft pair potentials, integrated as LAMMPS `fix sph`.
//!
//! A scene builds [`Particles`] (with [`Lattice`]), picks a [`Domain`], a [`Model`] and a wall
//! [`Motion`], makes a [`System`] and steps it, sampling what it needs in between.

pub mod clusters;
pub mod cosine_squared;
pub mod density_sum;
pub mod elastic;
pub mod energy;
pub mod eos;
pub mod integrator;
pub mod kernel;
pub mod lanes;
pub mod lattice;
pub mod neighbours;
pub mod no_slip;
pub mod paper;
pub mod parallel;
pub mod particles;
pub mod schedule;
pub mod soft;
pub mod sph;
pub mod system;
pub mod timestep;
pub mod virial;
pub mod viscosity;
pub mod walls;

pub use cosine_squared::CosineSquared;
pub use elastic::Elastic;
pub use energy::Energies;
pub use eos::Tait;
pub use kernel::Kernel;
pub use lattice::{Lattice, LatticeKind, Region};
pub use neighbours::{Domain, DomainTooSmall, NeighbourList, Slide};
pub use no_slip::WallModel;
pub use particles::{Kind, Particles};
pub use soft::Soft;
pub use system::{Model, System, ViscosityModel};
pub use walls::{Motion, Plate};
