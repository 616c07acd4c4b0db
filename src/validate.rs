//! `rheolab validate`: the analytic cases at several resolutions, as error against run time
//! (a work-precision table).

use crate::analysis::bingham;
use crate::model::WallModel;
use crate::report::Report;
use crate::scene::hydrostatic::Column;
use crate::scene::run;
use crate::scene::slab::Layer;
use crate::spec::{Spec, SpecErrors};
use serde_json::{json, Value};

/// One validation run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub case: String,
    /// Lattice cells across the gap, column height or radius (points for the fit).
    pub resolution: usize,
    pub particles: usize,
    /// The wall model of the run; `None` for a case without walls.
    pub walls: Option<WallModel>,
    /// Relative L2 error against the exact solution.
    pub error: f64,
    pub wall_time_s: f64,
}

/// The validation cases at their resolutions: (case name, resolution, runner).
pub type Case = (&'static str, usize, Box<dyn Fn() -> Row + Send + Sync>);

/// The cases of `rheolab validate`; `quick` leaves out the finest resolution; `with` sets
/// spec fields (dotted, as `fluid.density_diffusion`) in every case that is a spec, to measure
/// a stabiliser's cost in accuracy (the hydrostatic column and the synthetic Bingham fit are
/// not specs and are left out when `with` is not empty).
/// `resolution` is lattice cells across the gap, height or radius (points for the fit).
///
/// Channel: gap 1 mm, water (ρ0 = 1000 kg/m³, μ = 1e-3 Pa s), c = 0.02 m/s (Mach ≤ 0.05),
/// compared at t = 0.2 L²/ν = 0.2 s, while the flow is still developing. Poiseuille with
/// f = 8e-3 m/s² (steady centre speed 1 mm/s); Couette with the top wall at 1 mm/s.
/// Hydrostatic column: 1 mm of water under a lid, g = 9.81 m/s², c = 1 m/s, pressure averaged
/// over 5–10 ms. The LAMMPS planar Poiseuille case at H/dL = 10 and 20, with both wall models.
/// Every other row has the default no-slip walls.
pub fn cases(quick: bool, with: &[(String, Value)]) -> Result<Vec<Case>, SpecErrors> {
    let resolutions: &[usize] = if quick { &[10, 20] } else { &[10, 20, 40] };
    let mut out: Vec<Case> = Vec::new();
    let case = |name, resolution, spec: Spec| -> Result<Case, SpecErrors> {
        let mut v = spec.to_value();
        for (field, value) in with {
            let mut node = &mut v;
            for key in field.split('.') {
                node = &mut node[key];
            }
            *node = value.clone();
        }
        Ok(spec_case(name, resolution, Spec::from_value(v)?))
    };
    for &cells in resolutions {
        out.push(case("poiseuille_startup", cells, channel(cells, json!({"body_force": 8e-3})))?);
        out.push(case("couette_startup", cells, channel(cells, json!({"wall_velocity": 1e-3})))?);
        if !with.is_empty() {
            continue;
        }
        let col = column(cells);
        out.push((
            "hydrostatic_column",
            cells,
            Box::new(move || {
                let o = col.run().0;
                Row {
                    case: "hydrostatic_column".into(),
                    resolution: cells,
                    particles: o.particles,
                    walls: Some(col.layer.walls),
                    error: o.error,
                    wall_time_s: o.wall_time_s,
                }
            }),
        ));
    }
    let pipes: &[usize] = if quick { &[6, 10] } else { &[6, 10, 14] };
    for &cells in pipes {
        out.push(case("pipe_startup", cells, pipe_spec(cells))?);
    }
    let gaps: &[usize] = if quick { &[8, 12] } else { &[8, 12, 16] };
    for &cells in gaps {
        out.push(case("oscillatory_newtonian", cells, oscillatory_spec(cells))?);
    }
    for cells in [10, 20] {
        for walls in [WallModel::NoSlip, WallModel::Lammps] {
            out.push(case("lammps_poiseuille", cells, lammps_poiseuille(cells, walls))?);
        }
    }
    let synthetic: &[usize] = if with.is_empty() { &[10, 40, 160] } else { &[] };
    for &points in synthetic {
        out.push((
            "bingham_fit_synthetic",
            points,
            Box::new(move || {
                let start = std::time::Instant::now();
                let error = bingham_synthetic(points);
                Row {
                    case: "bingham_fit_synthetic".into(),
                    resolution: points,
                    particles: 0,
                    walls: None,
                    error,
                    wall_time_s: start.elapsed().as_secs_f64(),
                }
            }),
        ));
    }
    Ok(out)
}

/// The planar Poiseuille case run in LAMMPS (issue 16): a 5 mm gap of `cells` FCC cells, 6 × 6
/// cells periodic, ρ0 = 1000 kg/m³, Morris μ = 1e-3 Pa s, c = 0.01 m/s, h = 1.95 dL, body
/// force 3.2e-5 m/s², compared at t = 20 s (0.8 H²/ν) with the exact profile of the nominal
/// gap, with the wall model `walls`.
pub fn lammps_poiseuille(cells: usize, walls: WallModel) -> Spec {
    let dl = 5e-3 / cells as f64;
    let geometry = json!({"gap": 5e-3, "length_x": 6.0 * dl, "length_z": 6.0 * dl});
    let run = json!({"t_end": 20.0, "walls": walls.name()});
    water("channel", 0.01, dl, geometry, json!({"body_force": 3.2e-5}), run)
}

/// A Newtonian pipe of radius 1.5 mm with `cells` lattice cells across the radius, compared
/// with the start-up series at t = 0.5 R²/ν (still developing).
pub fn pipe_spec(cells: usize) -> Spec {
    let dl = 1.5e-3 / cells as f64;
    let geometry = json!({"radius": 1.5e-3, "length": 3.0 * dl});
    water("pipe", 0.05, dl, geometry, json!({"body_force": 0.01}), json!({"t_end": 1.125}))
}

/// Newtonian oscillatory shear of water in a 2 mm gap of `cells` lattice cells, ω = 0.5 rad/s
/// (|q| = 1.4), against the exact finite-gap answer at the fixed wall.
pub fn oscillatory_spec(cells: usize) -> Spec {
    let dl = 2e-3 / cells as f64;
    let geometry = json!({"gap": 2e-3, "length_x": 3.0 * dl, "length_z": 3.0 * dl});
    let drive = json!({"strain_amplitude": 0.05, "angular_frequency": 0.5, "periods": 3, "discard_periods": 1});
    water("oscillatory_shear", 0.01, dl, geometry, drive, json!({}))
}

/// A spec of water (ρ0 = 1000 kg/m³, Morris μ = 1e-3 Pa s) at sound speed `c` (m/s) on an FCC
/// lattice of constant `dl` (m).
fn water(scene: &str, c: f64, dl: f64, geometry: Value, drive: Value, run: Value) -> Spec {
    Spec::from_value(json!({
        "scene": scene,
        "fluid": {"rho0": 1000.0, "c": c, "viscosity": {"model": "morris", "mu": 1e-3}},
        "lattice": {"kind": "fcc", "dl": dl},
        "geometry": geometry,
        "drive": drive,
        "run": run
    }))
    .expect("a valid spec")
}

/// Relative error of the fitted yield stress for an exact Bingham profile (τy = 2 Pa,
/// μp = 0.1 Pa s, R = 1 mm, G = 1e4 Pa/m: plug radius 0.4 R) sampled at `points` radii with
/// 1 % deterministic noise.
fn bingham_synthetic(points: usize) -> f64 {
    let (radius, g, tau, mu) = (1e-3, 1e4, 2.0, 0.1);
    let r: Vec<f64> = (0..points).map(|k| (k as f64 + 0.5) / points as f64 * radius).collect();
    let u: Vec<f64> = r
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            bingham::pipe_profile(r, radius, g, tau, mu) * (1.0 + 0.01 * ((k * 7919 % 13) as f64 / 6.0 - 1.0))
        })
        .collect();
    let fit = bingham::fit_pipe(&r, &u, &[], radius, g).expect("a fit");
    (fit.yield_stress - tau).abs() / tau
}

