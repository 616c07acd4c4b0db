//! Oscillatory shear between plates, the virtual rheometer's main experiment.
//!
//! A fluid slab between a fixed bottom wall and a top wall displaced x(t) = γ0 H sin(ωt),
//! periodic in x and z, no gravity. The elastic pairs act between fluid and wall particles
//! when `fluid.elastic_walls` (the default here), so the network is anchored to the plates.
//!
//! Stress: τ(t) = F_x / A, the x force of the fluid on the *fixed bottom* wall over the plate
//! area, positive when the fluid drags the plate along +x (the direction the top plate moves
//! at t = 0): for a Newtonian fluid at small gap loading, τ = μ γ0 ω cos(ωt). Strain:
//! γ(t) = displacement / H. After `discard_periods`, τ(t) = γ0 (G' sin ωt + G'' cos ωt) is
//! fitted over whole periods. Fluid inertia is undone by inverting the exact finite-gap
//! relation for the fixed wall, G*_apparent = G* q / sinh q (`docs/validation.md` §4.4).

use num_complex::Complex64;
use serde_json::{json, Value};

use super::run::{lattice, model, whole_cells, Experiment};
use super::slab::Slabs;
use crate::analysis::born;
use crate::analysis::oscillation::{self, Wall};
use crate::model::{Kind, Motion, Particles, System};
use crate::report::Reference;
use crate::spec::{ShearDrive, ShearGeometry, Spec};
use crate::stability::Scales;

struct Shear {
    gap: f64,
    area: f64,
    gamma0: f64,
    omega: f64,
    periods: u32,
    discard: u32,
    rho: f64,
    mu: f64,
    elastic_estimate: f64,
    newtonian: bool,
    t: Vec<f64>,
    stress: Vec<f64>,
}

/// Builds the slab and its experiment.
pub fn build(spec: &Spec, g: ShearGeometry, d: ShearDrive) -> (System, Box<dyn Experiment>) {
    let dl = spec.lattice.dl;
    let lat = lattice(spec);
    let slabs =
        Slabs::on(lat, spec.lattice.h, whole_cells(g.length_x, dl), whole_cells(g.length_z, dl), spec.fluid.rho0);
    let gap = whole_cells(g.gap, dl);
    let rho0 = spec.fluid.rho0;
    let mut particles = Particles::default();
    slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
    slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
    slabs.fill(&mut particles, Kind::Driven, gap, gap + slabs.wall, |_| rho0);
    let motion = Motion::Sinusoid { amplitude: [d.strain_amplitude * gap, 0.0, 0.0], omega: d.angular_frequency };
    let system = slabs.system(particles, gap, model(spec, [0.0; 3]), motion);
    let shear = Shear {
        gap,
        area: slabs.lx * slabs.lz,
        gamma0: d.strain_amplitude,
        omega: d.angular_frequency,
        periods: d.periods.unwrap_or(4),
        discard: d.discard_periods.unwrap_or(1),
        rho: rho0,
        mu: spec.dynamic_viscosity(),
        elastic_estimate: system.model.elastic.map_or(0.0, |e| {
            let u = |r: f64| {
                let cs = if r < e.cs.rc { e.cs.energy(r) } else { 0.0 };
                cs + if r < e.soft.rc { e.soft.energy(r) } else { 0.0 }
            };
            born::affine_shear_modulus(&lat, u, e.cutoff())
        }),
        newtonian: spec.fluid.eps_cs == 0.0,
        t: Vec::new(),
        stress: Vec::new(),
    };
    (system, Box::new(shear))
}

impl Shear {
    /// |G*| expected from the model parameters (Pa): Kelvin–Voigt, G_el + iωμ with G_el the
    /// lattice's affine (Born) modulus (`docs/validation.md` §4.8).
    fn expected_modulus(&self) -> f64 {
        Complex64::new(self.elastic_estimate, self.omega * self.mu).norm()
    }
}

impl Experiment for Shear {
    fn scales(&self) -> Scales {
        let q = oscillation::gap_loading(self.expected_modulus(), self.rho, self.omega, self.gap);
        Scales { velocity: self.gamma0 * self.gap * self.omega, gap_loading: Some(q) }
    }

