//! `rheolab validate`: the analytic cases at several resolutions, as error against run time
//! (a work-precision table).

use crate::scene::channel::{Channel, Flow};
use crate::scene::hydrostatic::Column;
use crate::scene::slab::{Layer, Outcome};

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
        let poiseuille = channel(cells, Flow::Poiseuille { body_force: 8e-3 });
        out.push(case("poiseuille_startup", cells, move || poiseuille.run()));
        let couette = channel(cells, Flow::Couette { wall_velocity: 1e-3 });
        out.push(case("couette_startup", cells, move || couette.run()));
        let col = column(cells);
        out.push(case("hydrostatic_column", cells, move || col.run().0));
    }
    out
}

fn case(name: &'static str, resolution: usize, run: impl Fn() -> Outcome + Send + Sync + 'static) -> Case {
    let row = move || {
        let o = run();
        Row { case: name.into(), resolution, particles: o.particles, error: o.error, wall_time_s: o.wall_time_s }
    };
    (name, resolution, Box::new(row))
}

/// The validation channel with `cells` lattice cells across a 1 mm gap.
pub fn channel(cells: usize, flow: Flow) -> Channel {
    Channel { layer: water_mm(cells, 0.02), flow, t_end: 0.2 }
}

/// The validation column with `cells` lattice cells in 1 mm of height.
pub fn column(cells: usize) -> Column {
    Column { layer: water_mm(cells, 1.0), g: 9.81, t_end: 0.01 }
}

/// 1 mm of water, `cells` lattice cells thick, 3 cells periodic, sound speed `c` (m/s).
fn water_mm(cells: usize, c: f64) -> Layer {
    Layer { dl: 1e-3 / cells as f64, cells, periodic_cells: 3, rho0: 1000.0, c, mu: 1e-3 }
}
