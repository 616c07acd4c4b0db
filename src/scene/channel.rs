//! Plane channel between two wall slabs, for validation: start-up Poiseuille (body force) or
//! start-up Couette (top wall at constant speed) against the series solutions.
//!
//! Geometry: the wall normal is y, the flow is along x, periodic in x and z. Lattice sites sit
//! a quarter cell off the planes y = 0 and y = gap, so those planes lie midway between the
//! last fluid layer and the first wall layer: they are the walls of the exact solution.

use std::time::Instant;

use crate::analysis::{analytic, profile};
use crate::model::{
    timestep, Domain, Kind, Lattice, LatticeKind, Model, Motion, Particles, Region, System, Tait,
    ViscosityModel,
};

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
    /// Lattice constant dL (m); FCC.
    pub dl: f64,
    /// Gap in lattice cells (the gap is `cells` · dL).
    pub cells: usize,
    /// Periodic lengths along x and z in lattice cells.
    pub periodic_cells: usize,
    /// Reference density (kg/m³), sound speed (m/s), dynamic viscosity (Pa s).
    pub rho0: f64,
    pub c: f64,
    pub mu: f64,
    pub flow: Flow,
    /// Time at which the profile is compared (s).
    pub t_end: f64,
}

/// The outcome of a channel run.
#[derive(Clone, Debug)]
pub struct ChannelResult {
    /// Velocity profile u(y): bins one lattice layer (dL/2) wide.
    pub profile: Vec<profile::Bin>,
    /// The exact u at each bin's mean y (m/s).
    pub exact: Vec<f64>,
    /// Relative L2 error of the profile.
    pub error: f64,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
}

impl Channel {
    /// Builds the system at t = 0 with the stable time step.
    pub fn build(&self) -> System {
        let dl = self.dl;
        let gap = self.cells as f64 * dl;
        let lx = self.periodic_cells as f64 * dl;
        let h = 1.95 * dl;
        let wall = (h / dl).ceil() * dl;
        let lattice = Lattice {
            kind: LatticeKind::Fcc,
            dl,
            origin: [0.25 * dl; 3],
        };
        let mass = lattice.particle_mass(self.rho0);
        let mut particles = Particles::default();
        let slab = |lo: f64, hi: f64| Region::Box {
            lo: [0.0, lo, 0.0],
            hi: [lx, hi, lx],
        };
        let top = match self.flow {
            Flow::Poiseuille { .. } => Kind::Wall,
            Flow::Couette { .. } => Kind::Driven,
        };
        for (kind, region) in [
            (Kind::Wall, slab(-wall, 0.0)),
            (Kind::Fluid, slab(0.0, gap)),
            (top, slab(gap, gap + wall)),
        ] {
            for x in lattice.fill(&region) {
                particles.push(kind, x, mass, self.rho0);
            }
        }
        let (body_force, motion) = match self.flow {
            Flow::Poiseuille { body_force } => ([body_force, 0.0, 0.0], Motion::Still),
            Flow::Couette { wall_velocity } => (
                [0.0; 3],
                Motion::Steady {
                    velocity: [wall_velocity, 0.0, 0.0],
                },
            ),
        };
        let model = Model {
            eos: Tait::new(self.rho0, self.c),
            h,
            viscosity: ViscosityModel::Morris { mu: self.mu },
            elastic: None,
            body_force,
            density_sum_every: 0,
        };
        let domain = Domain {
            lo: [0.0, -wall, 0.0],
            hi: [lx, gap + wall, lx],
            periodic: [true, false, true],
        };
        let dt = timestep::stable_dt(&timestep::limits(&model, mass));
        System::new(particles, domain, model, motion, dt, 0.1 * h)
            .expect("periodic lengths of at least 3 cells")
    }

    /// The exact u(y, t) (m/s).
    pub fn exact(&self, y: f64, t: f64) -> f64 {
        let (gap, nu) = (self.cells as f64 * self.dl, self.mu / self.rho0);
        match self.flow {
            Flow::Poiseuille { body_force } => {
                analytic::poiseuille_startup(y, t, gap, body_force, nu)
            }
            Flow::Couette { wall_velocity } => {
                analytic::couette_startup(y, t, gap, wall_velocity, nu)
            }
        }
    }

    /// Runs to `t_end` and compares the profile with the exact one.
    pub fn run(&self) -> ChannelResult {
        let start = Instant::now();
        let mut system = self.build();
        let steps = (self.t_end / system.dt).ceil() as u64;
        system.dt = self.t_end / steps as f64;
        for _ in 0..steps {
            system.step();
        }
        let p = &system.particles;
        let samples = p.of_kind(Kind::Fluid).map(|i| (p.x[i][1], p.v[i][0]));
        let profile = profile::bin(samples, 0.0, 0.5 * self.dl);
        let exact: Vec<f64> = profile
            .iter()
            .map(|b| self.exact(b.at, system.time()))
            .collect();
        let measured: Vec<f64> = profile.iter().map(|b| b.mean).collect();
        ChannelResult {
            error: analytic::relative_l2(&measured, &exact),
            profile,
            exact,
            particles: p.len(),
            steps,
            wall_time_s: start.elapsed().as_secs_f64(),
        }
    }
}