    fn sample(&mut self, system: &System) {
        self.t.push(system.time());
        self.stress.push(system.force_on(Kind::Wall)[0] / self.area);
    }

    fn finish(&mut self, system: &System, complete: bool) -> (Value, Option<Reference>) {
        let period = 2.0 * std::f64::consts::PI / self.omega;
        let from = self.discard as f64 * period;
        // Whole periods after the discarded ones, as far as the run got.
        let whole = ((system.time() - from) / period + 1e-9).floor();
        let to = from + whole * period;
        let window: Vec<usize> =
            (0..self.t.len()).filter(|&k| self.t[k] > from && self.t[k] <= to + 1e-12 * period).collect();
        let series = downsample(&self.t, &self.stress, self.gamma0, self.omega, 400);
        if whole < 1.0 || window.len() < 8 {
            let result = json!({"clean": false, "periods_fitted": 0, "gap": self.gap, "series": series});
            return (result, None);
        }
        let t: Vec<f64> = window.iter().map(|&k| self.t[k]).collect();
        let tau: Vec<f64> = window.iter().map(|&k| self.stress[k]).collect();
        let fit = oscillation::fit_moduli(&t, &tau, self.gamma0, self.omega);
        let derived = oscillation::derived(fit.g_storage, fit.g_loss, self.omega);
        let i3_i1 = oscillation::third_harmonic_ratio(&t, &tau, self.omega);
        let apparent = Complex64::new(fit.g_storage, fit.g_loss);
        // Above |q| = 2 several materials show the same stress at the wall, and a root with
        // G'' < 0 is no passive material: no correction is reported then.
        let corrected =
            oscillation::correct_for_inertia(apparent, self.rho, self.omega, self.gap, Wall::Fixed).filter(|g| {
                g.im >= 0.0
                    && oscillation::gap_loading(g.norm(), self.rho, self.omega, self.gap)
                        < oscillation::UNIQUE_GAP_LOADING
            });
        let g_abs = corrected.map_or(derived.g_complex_abs, |g| g.norm());
        let result = json!({
            "g_storage": fit.g_storage,
            "g_loss": fit.g_loss,
            "tan_delta": derived.tan_delta,
            "phase_angle_deg": derived.phase_angle_deg,
            "g_complex_abs": derived.g_complex_abs,
            "eta_complex_abs": derived.eta_complex_abs,
            "i3_i1": i3_i1,
            "gap_loading": oscillation::gap_loading(g_abs, self.rho, self.omega, self.gap),
            "fit_r2": fit.fit_r2,
            "corrected": corrected.map(|g| json!({"g_storage": g.re, "g_loss": g.im})),
            "stress_wall": "fixed bottom wall, +x",
            "affine_modulus": self.elastic_estimate,
            "gap": self.gap,
            "periods_fitted": whole as u32,
            "periods_requested": self.periods,
            "clean": complete,
            "series": series,
        });
        let reference = if self.newtonian {
            let exact = oscillation::newtonian_apparent(self.mu, self.rho, self.omega, self.gap, Wall::Fixed);
            Some(Reference {
                name: "newtonian finite-gap oscillatory Couette, fixed wall: G* q/sinh q".into(),
                error: (apparent - exact).norm() / exact.norm(),
            })
        } else if self.mu == 0.0 {
            // Elastic only: the storage modulus against the lattice's affine modulus.
            corrected.map(|g| Reference {
                name: "affine (Born) shear modulus of the lattice".into(),
                error: (g.re - self.elastic_estimate).abs() / self.elastic_estimate,
            })
        } else {
            None
        };
        (result, reference)
    }
}

/// About `points` samples of (t, strain, stress) for plots (s, –, Pa).
fn downsample(t: &[f64], stress: &[f64], gamma0: f64, omega: f64, points: usize) -> Value {
    let stride = (t.len() / points).max(1);
    let idx: Vec<usize> = (0..t.len()).step_by(stride).collect();
    json!({
        "t": idx.iter().map(|&k| t[k]).collect::<Vec<_>>(),
        "strain": idx.iter().map(|&k| gamma0 * (omega * t[k]).sin()).collect::<Vec<_>>(),
        "stress": idx.iter().map(|&k| stress[k]).collect::<Vec<_>>(),
    })
}
