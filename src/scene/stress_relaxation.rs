//! Stress relaxation between plates: a step strain reached by a smooth ramp and held.
//!
//! A fluid slab between a fixed bottom wall and a top wall displaced by the cosine ramp
//! d(t) = γ0 H (1 − cos(π t/t_r))/2 for t < t_r (`drive.rise_time`), then held at γ0 H for
//! `drive.hold`; periodic in x and z, no gravity; the elastic pairs act on the walls when
//! `fluid.elastic_walls` (the default), so the network is anchored to the plates. The ramp's
//! velocity starts and ends at zero, so the hold begins without a velocity jump.
//!
//! Stress: σ(t) = F_x / A on the *fixed bottom* wall, positive along the top plate's
//! displacement. Over the hold, G(t) = σ(t)/γ0; its plateau, the mean of the last quarter of
//! the hold, is the equilibrium modulus, reported beside the lattice's affine (Born) G_el (an
//! estimate, not an exact answer). G(t) − G_eq is fitted with one or two exponentials for the
//! relaxation times. Over the ramp, σ against γ̇ gives a viscosity: for a Newtonian fluid
//! σ = μ γ̇ (the exact answer when the ramp is slow against the viscous time H²/ν) and it
//! relaxes to zero in the hold.
//!
//! With `"geometry": {"kind": "lees_edwards", …}` the sample is a wall-free box
//! ([`bulk`](super::bulk)) whose image above slides along x by the same strain path times
//! L_y: the stress is the box's σ_yx, the shear is homogeneous at any ramp speed (so σ = μ γ̇
//! over the ramp is exact for a Newtonian fluid), and the report adds the tensor and N1.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::bulk::{self, Built, Bulk, ShearGeometry, Start, TensorSampler};
use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::numbers::{number as nan_if_null, numbers};
use crate::analysis::predicted::Predicted;
use crate::analysis::relaxation::{self, RelaxationFit};
use crate::analysis::{born, steady};
use crate::model::{Kind, Motion, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};

/// The drive of the top plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = StressRelaxationDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// The step strain γ0 (–), in (0, 10]: the top plate ends displaced by γ0 H.
    pub strain: f64,
    /// Duration t_r of the cosine ramp to γ0 (s), > 0.
    pub rise_time: f64,
    /// Duration of the hold at γ0 after the ramp (s), > 0; t_end = rise_time + hold.
    pub hold: f64,
}

/// Stress relaxation: its plates or bulk box, and drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressRelaxation {
    pub geometry: ShearGeometry,
    pub drive: Drive,
}

/// Fraction of the hold, at its end, whose mean G(t) is the equilibrium modulus (–).
const PLATEAU_FRACTION: f64 = 0.25;
/// Largest change of G(t) between the two halves of the plateau window, relative to the
/// largest |G(t)| of the run, that counts as a plateau (–): 2 %, the rheometer's accuracy.
const PLATEAU_THRESHOLD: f64 = 0.02;
/// Points of the downsampled series.
const SERIES_POINTS: usize = 400;

/// Parses the scene parts of a `stress_relaxation` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let geometry = ShearGeometry::parse(geometry, lattice, ck);
    let d: Drive = ck.part("drive", drive)?;
    ck.range("drive.strain", d.strain, 0.0, false, 10.0);
    super::setup::resolvable_strain("drive.strain", d.strain, ck);
    ck.positive("drive.rise_time", d.rise_time);
    ck.positive("drive.hold", d.hold);
    Some(Box::new(StressRelaxation { geometry: geometry?, drive: d }))
}

impl Scene for StressRelaxation {
    super::plate_parts!("stress_relaxation");

    fn default_t_end(&self, _nu: f64) -> f64 {
        self.drive.rise_time + self.drive.hold
    }

    fn check_t_end(&self, t_end: f64, default: f64, _until_steady: bool, ck: &mut Checker) {
        setup::check_drive_t_end(t_end, default, "stress_relaxation", "drive.rise_time and drive.hold", ck);
    }

