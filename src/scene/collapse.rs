//! Column collapse under gravity in a closed box (paper section 5.3).
//!
//! A prism (in the x = 0 corner) or a cylinder (at the centre) of fluid stands in a closed box
//! of wall particles one kernel support thick; gravity along −z. The elastic pairs do not act
//! on the walls by default: a collapsing column is not glued to its box. Measured: the energy
//! budget over time (kinetic, gravitational relative to the start, SPH internal relative to
//! the start, elastic, total), its drift relative to the released potential energy scale
//! M g H/2, τ (the first time the internal energy reaches 99 % of a verified plateau, reported
//! only when the plateau holds), the maxima of the gravitational energy (bounces), the front
//! (largest x of the prism, largest radius of the cylinder) and the residual height (99th
//! percentile of the fluid heights at the end), the shift of the fluid's centre of mass in the
//! horizontal plane (a symmetric column in a centred box keeps it), and side views (x, z,
//! speed) at four times of the run and at the fractions of τ the paper's figures show.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::groups::Groups;
use crate::analysis::numbers::{number as nan_if_null, numbers_f32};
use crate::analysis::predicted::{self, Predicted};
use crate::analysis::steady::{self, SteadyState};
use crate::analysis::{analytic, energy, groups};
use crate::model::{paper, Domain, Kind, Lattice, Motion, Particles, Region, System, Tait, WallModel};
use crate::plot::svg::{number, Axis, Figure, Mark, Point, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};
use crate::table::{EnergySample, Tables};

/// Energy and front samples over the run.
const SAMPLES: u64 = 200;
/// Side views over the run: at the first step, a third, two thirds and the end.
const SNAPSHOTS: u64 = 4;
/// Most particles a side view keeps (every k-th fluid particle).
const SNAPSHOT_PARTICLES: usize = 1500;
/// The fractions of τ (–) of the side views kept beside those of the run: the paper's
/// Figure 31 (0.4 τ, 0.55 τ) and Figure 33 (0.2 τ, 0.55 τ, 1.1 τ).
const TAU_FRACTIONS: [f64; 4] = [0.2, 0.4, 0.55, 1.1];

/// Shape of the collapsing column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Prism,
    Cylinder,
}

/// The column and its box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = CollapseGeometry)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// A prism or a cylinder.
    pub shape: Shape,
    /// Column width along x (m); the diameter of a cylinder; at least one kernel support.
    pub width: f64,
    /// Column depth along y (m), at least 1.1 kernel supports; ignored for a cylinder.
    pub depth: f64,
    /// Column height along z (m); at least one kernel support.
    pub height: f64,
    /// Inner size of the closed box [x, y, z] (m), holding the column; the prism stands in
    /// its x = 0 corner, the cylinder at its centre.
    #[serde(rename = "box")]
    pub container: [f64; 3],
    /// Shift of the fluid's lattice against the column along x, as a fraction of dL (–), 0 to
    /// 0.25; default 0. The lattice's mirror planes normal to x are a quarter cell apart, and
    /// in the paper's box the column's axis lies on one: a shift of 1/8 cell moves the axis
    /// midway between two, so that the column's edge is cut differently on its two sides —
    /// the deliberately unbalanced start of the paper's Figure 37, whose amount it does not
    /// give.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unbalance: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The largest [`Geometry::unbalance`] (–): a quarter cell, the spacing of the lattice's
/// mirror planes normal to x (a shift by it is a mirror image of no shift).
const MAX_UNBALANCE: f64 = 0.25;

/// What drives the collapse.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = CollapseDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Gravity (m/s²), > 0, along −z.
    pub gravity: f64,
}

/// Column collapse: its column, box and gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collapse {
    pub geometry: Geometry,
    pub drive: Drive,
}

