//! A column of fluid at rest between a floor and a lid of wall particles under gravity, for
//! validation: its pressure against ρ0 g (H − y). (A lid rather than a free surface: free
//! surface particles of weakly compressible SPH without a surface treatment spray off and
//! make the test about that instead.)
//!
//! The column starts at the hydrostatic density of the EOS (so that it starts at rest in
//! equilibrium, not with a pressure wave) and is stepped for a while; the error measures the
//! pressure field it holds. Gravity is along −y; periodic in x and z.

use std::time::Instant;

use crate::analysis::{analytic, profile};
use crate::model::{
    timestep, Domain, Kind, Lattice, LatticeKind, Model, Motion, Particles, Region, System, Tait,
    ViscosityModel,
};

/// A hydrostatic column run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    /// Lattice constant dL (m); FCC.
    pub dl: f64,
    /// Height in lattice cells.
    pub cells: usize,
    /// Periodic lengths along x and z in lattice cells.
    pub periodic_cells: usize,
    pub rho0: f64,
    pub c: f64,
    pub mu: f64,
    /// Gravity (m/s²), along −y.
    pub g: f64,
    /// Simulated time (s).
    pub t_end: f64,
}

/// The outcome of a column run.
#[derive(Clone, Debug)]
pub struct ColumnResult {
    /// Pressure profile p(y) in bins of one layer, time-averaged (Pa).
    pub profile: Vec<profile::Bin>,
    /// ρ0 g (H − y) at each bin (Pa).
    pub exact: Vec<f64>,
    /// Relative L2 error of the pressure profile.
    pub error: f64,
    /// Largest fluid speed at the end (m/s): a column at rest stays at rest.
    pub max_speed: f64,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
}

impl Column {
    fn height(&self) -> f64 {
        self.cells as f64 * self.dl
    }

    /// Builds the column at t = 0.
    pub fn build(&self) -> System {
        let dl = self.dl;
        let (height, lx, h) = (self.height(), self.periodic_cells as f64 * dl, 1.95 * dl);
        let wall = (h / dl).ceil() * dl;
        let lattice = Lattice {
            kind: LatticeKind::Fcc,
            dl,
            origin: [0.25 * dl; 3],
        };
        let mass = lattice.particle_mass(self.rho0);
        let eos = Tait::new(self.rho0, self.c);
        let mut particles = Particles::default();
        let slab = |lo: f64, hi: f64| Region::Box {
            lo: [0.0, lo, 0.0],
            hi: [lx, hi, lx],
        };
        let regions = [
            (Kind::Wall, slab(-wall, 0.0)),
            (Kind::Fluid, slab(0.0, height)),
            (Kind::Wall, slab(height, height + wall)),
        ];
        for (kind, region) in regions {
            for x in lattice.fill(&region) {
                let p = analytic::hydrostatic_pressure(self.rho0, self.g, height - x[1]);
                particles.push(kind, x, mass, eos.density_at(p));
            }
        }
        let model = Model {
            eos,
            h,
            viscosity: ViscosityModel::Morris { mu: self.mu },
            elastic: None,
            body_force: [0.0, -self.g, 0.0],
            density_sum_every: 0,
        };
        let domain = Domain {
            lo: [0.0, -wall, 0.0],
            hi: [lx, height + wall, lx],
            periodic: [true, false, true],
        };
        let dt = timestep::stable_dt(&timestep::limits(&model, mass));
        System::new(particles, domain, model, Motion::Still, dt, 0.1 * h)
            .expect("periodic lengths of at least 3 cells")
    }

    /// Runs to `t_end` and compares the pressure, averaged over the second half of the run
    /// (several acoustic periods 4H/c, which the start excites), with ρ0 g (H − y).
    pub fn run(&self) -> ColumnResult {
        let start = Instant::now();
        let mut system = self.build();
        let steps = (self.t_end / system.dt).ceil() as u64;
        system.dt = self.t_end / steps as f64;
        let mut samples = Vec::new();
        for step in 1..=steps {
            system.step();
            if 2 * step > steps {
                let p = &system.particles;
                let eos = system.model.eos;
                samples.extend(
                    p.of_kind(Kind::Fluid)
                        .map(|i| (p.x[i][1], eos.pressure(p.rho[i]))),
                );
            }
        }
        let p = &system.particles;
        let profile = profile::bin(samples, 0.0, 0.5 * self.dl);
        let exact: Vec<f64> = profile
            .iter()
            .map(|b| analytic::hydrostatic_pressure(self.rho0, self.g, self.height() - b.at))
            .collect();
        let measured: Vec<f64> = profile.iter().map(|b| b.mean).collect();
        let max_speed = p
            .of_kind(Kind::Fluid)
            .map(|i| p.v[i].iter().map(|v| v * v).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        ColumnResult {
            error: analytic::relative_l2(&measured, &exact),
            profile,
            exact,
            max_speed,
            particles: p.len(),
            steps,
            wall_time_s: start.elapsed().as_secs_f64(),
        }
    }
}
