//! A particle system and its time step: what every scene builds, steps and samples.
//!
//! The force call is composed from what the model has: the pair pass is monomorphised for the
//! viscosity and for the elastic potential (none when ε_CS = 0), the body-force pass runs only
//! when there is a body force, the density summation only on its steps, the no-slip wall
//! extrapolation only with no-slip walls.

use super::density_sum;
use super::elastic::{Elastic, NoPotential};
use super::eos::Tait;
use super::integrator;
use super::kernel::{Kernel, Shape};
use super::neighbours::{Domain, DomainTooSmall, ListSpec, NeighbourList, Slide};
use super::no_slip::{WallModel, WallPairs};
use super::parallel::{par_shares, Scatter};
use super::particles::{Kind, Particles};
use super::sph::{self, DensityDiffusion, PairScratch};
use super::virial;
use super::viscosity::{Artificial, Morris, Viscosity};
use super::walls::Motion;

/// The SPH viscosity of the fluid. Default: Morris, μ = 1e-3 Pa s (water).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[schema(as = Viscosity)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum ViscosityModel {
    /// Morris laminar viscosity, dynamic viscosity μ (Pa s).
    Morris { mu: f64 },
    /// Monaghan artificial viscosity, dissipation factor α (–); μ = α c h ρ / 10 (eq. 17).
    Artificial { alpha: f64 },
}

/// Water's: Morris, μ = 1e-3 Pa s.
impl Default for ViscosityModel {
    fn default() -> Self {
        ViscosityModel::Morris { mu: 1e-3 }
    }
}

/// The physical model: one fluid (and its walls, which share ρ0 and c0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    pub eos: Tait,
    /// SPH support radius, LAMMPS `h` (m).
    pub h: f64,
    /// The SPH kernel: Lucy's (LAMMPS's) or Wendland's C2.
    pub kernel: Shape,
    pub viscosity: ViscosityModel,
    /// The elastic pair potential; `None` when ε_CS = 0 (no elastic pair work at all).
    pub elastic: Option<Elastic>,
    /// Body acceleration on fluid particles (m/s²).
    pub body_force: [f64; 3],
    /// Density summation every this many steps (LAMMPS `sph/rhosum N`); 0: never.
    pub density_sum_every: u64,
    /// δ of δ-SPH (–): the density diffusion of Molteni & Colagrossi (2009) in the continuity
    /// equation ([`DensityDiffusion`]); 0: none (LAMMPS has none).
    pub density_diffusion: f64,
    /// How the walls take part in the velocity-dependent pair terms.
    pub walls: WallModel,
}

/// Particles, their box, the model and the clock.
pub struct System {
    pub particles: Particles,
    pub domain: Domain,
    pub model: Model,
    /// Path of the driven wall particles; in a sliding (Lees–Edwards) box, the path along x
    /// of the image above, γ(t) L_y.
    pub motion: Motion,
    /// Time step (s).
    pub dt: f64,
    step: u64,
    kernel: Kernel,
    list: NeighbourList,
    scratch: PairScratch,
    /// The fluid–wall pairs of the no-slip extrapolation; `None` with LAMMPS walls.
    wall_pairs: Option<WallPairs>,
}

impl System {
    /// Sets up a system at t = 0 as LAMMPS's `run` setup does: vest = v for fluid, driven
    /// walls on their path, neighbour lists built, forces of step 0 computed. `skin` (m) is
    /// the Verlet skin.
    pub fn new(
        mut particles: Particles,
        domain: Domain,
        model: Model,
        motion: Motion,
        dt: f64,
        skin: f64,
    ) -> Result<Self, DomainTooSmall> {
        let spec = ListSpec { cutoff: model.elastic.map_or(model.h, |e| model.h.max(e.cutoff())), skin };
        for i in 0..particles.len() {
            match particles.kind[i] {
                Kind::Fluid => particles.vest[i] = particles.v[i],
                Kind::Driven => {
                    let d = motion.displacement(0.0);
                    particles.x[i] = std::array::from_fn(|a| particles.x_ref[i][a] + d[a]);
                    particles.v[i] = motion.velocity(0.0);
                    particles.vest[i] = particles.v[i];
                }
                Kind::Wall => {}
            }
        }
        let mut list = NeighbourList::new(spec, &domain, &mut particles)?;
        if domain.sliding {
            list.slide_to(slide(&motion, 0.0));
            list.update(&domain, &mut particles);
        }
        let wall_pairs = (model.walls == WallModel::NoSlip).then(|| {
            let mut pairs = WallPairs::default();
            pairs.collect(&list, &particles);
            pairs
        });
        let mut system = Self {
            scratch: PairScratch::default(),
            wall_pairs,
            particles,
            domain,
            model,
            motion,
            dt,
            step: 0,
            kernel: Kernel::of(model.h, model.kernel),
            list,
        };
        system.compute_forces();
        if let Motion::ForceDriven(plate) = &mut system.motion {
            plate.start(force_on(&system.particles, Kind::Driven)[0], 0.0, dt);
        }
        Ok(system)
    }