/// Parses the scene parts of a `collapse` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let g: Option<Geometry> = ck.part("geometry", geometry);
    if let Some(g) = g {
        let (dl, h) = (lattice.dl, lattice.h);
        ck.thick("geometry.width", g.width, 1.0, dl, h);
        if g.shape == Shape::Prism {
            ck.thick("geometry.depth", g.depth, 1.1, dl, h);
        }
        ck.thick("geometry.height", g.height, 1.0, dl, h);
        if !(0.0..=MAX_UNBALANCE).contains(&g.unbalance) {
            ck.fail("geometry.unbalance", g.unbalance, format!("a fraction of dL from 0 to {MAX_UNBALANCE}"));
        }
        let need = [g.width, if g.shape == Shape::Prism { g.depth } else { g.width }, g.height];
        for (a, name) in ["geometry.box[0]", "geometry.box[1]", "geometry.box[2]"].iter().enumerate() {
            if g.container[a].partial_cmp(&need[a]).is_none_or(|o| o == std::cmp::Ordering::Less) {
                ck.fail(name, g.container[a], format!("the box must hold the column: ≥ {:e}", need[a]));
            }
        }
    }
    let d: Drive = ck.part("drive", drive)?;
    ck.positive("drive.gravity", d.gravity);
    Some(Box::new(Collapse { geometry: g?, drive: d }))
}

impl Scene for Collapse {
    fn name(&self) -> &'static str {
        "collapse"
    }

    fn geometry(&self) -> Value {
        json!(self.geometry)
    }

    fn drive(&self) -> Value {
        json!(self.drive)
    }

    fn estimated_particles(&self, lattice: &LatticeSpec) -> f64 {
        let wall = paper::wall_thickness(lattice.h, lattice.dl);
        self.geometry.container.iter().map(|l| l + 2.0 * wall).product::<f64>() / setup::site_volume(lattice)
    }

    fn default_t_end(&self, _nu: f64) -> f64 {
        // About ten free-fall times of the column.
        10.0 * (2.0 * self.geometry.height / self.drive.gravity.max(f64::MIN_POSITIVE)).sqrt()
    }

    fn elastic_walls(&self) -> bool {
        false
    }

    fn walls(&self) -> WallModel {
        // The paper's box, as LAMMPS ran it: no exact solution here refers to a wall plane.
        WallModel::Lammps
    }

    fn body_force(&self) -> [f64; 3] {
        [0.0, 0.0, -self.drive.gravity]
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let (g, gravity) = (self.geometry, self.drive.gravity);
        let (dl, h, rho0) = (spec.lattice.dl, spec.lattice.h, spec.fluid.rho0);
        let lat = setup::lattice(&spec.lattice);
        let mass = lat.particle_mass(rho0);
        let wall = paper::wall_thickness(h, dl);
        let b = g.container;
        let centre = [0.5 * b[0], 0.5 * b[1]];
        let column = match g.shape {
            Shape::Prism => Region::Box { lo: [0.0; 3], hi: [g.width, g.depth, g.height] },
            Shape::Cylinder => {
                Region::Shell { axis: 2, centre, r_in: 0.0, r_out: 0.5 * g.width, lo: 0.0, hi: g.height }
            }
        };
        let eos = Tait::new(rho0, spec.fluid.c);
        // Start at the hydrostatic density, so the column does not begin with a pressure wave.
        let rho =
            |x: [f64; 3]| eos.density_at(analytic::hydrostatic_pressure(rho0, gravity, (g.height - x[2]).max(0.0)));
        let mut particles = Particles::default();
        let shift = g.unbalance * dl;
        let fluid_lattice = Lattice { origin: [lat.origin[0] + shift, lat.origin[1], lat.origin[2]], ..lat };
        for x in fluid_lattice.fill(&column) {
            particles.push(Kind::Fluid, x, mass, rho(x));
        }
        let outer = Region::Box { lo: [-wall; 3], hi: [b[0] + wall, b[1] + wall, b[2] + wall] };
        let inside = |x: [f64; 3]| (0..3).all(|a| x[a] >= 0.0 && x[a] < b[a]);
        for x in lat.fill(&outer).into_iter().filter(|&x| !inside(x)) {
            particles.push(Kind::Wall, x, mass, rho(x));
        }
        let domain = Domain {
            lo: [-wall; 3],
            hi: [b[0] + wall, b[1] + wall, b[2] + wall],
            periodic: [false; 3],
            sliding: false,
        };
        let system = setup::system(particles, domain, setup::model(spec, self.body_force()), Motion::Still, plan);
        let steps = plan.steps;
        let probe = Budget {
            shape: g.shape,
            centre,
            height: g.height,
            gravity,
            every: (steps / SAMPLES).max(1),
            start: None,
            series: Vec::new(),
            front: Vec::new(),
            snapshot_steps: (0..SNAPSHOTS).map(|k| (k * steps / (SNAPSHOTS - 1)).max(1)).collect(),
            snapshots: Vec::new(),
            candidates: Vec::new(),
            centre_start: None,
        };
        (system, Box::new(probe))
    }

    fn predict(&self, spec: &Spec, p: &mut Predicted) {
        let stress = spec.fluid.rho0 * self.drive.gravity * self.geometry.height;
        p.elastic_to_gravity = Some(p.elastic_modulus / stress);
        p.break_up_time =
            p.yield_strain.and_then(|y| predicted::creep_break_up_time(stress, p.elastic_modulus, p.mu, y));
    }

    fn groups(&self, spec: &Spec, g: &mut Groups) {
        g.pi2 = Some(groups::pi2(g.mu, spec.lattice.h, spec.fluid.c, self.drive.gravity, spec.fluid.eps_cs));
    }
}

