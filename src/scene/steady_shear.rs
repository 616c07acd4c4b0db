//! Steady shear and its start-up between plates: a point of the flow curve.
//!
//! The sample between a fixed bottom wall and a top wall that moves at the constant speed
//! U = γ̇ H along x from t = 0 (H the nominal gap, in whole lattice cells), periodic in x and
//! z, no gravity; the plates of [`oscillatory_shear`](super::oscillatory_shear), with the
//! network anchored to them when `fluid.elastic_walls` (the default). With a `lees_edwards`
//! geometry the sample is a wall-free box sheared homogeneously at γ̇ ([`bulk`](super::bulk)),
//! its stress the box-averaged σ_yx and its normal stress differences N1, N2 and Ψ1, Ψ2
//! reported beside it.
//!
//! Stress: σ(t) = F_x / A, the x force of the fluid on the fixed bottom wall over the plate
//! area, positive along the top plate's motion, as oscillatory shear reads it. The steady
//! stress is its mean over the steady part, the last 30 % of the run in three windows whose
//! means must agree ([`start_up`]); η = σ/γ̇ with the nominal γ̇. A Newtonian sample is
//! checked against the exact start-up of plane Couette flow in the finite gap
//! (`docs/validation.md` §4.1), whose fixed-wall stress is averaged over the same samples.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::bulk::{self, Built, Bulk, ShearGeometry, Start, TensorSampler};
use super::slab::StressSeries;
use super::{Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::steady::SteadyState;
use crate::analysis::{analytic, start_up};
use crate::model::{Kind, Motion, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Mark, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};

/// The drive of the top plate, or of the bulk box's sliding image.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = SteadyShearDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Nominal shear rate γ̇ (1/s), > 0: the top plate moves at γ̇ H from t = 0, H the gap
    /// (in a bulk box, the image above slides at γ̇ L_y).
    pub shear_rate: f64,
    /// How a bulk box starts: `affine` (on the streaming profile, the default) or `rest`.
    /// A bulk box only: plates start from rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Start>,
}

/// Steady shear: its geometry and drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyShear {
    pub geometry: ShearGeometry,
    pub drive: Drive,
}

/// Parses the scene parts of a `steady_shear` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let geometry = ShearGeometry::parse(geometry, lattice, ck);
    let mut d: Drive = ck.part("drive", drive)?;
    ck.positive("drive.shear_rate", d.shear_rate);
    let geometry = geometry?;
    bulk::check_start(d.start, &geometry, ck);
    if geometry.bulk().is_some() {
        d.start.get_or_insert(Start::default());
    }
    Some(Box::new(SteadyShear { geometry, drive: d }))
}

/// Viscous diffusion times H²/ν the default run lasts at least: the slowest Newtonian mode
/// decays as exp(−π² ν t/H²), so at the start of the steady part (0.7 of the run) the
/// start-up's stress is within 2e-6 of steady.
const DIFFUSION_TIMES: f64 = 2.0;

/// Strain γ̇ t the default run reaches at least (–): the elastic and plastic time scale. A
/// network yields within a strain of order its yield strain (a few tenths on the paper's
/// lattices) and its elastic start-up is over by then; five strain units put the steady part
/// after many yield events.
const STRAIN: f64 = 5.0;

/// Largest relative change between the steady part's window means that counts as steady (–):
/// 2 %, the accuracy the rheometer aims at, as for oscillatory shear.
const THRESHOLD: f64 = 0.02;

/// Blocks of the start-up curve a report keeps (about).
const CURVE_BLOCKS: usize = 200;

impl Scene for SteadyShear {
    super::plate_parts!("steady_shear");

