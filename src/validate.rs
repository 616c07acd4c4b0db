//! `rheolab validate`: the analytic cases at several resolutions, as error against run time
//! (a work-precision table).

use crate::scene::channel::{Channel, Flow};
use crate::scene::hydrostatic::Column;

/// One validation run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub case: String,
    /// Lattice cells across the gap or column height.
    pub resolution: usize,
    pub particles: usize,
    /// Relative L2 error against the exact solution.
    pub error: f64,
    pub wall_time_s: f64,
}

/// The validation cases at their resolutions: (case name, resolution, runner).
pub type Case = (&'static str, usize, Box<dyn Fn() -> Row + Send + Sync>);

/// The cases of `rheolab validate`; `quick` leaves out the finest resolution.
///
/// Channel: gap 1 mm, water (ρ0 = 1000 kg/m³, μ = 1e-3 Pa s), c = 0.02 m/s (Mach ≤ 0.05),
/// compared at t = 0.2 L²/ν = 0.2 s, while the flow is still developing. Poiseuille with
/// f = 8e-3 m/s² (steady centre speed 1 mm/s); Couette with the top wall at 1 mm/s.
/// Hydrostatic column: 1 mm of water under a lid, g = 9.81 m/s², c = 1 m/s, pressure averaged
/// over 5–10 ms.
pub fn cases(quick: bool) -> Vec<Case> {
    let resolutions: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40] };
    let mut out: Vec<Case> = Vec::new();
    for &cells in resolutions {
        let channel = channel(cells, Flow::Poiseuille { body_force: 8e-3 });
        out.push((
            "poiseuille_startup",
            cells,
            Box::new(move || {
                let r = channel.run();
                Row {
                    case: "poiseuille_startup".into(),
                    resolution: cells,
                    particles: r.particles,
                    error: r.error,
                    wall_time_s: r.wall_time_s,
                }
            }),
        ));
        let channel = self::channel(
            cells,
            Flow::Couette {
                wall_velocity: 1e-3,
            },
        );
        out.push((
            "couette_startup",
            cells,
            Box::new(move || {
                let r = channel.run();
                Row {
                    case: "couette_startup".into(),
                    resolution: cells,
                    particles: r.particles,
                    error: r.error,
                    wall_time_s: r.wall_time_s,
                }
            }),
        ));
        let col = column(cells);
        out.push((
            "hydrostatic_column",
            cells,
            Box::new(move || {
                let r = col.run();
                Row {
                    case: "hydrostatic_column".into(),
                    resolution: cells,
                    particles: r.particles,
                    error: r.error,
                    wall_time_s: r.wall_time_s,
                }
            }),
        ));
    }
    out
}

/// The validation channel with `cells` lattice cells across a 1 mm gap.
pub fn channel(cells: usize, flow: Flow) -> Channel {
    Channel {
        dl: 1e-3 / cells as f64,
        cells,
        periodic_cells: 3,
        rho0: 1000.0,
        c: 0.02,
        mu: 1e-3,
        flow,
        t_end: 0.2,
    }
}

/// The validation column with `cells` lattice cells in 1 mm of height.
pub fn column(cells: usize) -> Column {
    Column {
        dl: 1e-3 / cells as f64,
        cells,
        periodic_cells: 3,
        rho0: 1000.0,
        c: 1.0,
        mu: 1e-3,
        g: 9.81,
        t_end: 0.01,
    }
}
