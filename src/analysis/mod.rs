//! Pure functions on measured series, and the exact solutions runs are compared against.

pub mod analytic;
pub mod profile;
