//! Body-force-driven pipe flow: from the Newtonian parabola to the Bingham plug.
//!
//! A fluid cylinder of radius R (axis x, periodic along it) inside a wall shell one kernel
//! support thick, body force f along +x on the fluid. Measured: the radial profile u(r) in
//! bins dL/2 wide, averaged over the last fifth of the run; the flow rate; u_max; a Bingham
//! fit with the driving G = ρ f known and the no-slip radius fitted within one dL outside R;
//! the Buckingham–Reiner flow rate of that fit; the wall shear stress ρ f R / 2; the regime
//! ([`crate::analysis::regime::classify`]).
//!
//! `fluid.elastic_walls` defaults to true: a gel adheres to its pipe, so the network is
//! anchored to the wall as the rheometer sample is to its plates; without the anchor it slides
//! as a plug on a viscous film (wall slip), which is a different experiment.

use serde_json::{json, Value};

use super::run::{lattice, model, whole_cells, Experiment};
use crate::analysis::{analytic, bingham, pipe_startup, profile, regime};
use crate::model::{Domain, Kind, Particles, Region, System};
use crate::report::Reference;
use crate::spec::{PipeDrive, PipeGeometry, Spec};
use crate::stability::Scales;

/// The profile is averaged over this last fraction of the run.
const AVERAGE_OVER: f64 = 0.2;
/// Samples taken in the averaging window.
const SAMPLES: u64 = 50;
/// Trial no-slip radii between R and R + dL.
const SLIP_STEPS: usize = 20;

struct Pipe {
    radius: f64,
    length: f64,
    body_force: f64,
    rho: f64,
    nu: f64,
    dl: f64,
    t_end: f64,
    newtonian: bool,
    every: u64,
    samples: Vec<(f64, f64)>,
    flow_rates: Vec<f64>,
}

/// Builds the pipe and its experiment.
pub fn build(spec: &Spec, g: PipeGeometry, d: PipeDrive) -> (System, Box<dyn Experiment>) {
    let dl = spec.lattice.dl;
    let h = spec.lattice.h;
    let lat = lattice(spec);
    let length = whole_cells(g.length, dl);
    let wall = (h / dl).ceil() * dl;
    let (r, rho0) = (g.radius, spec.fluid.rho0);
    let mass = lat.particle_mass(rho0);
    let shell = |r_in, r_out| Region::Shell { axis: 0, centre: [0.0, 0.0], r_in, r_out, lo: 0.0, hi: length };
    let mut particles = Particles::default();
    for (kind, region) in [(Kind::Fluid, shell(0.0, r)), (Kind::Wall, shell(r, r + wall))] {
        for x in lat.fill(&region) {
            particles.push(kind, x, mass, rho0);
        }
    }
    let outer = r + wall + dl;
    let domain = Domain { lo: [0.0, -outer, -outer], hi: [length, outer, outer], periodic: [true, false, false] };
    let model = model(spec, [d.body_force, 0.0, 0.0]);
    let dt = crate::model::timestep::stable_dt(&crate::model::timestep::limits(&model, mass));
    let system = System::new(particles, domain, model, crate::model::Motion::Still, dt, 0.1 * h)
        .expect("the spec check keeps the pipe longer than the cutoff");
    let steps = (spec.run.t_end / dt).ceil() as u64;
    let window = ((AVERAGE_OVER * steps as f64) as u64).max(1);
    let pipe = Pipe {
        radius: r,
        length,
        body_force: d.body_force,
        rho: rho0,
        nu: spec.kinematic_viscosity(),
        dl,
        t_end: spec.run.t_end,
        newtonian: spec.fluid.eps_cs == 0.0,
        every: (window / SAMPLES).max(1),
        samples: Vec::new(),
        flow_rates: Vec::new(),
    };
    (system, Box::new(pipe))
}

impl Pipe {
    fn radial(x: [f64; 3]) -> f64 {
        (x[1] * x[1] + x[2] * x[2]).sqrt()
    }

