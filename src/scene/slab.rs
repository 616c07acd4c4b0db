//! The layout shared by the wall-bounded scenes: layers of fluid and wall particles stacked
//! along y, periodic in x and z, on a lattice whose sites sit a quarter cell off the planes
//! between layers (so a plane y = const between a fluid and a wall layer is the wall of the
//! exact solution); the plate geometry of the scenes built on it; and the validation run loop
//! with its measured outcome.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use serde_json::Value;

use super::setup;
use crate::analysis::numbers::numbers;
use crate::analysis::{analytic, profile};
use crate::model::{
    paper, timestep, Domain, Kind, Lattice, LatticeKind, Model, Motion, Particles, Region, System, Tait,
    ViscosityModel, WallModel,
};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::Plan;

/// The geometry of the plate scenes: a fluid gap between two wall slabs, periodic in x and z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Plates {
    /// Plate gap H (m), rounded to whole lattice cells; at least 2 kernel supports.
    pub gap: f64,
    /// Periodic length along x (m), rounded to whole lattice cells; at least 1.1 h.
    pub length_x: f64,
    /// Periodic length along z (m), rounded to whole lattice cells; at least 1.1 h.
    pub length_z: f64,
}

impl Plates {
    /// Parses and checks the spec's `geometry` on `lattice`.
    pub fn parse(geometry: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Plates> {
        if let Some(kind) = geometry.get("kind") {
            ck.fail(
                "geometry.kind",
                kind,
                "a lees_edwards (bulk) box is offered by steady_shear, oscillatory_shear and stress_relaxation only: \
                 this scene runs between plates (creep controls the stress on a plate, and a box has none: its slide \
                 would have to follow a stress, a control problem of its own); leave kind out for plates",
            );
            return None;
        }
        let g: Plates = ck.part("geometry", geometry)?;
        ck.thick("geometry.gap", g.gap, 2.0, lattice.dl, lattice.h);
        setup::check_periodic(ck, "geometry.length_x", g.length_x, lattice);
        setup::check_periodic(ck, "geometry.length_z", g.length_z, lattice);
        Some(g)
    }

    /// The periodic lengths along x and z as built on `lattice` (m), by their spec fields
    /// ([`super::Scene::periodic_lengths`] of every plate scene).
    pub fn periodic_lengths(&self, lattice: &LatticeSpec) -> Vec<(&'static str, f64)> {
        vec![
            ("geometry.length_x", setup::whole_cells(self.length_x, lattice.dl)),
            ("geometry.length_z", setup::whole_cells(self.length_z, lattice.dl)),
        ]
    }

    /// Particles between and in the plates on `lattice`, estimated from the volume.
    pub fn estimated_particles(&self, lattice: &LatticeSpec) -> f64 {
        let wall = paper::wall_thickness(lattice.h, lattice.dl);
        self.length_x * self.length_z * (self.gap + 2.0 * wall) / setup::site_volume(lattice)
    }

    /// The plate cell of `spec` for the run `plan`: the fixed wall slab, the fluid gap and the
    /// driven wall slab, the driven one moving along `path(H)` (the strain path times the built
    /// gap H, m), no body force. Returns the system, H (m) and the plate area (m²).
    pub fn cell(&self, spec: &Spec, plan: &Plan, path: impl Fn(f64) -> Motion) -> (System, f64, f64) {
        let (slabs, gap) = self.slabs(spec);
        let rho0 = spec.fluid.rho0;
        let mut particles = Particles::default();
        slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
        slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
        slabs.fill(&mut particles, Kind::Driven, gap, gap + slabs.wall, |_| rho0);
        let model = setup::model(spec, [0.0; 3]);
        (setup::system(particles, slabs.domain(gap), model, path(gap), plan), gap, slabs.lx * slabs.lz)
    }

    /// The slabs of these plates for `spec` and the gap (m), in whole lattice cells.
    pub fn slabs(&self, spec: &Spec) -> (Slabs, f64) {
        let dl = spec.lattice.dl;
        let slabs = Slabs::on(
            setup::lattice(&spec.lattice),
            spec.lattice.h,
            setup::whole_cells(self.length_x, dl),
            setup::whole_cells(self.length_z, dl),
            spec.fluid.rho0,
        );
        (slabs, setup::whole_cells(self.gap, dl))
    }
}

/// The wall stress and imposed strain of a plate scene over time, downsampled for plots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct StressSeries {
    /// Times (s).
    #[serde(deserialize_with = "numbers")]
    pub t: Vec<f64>,
    /// Strain imposed by the top plate, its displacement over the gap (–): γ0 sin ωt in
    /// oscillation, γ̇ t in steady shear.
    #[serde(deserialize_with = "numbers")]
    pub strain: Vec<f64>,
    /// Shear stress on the fixed wall (Pa).
    #[serde(deserialize_with = "numbers")]
    pub stress: Vec<f64>,
}

/// A Newtonian fluid layer between wall slabs, at one resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer {
    /// Lattice constant dL (m); FCC.
    pub dl: f64,
    /// Thickness of the fluid layer in lattice cells (it is `cells` · dL).
    pub cells: usize,
    /// Periodic lengths along x and z in lattice cells.
    pub periodic_cells: usize,
    /// Reference density (kg/m³).
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c: f64,
    /// Dynamic viscosity (Pa s).
    pub mu: f64,
    /// The wall model.
    pub walls: WallModel,
}

