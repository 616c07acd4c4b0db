//! Plane channel between two wall slabs, for validation and convergence: start-up Poiseuille
//! (body force along x) or start-up Couette (top wall at constant speed along x), with the
//! error against the series solutions (`docs/validation.md` §4.1–4.2). The wall normal is y,
//! periodic in x and z ([`super::slab`]).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::slab::Plates;
use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::numbers::number as nan_if_null;
use crate::analysis::{analytic, profile};
use crate::model::{Kind, Motion, Particles, System, WallModel};
use crate::plot::svg::{Axis, Figure, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};

/// What drives a channel: exactly one of the two, finite and non-zero.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = ChannelDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Body force per unit mass along x (m/s²): plane Poiseuille.
    #[serde(default)]
    pub body_force: Option<f64>,
    /// Top wall speed along x (m/s): plane Couette.
    #[serde(default)]
    pub wall_velocity: Option<f64>,
}

/// What drives the flow, resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Flow {
    /// Body force per unit mass along x (m/s²), both walls fixed.
    Poiseuille { body_force: f64 },
    /// Top wall speed along x (m/s), bottom wall fixed.
    Couette { wall_velocity: f64 },
}

/// A plane channel: its plates and drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    pub geometry: Plates,
    pub drive: Drive,
}

/// Parses the scene parts of a `channel` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let geometry = Plates::parse(geometry, lattice, ck);
    let d: Drive = ck.part("drive", drive)?;
    match (d.body_force, d.wall_velocity) {
        (Some(f), None) if f.is_finite() && f != 0.0 => {}
        (None, Some(u)) if u.is_finite() && u != 0.0 => {}
        (Some(f), None) => ck.fail("drive.body_force", f, "must be finite and non-zero"),
        (None, Some(u)) => ck.fail("drive.wall_velocity", u, "must be finite and non-zero"),
        _ => ck.fail("drive", drive, "exactly one of body_force, wall_velocity, finite and non-zero"),
    }
    Some(Box::new(Channel { geometry: geometry?, drive: d }))
}

impl Channel {
    fn flow(&self) -> Flow {
        match (self.drive.body_force, self.drive.wall_velocity) {
            (Some(f), _) => Flow::Poiseuille { body_force: f },
            (None, u) => Flow::Couette { wall_velocity: u.unwrap_or(0.0) },
        }
    }
}

impl Scene for Channel {
    super::plate_parts!("channel");

    fn default_t_end(&self, nu: f64) -> f64 {
        0.2 * self.geometry.gap * self.geometry.gap / nu.max(f64::MIN_POSITIVE)
    }

    fn body_force(&self) -> [f64; 3] {
        match self.flow() {
            Flow::Poiseuille { body_force } => [body_force, 0.0, 0.0],
            Flow::Couette { .. } => [0.0; 3],
        }
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let (slabs, gap) = self.geometry.slabs(spec);
        let rho0 = spec.fluid.rho0;
        let flow = self.flow();
        let (top, motion) = match flow {
            Flow::Poiseuille { .. } => (Kind::Wall, Motion::Still),
            Flow::Couette { wall_velocity } => (Kind::Driven, Motion::Steady { velocity: [wall_velocity, 0.0, 0.0] }),
        };
        let mut particles = Particles::default();
        slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
        slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
        slabs.fill(&mut particles, top, gap, gap + slabs.wall, |_| rho0);
        let model = setup::model(spec, self.body_force());
        let system = setup::system(particles, slabs.domain(gap), model, motion, plan);
        let walls = spec.run.walls;
        (system, Box::new(Velocimeter { gap, nu: spec.kinematic_viscosity(), dl: spec.lattice.dl, flow, walls }))
    }
}

/// What the channel measures: the velocity profile at the end.
struct Velocimeter {
    gap: f64,
    nu: f64,
    dl: f64,
    flow: Flow,
    walls: WallModel,
}

impl Velocimeter {
    fn exact(&self, y: f64, t: f64) -> f64 {
        match self.flow {
            Flow::Poiseuille { body_force } => analytic::poiseuille_startup(y, t, self.gap, body_force, self.nu),
            Flow::Couette { wall_velocity } => analytic::couette_startup(y, t, self.gap, wall_velocity, self.nu),
        }
    }
}

impl Probe for Velocimeter {
    fn scales(&self) -> Scales {
        let velocity = match self.flow {
            Flow::Poiseuille { body_force } => body_force.abs() * self.gap * self.gap / (8.0 * self.nu),
            Flow::Couette { wall_velocity } => wall_velocity.abs(),
        };
        Scales { velocity, gap_loading: None }
    }

    fn sample(&mut self, _system: &System) {}

    fn finish(&mut self, system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        let p = &system.particles;
        let bins = profile::bin(p.of_kind(Kind::Fluid).map(|i| (p.x[i][1], p.v[i][0])), 0.0, 0.5 * self.dl);
        let t = system.time();
        let exact: Vec<f64> = bins.iter().map(|b| self.exact(b.at, t)).collect();
        let measured: Vec<f64> = bins.iter().map(|b| b.mean).collect();
        let result = Result {
            profile: bins
                .iter()
                .zip(&exact)
                .map(|(b, &e)| Bin { y: b.at, u: b.mean, u_std: b.std, n: b.n, exact: e })
                .collect(),
            gap: self.gap,
            walls: self.walls,
            t,
        };
        let name = match self.flow {
            Flow::Poiseuille { .. } => "start-up plane Poiseuille series",
            Flow::Couette { .. } => "start-up plane Couette series",
        };
        let reference =
            complete.then(|| Reference { name: name.into(), error: analytic::relative_l2(&measured, &exact) });
        (super::Result::Channel(result), reference)
    }
}

/// One bin of the channel's velocity profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = ChannelBin)]
pub struct Bin {
    /// Mean height of the bin's particles above the bottom wall (m).
    pub y: f64,
    /// Mean velocity along x (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u: f64,
    /// Its standard deviation (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u_std: f64,
    /// Particles in the bin.
    pub n: usize,
    /// The exact start-up velocity there at the end (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub exact: f64,
}

/// The result of a channel run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = ChannelResult)]
pub struct Result {
    /// The velocity profile across the gap at the end, beside the exact one.
    pub profile: Vec<Bin>,
    /// The gap the profile is analysed with (m): the nominal one, in whole lattice cells.
    pub gap: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[serde(default = "super::walls_of_older_reports")]
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// The time of the profile (s).
    #[serde(default)]
    pub t: f64,
}

impl Result {
    /// u(y) measured and exact.
    fn profile_figure(&self) -> Figure {
        let mut f = Figure::new(
            "profile",
            &format!("Velocity profile across the gap at t = {} s", crate::plot::svg::number(self.t)),
            Axis::linear("height above the bottom wall y (m)"),
            Axis::linear("velocity u (m/s)"),
        );
        f.series.push(Series::xy("measured u(y)", Style::Markers, self.profile.iter().map(|b| (b.y, b.u))));
        f.series.push(Series::xy("exact start-up series", Style::Line, self.profile.iter().map(|b| (b.y, b.exact))));
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        vec!["profile".into()]
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        (name == "profile").then(|| self.profile_figure())
    }

    fn summary(&self) -> Vec<Fact> {
        let u_max = self.profile.iter().map(|b| b.u).fold(f64::NEG_INFINITY, f64::max);
        vec![
            Fact::number("gap", self.gap, "m"),
            Fact::text("walls", self.walls.name()),
            Fact::number("u_max", u_max, "m/s"),
            Fact::number("profile time", self.t, "s"),
        ]
    }
}