    fn predict(&self, _spec: &Spec, p: &mut Predicted) {
        // The ramp reaches γ_y where (1 − cos(π t/t_r))/2 = γ_y/γ0.
        let (strain, rise) = (self.drive.strain, self.drive.rise_time);
        p.break_up_time = p
            .yield_strain
            .filter(|&y| strain > y)
            .map(|y| rise / std::f64::consts::PI * (1.0 - 2.0 * y / strain).acos());
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let d = self.drive;
        let ramp = |span: f64| Motion::Ramp { displacement: [d.strain * span, 0.0, 0.0], rise: d.rise_time };
        let (system, gap, area, bulk) = match &self.geometry {
            ShearGeometry::Plates(plates) => {
                let (system, gap, area) = plates.cell(spec, plan, ramp);
                (system, gap, area, None)
            }
            ShearGeometry::LeesEdwards(b) => {
                // The ramp starts at rest (its rate is zero at t = 0): affine and rest agree.
                let (system, built) = b.system(spec, plan, ramp, Start::Rest);
                let l = built.lengths;
                (system, l[1], l[0] * l[2], Some((TensorSampler::new(plan.steps, 0, 0), built)))
            }
        };
        let motion = system.motion;
        let lat = setup::lattice(&spec.lattice);
        let probe = Relaxometer {
            drive: d,
            gap,
            area,
            bulk,
            mu: spec.dynamic_viscosity(),
            elastic_estimate: system.model.elastic.map_or(0.0, |e| born::elastic_modulus(&lat, &e)),
            newtonian: spec.fluid.eps_cs == 0.0,
            walls: spec.run.walls,
            motion,
            t: Vec::new(),
            stress: Vec::new(),
        };
        (system, Box::new(probe))
    }
}

/// What the relaxation measures: the bottom wall's stress over time; in a bulk box, the box's
/// σ_yx.
struct Relaxometer {
    drive: Drive,
    gap: f64,
    area: f64,
    /// The bulk box's tensor sampler and the box; `None` between plates.
    bulk: Option<(TensorSampler, Built)>,
    mu: f64,
    elastic_estimate: f64,
    newtonian: bool,
    walls: WallModel,
    motion: Motion,
    t: Vec<f64>,
    stress: Vec<f64>,
}

impl Relaxometer {
    /// The imposed shear rate γ̇(t) (1/s).
    fn shear_rate(&self, t: f64) -> f64 {
        self.motion.velocity(t)[0] / self.gap
    }
}

impl Probe for Relaxometer {
    fn scales(&self) -> Scales {
        let peak_rate = self.drive.strain * std::f64::consts::PI / (2.0 * self.drive.rise_time);
        Scales { velocity: peak_rate * self.gap, gap_loading: None }
    }

    fn sample(&mut self, system: &System) {
        let stress = match &mut self.bulk {
            Some((sampler, _)) => match sampler.sample(system) {
                Some(s) => bulk::shear(&s.total()),
                None => return,
            },
            None => system.force_on(Kind::Wall)[0] / self.area,
        };
        self.t.push(system.time());
        self.stress.push(stress);
    }

    fn finish(&mut self, _system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        let (gamma0, rise) = (self.drive.strain, self.drive.rise_time);
        // Ramp samples: σ = η γ̇ by least squares through the origin.
        let (mut sg, mut gg) = (0.0, 0.0);
        for (&t, &s) in self.t.iter().zip(&self.stress) {
            if t <= rise {
                let rate = self.shear_rate(t);
                sg += s * rate;
                gg += rate * rate;
            }
        }
        let ramp_viscosity = (gg > 0.0).then(|| sg / gg);
        let hold: Vec<(f64, f64)> =
            self.t.iter().zip(&self.stress).filter(|(&t, _)| t > rise).map(|(&t, &s)| (t - rise, s / gamma0)).collect();
        let g: Vec<f64> = hold.iter().map(|h| h.1).collect();
        let peak = self.stress.iter().fold(0.0f64, |m, s| m.max(s.abs())) / gamma0;
        let window = (((PLATEAU_FRACTION * g.len() as f64).ceil() as usize).max(2)).min(g.len());
        let tail = &g[g.len() - window..];
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let equilibrium_modulus = (window >= 2).then(|| mean(tail));
        let change =
            (window >= 4 && peak > 0.0).then(|| (mean(&tail[window / 2..]) - mean(&tail[..window / 2])).abs() / peak);
        let steady_state = steady::SteadyState::judge(
            "change of G(t) between the halves of the last quarter of the hold, over the largest |G(t)|",
            change,
            PLATEAU_THRESHOLD,
        );
        let (relaxation, relaxation_absent) = match equilibrium_modulus {
            Some(g_eq) => {
                let (t, y): (Vec<f64>, Vec<f64>) = hold.iter().map(|&(t, g)| (t, g - g_eq)).unzip();
                match relaxation::relaxation_times(&t, &y) {
                    Ok(fit) => (Some(fit), None),
                    Err(reason) => (None, Some(reason)),
                }
            }
            None => (None, Some("the run stopped before the hold".into())),
        };
        let predicted = self.elastic_estimate;
        let bulk = self.bulk.as_ref().map(|(sampler, built)| {
            let motion = self.motion;
            let span = built.lengths[1];
            // N1's mean over the hold.
            Box::new(Bulk::of(*built, Start::Rest, sampler, |t| motion.displacement(t)[0] / span, Some(rise)))
        });
        let modulus_difference = equilibrium_modulus.filter(|_| predicted > 0.0).map(|g| (g - predicted) / predicted);
        let result = Result {
            strain: gamma0,
            rise_time: rise,
            hold: self.drive.hold,
            stress_wall: if bulk.is_some() { bulk::STRESS_READ } else { "fixed bottom wall, +x" }.into(),
            gap: self.gap,
            walls: self.walls,
            equilibrium_modulus,
            steady_state,
            predicted_modulus: predicted,
            modulus_difference,
            ramp_viscosity,
            relaxation,
            relaxation_absent,
            clean: complete,
            series: RelaxationSeries {
                t: setup::sample_indices(hold.len(), SERIES_POINTS).map(|k| hold[k].0).collect(),
                modulus: setup::sample_indices(hold.len(), SERIES_POINTS).map(|k| hold[k].1).collect(),
            },
            ramp: setup::sample_indices(self.t.len(), SERIES_POINTS)
                .filter(|&k| self.t[k] <= rise)
                .map(|k| RampPoint { t: self.t[k], shear_rate: self.shear_rate(self.t[k]), stress: self.stress[k] })
                .collect(),
            bulk,
        };
        // The Newtonian exact answer: σ = μ γ̇ over the ramp (between plates where the ramp is
        // slow against H²/ν; in a bulk box at any speed, the shear being homogeneous).
        let name = if self.bulk.is_some() {
            "newtonian ramp stress σ = μ γ̇ (homogeneous shear, Lees–Edwards)"
        } else {
            "newtonian ramp stress σ = μ γ̇ (quasi-steady Couette)"
        };
        let reference = (self.newtonian && complete).then(|| Reference {
            name: name.into(),
            error: ramp_viscosity.map_or(f64::NAN, |eta| (eta - self.mu).abs() / self.mu),
        });
        (super::Result::StressRelaxation(result), reference)
    }
}

