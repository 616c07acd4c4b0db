//! Creep and recovery between plates: a stress-controlled rheometer.
//!
//! A fluid slab between a fixed bottom wall and a top wall that is a rigid plate free to slide
//! along x, periodic in x and z, no gravity; the elastic pairs act on the walls when
//! `fluid.elastic_walls` (the default). The plate's x velocity is integrated (velocity Verlet,
//! with the fluid, [`crate::model::walls::Plate`]) from the applied force σ A minus the fluid's
//! reaction, over its mass: `drive.plate_mass` per area, by default the mass of the wall
//! particles that make the plate. σ is applied for `drive.duration`, then removed for
//! `drive.recovery`.
//!
//! Strain γ(t) = x_plate / H; compliance J(t) = γ(t)/σ. Over the last [`STEADY_FRACTION`] of
//! the creep phase a straight line fitted to γ(t) gives the creep rate γ̇ and the creep
//! viscosity σ/γ̇; for a Newtonian fluid it is μ, the exact answer, once the plate's start-up
//! (viscous diffusion across the gap with the plate's inertia) has died out. A plate coupled
//! to an elastic sample rings: its velocity oscillates about its final level, and the
//! frequency of that oscillation is reported where it is seen.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::slab::Plates;
use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::numbers::numbers;
use crate::analysis::predicted::Predicted;
use crate::analysis::{born, steady};
use crate::model::{Kind, Motion, Particles, Plate, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};

/// The drive of the top plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = CreepDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Applied shear stress σ along +x (Pa), non-zero, |σ| ≤ 1e6.
    pub stress: f64,
    /// How long σ is applied (s), > 0.
    pub duration: f64,
    /// How long the plate is left free after σ is removed (s), ≥ 0; t_end = duration + recovery.
    #[serde(default)]
    pub recovery: f64,
    /// The plate's mass per area (kg/m²), > 0; default: the mass of the wall particles that
    /// make the plate, per area.
    #[serde(default)]
    pub plate_mass: Option<f64>,
}

/// Creep: its plates and drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Creep {
    pub geometry: Plates,
    pub drive: Drive,
}

/// Fraction of the creep phase, at its end, over which the creep rate is fitted (–).
pub const STEADY_FRACTION: f64 = 0.3;
/// Largest relative change of the creep rate between the halves of that window that counts
/// as steady creep (–): 2 %.
const STEADY_THRESHOLD: f64 = 0.02;
/// The sample yielded when the strain gained over the window is at least this fraction of the
/// strain at the end of the creep phase (–). Flow at a constant rate gains 0.3 of it there; a
/// Kelvin–Voigt solid with a retardation time of a fifth of the phase gains under 0.03.
const YIELD_GAIN: f64 = 0.1;
/// The ringing seen: crossings of the plate velocity about its final level, outside a band of
/// this fraction of the largest excursion from it (–).
const RINGING_BAND: f64 = 0.05;
/// Points of the downsampled series.
const SERIES_POINTS: usize = 400;

/// Parses the scene parts of a `creep` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let geometry = Plates::parse(geometry, lattice, ck);
    let d: Drive = ck.part("drive", drive)?;
    if !(d.stress.is_finite() && d.stress != 0.0 && d.stress.abs() <= 1e6) {
        ck.fail("drive.stress", d.stress, "must be non-zero with |σ| ≤ 1e6 Pa");
    }
    ck.positive("drive.duration", d.duration);
    if !(d.recovery.is_finite() && d.recovery >= 0.0) {
        ck.fail("drive.recovery", d.recovery, "must be ≥ 0 s");
    }
    if let Some(m) = d.plate_mass {
        ck.positive("drive.plate_mass", m);
    }
    Some(Box::new(Creep { geometry: geometry?, drive: d }))
}

impl Scene for Creep {
    super::plate_parts!("creep");

    fn default_t_end(&self, _nu: f64) -> f64 {
        self.drive.duration + self.drive.recovery
    }

