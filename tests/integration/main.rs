//! rheolab's integration tests, one binary.

// Loops over the three axes index several arrays at once; `for a in 0..3` says that best.
#![allow(clippy::needless_range_loop)]

mod bulk;
mod calibrate;
mod cases;
mod contract;
mod dashboard;
mod engine;
mod experiments;
mod fit;
mod fuzz;
mod hardening;
mod hardening_second;
mod lammps_engine;
mod laos;
mod paper;
mod parity;
mod postgres;
mod references;
mod rheometer;
mod scenes;
mod service;
mod snapshots;
mod stability;
mod steady_shear;
mod validation;
