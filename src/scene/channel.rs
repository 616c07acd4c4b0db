//! Plane channel between two wall slabs, for validation and convergence: start-up Poiseuille
//! (body force along x) or start-up Couette (top wall at constant speed along x), with the
//! error against the series solutions (`docs/validation.md` §4.1–4.2). The wall normal is y,
//! periodic in x and z ([`super::slab`]).

use serde_json::{json, Value};

use super::run::{lattice, model, whole_cells, Experiment};
use super::slab::Slabs;
use crate::analysis::{analytic, profile};
use crate::model::{Kind, Motion, Particles, System};
use crate::report::Reference;
use crate::spec::{ChannelDrive, ShearGeometry, Spec};
use crate::stability::Scales;

/// What drives the flow.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Flow {
    /// Body force per unit mass along x (m/s²), both walls fixed.
    Poiseuille { body_force: f64 },
    /// Top wall speed along x (m/s), bottom wall fixed.
    Couette { wall_velocity: f64 },
}

struct ChannelRun {
    gap: f64,
    nu: f64,
    dl: f64,
    flow: Flow,
}

/// Builds the channel and its experiment.
pub fn build(spec: &Spec, g: ShearGeometry, d: ChannelDrive) -> (System, Box<dyn Experiment>) {
    let dl = spec.lattice.dl;
    let slabs = Slabs::on(
        lattice(spec),
        spec.lattice.h,
        whole_cells(g.length_x, dl),
        whole_cells(g.length_z, dl),
        spec.fluid.rho0,
    );
    let gap = whole_cells(g.gap, dl);
    let rho0 = spec.fluid.rho0;
    let flow = match (d.body_force, d.wall_velocity) {
        (Some(f), _) => Flow::Poiseuille { body_force: f },
        (None, u) => Flow::Couette { wall_velocity: u.unwrap_or(0.0) },
    };
    let (top, gvec, motion) = match flow {
        Flow::Poiseuille { body_force } => (Kind::Wall, [body_force, 0.0, 0.0], Motion::Still),
        Flow::Couette { wall_velocity } => {
            (Kind::Driven, [0.0; 3], Motion::Steady { velocity: [wall_velocity, 0.0, 0.0] })
        }
    };
    let mut particles = Particles::default();
    slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
    slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
    slabs.fill(&mut particles, top, gap, gap + slabs.wall, |_| rho0);
    let system = slabs.system(particles, gap, model(spec, gvec), motion);
    (system, Box::new(ChannelRun { gap, nu: spec.kinematic_viscosity(), dl, flow }))
}

impl ChannelRun {
    fn exact(&self, y: f64, t: f64) -> f64 {
        match self.flow {
            Flow::Poiseuille { body_force } => analytic::poiseuille_startup(y, t, self.gap, body_force, self.nu),
            Flow::Couette { wall_velocity } => analytic::couette_startup(y, t, self.gap, wall_velocity, self.nu),
        }
    }
}

impl Experiment for ChannelRun {
    fn scales(&self) -> Scales {
        let velocity = match self.flow {
            Flow::Poiseuille { body_force } => body_force.abs() * self.gap * self.gap / (8.0 * self.nu),
            Flow::Couette { wall_velocity } => wall_velocity.abs(),
        };
        Scales { velocity, gap_loading: None }
    }

    fn sample(&mut self, _system: &System) {}

    fn finish(&mut self, system: &System, complete: bool) -> (Value, Option<Reference>) {
        let p = &system.particles;
        let bins = profile::bin(p.of_kind(Kind::Fluid).map(|i| (p.x[i][1], p.v[i][0])), 0.0, 0.5 * self.dl);
        let t = system.time();
        let exact: Vec<f64> = bins.iter().map(|b| self.exact(b.at, t)).collect();
        let measured: Vec<f64> = bins.iter().map(|b| b.mean).collect();
        let result = json!({
            "profile": bins.iter().zip(&exact).map(|(b, e)| json!({"y": b.at, "u": b.mean, "u_std": b.std, "n": b.n, "exact": e})).collect::<Vec<_>>(),
            "gap": self.gap,
        });
        let name = match self.flow {
            Flow::Poiseuille { .. } => "start-up plane Poiseuille series",
            Flow::Couette { .. } => "start-up plane Couette series",
        };
        let reference =
            complete.then(|| Reference { name: name.into(), error: analytic::relative_l2(&measured, &exact) });
        (result, reference)
    }
}