    fn check_t_end(&self, t_end: f64, default: f64, _until_steady: bool, ck: &mut Checker) {
        setup::check_drive_t_end(t_end, default, "creep", "drive.duration and drive.recovery", ck);
    }

    fn predict(&self, _spec: &Spec, p: &mut Predicted) {
        p.break_up_time = p.yield_strain.and_then(|y| {
            crate::analysis::predicted::creep_break_up_time(self.drive.stress, p.elastic_modulus, p.mu, y)
        });
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let (slabs, gap) = self.geometry.slabs(spec);
        let rho0 = spec.fluid.rho0;
        let d = self.drive;
        let mut particles = Particles::default();
        slabs.fill(&mut particles, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
        slabs.fill(&mut particles, Kind::Fluid, 0.0, gap, |_| rho0);
        slabs.fill(&mut particles, Kind::Driven, gap, gap + slabs.wall, |_| rho0);
        let area = slabs.lx * slabs.lz;
        let wall_mass: f64 = particles.of_kind(Kind::Driven).map(|i| particles.mass[i]).sum();
        let plate_mass = d.plate_mass.unwrap_or(wall_mass / area);
        let motion = Motion::ForceDriven(Plate::at_rest(plate_mass * area, d.stress * area, d.duration));
        let model = setup::model(spec, self.body_force());
        let system = setup::system(particles, slabs.domain(gap), model, motion, plan);
        let lat = slabs.lattice;
        let elastic_modulus = system.model.elastic.map_or(0.0, |e| born::elastic_modulus(&lat, &e));
        let yield_strain = system.model.elastic.and_then(|e| born::affine_yield(&lat, &e)).map(|(strain, _)| strain);
        let probe = Creepmeter {
            drive: d,
            gap,
            plate_mass,
            rho: rho0,
            mu: spec.dynamic_viscosity(),
            elastic_modulus,
            yield_strain,
            newtonian: spec.fluid.eps_cs == 0.0,
            walls: spec.run.walls,
            t: Vec::new(),
            strain: Vec::new(),
            rate: Vec::new(),
        };
        (system, Box::new(probe))
    }
}

/// Whether the sample yielded: by the strain `gain` over the last 30 % of the creep phase
/// (–) when the run got to the release; in a run that stopped before it (a flowing lattice
/// comes apart), by whether the largest strain `reached` (–) passed the lattice's affine yield
/// strain `yield_strain` (–), past which the lattice's own stress falls and nothing bounds the
/// creep. `None` when neither can say.
fn yielded(gain: Option<f64>, released: bool, reached: f64, yield_strain: Option<f64>) -> Option<bool> {
    match (gain, yield_strain) {
        (Some(g), _) => Some(g >= YIELD_GAIN),
        (None, Some(y)) if !released && reached >= y => Some(true),
        _ => None,
    }
}

/// [`yielded`]'s rule in words, with the lattice's affine yield strain γ_y (–) where it has one.
fn yield_criterion(yield_strain: Option<f64>) -> String {
    let gain = format!(
        "yielded when the strain gained over the last 30 % of the creep phase is at least {YIELD_GAIN} of the strain at release"
    );
    match yield_strain {
        Some(y) => format!("{gain}; in a run stopped before the release, when its strain passed the lattice's affine yield strain γ_y = {y:.3}"),
        None => gain,
    }
}

/// What the creep measures: the plate's strain and strain rate over time.
struct Creepmeter {
    drive: Drive,
    gap: f64,
    plate_mass: f64,
    rho: f64,
    mu: f64,
    elastic_modulus: f64,
    /// The lattice's affine yield strain γ_y (–), `None` without elastic pairs.
    yield_strain: Option<f64>,
    newtonian: bool,
    walls: WallModel,
    t: Vec<f64>,
    strain: Vec<f64>,
    rate: Vec<f64>,
}

impl Probe for Creepmeter {
    fn scales(&self) -> Scales {
        // Steady creep σH/μ, or, on an elastic sample, the shear wave the plate starts σ/√(ρG).
        let sigma = self.drive.stress.abs();
        let viscous = (self.mu > 0.0).then(|| sigma * self.gap / self.mu);
        let elastic = (self.elastic_modulus > 0.0).then(|| sigma / (self.rho * self.elastic_modulus).sqrt());
        let velocity = match (viscous, elastic) {
            (Some(a), Some(b)) => a.min(b),
            (a, b) => a.or(b).unwrap_or(0.0),
        };
        Scales { velocity, gap_loading: None }
    }