impl Layer {
    /// Thickness of the fluid layer (m).
    pub fn thickness(&self) -> f64 {
        self.cells as f64 * self.dl
    }

    /// Its slabs.
    pub fn slabs(&self) -> Slabs {
        Slabs::new(self.dl, self.periodic_cells, self.rho0)
    }

    /// Its fluid with body acceleration `g` (m/s²).
    pub fn model(&self, g: [f64; 3]) -> Model {
        self.slabs().newtonian(self.rho0, self.c, self.mu, g, self.walls)
    }
}

/// Slabs on a lattice, periodic in x and z, with wall slabs one kernel support thick.
#[derive(Clone, Copy, Debug)]
pub struct Slabs {
    /// Periodic lengths in x and z (m), whole lattice cells.
    pub lx: f64,
    pub lz: f64,
    /// Wall thickness (m): h rounded up to whole cells.
    pub wall: f64,
    /// Kernel support h (m).
    pub h: f64,
    pub lattice: Lattice,
    /// Particle mass (kg).
    pub mass: f64,
}

impl Slabs {
    /// FCC slabs of constant `dl` (m), `periodic_cells` cells long in x and z, h = 1.95 dL (the
    /// paper's value), density `rho0` (kg/m³).
    pub fn new(dl: f64, periodic_cells: usize, rho0: f64) -> Self {
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.25 * dl; 3] };
        let l = periodic_cells as f64 * dl;
        Self::on(lattice, paper::H_PER_DL * dl, l, l, rho0)
    }

    /// Slabs on `lattice` with kernel support `h` (m), periodic lengths `lx`, `lz` (m, whole
    /// cells), density `rho0` (kg/m³).
    pub fn on(lattice: Lattice, h: f64, lx: f64, lz: f64, rho0: f64) -> Self {
        let dl = lattice.dl;
        Self { lx, lz, wall: paper::wall_thickness(h, dl), h, lattice, mass: lattice.particle_mass(rho0) }
    }

    /// Adds the sites with y in [lo, hi) as particles of `kind`, with density `rho(x)` (kg/m³).
    pub fn fill(&self, p: &mut Particles, kind: Kind, lo: f64, hi: f64, rho: impl Fn([f64; 3]) -> f64) {
        let region = Region::Box { lo: [0.0, lo, 0.0], hi: [self.lx, hi, self.lz] };
        for x in self.lattice.fill(&region) {
            p.push(kind, x, self.mass, rho(x));
        }
    }

    /// A Newtonian (Morris) fluid of density `rho0` (kg/m³), sound speed `c` (m/s), viscosity
    /// `mu` (Pa s) and body acceleration `g` (m/s²), with the kernel of these slabs and `walls`.
    pub fn newtonian(&self, rho0: f64, c: f64, mu: f64, g: [f64; 3], walls: WallModel) -> Model {
        Model {
            eos: Tait::new(rho0, c),
            h: self.h,
            kernel: crate::model::kernel::Shape::Lucy,
            viscosity: ViscosityModel::Morris { mu },
            elastic: None,
            body_force: g,
            density_sum_every: 0,
            density_diffusion: 0.0,
            walls,
        }
    }

    /// The domain between the walls below y = 0 and above y = `height` (m), periodic in x, z.
    pub fn domain(&self, height: f64) -> Domain {
        Domain {
            lo: [0.0, -self.wall, 0.0],
            hi: [self.lx, height + self.wall, self.lz],
            periodic: [true, false, true],
            sliding: false,
        }
    }

    /// The system of these particles between the walls below y = 0 and above y = `height` (m),
    /// at the most stable time step.
    pub fn system(&self, particles: Particles, height: f64, model: Model, motion: Motion) -> System {
        let dt = timestep::stable_dt(&timestep::limits(&model, self.mass));
        System::new(particles, self.domain(height), model, motion, dt, paper::SKIN_PER_H * self.h)
            .expect("periodic lengths of at least one cutoff")
    }
}

/// A measured profile against its exact values.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The profile in bins one lattice layer (dL/2) wide.
    pub profile: Vec<profile::Bin>,
    /// The exact value at each bin's mean coordinate.
    pub exact: Vec<f64>,
    /// Relative L2 error of the profile.
    pub error: f64,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
}

/// Steps `system` to `t_end` (s), with dt shrunk to divide it, calling `sample(system, step,
/// steps)` after every step; then bins the `(y, value)` samples it collected in bins `layer`
/// (m) wide and compares them with `exact(y)`. The wall time includes building, which `started` marks.
#[allow(clippy::too_many_arguments)]
pub fn run_to(
    mut system: System,
    layer: f64,
    t_end: f64,
    started: Instant,
    mut sample: impl FnMut(&System, u64, u64, &mut Vec<(f64, f64)>),
    exact: impl Fn(f64, f64) -> f64,
) -> (System, Outcome) {
    let steps = (t_end / system.dt).ceil() as u64;
    system.dt = t_end / steps as f64;
    let mut samples = Vec::new();
    for step in 1..=steps {
        system.step();
        sample(&system, step, steps, &mut samples);
    }
    let profile = profile::bin(samples, 0.0, layer);
    let exact: Vec<f64> = profile.iter().map(|b| exact(b.at, system.time())).collect();
    let measured: Vec<f64> = profile.iter().map(|b| b.mean).collect();
    let outcome = Outcome {
        error: analytic::relative_l2(&measured, &exact),
        profile,
        exact,
        particles: system.particles.len(),
        steps,
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    (system, outcome)
}