fn spec_case(name: &'static str, resolution: usize, spec: Spec) -> Case {
    (
        name,
        resolution,
        Box::new(move || {
            let report = run_quietly(&spec);
            Row {
                case: name.into(),
                resolution,
                particles: report.particles,
                walls: Some(spec.run.walls),
                error: report.reference.map_or(f64::NAN, |r| r.error),
                wall_time_s: report.wall_time_s,
            }
        }),
    )
}

/// Runs a validation spec without progress output.
pub fn run_quietly(spec: &Spec) -> Report {
    run::unattended(spec).expect("the validation specs pass pre-flight")
}

/// The validation channel: 1 mm of water, `cells` lattice cells across, 3 cells periodic,
/// c = 0.02 m/s, driven by `drive` (`{"body_force": ..}` or `{"wall_velocity": ..}`),
/// compared at t = 0.2 s = 0.2 L²/ν.
pub fn channel(cells: usize, drive: Value) -> Spec {
    let dl = 1e-3 / cells as f64;
    let geometry = json!({"gap": 1e-3, "length_x": 3.0 * dl, "length_z": 3.0 * dl});
    water("channel", 0.02, dl, geometry, drive, json!({"t_end": 0.2}))
}

/// The validation column with `cells` lattice cells in 1 mm of height.
pub fn column(cells: usize) -> Column {
    let layer = Layer {
        dl: 1e-3 / cells as f64,
        cells,
        periodic_cells: 3,
        rho0: 1000.0,
        c: 1.0,
        mu: 1e-3,
        walls: WallModel::NoSlip,
    };
    Column { layer, g: 9.81, t_end: 0.01 }
}