/// What the collapse measures: the energy budget, the front and side views.
struct Budget {
    shape: Shape,
    centre: [f64; 2],
    height: f64,
    gravity: f64,
    /// Steps between energy and front samples.
    every: u64,
    /// Gravitational and internal energy at the first sample (J).
    start: Option<(f64, f64)>,
    series: Vec<EnergyPoint>,
    front: Vec<FrontPoint>,
    /// Steps at which a side view is kept.
    snapshot_steps: Vec<u64>,
    snapshots: Vec<SideView>,
    /// A side view at every sample: those nearest the fractions of τ are kept once τ is known.
    candidates: Vec<SideView>,
    /// The fluid's centre of mass in the horizontal plane at the first sample (m).
    centre_start: Option<[f64; 2]>,
}

impl Budget {
    fn front_of(&self, system: &System) -> f64 {
        let p = &system.particles;
        let reach = |x: [f64; 3]| match self.shape {
            Shape::Prism => x[0],
            Shape::Cylinder => ((x[0] - self.centre[0]).powi(2) + (x[1] - self.centre[1]).powi(2)).sqrt(),
        };
        p.of_kind(Kind::Fluid).map(|i| reach(p.x[i])).fold(f64::NEG_INFINITY, f64::max)
    }

    /// A side view: x and z (m) and speed |v| (m/s) of every k-th fluid particle, as f32.
    fn side_view(system: &System) -> SideView {
        let p = &system.particles;
        let fluid: Vec<usize> = p.of_kind(Kind::Fluid).collect();
        let stride = fluid.len().div_ceil(SNAPSHOT_PARTICLES).max(1);
        let kept: Vec<usize> = fluid.into_iter().step_by(stride).collect();
        let speed = |i: usize| (p.v[i][0].powi(2) + p.v[i][1].powi(2) + p.v[i][2].powi(2)).sqrt();
        SideView {
            t: system.time(),
            x: kept.iter().map(|&i| p.x[i][0] as f32).collect(),
            z: kept.iter().map(|&i| p.x[i][2] as f32).collect(),
            speed: kept.iter().map(|&i| speed(i) as f32).collect(),
        }
    }

    fn fluid_mass(system: &System) -> f64 {
        let p = &system.particles;
        p.of_kind(Kind::Fluid).map(|i| p.mass[i]).sum()
    }

    /// The fluid's centre of mass along x and y (m).
    fn horizontal_centre(system: &System) -> [f64; 2] {
        let p = &system.particles;
        let mass = Self::fluid_mass(system);
        std::array::from_fn(|a| p.of_kind(Kind::Fluid).map(|i| p.mass[i] * p.x[i][a]).sum::<f64>() / mass)
    }

