//! Plane channel between two wall slabs, for validation: start-up Poiseuille (body force) or
//! start-up Couette (top wall at constant speed) against the series solutions.
//!
//! The wall normal is y, the flow is along x, periodic in x and z ([`super::slab`]).

use std::time::Instant;

use super::slab::{run_to, Layer, Outcome};
use crate::analysis::analytic;
use crate::model::{Kind, Motion, Particles, System};

/// What drives the flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Flow {
    /// Body force per unit mass along x (m/s²), both walls fixed.
    Poiseuille { body_force: f64 },
    /// Top wall speed along x (m/s), bottom wall fixed.
    Couette { wall_velocity: f64 },
}

/// A channel run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// The fluid between the walls; its thickness is the gap.
    pub layer: Layer,
    pub flow: Flow,
    /// Time at which the profile is compared (s).
    pub t_end: f64,
}

impl Channel {
    /// Builds the system at t = 0 with the stable time step.
    pub fn build(&self) -> System {
        let (slabs, gap, rho0) = (self.layer.slabs(), self.layer.thickness(), self.layer.rho0);
        let (top, g, motion) = match self.flow {
            Flow::Poiseuille { body_force } => (Kind::Wall, [body_force, 0.0, 0.0], Motion::Still),
            Flow::Couette { wall_velocity } => {
                (Kind::Driven, [0.0; 3], Motion::Steady { velocity: [wall_velocity, 0.0, 0.0] })
            }
        };
        let mut particles = Particles::default();
        slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
        slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
        slabs.fill(&mut particles, top, gap, gap + slabs.wall, |_| rho0);
        slabs.system(particles, gap, self.layer.model(g), motion)
    }

    /// The exact u(y, t) (m/s).
    pub fn exact(&self, y: f64, t: f64) -> f64 {
        let (gap, nu) = (self.layer.thickness(), self.layer.mu / self.layer.rho0);
        match self.flow {
            Flow::Poiseuille { body_force } => analytic::poiseuille_startup(y, t, gap, body_force, nu),
            Flow::Couette { wall_velocity } => analytic::couette_startup(y, t, gap, wall_velocity, nu),
        }
    }

    /// Runs to `t_end` and compares the velocity profile u(y) with the exact one.
    pub fn run(&self) -> Outcome {
        let started = Instant::now();
        let sample = |s: &System, step: u64, steps: u64, out: &mut Vec<(f64, f64)>| {
            if step == steps {
                let p = &s.particles;
                out.extend(p.of_kind(Kind::Fluid).map(|i| (p.x[i][1], p.v[i][0])));
            }
        };
        run_to(self.build(), 0.5 * self.layer.dl, self.t_end, started, sample, |y, t| self.exact(y, t)).1
    }
}