    /// Steps taken since t = 0.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// The neighbour lists (for their statistics and for samplers that need neighbours).
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// Heap bytes of the system: particles, neighbour lists, the pair pass's scratch and the
    /// wall pairs.
    pub fn heap_bytes(&self) -> usize {
        self.particles.heap_bytes()
            + self.list.heap_bytes()
            + self.scratch.heap_bytes()
            + self.wall_pairs.as_ref().map_or(0, |w| w.heap_bytes())
    }

    /// One velocity-Verlet step of `fix sph`; a force-driven plate takes the same step, its
    /// drift before the force call and its kick, from the fluid force on it, after.
    pub fn step(&mut self) {
        let t_next = (self.step + 1) as f64 * self.dt;
        if let Motion::ForceDriven(plate) = &mut self.motion {
            plate.drift(self.dt);
        }
        integrator::initial_integrate(&mut self.particles, self.dt, &self.motion, t_next, self.domain.length());
        self.step += 1;
        if self.domain.sliding {
            self.list.slide_to(slide(&self.motion, t_next));
        }
        if self.list.update(&self.domain, &mut self.particles) {
            if let Some(pairs) = &mut self.wall_pairs {
                pairs.collect(&self.list, &self.particles);
            }
        }
        self.compute_forces();
        if let Motion::ForceDriven(plate) = &mut self.motion {
            plate.kick(force_on(&self.particles, Kind::Driven)[0], t_next, self.dt);
            let v = [plate.v, 0.0, 0.0];
            for i in 0..self.particles.len() {
                if self.particles.kind[i] == Kind::Driven {
                    self.particles.v[i] = v;
                }
            }
        }
        integrator::final_integrate(&mut self.particles, self.dt);
    }

    /// Takes the particles as another engine left them after `step` steps (their x, image,
    /// v, f, ρ and E written into [`System::particles`] by the caller): sets the clock and
    /// rebuilds the lists where the particles have moved past the skin, with no force call,
    /// so that what is sampled is the other engine's state. A force-driven plate takes the
    /// displacement and velocity of its first driven particle (by id; the other engine moves
    /// them rigidly) and the sum of their forces.
    pub fn restore(&mut self, step: u64) {
        self.step = step;
        let t = self.time();
        if let Motion::ForceDriven(plate) = &mut self.motion {
            let p = &self.particles;
            if let Some(i) = p.of_kind(Kind::Driven).min_by_key(|&i| p.id[i]) {
                let x = self.domain.unwrap(p.x[i], p.image[i])[0] - p.x_ref[i][0];
                plate.restore(x, p.v[i][0], force_on(p, Kind::Driven)[0], t, self.dt);
            }
        }
        if self.list.update(&self.domain, &mut self.particles) {
            if let Some(pairs) = &mut self.wall_pairs {
                pairs.collect(&self.list, &self.particles);
            }
        }
    }

    /// Total force (N) on the particles of one kind: for a wall, the force the fluid exerts
    /// on it.
    pub fn force_on(&self, kind: Kind) -> [f64; 3] {
        force_on(&self.particles, kind)
    }

    /// The box-averaged stress tensor by term (Pa): see [`virial`]. In a sliding box the
    /// kinetic term is of the velocities relative to the streaming flow.
    pub fn stress(&self) -> virial::Stress {
        let (m, l) = (&self.model, self.domain.length());
        let volume = l[0] * l[1] * l[2];
        let rate = if self.domain.sliding { self.list.slide().velocity / l[1] } else { 0.0 };
        let mid = 0.5 * (self.domain.lo[1] + self.domain.hi[1]);
        let (list, p) = (&self.list, &self.particles);
        let (kernel, eos, elastic) = (&self.kernel, &m.eos, m.elastic.as_ref());
        match m.viscosity {
            ViscosityModel::Morris { mu } => {
                let terms = virial::Terms { kernel, eos, viscosity: &Morris { mu }, elastic };
                virial::stress(&terms, list, p, volume, rate, mid)
            }
            ViscosityModel::Artificial { alpha } => {
                let terms =
                    virial::Terms { kernel, eos, viscosity: &Artificial { alpha, c0: m.eos.c0, h: m.h }, elastic };
                virial::stress(&terms, list, p, volume, rate, mid)
            }
        }
    }

    /// Elastic energy of the current configuration (J); 0 without an elastic potential.
    pub fn elastic_energy(&self) -> f64 {
        self.model.elastic.map_or(0.0, |e| e.energy(&self.particles.x, &self.particles.kind, &self.list))
    }