    fn sample(&mut self, system: &System) {
        let Motion::ForceDriven(plate) = system.motion else { return };
        self.t.push(system.time());
        self.strain.push(plate.x / self.gap);
        self.rate.push(plate.v / self.gap);
    }

    fn finish(&mut self, _system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        let d = self.drive;
        let sigma = d.stress;
        // The plate feels σ at the steps before the release, within half a step (`Plate`).
        let half_step = 0.5 * self.t.get(1).map_or(0.0, |t1| t1 - self.t[0]);
        let creep: Vec<usize> = (0..self.t.len()).filter(|&k| self.t[k] < d.duration + half_step).collect();
        let released = creep.last().is_some_and(|&k| self.t[k] >= d.duration - half_step);
        let window_start = (1.0 - STEADY_FRACTION) * d.duration;
        let window: Vec<usize> = creep.iter().copied().filter(|&k| self.t[k] >= window_start).collect();
        let (t, g): (Vec<f64>, Vec<f64>) = window.iter().map(|&k| (self.t[k], self.strain[k])).unzip();
        let creep_rate = (released && t.len() >= 4).then(|| slope(&t, &g)).flatten();
        let half = t.len() / 2;
        let change = creep_rate.and_then(|rate| {
            let (a, b) = (slope(&t[..half], &g[..half])?, slope(&t[half..], &g[half..])?);
            Some((b - a).abs() / rate.abs())
        });
        let steady_state = steady::SteadyState::judge(
            "relative change of the creep rate between the halves of the last 30 % of the creep phase",
            change,
            STEADY_THRESHOLD,
        );
        let strain_at_release = released.then(|| self.strain[*creep.last().unwrap()]);
        let gain = match (window.first(), strain_at_release) {
            (Some(&k), Some(end)) if end != 0.0 => Some((end - self.strain[k]) / end),
            _ => None,
        };
        let reached = self.strain.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        let yielded = yielded(gain, released, reached, self.yield_strain);
        let final_strain = complete.then(|| *self.strain.last().unwrap_or(&f64::NAN));
        let recovered_strain = strain_at_release.zip(final_strain).filter(|_| d.recovery > 0.0).map(|(a, b)| a - b);
        let level = creep_rate.unwrap_or(0.0);
        let ringing_frequency = ringing(&creep.iter().map(|&k| (self.t[k], self.rate[k] - level)).collect::<Vec<_>>());
        let idx: Vec<usize> = setup::sample_indices(self.t.len(), SERIES_POINTS).collect();
        let result = Result {
            stress: sigma,
            duration: d.duration,
            recovery: d.recovery,
            plate_mass: self.plate_mass,
            gap: self.gap,
            walls: self.walls,
            creep_rate,
            creep_viscosity: creep_rate.map(|r| sigma / r),
            steady_state,
            strain_at_release,
            recovered_strain,
            yielded,
            yield_criterion: yield_criterion(self.yield_strain),
            strain_gain: gain,
            ringing_frequency,
            predicted_modulus: self.elastic_modulus,
            clean: complete,
            series: CreepSeries {
                t: idx.iter().map(|&k| self.t[k]).collect(),
                strain: idx.iter().map(|&k| self.strain[k]).collect(),
                compliance: idx.iter().map(|&k| self.strain[k] / sigma).collect(),
            },
        };
        let reference = (self.newtonian && complete).then(|| Reference {
            name: "newtonian creep: γ̇ = σ/μ".into(),
            error: result.creep_viscosity.map_or(f64::NAN, |eta| (eta - self.mu).abs() / self.mu),
        });
        (super::Result::Creep(result), reference)
    }
}

/// The least-squares slope of y(t) (y's unit per s); `None` for fewer than two distinct times.
fn slope(t: &[f64], y: &[f64]) -> Option<f64> {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sty, mut stt) = (0.0, 0.0);
    for (&a, &b) in t.iter().zip(y) {
        sty += (a - mt) * (b - my);
        stt += (a - mt) * (a - mt);
    }
    (stt > 0.0).then(|| sty / stt)
}