    /// The candidate side views nearest each of [`TAU_FRACTIONS`] of `tau` (s), for the
    /// fractions the run reached (within half a sample interval).
    fn tau_views(&self, tau: f64) -> Vec<TauView> {
        let half_interval = self.candidates.windows(2).map(|w| w[1].t - w[0].t).fold(0.0, f64::max) / 2.0;
        TAU_FRACTIONS
            .iter()
            .filter_map(|&fraction| {
                let want = fraction * tau;
                let nearest =
                    self.candidates.iter().min_by(|a, b| (a.t - want).abs().total_cmp(&(b.t - want).abs()))?;
                ((nearest.t - want).abs() <= half_interval).then(|| TauView {
                    fraction,
                    of_tau: nearest.t / tau,
                    view: nearest.clone(),
                })
            })
            .collect()
    }
}

/// The internal energy's plateau is looked for over this last fraction of the samples.
const PLATEAU_OVER: f64 = 0.2;
/// Largest spread of the internal energy over the plateau window, relative to its rise, of a
/// verified plateau (–): τ is 99 % of the rise, so the plateau must hold to 1 % of it, and the
/// window's spread is at most twice the distance of its mean from any sample.
const PLATEAU_THRESHOLD: f64 = 0.02;
/// Fewest samples before a run extended until steady may stop (10 % of the planned samples):
/// a column just released has not risen yet, and a handful of samples shows no plateau.
const PLATEAU_SAMPLES: usize = (SAMPLES / 10) as usize;
/// A maximum of the gravitational energy counts as a bounce when it stands this fraction of
/// the energy scale M g H/2 above the preceding minimum and the next one (–): SPH noise in a
/// resting deposit is orders of magnitude smaller, a bounce of the paper's Figure 35 a tenth
/// of the scale or more.
const BOUNCE_PROMINENCE: f64 = 0.01;

impl Budget {
    /// The verdict on the internal energy's plateau and its level (J).
    fn plateau(&self) -> (SteadyState, Option<f64>) {
        let internal: Vec<f64> = self.series.iter().map(|s| s.internal).collect();
        let p = steady::plateau(&internal, PLATEAU_OVER);
        let verdict = SteadyState::judge(
            "spread (max − min) of the internal energy over the last fifth of the samples, relative to its rise",
            p.map(|p| p.spread),
            PLATEAU_THRESHOLD,
        );
        (verdict, p.map(|p| p.level))
    }
}

impl Probe for Budget {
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
        self.candidates.push(Self::side_view(system));
        self.centre_start.get_or_insert_with(|| Self::horizontal_centre(system));
        let e = system.energies();
        let (g0, i0) = *self.start.get_or_insert((e.gravitational, e.internal));
        let (gravitational, internal) = (e.gravitational - g0, e.internal - i0);
        let t = system.time();
        self.series.push(EnergyPoint {
            t,
            kinetic: e.kinetic,
            gravitational,
            internal,
            elastic: e.elastic,
            total: e.kinetic + gravitational + internal + e.elastic,
        });
        self.front.push(FrontPoint { t, x: self.front_of(system) });
    }

    fn steady(&mut self, _system: &System) -> Option<bool> {
        Some(self.series.len() >= PLATEAU_SAMPLES && self.plateau().0.reached)
    }

    fn finish(&mut self, system: &System, _complete: bool) -> (super::Result, Option<Reference>) {
        let t: Vec<f64> = self.series.iter().map(|s| s.t).collect();
        let internal: Vec<f64> = self.series.iter().map(|s| s.internal).collect();
        let total: Vec<f64> = self.series.iter().map(|s| s.total).collect();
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
        let (steady_state, level) = self.plateau();
        let tau_s = level.filter(|_| steady_state.reached).and_then(|l| energy::characteristic_time(&t, &internal, l));
        let gravitational: Vec<f64> = self.series.iter().map(|s| s.gravitational).collect();
        let centre = Self::horizontal_centre(system);
        let result = Result {
            tau_views: tau_s.map(|tau| self.tau_views(tau)).unwrap_or_default(),
            centre_shift: self.centre_start.map(|c0| [centre[0] - c0[0], centre[1] - c0[1]]),
            potential_energy_maxima: steady::maxima(&gravitational, BOUNCE_PROMINENCE * scale),
            steady_state,
            energy: std::mem::take(&mut self.series),
            energy_drift: energy::relative_drift(&total, scale),
            energy_scale: scale,
            tau_s,
            front: std::mem::take(&mut self.front),
            residual_height: residual,
            snapshots: std::mem::take(&mut self.snapshots),
        };
        (super::Result::Collapse(result), None)
    }
}

