//! Start-up channel flows and a column at rest against their exact solutions
//! (`docs/validation.md` §4.1, 4.2), at two resolutions.
//!
//! The dynamic wall particles of LAMMPS SPH put the no-slip plane a fraction of a lattice
//! constant away from the geometric wall (midway between the last fluid and first wall
//! layer), so the error is first order in dL/gap: measured 16.3 % → 8.1 % (Poiseuille) and
//! 5.7 % → 2.8 % (Couette) from 10 to 20 cells across. The bounds below are those values with
//! about 15 % headroom (the runs are laminar and deterministic, so the headroom only covers
//! changes of the engine that move the error slightly), plus the order itself.

use rheolab::validate::{channel, column, run_quietly};
use serde_json::json;

/// The error of a channel run against its series solution.
fn channel_error(cells: usize, drive: serde_json::Value) -> f64 {
    run_quietly(&channel(cells, drive)).reference.expect("a completed channel run has a reference").error
}

#[test]
fn startup_poiseuille_converges_to_the_series_solution() {
    let (coarse, fine) =
        (channel_error(10, json!({"body_force": 8e-3})), channel_error(20, json!({"body_force": 8e-3})));
    eprintln!("poiseuille error: {:.3e} (10 cells), {:.3e} (20 cells)", coarse, fine);
    assert!(coarse < 0.19 && fine < 0.095);
    // First order in dL: halving it at least nearly halves the error.
    assert!(fine < 0.55 * coarse);
}

#[test]
fn startup_couette_converges_to_the_series_solution() {
    let (coarse, fine) =
        (channel_error(10, json!({"wall_velocity": 1e-3})), channel_error(20, json!({"wall_velocity": 1e-3})));
    eprintln!("couette error: {:.3e} (10 cells), {:.3e} (20 cells)", coarse, fine);
    assert!(coarse < 0.066 && fine < 0.032);
    assert!(fine < 0.55 * coarse);
}

#[test]
fn a_column_at_rest_holds_hydrostatic_pressure() {
    for cells in [10, 20] {
        let (r, max_speed) = column(cells).run();
        eprintln!("column {cells}: pressure error {:.3e}, max speed {:.2e} m/s", r.error, max_speed);
        // Measured 1.4 % and 1.5 %: the discrete pressure gradient of the Lucy kernel on a
        // lattice is not exactly the continuum one, which the start from the continuum
        // profile turns into an acoustic oscillation; 2 % bounds it.
        assert!(r.error < 0.02, "{cells} cells: {}", r.error);
        // At rest means at rest: below 0.1 % of the sound speed (1 m/s).
        assert!(max_speed < 1e-3, "{cells} cells: {} m/s", max_speed);
    }
}
