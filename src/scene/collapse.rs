//! Column collapse under gravity in a closed box (paper section 5.3).
//!
//! A prism (in the x = 0 corner) or a cylinder (at the centre) of fluid stands in a closed box
//! of wall particles one kernel support thick; gravity along −z. The elastic pairs do not act
//! on the walls by default: a collapsing column is not glued to its box. Measured: the energy
//! budget over time (kinetic, gravitational relative to the start, SPH internal relative to
//! the start, elastic, total), its drift relative to the released potential energy scale
//! M g H/2, τ (the first time the internal energy reaches 99 % of its final value), the front
//! (largest x of the prism, largest radius of the cylinder) and the residual height (99th
//! percentile of the fluid heights at the end), and side views (x, z, speed) at four times.

use serde_json::{json, Value};

use super::run::{lattice, model, Experiment};
use crate::analysis::{analytic, energy};
use crate::model::{timestep, Domain, Kind, Motion, Particles, Region, System, Tait};
use crate::report::Reference;
use crate::spec::{CollapseDrive, CollapseGeometry, Shape, Spec};
use crate::stability::Scales;

/// Energy and front samples over the run.
const SAMPLES: u64 = 200;
/// Side views over the run: at the first step, a third, two thirds and the end.
const SNAPSHOTS: u64 = 4;
/// Most particles a side view keeps (every k-th fluid particle).
const SNAPSHOT_PARTICLES: usize = 1500;

struct Collapse {
    shape: Shape,
    centre: [f64; 2],
    height: f64,
    gravity: f64,
    every: u64,
    start: Option<(f64, f64)>,
    series: Vec<[f64; 6]>,
    front: Vec<(f64, f64)>,
    /// Steps at which a side view is kept.
    snapshot_steps: Vec<u64>,
    snapshots: Vec<Value>,
}

/// Builds the box, the column and the experiment.
pub fn build(spec: &Spec, g: CollapseGeometry, d: CollapseDrive) -> (System, Box<dyn Experiment>) {
    let (dl, h, rho0) = (spec.lattice.dl, spec.lattice.h, spec.fluid.rho0);
    let lat = lattice(spec);
    let mass = lat.particle_mass(rho0);
    let wall = (h / dl).ceil() * dl;
    let b = g.container;
    let centre = [0.5 * b[0], 0.5 * b[1]];
    let column = match g.shape {
        Shape::Prism => Region::Box { lo: [0.0; 3], hi: [g.width, g.depth, g.height] },
        Shape::Cylinder => Region::Shell { axis: 2, centre, r_in: 0.0, r_out: 0.5 * g.width, lo: 0.0, hi: g.height },
    };
    let eos = Tait::new(rho0, spec.fluid.c);
    // Start at the hydrostatic density, so the column does not begin with a pressure wave.
    let rho = |x: [f64; 3]| eos.density_at(analytic::hydrostatic_pressure(rho0, d.gravity, (g.height - x[2]).max(0.0)));
    let mut particles = Particles::default();
    for x in lat.fill(&column) {
        particles.push(Kind::Fluid, x, mass, rho(x));
    }
    let outer = Region::Box { lo: [-wall; 3], hi: [b[0] + wall, b[1] + wall, b[2] + wall] };
    let inside = |x: [f64; 3]| (0..3).all(|a| x[a] >= 0.0 && x[a] < b[a]);
    for x in lat.fill(&outer).into_iter().filter(|&x| !inside(x)) {
        particles.push(Kind::Wall, x, mass, rho(x));
    }
    let domain = Domain { lo: [-wall; 3], hi: [b[0] + wall, b[1] + wall, b[2] + wall], periodic: [false; 3] };
    let model = model(spec, [0.0, 0.0, -d.gravity]);
    let dt = timestep::stable_dt(&timestep::limits(&model, mass));
    let system = System::new(particles, domain, model, Motion::Still, dt, 0.1 * h).expect("no periodic axes");
    let steps = (spec.run.t_end / dt).ceil() as u64;
    let collapse = Collapse {
        shape: g.shape,
        centre,
        height: g.height,
        gravity: d.gravity,
        every: (steps / SAMPLES).max(1),
        start: None,
        series: Vec::new(),
        front: Vec::new(),
        snapshot_steps: (0..SNAPSHOTS).map(|k| (k * steps / (SNAPSHOTS - 1)).max(1)).collect(),
        snapshots: Vec::new(),
    };
    (system, Box::new(collapse))
}