/// One sample of the energy budget (J), energies relative to the start where marked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EnergyPoint {
    /// Time (s).
    pub t: f64,
    /// Kinetic energy (J).
    #[serde(deserialize_with = "nan_if_null")]
    pub kinetic: f64,
    /// Gravitational energy relative to the start (J).
    #[serde(deserialize_with = "nan_if_null")]
    pub gravitational: f64,
    /// SPH internal energy relative to the start (J).
    #[serde(deserialize_with = "nan_if_null")]
    pub internal: f64,
    /// Elastic energy (J).
    #[serde(deserialize_with = "nan_if_null")]
    pub elastic: f64,
    /// Their sum (J).
    #[serde(deserialize_with = "nan_if_null")]
    pub total: f64,
}

/// The front at one time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FrontPoint {
    /// Time (s).
    pub t: f64,
    /// Front position (m): the largest x of the prism, the largest radius of the cylinder.
    #[serde(deserialize_with = "nan_if_null")]
    pub x: f64,
}

/// A side view of the fluid at one time, every k-th particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SideView {
    /// Time (s).
    pub t: f64,
    /// Positions along x (m).
    #[serde(deserialize_with = "numbers_f32")]
    pub x: Vec<f32>,
    /// Heights z (m).
    #[serde(deserialize_with = "numbers_f32")]
    pub z: Vec<f32>,
    /// Speeds |v| (m/s).
    #[serde(deserialize_with = "numbers_f32")]
    pub speed: Vec<f32>,
}

/// The result of a collapse run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = CollapseResult)]
pub struct Result {
    /// The energy budget over time.
    pub energy: Vec<EnergyPoint>,
    /// Largest drift of the total energy relative to `energy_scale` (–).
    #[serde(deserialize_with = "nan_if_null")]
    pub energy_drift: f64,
    /// The released potential energy scale M g H/2 (J).
    pub energy_scale: f64,
    /// τ: the first time the internal energy reaches 99 % of its plateau (s); null without a
    /// verified plateau (see `steady_state`).
    pub tau_s: Option<f64>,
    /// Whether the internal energy reached a plateau: τ assumes it.
    #[serde(default)]
    pub steady_state: SteadyState,
    /// Maxima of the gravitational energy (bounces): the paper's fluid-versus-gel criterion
    /// (Figs 33–36): several for a fluid-like collapse that bounces, none or one for a
    /// gel-like one. A maximum counts when it stands 1 % of `energy_scale` above the minima
    /// around it.
    #[serde(default)]
    pub potential_energy_maxima: usize,
    /// The front over time.
    pub front: Vec<FrontPoint>,
    /// The 99th percentile of the fluid heights at the end (m).
    #[serde(deserialize_with = "nan_if_null")]
    pub residual_height: f64,
    /// Side views at the start, a third, two thirds and the end of the run.
    pub snapshots: Vec<SideView>,
    /// Side views at 0.2, 0.4, 0.55 and 1.1 τ (the paper's Figures 31 and 33), each from the
    /// sample nearest that time; empty without τ, short of the fractions the run did not reach.
    #[serde(default)]
    pub tau_views: Vec<TauView>,
    /// Shift of the fluid's centre of mass along x and y from the start to the end (m): zero
    /// for a symmetric column in a centred box, so a measure of a non-symmetric collapse
    /// (Figure 37); null in reports older than it.
    #[serde(default)]
    pub centre_shift: Option<[f64; 2]>,
}

/// A side view at a fraction of τ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TauView {
    /// The fraction of τ asked for (–).
    pub fraction: f64,
    /// The fraction of τ the view was taken at (–): the sample nearest `fraction`.
    pub of_tau: f64,
    /// The side view.
    pub view: SideView,
}