    fn default_t_end(&self, nu: f64) -> f64 {
        let gap = self.geometry.span();
        (DIFFUSION_TIMES * gap * gap / nu.max(f64::MIN_POSITIVE)).max(STRAIN / self.drive.shear_rate)
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let rate = self.drive.shear_rate;
        let path = |span: f64| Motion::Steady { velocity: [rate * span, 0.0, 0.0] };
        let (system, gap, area, bulk) = match &self.geometry {
            ShearGeometry::Plates(plates) => {
                let (system, gap, area) = plates.cell(spec, plan, path);
                (system, gap, area, None)
            }
            ShearGeometry::LeesEdwards(b) => {
                let start = self.drive.start.unwrap_or_default();
                let (system, built) = b.system(spec, plan, path, start);
                let l = built.lengths;
                (system, l[1], l[0] * l[2], Some((TensorSampler::new(plan.steps, 0, 0), built, start)))
            }
        };
        let probe = Shear {
            gap,
            area,
            bulk,
            rate: self.drive.shear_rate,
            mu: spec.dynamic_viscosity(),
            nu: spec.kinematic_viscosity(),
            newtonian: spec.fluid.eps_cs == 0.0,
            walls: spec.run.walls,
            normal_rest: None,
            t: Vec::new(),
            stress: Vec::new(),
            stress_sums: vec![0.0],
            normal: Vec::new(),
        };
        (system, Box::new(probe))
    }
}

/// What the plate rheometer measures: the wall's shear and normal stress over time; in a bulk
/// box, the box's σ_yx and N1 instead.
struct Shear {
    gap: f64,
    area: f64,
    /// The bulk box's tensor sampler, the box and how it started; `None` between plates.
    bulk: Option<(TensorSampler, Built, Start)>,
    rate: f64,
    mu: f64,
    nu: f64,
    newtonian: bool,
    walls: WallModel,
    /// F_y / A on the bottom wall at t = 0, the sample at rest (Pa).
    normal_rest: Option<f64>,
    t: Vec<f64>,
    /// F_x / A on the bottom wall (Pa); in a bulk box σ_yx.
    stress: Vec<f64>,
    /// Its running sums ([`start_up::prefix_sums`]), kept as it is sampled (Pa).
    stress_sums: Vec<f64>,
    /// F_y / A on the bottom wall (Pa); in a bulk box N1.
    normal: Vec<f64>,
}

impl Shear {
    fn criterion() -> &'static str {
        "largest difference between the mean wall stress of three consecutive windows, each a tenth of the run, at its end, relative to their mean"
    }
}

impl Probe for Shear {
    fn scales(&self) -> Scales {
        Scales { velocity: self.rate * self.gap, gap_loading: None }
    }

    fn sample(&mut self, system: &System) {
        let (stress, normal) = match &mut self.bulk {
            Some((sampler, ..)) => match sampler.sample(system) {
                Some(s) => {
                    let s = s.total();
                    (bulk::shear(&s), bulk::n1(&s))
                }
                None => return,
            },
            None => {
                let f = system.force_on(Kind::Wall);
                (f[0] / self.area, f[1] / self.area)
            }
        };
        self.t.push(system.time());
        self.stress.push(stress);
        self.stress_sums.push(self.stress_sums[self.stress_sums.len() - 1] + stress);
        self.normal.push(normal);
        self.normal_rest.get_or_insert(normal);
    }

    fn steady(&mut self, _system: &System) -> Option<bool> {
        Some(start_up::steady_part(&self.t, &self.stress_sums).is_some_and(|p| p.change <= THRESHOLD))
    }