/// G(t) over the hold, downsampled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RelaxationSeries {
    /// Time since the hold began (s).
    #[serde(deserialize_with = "numbers")]
    pub t: Vec<f64>,
    /// G(t) = σ(t)/γ0 (Pa).
    #[serde(deserialize_with = "numbers")]
    pub modulus: Vec<f64>,
}

/// One sample of the ramp.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RampPoint {
    /// Time (s).
    pub t: f64,
    /// Imposed shear rate γ̇ (1/s).
    pub shear_rate: f64,
    /// Shear stress on the fixed wall (Pa).
    #[serde(deserialize_with = "nan_if_null")]
    pub stress: f64,
}

/// The result of a stress relaxation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = StressRelaxationResult)]
pub struct Result {
    /// The step strain γ0 (–).
    pub strain: f64,
    /// The ramp's duration (s).
    pub rise_time: f64,
    /// The hold's duration (s).
    pub hold: f64,
    /// Where and along which direction the stress is read.
    pub stress_wall: String,
    /// The gap H the strain is analysed with (m): the nominal one, in whole lattice cells.
    pub gap: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// The plateau of G(t): its mean over the last quarter of the hold (Pa); null if the run
    /// stopped before.
    pub equilibrium_modulus: Option<f64>,
    /// Whether G(t) reached its plateau.
    pub steady_state: steady::SteadyState,
    /// The lattice's affine (Born) shear modulus G_el (Pa), 0 without elastic pairs: an
    /// estimate beside the measured plateau, not an exact answer.
    pub predicted_modulus: f64,
    /// (G_eq − G_el)/G_el (–); null without elastic pairs or plateau.
    pub modulus_difference: Option<f64>,
    /// Least-squares η of σ = η γ̇ over the ramp (Pa s): μ for a Newtonian fluid.
    pub ramp_viscosity: Option<f64>,
    /// Exponentials fitted to G(t) − G_eq over the hold; null when no decay is resolved.
    pub relaxation: Option<RelaxationFit>,
    /// Why no relaxation time is reported, when none is.
    pub relaxation_absent: Option<String>,
    /// Whether the run completed.
    pub clean: bool,
    /// G(t) over the hold.
    pub series: RelaxationSeries,
    /// Shear rate and stress over the ramp, downsampled.
    pub ramp: Vec<RampPoint>,
    /// A bulk (Lees–Edwards) run's stress tensor and normal stress differences, their means
    /// over the hold; absent between plates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<Box<Bulk>>,
}