impl Result {
    /// The energy budget over time, τ marked.
    fn energy_figure(&self) -> Figure {
        let mut f = Figure::new(
            "energy",
            "Energy budget (relative to the start)",
            Axis::linear("time t (s)"),
            Axis::linear("energy E (J)"),
        );
        type Term = fn(&EnergyPoint) -> f64;
        let terms: [(&str, Term); 5] = [
            ("kinetic", |s| s.kinetic),
            ("gravitational", |s| s.gravitational),
            ("internal (SPH)", |s| s.internal),
            ("elastic", |s| s.elastic),
            ("total", |s| s.total),
        ];
        for (name, term) in terms {
            let style = if name == "total" { Style::Dashed } else { Style::Line };
            f.series.push(Series::xy(name, style, self.energy.iter().map(|s| (s.t, term(s)))));
        }
        if let Some(tau) = self.tau_s {
            f.marks.push(Mark::X(tau, format!("τ = {} s", number(tau))));
        }
        f
    }

    /// The front position over time.
    fn front_figure(&self) -> Figure {
        let mut f =
            Figure::new("front", "Front position", Axis::linear("time t (s)"), Axis::linear("front position x_f (m)"));
        f.series.push(Series::xy("front", Style::Line, self.front.iter().map(|s| (s.t, s.x))));
        if let Some(tau) = self.tau_s {
            f.marks.push(Mark::X(tau, "τ".into()));
        }
        f
    }

    /// A side view of the fluid coloured by speed, named `name` and titled `title`.
    fn side_view_figure(s: &SideView, name: &str, title: &str) -> Figure {
        let mut f = Figure::new(name, title, Axis::linear("x (m)"), Axis::linear("height z (m)"));
        let points =
            s.x.iter()
                .zip(&s.z)
                .zip(&s.speed)
                .map(|((&x, &z), &v)| Point { value: Some(v as f64), ..Point::at(x as f64, z as f64) });
        f.series.push(Series::new("fluid particles", Style::Markers, points.collect()));
        f.colour_bar = Some("speed |v| (m/s)".into());
        f
    }

    /// The name of the side view at the `k`-th fraction of τ.
    fn tau_view_name(k: usize) -> String {
        format!("tau-view-{k}")
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        let mut out = vec!["energy".to_string(), "front".to_string()];
        out.extend((0..self.snapshots.len()).map(|k| format!("snapshot-{k}")));
        out.extend((0..self.tau_views.len()).map(Result::tau_view_name));
        out
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        match name {
            "energy" => Some(self.energy_figure()),
            "front" => Some(self.front_figure()),
            _ => {
                if let Some(k) = name.strip_prefix("snapshot-") {
                    let s = self.snapshots.get(k.parse::<usize>().ok()?)?;
                    return Some(Self::side_view_figure(s, name, &format!("Side view at t = {} s", number(s.t))));
                }
                let k: usize = name.strip_prefix("tau-view-")?.parse().ok()?;
                let v = self.tau_views.get(k)?;
                let title = format!("Side view at t = {} τ = {} s", number(v.of_tau), number(v.view.t));
                Some(Self::side_view_figure(&v.view, name, &title))
            }
        }
    }

    fn tables(&self) -> Tables {
        let finite = |x: f64| x.is_finite().then_some(x);
        let energy = self
            .energy
            .iter()
            .map(|e| EnergySample {
                t: e.t,
                kinetic: finite(e.kinetic),
                gravitational: finite(e.gravitational),
                internal: finite(e.internal),
                elastic: finite(e.elastic),
                total: finite(e.total),
            })
            .collect();
        Tables { energy, ..Tables::default() }
    }

