//! Pure functions on measured series, and the exact solutions runs are compared against.

pub mod analytic;
pub mod bingham;
pub mod born;
pub mod energy;
pub mod groups;
pub mod oscillation;
pub mod pipe_startup;
pub mod profile;
pub mod regime;
pub mod sweep;