/// The frequency (Hz) of an oscillation of `series` (t in s, value about 0): its crossings of
/// zero, each counted once the value has left a band of [`RINGING_BAND`] of the largest
/// excursion on the other side; `None` with fewer than three crossings (a period and a half).
fn ringing(series: &[(f64, f64)]) -> Option<f64> {
    let band = RINGING_BAND * series.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
    if band == 0.0 {
        return None;
    }
    let (mut side, mut zero) = (0.0, f64::NAN);
    let mut crossings = Vec::new();
    for (k, &(t, v)) in series.iter().enumerate() {
        // The last change of sign, interpolated: the crossing once the band is left.
        if let Some(&(t0, v0)) = k.checked_sub(1).map(|j| &series[j]) {
            if v0.signum() != v.signum() && v != v0 {
                zero = t0 + (t - t0) * v0 / (v0 - v);
            }
        }
        if v.abs() > band && v.signum() != side {
            if side != 0.0 {
                crossings.push(zero);
            }
            side = v.signum();
        }
    }
    (crossings.len() >= 3).then(|| 0.5 * (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0]))
}

/// Strain and compliance over time, downsampled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CreepSeries {
    /// Times (s).
    #[serde(deserialize_with = "numbers")]
    pub t: Vec<f64>,
    /// Strain γ = x_plate / H (–).
    #[serde(deserialize_with = "numbers")]
    pub strain: Vec<f64>,
    /// Compliance J = γ/σ (1/Pa), σ the applied stress also after its release.
    #[serde(deserialize_with = "numbers")]
    pub compliance: Vec<f64>,
}

/// The result of a creep and recovery run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = CreepResult)]
pub struct Result {
    /// Applied shear stress σ (Pa).
    pub stress: f64,
    /// How long σ was applied (s).
    pub duration: f64,
    /// How long the plate was free after (s).
    pub recovery: f64,
    /// The plate's mass per area (kg/m²).
    pub plate_mass: f64,
    /// The gap H the strain is analysed with (m): the nominal one, in whole lattice cells.
    pub gap: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// The creep rate γ̇ over the last 30 % of the creep phase (1/s); null if the run stopped
    /// before the release.
    pub creep_rate: Option<f64>,
    /// The creep viscosity σ/γ̇ (Pa s).
    pub creep_viscosity: Option<f64>,
    /// Whether the creep rate is steady over that window.
    pub steady_state: steady::SteadyState,
    /// The strain when σ is removed (–).
    pub strain_at_release: Option<f64>,
    /// Strain recovered by the end of the recovery (–): strain at release minus final strain;
    /// null without recovery.
    pub recovered_strain: Option<f64>,
    /// Whether the sample yielded (unbounded creep), by `yield_criterion`.
    pub yielded: Option<bool>,
    /// The yield criterion, in words.
    pub yield_criterion: String,
    /// The strain gained over the last 30 % of the creep phase over the strain at release (–).
    pub strain_gain: Option<f64>,
    /// Frequency of the creep ringing (Hz): the plate's velocity oscillating about its final
    /// level during the creep phase; null where it is not seen.
    pub ringing_frequency: Option<f64>,
    /// The lattice's affine (Born) shear modulus G_el (Pa), 0 without elastic pairs.
    pub predicted_modulus: f64,
    /// Whether the run completed.
    pub clean: bool,
    /// Strain and compliance over time.
    pub series: CreepSeries,
}