    fn summary(&self) -> Vec<Fact> {
        let mut out = Vec::new();
        if let Some(tau) = self.tau_s {
            out.push(Fact::number("τ", tau, "s"));
        }
        out.extend([
            Fact::number("energy drift", self.energy_drift, ""),
            Fact::number("energy scale M g H/2", self.energy_scale, "J"),
            Fact::number("residual height", self.residual_height, "m"),
            Fact::number("potential-energy maxima", self.potential_energy_maxima as f64, ""),
            Fact::text("steady state", self.steady_state.summary()),
        ]);
        if let Some(front) = self.front.last() {
            out.push(Fact::number("final front", front.x, "m"));
        }
        if let Some([dx, dy]) = self.centre_shift {
            out.push(Fact::number("centre-of-mass shift", dx.hypot(dy), "m"));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::Plan;

    fn cylinder(unbalance: f64) -> Spec {
        Spec::from_value(json!({
            "scene": "collapse",
            "fluid": {"rho0": 1000.0, "c": 2.0, "viscosity": {"model": "artificial", "alpha": 0.2}},
            "lattice": {"kind": "fcc", "dl": 2.5e-4, "h": 5.25e-4},
            "geometry": {"shape": "cylinder", "width": 2e-3, "depth": 2e-3, "height": 1e-3, "box": [3e-3, 3e-3, 1.5e-3], "unbalance": unbalance},
            "drive": {"gravity": 9.81}
        }))
        .unwrap()
    }

    /// The fluid's centre along x, relative to the box centre (m).
    fn centre_offset(spec: &Spec) -> f64 {
        let (system, _) = spec.scene.build(spec, &Plan { dt: 1e-5, steps: 10 });
        Budget::horizontal_centre(&system)[0] - 1.5e-3
    }

    #[test]
    fn an_unbalanced_lattice_moves_the_columns_mass_off_its_axis() {
        // The 3 mm box's centre is 6 cells from the origin, on a mirror plane of the lattice:
        // the balanced column's centre is on its axis to round-off; shifted by 1/8 cell, the
        // edge keeps different sites on the two sides and the centre leaves the axis by a
        // fraction of the shift (here the shift is 3.1e-5 m).
        let (balanced, unbalanced) = (centre_offset(&cylinder(0.0)), centre_offset(&cylinder(0.125)));
        assert!(balanced.abs() < 1e-15, "balanced {balanced:e} m");
        assert!(unbalanced.abs() > 1e-7, "unbalanced {unbalanced:e} m");
        let e = Spec::from_value(json!({
            "scene": "collapse",
            "geometry": {"shape": "cylinder", "width": 2e-3, "depth": 2e-3, "height": 1e-3, "box": [3e-3, 3e-3, 1.5e-3], "unbalance": 0.7},
            "lattice": {"kind": "fcc", "dl": 2.5e-4},
            "drive": {"gravity": 9.81}
        }))
        .expect_err("an unbalance beyond a quarter cell")
        .to_string();
        assert!(e.contains("geometry.unbalance") && e.contains("0.7") && e.contains("0.25"), "{e}");
    }

    #[test]
    fn side_views_at_fractions_of_tau_are_the_nearest_samples_the_run_reached() {
        let view = |t: f64| SideView { t, x: vec![0.0], z: vec![0.0], speed: vec![0.0] };
        let budget = Budget {
            shape: Shape::Prism,
            centre: [0.0; 2],
            height: 1.0,
            gravity: 9.81,
            every: 1,
            start: None,
            series: Vec::new(),
            front: Vec::new(),
            snapshot_steps: Vec::new(),
            snapshots: Vec::new(),
            candidates: (0..=20).map(|k| view(0.1 * k as f64)).collect(),
            centre_start: None,
        };
        // τ = 1.4 s over a 2 s run sampled every 0.1 s: 0.2 τ = 0.28 s, 0.4 τ = 0.56 s,
        // 0.55 τ = 0.77 s, 1.1 τ = 1.54 s, nearest samples 0.3, 0.6, 0.8 and 1.5 s.
        let views = budget.tau_views(1.4);
        let times: Vec<f64> = views.iter().map(|v| v.view.t).collect();
        assert_eq!(views.iter().map(|v| v.fraction).collect::<Vec<_>>(), TAU_FRACTIONS);
        for (t, want) in times.iter().zip([0.3, 0.6, 0.8, 1.5]) {
            assert!((t - want).abs() < 1e-12, "{times:?}");
        }
        assert!((views[2].of_tau - 0.8 / 1.4).abs() < 1e-12);
        // τ = 1.9 s: 1.1 τ = 2.09 s is beyond the run's 2 s by more than half a sample.
        assert_eq!(budget.tau_views(1.9).len(), 3);
    }
}