    fn finish(&mut self, _system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        let part = start_up::steady_part(&self.t, &self.stress_sums);
        let steady_state = SteadyState::judge(Self::criterion(), part.as_ref().map(|p| p.change), THRESHOLD);
        let curve = start_up::block_means(&self.t, &self.stress, CURVE_BLOCKS);
        let overshoot = part
            .as_ref()
            .and_then(|p| start_up::overshoot(&curve, p.mean, p.from))
            .map(|(t, stress)| Overshoot { stress, strain: self.rate * t });
        let speed = self.rate * self.gap;
        let reference = match (&part, self.newtonian) {
            (Some(p), true) if self.bulk.is_some() => Some(Reference {
                name: "newtonian homogeneous shear (Lees–Edwards): σ_yx = μ γ̇".into(),
                error: (p.mean - self.mu * self.rate).abs() / (self.mu * self.rate),
            }),
            (Some(p), true) => {
                // The series over the steady part's samples only: early ones need many terms.
                let exact: Vec<f64> = self
                    .t
                    .iter()
                    .map(|&t| {
                        if t > p.from {
                            analytic::couette_startup_wall_stress(t, self.gap, speed, self.mu, self.nu)
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let exact = start_up::mean_after(&self.t, &exact, p.from);
                Some(Reference {
                    name: "newtonian start-up plane Couette in the gap: the fixed-wall stress series averaged over the steady part".into(),
                    error: (p.mean - exact).abs() / exact,
                })
            }
            _ => None,
        };
        let rest = self.normal_rest.unwrap_or(f64::NAN);
        let bulk = self.bulk.as_ref().map(|(sampler, built, start)| {
            let rate = self.rate;
            let mut b = Bulk::of(*built, *start, sampler, |t| rate * t, part.as_ref().map(|p| p.from));
            (b.psi1, b.psi2) = (b.n1.map(|n| n / (rate * rate)), b.n2.map(|n| n / (rate * rate)));
            Box::new(b)
        });
        let normal_stress = match bulk {
            Some(_) => None,
            None => part.as_ref().map(|p| start_up::mean_after(&self.t, &self.normal, p.from) - rest),
        };
        let result = Result {
            shear_rate: self.rate,
            plate_speed: speed,
            stress: part.as_ref().map(|p| p.mean),
            viscosity: part.as_ref().map(|p| p.mean / self.rate),
            normal_stress,
            steady_from: part.as_ref().map(|p| p.from),
            steady_state,
            overshoot,
            stress_wall: if bulk.is_some() { bulk::STRESS_READ } else { "fixed bottom wall, +x" }.into(),
            gap: self.gap,
            walls: self.walls,
            clean: complete && part.is_some(),
            bulk,
            series: StressSeries {
                t: curve.iter().map(|p| p.0).collect(),
                strain: curve.iter().map(|p| self.rate * p.0).collect(),
                stress: curve.iter().map(|p| p.1).collect(),
            },
        };
        (super::Result::SteadyShear(result), reference)
    }
}

/// The start-up stress overshoot: the peak of the block-averaged wall stress before the steady
/// part, when it exceeds the steady stress by more than 5 %.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Overshoot {
    /// The peak stress (Pa).
    pub stress: f64,
    /// The strain γ̇ t at the peak (–).
    pub strain: f64,
}

/// The result of a steady-shear run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = SteadyShearResult)]
pub struct Result {
    /// The nominal shear rate γ̇ (1/s), as the drive gives it: the plate speed over the gap.
    pub shear_rate: f64,
    /// The top plate's speed U = γ̇ H (m/s).
    pub plate_speed: f64,
    /// Shear stress σ (Pa) on the fixed wall, the mean over the steady part; null when the run
    /// ended before each window of it held two samples.
    pub stress: Option<f64>,
    /// Viscosity η = σ/γ̇ (Pa s) at the nominal shear rate; null with `stress`.
    pub viscosity: Option<f64>,
    /// Change of the wall-normal stress from rest (Pa): the y force of the fluid on the fixed
    /// wall over the plate area, mean over the steady part, minus its value at t = 0 (the rest
    /// pressure and the lattice's prestress). With periodic x and z and a fixed gap this is
    /// the change of the total normal stress σ_yy = −p + τ_yy on the wall, not the first normal
    /// stress difference N1 = σ_xx − σ_yy (the wall cannot see σ_xx, and p is set by the
    /// confined density): it is a Poynting proxy only in the sense that a sample pushing its
    /// plates apart under shear shows −σ_yy > 0. Null with `stress`.
    pub normal_stress: Option<f64>,
    /// Start of the steady part (s): the last 30 % of the run.
    pub steady_from: Option<f64>,
    /// Whether the stress is steady: the three windows of the steady part agree.
    pub steady_state: SteadyState,
    /// The start-up overshoot; null when the stress rises to its steady value without one.
    pub overshoot: Option<Overshoot>,
    /// Where and along which direction the stress is read.
    pub stress_wall: String,
    /// The gap H the shear rate is analysed with (m): the nominal one, in whole lattice cells.
    pub gap: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// Whether the run completed with a steady part to average.
    pub clean: bool,
    /// The start-up stress over time, block means over about 200 consecutive blocks of samples.
    pub series: StressSeries,
    /// A bulk (Lees–Edwards) run's stress tensor, N1, N2, Ψ1 and Ψ2; absent between plates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<Box<Bulk>>,
}

impl Result {
    /// The start-up wall stress against time, with the steady stress and the steady part.
    fn stress_figure(&self) -> Figure {
        let title = match self.stress {
            Some(s) => format!(
                "Start-up at γ̇ = {} 1/s: steady σ = {} Pa, η = {} Pa s",
                number(self.shear_rate),
                number(s),
                number(s / self.shear_rate)
            ),
            None => format!("Start-up at γ̇ = {} 1/s (no steady part: too short a run)", number(self.shear_rate)),
        };
        let s = &self.series;
        let mut f = Figure::new("stress", &title, Axis::linear("time t (s)"), Axis::linear("shear stress σ (Pa)"));
        f.series.push(Series::xy("wall stress σ(t)", Style::Line, s.t.iter().copied().zip(s.stress.iter().copied())));
        if let Some(stress) = self.stress {
            f.marks.push(Mark::Y(stress, format!("steady σ = {} Pa", number(stress))));
        }
        if let Some(from) = self.steady_from {
            f.marks.push(Mark::X(from, "steady part".into()));
        }
        if let Some(o) = self.overshoot {
            f.marks.push(Mark::X(
                o.strain / self.shear_rate,
                format!("overshoot {} Pa at γ = {}", number(o.stress), number(o.strain)),
            ));
        }
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        let mut names = vec!["stress".to_string()];
        if self.bulk.is_some() {
            names.push(bulk::TENSOR_FIGURE.into());
        }
        names
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        match name {
            "stress" => Some(self.stress_figure()),
            bulk::TENSOR_FIGURE => self.bulk.as_ref().map(|b| b.figure()),
            _ => None,
        }
    }

    fn summary(&self) -> Vec<Fact> {
        let mut out = vec![
            Fact::number("shear rate", self.shear_rate, "1/s"),
            Fact::number("plate speed", self.plate_speed, "m/s"),
        ];
        for (name, value, unit) in [
            ("stress", self.stress, "Pa"),
            ("viscosity", self.viscosity, "Pa s"),
            ("normal stress change", self.normal_stress, "Pa"),
        ] {
            if let Some(v) = value {
                out.push(Fact::number(name, v, unit));
            }
        }
        match self.overshoot {
            Some(o) => {
                out.push(Fact::number("overshoot stress", o.stress, "Pa"));
                out.push(Fact::number("overshoot strain", o.strain, ""));
            }
            None => out.push(Fact::text("overshoot", "none")),
        }
        if let Some(b) = &self.bulk {
            for (name, value, unit) in
                [("N1", b.n1, "Pa"), ("N2", b.n2, "Pa"), ("Ψ1", b.psi1, "Pa s²"), ("Ψ2", b.psi2, "Pa s²")]
            {
                if let Some(v) = value {
                    out.push(Fact::number(name, v, unit));
                }
            }
            out.push(b.geometry_fact());
        } else {
            out.push(Fact::number("gap", self.gap, "m"));
            out.push(Fact::text("walls", self.walls.name()));
        }
        out.push(Fact::text("clean", if self.clean { "yes" } else { "no" }));
        out.push(Fact::text("steady state", self.steady_state.summary()));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_shows_the_steady_stress_and_the_overshoot() {
        let r = Result {
            shear_rate: 2.0,
            plate_speed: 2e-3,
            stress: Some(0.5),
            viscosity: Some(0.25),
            normal_stress: Some(0.0),
            steady_from: Some(7.0),
            steady_state: SteadyState::judge("test", Some(0.01), THRESHOLD),
            overshoot: Some(Overshoot { stress: 0.8, strain: 2.0 }),
            stress_wall: String::new(),
            gap: 1e-3,
            walls: WallModel::NoSlip,
            clean: true,
            series: StressSeries { t: vec![0.0, 1.0, 10.0], strain: vec![0.0, 2.0, 20.0], stress: vec![0.0, 0.8, 0.5] },
            bulk: None,
        };
        let svg = r.figure("stress").unwrap().to_svg();
        assert!(svg.contains("steady σ = 0.5 Pa") && svg.contains("overshoot 0.8 Pa at γ = 2"), "{svg}");
        assert!(r.figure("moduli").is_none());
        let back: Result = serde_json::from_value(serde_json::to_value(&r).unwrap()).unwrap();
        assert_eq!(back, r);
    }
}