impl Result {
    /// J(t) with the steady creep line and the release.
    fn compliance_figure(&self) -> Figure {
        let s = &self.series;
        let title = match self.creep_viscosity {
            Some(eta) => format!("Creep compliance J(t); creep viscosity σ/γ̇ = {} Pa s", number(eta)),
            None => "Creep compliance J(t)".into(),
        };
        let mut f =
            Figure::new("compliance", &title, Axis::linear("time t (s)"), Axis::linear("compliance J = γ/σ (1/Pa)"));
        f.series.push(Series::xy("J(t)", Style::Line, s.t.iter().copied().zip(s.compliance.iter().copied())));
        if let (Some(rate), Some(end)) = (self.creep_rate, self.strain_at_release) {
            // The steady line through the strain at release with the creep rate.
            let t0 = (1.0 - STEADY_FRACTION) * self.duration;
            let line = [t0, self.duration].map(|t| (t, (end - rate * (self.duration - t)) / self.stress));
            f.series.push(Series::xy("steady creep rate", Style::Dashed, line));
        }
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        vec!["compliance".into()]
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        (name == "compliance").then(|| self.compliance_figure())
    }

    fn summary(&self) -> Vec<Fact> {
        let mut out =
            vec![Fact::number("stress σ", self.stress, "Pa"), Fact::number("plate mass", self.plate_mass, "kg/m²")];
        for (name, value, unit) in [
            ("creep rate γ̇", self.creep_rate, "1/s"),
            ("creep viscosity σ/γ̇", self.creep_viscosity, "Pa s"),
            ("strain at release", self.strain_at_release, ""),
            ("recovered strain", self.recovered_strain, ""),
            ("ringing frequency", self.ringing_frequency, "Hz"),
        ] {
            if let Some(v) = value {
                out.push(Fact::number(name, v, unit));
            }
        }
        if let Some(y) = self.yielded {
            out.push(Fact::text("yielded", if y { "yes (unbounded creep)" } else { "no (bounded creep)" }));
        }
        out.push(Fact::number("predicted G_el (Born)", self.predicted_modulus, "Pa"));
        out.push(Fact::number("gap", self.gap, "m"));
        out.push(Fact::text("walls", self.walls.name()));
        out.push(Fact::text("clean", if self.clean { "yes" } else { "no" }));
        out.push(Fact::text("steady state", self.steady_state.summary()));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_cut_off_past_the_affine_yield_strain_yielded_and_one_cut_off_before_it_cannot_say() {
        assert_eq!(yielded(Some(0.3), true, 2.0, Some(0.5)), Some(true));
        assert_eq!(yielded(Some(0.01), true, 0.2, Some(0.5)), Some(false));
        assert_eq!(yielded(None, false, 0.7, Some(0.5)), Some(true));
        assert_eq!(yielded(None, false, 0.3, Some(0.5)), None);
        assert_eq!(yielded(None, false, 0.7, None), None);
        assert!(yield_criterion(Some(0.495)).contains("γ_y = 0.495"));
    }

    #[test]
    fn ringing_is_the_frequency_of_a_decaying_oscillation_and_absent_for_a_monotone_approach() {
        let f = 3.0;
        let series: Vec<(f64, f64)> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                (t, (-t / 0.8).exp() * (2.0 * std::f64::consts::PI * f * t).cos())
            })
            .collect();
        let got = ringing(&series).unwrap();
        // Crossings sampled every 1 ms over ~2 s: the frequency to 1e-3 relative, and the decay
        // shifts no crossing of a cosine.
        assert!((got / f - 1.0).abs() < 1e-3, "{got} Hz");
        let approach: Vec<(f64, f64)> = (0..2000).map(|k| (k as f64, -(-(k as f64) / 300.0).exp())).collect();
        assert_eq!(ringing(&approach), None);
    }

    #[test]
    fn slope_of_a_line() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = t.map(|x| 2.0 + 0.5 * x);
        assert_eq!(slope(&t, &y), Some(0.5));
        assert_eq!(slope(&[1.0, 1.0], &[0.0, 1.0]), None);
    }
}
