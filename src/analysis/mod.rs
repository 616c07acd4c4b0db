//! Pure functions on measured series, and the exact solutions runs are compared against.

pub mod analytic;
pub mod bingham;
pub mod born;
pub mod calibrate;
pub mod effective_viscosity;
pub mod energy;
pub mod fit;
pub mod flow_curve;
pub mod groups;
pub mod laos;
pub mod lattice_viscosity;
pub mod linear_stability;
pub mod measured;
pub mod models;
pub mod numbers;
pub mod oscillation;
pub mod pipe_startup;
pub mod predicted;
pub mod profile;
pub mod regime;
pub mod relaxation;
pub mod start_up;
pub mod steady;
pub mod sweep;