    /// Volumetric flow rate Σ u_i V_i / L (m³/s), V_i = m_i/ρ_i.
    fn flow_rate(&self, system: &System) -> f64 {
        let p = &system.particles;
        p.of_kind(Kind::Fluid).map(|i| p.v[i][0] * p.mass[i] / p.rho[i]).sum::<f64>() / self.length
    }
}

impl Experiment for Pipe {
    fn scales(&self) -> Scales {
        // The Newtonian centre-line speed: an upper bound for any elastic fluid.
        Scales { velocity: self.body_force.abs() * self.radius * self.radius / (4.0 * self.nu), gap_loading: None }
    }

    fn sample(&mut self, system: &System) {
        let in_window = system.time() >= (1.0 - AVERAGE_OVER) * self.t_end;
        if in_window && system.steps().is_multiple_of(self.every) {
            let p = &system.particles;
            self.samples.extend(p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])));
            self.flow_rates.push(self.flow_rate(system));
        }
    }

    fn finish(&mut self, system: &System, complete: bool) -> (Value, Option<Reference>) {
        let p = &system.particles;
        // An unstable run stops before the window: use its last state.
        if self.samples.is_empty() {
            self.samples.extend(p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])));
            self.flow_rates.push(self.flow_rate(system));
        }
        let bins = profile::bin(self.samples.iter().copied(), 0.0, 0.5 * self.dl);
        let flow_rate = self.flow_rates.iter().sum::<f64>() / self.flow_rates.len() as f64;
        let g_drive = self.rho * self.body_force;
        let (r, u, n): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            bins.iter().map(|b| b.at).collect(),
            bins.iter().map(|b| b.mean).collect(),
            bins.iter().map(|b| b.n as f64).collect(),
        );
        // Dynamic wall particles put the no-slip surface a fraction of dL beyond the first
        // wall layer, not at R: fit it too, as the no-slip radius R_s in [R, R + dL].
        let (no_slip_radius, fit) = (0..=SLIP_STEPS)
            .map(|k| self.radius + self.dl * k as f64 / SLIP_STEPS as f64)
            .filter_map(|rs| bingham::fit_pipe(&r, &u, &n, rs, g_drive).map(|f| (rs, f)))
            .min_by(|a, b| a.1.fit_error.total_cmp(&b.1.fit_error))
            .unzip();
        let regime = regime::classify(fit.as_ref(), no_slip_radius.unwrap_or(self.radius), complete);
        let br = fit
            .map(|f| bingham::buckingham_reiner_flow_rate(self.radius, g_drive, f.yield_stress, f.plastic_viscosity));
        let result = json!({
            "profile": bins.iter().map(|b| json!({"r": b.at, "u": b.mean, "u_std": b.std, "n": b.n})).collect::<Vec<_>>(),
            "u_max": u.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            "u_mean": flow_rate / (std::f64::consts::PI * self.radius * self.radius),
            "flow_rate": flow_rate,
            "wall_shear_stress": g_drive * self.radius / 2.0,
            "driving": g_drive,
            "bingham": fit,
            "no_slip_radius": no_slip_radius,
            "buckingham_reiner_flow_rate": br,
            "regime": regime,
            "length": self.length,
        });
        let reference = (self.newtonian && complete).then(|| {
            // Against the instantaneous profile at the end: the series holds at any time.
            let t = system.time();
            let now =
                profile::bin(p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])), 0.0, 0.5 * self.dl);
            let exact: Vec<f64> = now
                .iter()
                .map(|b| pipe_startup::pipe_startup(b.at, t, self.radius, self.body_force, self.nu))
                .collect();
            let measured: Vec<f64> = now.iter().map(|b| b.mean).collect();
            Reference {
                name: "newtonian start-up pipe Poiseuille (Fourier-Bessel series)".into(),
                error: analytic::relative_l2(&measured, &exact),
            }
        });
        (result, reference)
    }
}
