//! Plots as SVG, drawn on the server (no script or network needed to see them): [`svg`] is the
//! chart, [`figures`] the figures of runs and sweeps that the dashboard and `rheolab plot` show.

pub mod figures;
pub mod svg;