impl Collapse {
    fn front_of(&self, system: &System) -> f64 {
        let p = &system.particles;
        let reach = |x: [f64; 3]| match self.shape {
            Shape::Prism => x[0],
            Shape::Cylinder => ((x[0] - self.centre[0]).powi(2) + (x[1] - self.centre[1]).powi(2)).sqrt(),
        };
        p.of_kind(Kind::Fluid).map(|i| reach(p.x[i])).fold(f64::NEG_INFINITY, f64::max)
    }

    /// A side view: x and z (m) and speed |v| (m/s) of every k-th fluid particle, as f32.
    fn side_view(system: &System) -> Value {
        let p = &system.particles;
        let fluid: Vec<usize> = p.of_kind(Kind::Fluid).collect();
        let stride = fluid.len().div_ceil(SNAPSHOT_PARTICLES).max(1);
        let kept: Vec<usize> = fluid.into_iter().step_by(stride).collect();
        let speed = |i: usize| (p.v[i][0].powi(2) + p.v[i][1].powi(2) + p.v[i][2].powi(2)).sqrt();
        json!({
            "t": system.time(),
            "x": kept.iter().map(|&i| p.x[i][0] as f32).collect::<Vec<_>>(),
            "z": kept.iter().map(|&i| p.x[i][2] as f32).collect::<Vec<_>>(),
            "speed": kept.iter().map(|&i| speed(i) as f32).collect::<Vec<_>>(),
        })
    }

    fn fluid_mass(system: &System) -> f64 {
        let p = &system.particles;
        p.of_kind(Kind::Fluid).map(|i| p.mass[i]).sum()
    }
}

impl Experiment for Collapse {
    fn scales(&self) -> Scales {
        Scales { velocity: (2.0 * self.gravity * self.height).sqrt(), gap_loading: None }
    }

    fn energy_scale(&self, system: &System) -> Option<f64> {
        Some(Self::fluid_mass(system) * self.gravity * self.height / 2.0)
    }

    fn watch_voids(&self) -> bool {
        false
    }

    fn sample(&mut self, system: &System) {
        if self.snapshot_steps.contains(&system.steps()) {
            self.snapshots.push(Self::side_view(system));
        }
        if !system.steps().is_multiple_of(self.every) {
            return;
        }
        let e = system.energies();
        let (g0, i0) = *self.start.get_or_insert((e.gravitational, e.internal));
        let (grav, internal) = (e.gravitational - g0, e.internal - i0);
        let t = system.time();
        self.series.push([t, e.kinetic, grav, internal, e.elastic, e.kinetic + grav + internal + e.elastic]);
        self.front.push((t, self.front_of(system)));
    }

    fn finish(&mut self, system: &System, _complete: bool) -> (Value, Option<Reference>) {
        let t: Vec<f64> = self.series.iter().map(|s| s[0]).collect();
        let internal: Vec<f64> = self.series.iter().map(|s| s[3]).collect();
        let total: Vec<f64> = self.series.iter().map(|s| s[5]).collect();
        let scale = Self::fluid_mass(system) * self.gravity * self.height / 2.0;
        let p = &system.particles;
        // The 99th percentile of the fluid heights: the top of the deposit, not of a few
        // particles splashed up a wall.
        let mut z: Vec<f64> = p.of_kind(Kind::Fluid).map(|i| p.x[i][2]).collect();
        z.sort_by(f64::total_cmp);
        let residual = z.get((0.99 * z.len() as f64) as usize).or(z.last()).copied().unwrap_or(f64::NAN);
        // A run stopped early still shows where it got to.
        if self.snapshot_steps.last().is_some_and(|&s| system.steps() < s) {
            self.snapshots.push(Self::side_view(system));
        }
        let result = json!({
            "energy": self.series.iter().map(|s| json!({
                "t": s[0], "kinetic": s[1], "gravitational": s[2], "internal": s[3], "elastic": s[4], "total": s[5]
            })).collect::<Vec<_>>(),
            "energy_drift": energy::relative_drift(&total, scale),
            "energy_scale": scale,
            "tau_s": energy::characteristic_time(&t, &internal),
            "front": self.front.iter().map(|&(t, x)| json!({"t": t, "x": x})).collect::<Vec<_>>(),
            "residual_height": residual,
            "snapshots": std::mem::take(&mut self.snapshots),
        });
        (result, None)
    }
}