    /// f, ρ̇ and Ė of every particle at the current positions (LAMMPS's force call).
    fn compute_forces(&mut self) {
        let m = &self.model;
        let p = &mut self.particles;
        if m.density_sum_every > 0 && self.step.is_multiple_of(m.density_sum_every) {
            density_sum::apply(&self.kernel, &self.list, p);
        }
        if let Some(pairs) = &mut self.wall_pairs {
            pairs.extrapolate(&self.kernel, &self.list, p);
        }
        let (scratch, list, kernel) = (&mut self.scratch, &self.list, &self.kernel);
        match m.viscosity {
            ViscosityModel::Morris { mu } => pair_pass(kernel, m, &Morris { mu }, scratch, list, p),
            ViscosityModel::Artificial { alpha } => {
                let visc = Artificial { alpha, c0: m.eos.c0, h: m.h };
                pair_pass(kernel, m, &visc, scratch, list, p)
            }
        }
        if let Some(pairs) = &self.wall_pairs {
            pairs.restore_continuity(kernel, list, p);
        }
        if self.domain.sliding {
            streaming_force(&self.motion, self.step as f64 * self.dt, &self.domain, p);
        }
        if m.body_force != [0.0; 3] {
            let (g, kind, mass) = (m.body_force, &p.kind, &p.mass);
            let f = Scatter::new(&mut p.f);
            par_shares(kind.len(), |share| {
                // SAFETY: the shares of par_shares are disjoint.
                for (i, f) in share.clone().zip(unsafe { f.slice(share) }) {
                    if kind[i] == Kind::Fluid {
                        for a in 0..3 {
                            f[a] += mass[i] * g[a];
                        }
                    }
                }
            });
        }
    }
}

/// The slide of a sliding box's image above at time `t` (s): the x displacement and velocity
/// of `motion`, the image's path.
fn slide(motion: &Motion, t: f64) -> Slide {
    Slide { offset: motion.displacement(t)[0], velocity: motion.velocity(t)[0] }
}

/// Adds the force that keeps homogeneous shear an exact solution in a sliding box to the
/// fluid's: m γ̈(t) (y − y_c) along x, γ̈ the image path's acceleration over L_y and y_c the
/// box's mid-height. With it, Newton's equations for the lab velocity are the SLLOD equations
/// for the velocity relative to the streaming flow γ̇(t) (y − y_c) (`docs/model.md`); in
/// steady shear it is zero.
fn streaming_force(motion: &Motion, t: f64, domain: &Domain, p: &mut Particles) {
    let rate_of_rate = motion.acceleration(t)[0] / domain.length()[1];
    if rate_of_rate == 0.0 {
        return;
    }
    let mid = 0.5 * (domain.lo[1] + domain.hi[1]);
    let (kind, mass, x) = (&p.kind, &p.mass, &p.x);
    let f = Scatter::new(&mut p.f);
    par_shares(kind.len(), |share| {
        // SAFETY: the shares of par_shares are disjoint.
        for (i, f) in share.clone().zip(unsafe { f.slice(share) }) {
            if kind[i] == Kind::Fluid {
                f[0] += mass[i] * rate_of_rate * (x[i][1] - mid);
            }
        }
    });
}

/// Total force (N) on the particles of `kind`, summed in index order (so bitwise the same
/// for any thread count).
fn force_on(p: &Particles, kind: Kind) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for i in p.of_kind(kind) {
        for a in 0..3 {
            sum[a] += p.f[i][a];
        }
    }
    sum
}

/// The pair pass of `model` with viscosity `visc`, with its kernel, elastic potential and
/// density diffusion each compiled in.
fn pair_pass<V: Viscosity>(
    kernel: &Kernel,
    model: &Model,
    visc: &V,
    scratch: &mut PairScratch,
    list: &NeighbourList,
    p: &mut Particles,
) {
    match kernel.shape {
        Shape::Lucy => pair_pass_of::<V, false>(kernel, model, visc, scratch, list, p),
        Shape::WendlandC2 => pair_pass_of::<V, true>(kernel, model, visc, scratch, list, p),
    }
}

/// [`pair_pass`] for a kernel that is Wendland's where `WENDLAND`, Lucy's where not.
fn pair_pass_of<V: Viscosity, const WENDLAND: bool>(
    kernel: &Kernel,
    model: &Model,
    visc: &V,
    scratch: &mut PairScratch,
    list: &NeighbourList,
    p: &mut Particles,
) {
    let eos = &model.eos;
    let (k, d0) = (kernel, NO_DIFFUSION);
    match (model.elastic, DensityDiffusion::new(model.density_diffusion, model.h, eos.c0)) {
        (Some(e), None) => sph::pair_forces::<_, _, false, WENDLAND>(k, eos, visc, e, d0, scratch, list, p),
        (None, None) => sph::pair_forces::<_, _, false, WENDLAND>(k, eos, visc, NoPotential, d0, scratch, list, p),
        (Some(e), Some(d)) => sph::pair_forces::<_, _, true, WENDLAND>(k, eos, visc, e, d, scratch, list, p),
        (None, Some(d)) => sph::pair_forces::<_, _, true, WENDLAND>(k, eos, visc, NoPotential, d, scratch, list, p),
    }
}

/// What the pass without density diffusion is given (and ignores).
const NO_DIFFUSION: DensityDiffusion = DensityDiffusion { kappa: 0.0 };
