//! A column of fluid at rest between a floor and a lid of wall particles under gravity, for
//! validation: its pressure against ρ0 g (H − y). (A lid rather than a free surface: free
//! surface particles of weakly compressible SPH without a surface treatment spray off and
//! make the test about that instead.)
//!
//! The column starts at the hydrostatic density of the EOS (so that it starts at rest in
//! equilibrium, not with a pressure wave) and is stepped for a while. Gravity is along −y;
//! periodic in x and z ([`super::slab`]).

use std::time::Instant;

use super::slab::{run_to, Layer, Outcome};
use crate::analysis::analytic;
use crate::model::{Kind, Motion, Particles, System, Tait};

/// A hydrostatic column run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    /// The fluid between floor and lid; its thickness is the height H.
    pub layer: Layer,
    /// Gravity (m/s²), along −y.
    pub g: f64,
    /// Simulated time (s).
    pub t_end: f64,
}

impl Column {
    /// ρ0 g (H − y) (Pa).
    fn exact(&self, y: f64) -> f64 {
        analytic::hydrostatic_pressure(self.layer.rho0, self.g, self.layer.thickness() - y)
    }

    /// Builds the column at t = 0.
    pub fn build(&self) -> System {
        let (slabs, height) = (self.layer.slabs(), self.layer.thickness());
        let eos = Tait::new(self.layer.rho0, self.layer.c);
        let rho = |x: [f64; 3]| eos.density_at(self.exact(x[1]));
        let mut particles = Particles::default();
        slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, rho);
        slabs.fill(&mut particles, Kind::Fluid, 0.0, height, rho);
        slabs.fill(&mut particles, Kind::Wall, height, height + slabs.wall, rho);
        slabs.system(particles, height, self.layer.model([0.0, -self.g, 0.0]), Motion::Still)
    }

    /// Runs to `t_end` and compares the pressure, averaged over the second half of the run
    /// (several acoustic periods 4H/c, which the start excites), with ρ0 g (H − y). Also
    /// returns the largest fluid speed at the end (m/s): a column at rest stays at rest.
    pub fn run(&self) -> (Outcome, f64) {
        let started = Instant::now();
        let sample = |s: &System, step: u64, steps: u64, out: &mut Vec<(f64, f64)>| {
            if 2 * step > steps {
                let (p, eos) = (&s.particles, s.model.eos);
                out.extend(p.of_kind(Kind::Fluid).map(|i| (p.x[i][1], eos.pressure(p.rho[i]))));
            }
        };
        let exact = |y: f64, _t: f64| self.exact(y);
        let (system, outcome) = run_to(self.build(), 0.5 * self.layer.dl, self.t_end, started, sample, exact);
        let p = &system.particles;
        let speed = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let max_speed = p.of_kind(Kind::Fluid).map(|i| speed(p.v[i])).fold(0.0, f64::max);
        (outcome, max_speed)
    }
}