impl Result {
    /// G(t) over the hold with its plateau, the predicted G_el and the fitted decay.
    fn modulus_figure(&self) -> Figure {
        let s = &self.series;
        let title = match self.equilibrium_modulus {
            Some(g) => format!(
                "Relaxation modulus G(t); plateau {} Pa, Born G_el {} Pa",
                number(g),
                number(self.predicted_modulus)
            ),
            None => "Relaxation modulus G(t) (no hold reached)".into(),
        };
        let mut f = Figure::new(
            "modulus",
            &title,
            Axis::linear("time since the hold began t (s)"),
            Axis::linear("relaxation modulus G(t) (Pa)"),
        );
        f.series.push(Series::xy("G(t) = σ(t)/γ0", Style::Line, s.t.iter().copied().zip(s.modulus.iter().copied())));
        if let (Some(g_eq), Some(&t1)) = (self.equilibrium_modulus, s.t.last()) {
            if let Some(fit) = &self.relaxation {
                let curve = (0..=200).map(|k| {
                    let t = t1 * k as f64 / 200.0;
                    (t, g_eq + fit.terms.iter().map(|e| e.amplitude * (-t / e.time).exp()).sum::<f64>())
                });
                f.series.push(Series::xy("fitted exponentials", Style::Dashed, curve));
            }
            f.series.push(Series::xy("plateau G_eq", Style::Dashed, [(0.0, g_eq), (t1, g_eq)]));
            if self.predicted_modulus > 0.0 {
                let g = self.predicted_modulus;
                f.series.push(Series::xy("Born G_el", Style::Dashed, [(0.0, g), (t1, g)]));
            }
        }
        f
    }

    /// Stress against shear rate over the ramp, with σ = η γ̇ of the fitted η.
    fn ramp_figure(&self) -> Figure {
        let mut f = Figure::new(
            "ramp",
            "Wall stress against imposed shear rate over the ramp",
            Axis::linear("shear rate γ̇ (1/s)"),
            Axis::linear("shear stress σ (Pa)"),
        );
        f.series.push(Series::xy("σ(γ̇)", Style::Markers, self.ramp.iter().map(|p| (p.shear_rate, p.stress))));
        if let Some(eta) = self.ramp_viscosity {
            let top = self.ramp.iter().fold(0.0f64, |m, p| m.max(p.shear_rate));
            f.series.push(Series::xy("σ = η γ̇, fitted", Style::Dashed, [(0.0, 0.0), (top, eta * top)]));
        }
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        let mut names = vec!["modulus".to_string(), "ramp".into()];
        if self.bulk.is_some() {
            names.push(bulk::TENSOR_FIGURE.into());
        }
        names
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        match name {
            "modulus" => Some(self.modulus_figure()),
            "ramp" => Some(self.ramp_figure()),
            bulk::TENSOR_FIGURE => self.bulk.as_ref().map(|b| b.figure()),
            _ => None,
        }
    }

    fn summary(&self) -> Vec<Fact> {
        let mut out = vec![Fact::number("strain γ0", self.strain, "")];
        if let Some(g) = self.equilibrium_modulus {
            out.push(Fact::number("equilibrium modulus G_eq", g, "Pa"));
        }
        out.push(Fact::number("predicted G_el (Born)", self.predicted_modulus, "Pa"));
        if let Some(d) = self.modulus_difference {
            out.push(Fact::number("(G_eq − G_el)/G_el", d, ""));
        }
        if let Some(eta) = self.ramp_viscosity {
            out.push(Fact::number("ramp viscosity σ/γ̇", eta, "Pa s"));
        }
        match (&self.relaxation, &self.relaxation_absent) {
            (Some(fit), _) => {
                for e in &fit.terms {
                    out.push(Fact::text(
                        "relaxation time",
                        format!("{:.4e} ± {:.2e} s (A = {:.4e} Pa)", e.time, e.time_se, e.amplitude),
                    ));
                }
            }
            (None, Some(reason)) => out.push(Fact::text("relaxation time", format!("none: {reason}"))),
            (None, None) => {}
        }
        match &self.bulk {
            Some(b) => {
                for (name, value) in [("N1 (mean over the hold)", b.n1), ("N2 (mean over the hold)", b.n2)] {
                    if let Some(v) = value {
                        out.push(Fact::number(name, v, "Pa"));
                    }
                }
                out.push(b.geometry_fact());
            }
            None => {
                out.push(Fact::number("gap", self.gap, "m"));
                out.push(Fact::text("walls", self.walls.name()));
            }
        }
        out.push(Fact::text("clean", if self.clean { "yes" } else { "no" }));
        out.push(Fact::text("steady state", self.steady_state.summary()));
        out
    }
}
