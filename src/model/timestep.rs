//! Time-step limits of the model, each by name (s). The step used is the smallest.

use super::system::{Model, ViscosityModel};

/// One stability limit on the time step.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Limit {
    pub name: &'static str,
    /// Largest stable time step by this criterion (s).
    pub seconds: f64,
}

/// The limits that apply to `model`, with `mass` the fluid particle mass (kg):
/// * `acoustic`: 0.1 h/c, as the LAMMPS SPH examples (h is the support radius);
/// * `viscous`: 0.125 (h/2)² ρ0/μ: Morris et al. (1997) with their smoothing length, half of
///   LAMMPS's support radius h (0.125 h² ρ0/μ is measurably unstable: a channel with
///   h = 9.75e-5 m, ν = 1e-6 m²/s blows up at dt = 4.9e-4 s < 0.125 h²/ν = 1.2e-3 s);
///   for the artificial viscosity with μ from paper eq. 17;
/// * `body_force`: 0.25 √(h/|g|) (Monaghan);
/// * `elastic`: a tenth of the period of the stiffest elastic bond, 0.1 · 2π √(m/k) with
///   k = max |U_CS''| + max |U_Soft''|.
pub fn limits(model: &Model, mass: f64) -> Vec<Limit> {
    let h = model.h;
    let rho0 = model.eos.rho0;
    let mut out = vec![Limit { name: "acoustic", seconds: 0.1 * h / model.eos.c0 }];
    let mu = match model.viscosity {
        ViscosityModel::Morris { mu } => mu,
        ViscosityModel::Artificial { alpha } => super::paper::artificial_mu(alpha, model.eos.c0, h, rho0),
    };
    if mu > 0.0 {
        out.push(Limit { name: "viscous", seconds: 0.125 * 0.25 * h * h * rho0 / mu });
    }
    let g = model.body_force.iter().map(|a| a * a).sum::<f64>().sqrt();
    if g > 0.0 {
        out.push(Limit { name: "body_force", seconds: 0.25 * (h / g).sqrt() });
    }
    if let Some(e) = &model.elastic {
        let k = e.max_curvature();
        out.push(Limit { name: "elastic", seconds: 0.1 * 2.0 * std::f64::consts::PI * (mass / k).sqrt() });
    }
    out
}

/// The smallest of the limits (s).
pub fn stable_dt(limits: &[Limit]) -> f64 {
    limits.iter().map(|l| l.seconds).fold(f64::INFINITY, f64::min)
}
