//! Oscillatory shear between plates, the virtual rheometer's main experiment.
//!
//! A fluid slab between a fixed bottom wall and a top wall displaced x(t) = γ0 H sin(ωt),
//! periodic in x and z, no gravity. The elastic pairs act between fluid and wall particles
//! when `fluid.elastic_walls` (the default here), so the network is anchored to the plates.
//!
//! Stress: τ(t) = F_x / A, the x force of the fluid on the *fixed bottom* wall over the plate
//! area, positive when the fluid drags the plate along +x (the direction the top plate moves
//! at t = 0): for a Newtonian fluid at small gap loading, τ = μ γ0 ω cos(ωt). Strain:
//! γ(t) = displacement / H. After `discard_periods`, τ(t) = γ0 (G' sin ωt + G'' cos ωt) is
//! fitted over whole periods: the apparent moduli. Fluid inertia is undone by inverting the
//! exact finite-gap relation for the fixed wall, G*_apparent = G* q / sinh q
//! (`docs/validation.md` §4.4): the corrected moduli. Each set carries its own tan δ, δ, |G*|, |η*|.
//!
//! With a `lees_edwards` geometry the sample is a wall-free box sheared homogeneously at
//! γ(t) = γ0 sin ωt ([`bulk`](super::bulk)): the moduli are fitted to the box-averaged σ_yx
//! with no inertia correction (the streaming flow is imposed, so there is none to undo), and
//! N1's mean and 2ω parts are reported beside them.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::bulk::{self, Built, Bulk, ShearGeometry, Start, TensorSampler};
use super::slab::StressSeries;
use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::laos::{self, Laos};
use crate::analysis::numbers::number as nan_if_null;
use crate::analysis::oscillation::{self, Wall};
use crate::analysis::predicted::{self, Predicted};
use crate::analysis::{born, steady};
use crate::model::{Kind, Motion, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};
use crate::table::{Modulus, Tables};

/// The drive of the top plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = OscillatoryShearDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Strain amplitude γ0 (–), in (0, 10]: the top plate moves γ0 H sin(ωt).
    pub strain_amplitude: f64,
    /// Angular frequency ω (rad/s), > 0.
    pub angular_frequency: f64,
    /// Periods simulated, 1 to 1000; default 4. They set `run.t_end`.
    #[serde(default)]
    pub periods: Option<u32>,
    /// Periods discarded before the fit, fewer than `periods`; default 1.
    #[serde(default)]
    pub discard_periods: Option<u32>,
    /// How a bulk box starts: `affine` (on the streaming profile, the default) or `rest`.
    /// A bulk box only: plates start from rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Start>,
}

/// Periods simulated when the drive gives none.
const PERIODS: u32 = 4;
/// Periods discarded before the fit when the drive gives none.
const DISCARD_PERIODS: u32 = 1;

/// Oscillatory shear: its geometry and drive, every default filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillatoryShear {
    pub geometry: ShearGeometry,
    pub drive: Drive,
}

/// Parses the scene parts of an `oscillatory_shear` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let geometry = ShearGeometry::parse(geometry, lattice, ck);
    let mut d: Drive = ck.part("drive", drive)?;
    ck.range("drive.strain_amplitude", d.strain_amplitude, 0.0, false, 10.0);
    super::setup::resolvable_strain("drive.strain_amplitude", d.strain_amplitude, ck);
    ck.positive("drive.angular_frequency", d.angular_frequency);
    let periods = *d.periods.get_or_insert(PERIODS);
    let discard = *d.discard_periods.get_or_insert(DISCARD_PERIODS);
    ck.range("drive.periods", periods as f64, 1.0, true, 1000.0);
    if discard >= periods {
        ck.fail("drive.discard_periods", discard, format!("must be < drive.periods = {periods}"));
    }
    let geometry = geometry?;
    bulk::check_start(d.start, &geometry, ck);
    if geometry.bulk().is_some() {
        d.start.get_or_insert(Start::default());
    }
    Some(Box::new(OscillatoryShear { geometry, drive: d }))
}

impl OscillatoryShear {
    fn periods(&self) -> u32 {
        self.drive.periods.unwrap_or(PERIODS)
    }
}

impl Scene for OscillatoryShear {
    super::plate_parts!("oscillatory_shear");

    fn default_t_end(&self, _nu: f64) -> f64 {
        self.periods() as f64 * 2.0 * std::f64::consts::PI / self.drive.angular_frequency
    }

    fn check_t_end(&self, t_end: f64, default: f64, until_steady: bool, ck: &mut Checker) {
        if until_steady {
            // The cap of a run extended past drive.periods until steady.
            if !(t_end.is_finite() && t_end >= default * (1.0 - 1e-12)) {
                ck.fail(
                    "run.t_end",
                    t_end,
                    format!(
                        "with run.until_steady it is the cap: must be ≥ {default:e} (the duration of drive.periods)"
                    ),
                );
            }
            return;
        }
        // A normalised spec carries the t_end that drive.periods gave it: accept that one.
        if (t_end / default - 1.0).abs() > 1e-12 {
            ck.fail(
                "run.t_end",
                t_end,
                format!("must be null (or {default:e}) for oscillatory_shear: drive.periods sets the duration"),
            );
        }
    }

    fn predict(&self, _spec: &Spec, p: &mut Predicted) {
        let (g_storage, g_loss) = predicted::kelvin_voigt(p.elastic_modulus, p.mu, self.drive.angular_frequency);
        p.g_storage = Some(g_storage);
        p.g_loss = Some(g_loss);
        p.break_up_time = p.yield_strain.and_then(|y| {
            predicted::oscillatory_break_up_time(self.drive.strain_amplitude, self.drive.angular_frequency, y)
        });
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let rho0 = spec.fluid.rho0;
        let d = self.drive;
        let (gamma0, omega) = (d.strain_amplitude, d.angular_frequency);
        let path = |span: f64| Motion::Sinusoid { amplitude: [gamma0 * span, 0.0, 0.0], omega };
        let (system, gap, area, bulk) = match &self.geometry {
            ShearGeometry::Plates(plates) => {
                let (system, gap, area) = plates.cell(spec, plan, path);
                (system, gap, area, None)
            }
            ShearGeometry::LeesEdwards(b) => {
                let start = d.start.unwrap_or_default();
                let (system, built) = b.system(spec, plan, path, start);
                let period_steps = (std::f64::consts::TAU / omega / plan.dt) as u64;
                let sampler = TensorSampler::new(plan.steps, period_steps, SAMPLES_PER_PERIOD);
                let l = built.lengths;
                (system, l[1], l[0] * l[2], Some((sampler, built, start)))
            }
        };
        let lat = setup::lattice(&spec.lattice);
        let probe = Rheometer {
            gap,
            area,
            bulk,
            gamma0,
            omega,
            periods: self.periods(),
            discard: d.discard_periods.unwrap_or(DISCARD_PERIODS),
            rho: rho0,
            mu: spec.dynamic_viscosity(),
            elastic_estimate: system.model.elastic.map_or(0.0, |e| born::elastic_modulus(&lat, &e)),
            newtonian: spec.fluid.eps_cs == 0.0,
            walls: spec.run.walls,
            t: Vec::new(),
            stress: Vec::new(),
            normal: Vec::new(),
            moving: Vec::new(),
            per_period: Vec::new(),
        };
        (system, Box::new(probe))
    }
}

/// Tensor samples a bulk run takes per period at least: enough for the third harmonic's fit
/// and the Lissajous figures.
const SAMPLES_PER_PERIOD: u64 = 200;

/// What the rheometer measures: the wall stress over time; in a bulk box, σ_yx and N1 of the
/// box stress instead.
struct Rheometer {
    gap: f64,
    area: f64,
    /// The bulk box's tensor sampler, the box and how it started; `None` between plates.
    bulk: Option<(TensorSampler, Built, Start)>,
    gamma0: f64,
    omega: f64,
    periods: u32,
    discard: u32,
    rho: f64,
    mu: f64,
    elastic_estimate: f64,
    newtonian: bool,
    walls: WallModel,
    t: Vec<f64>,
    stress: Vec<f64>,
    /// F_y / A on the fixed wall (Pa), per sample.
    normal: Vec<f64>,
    /// −F_x / A of the fluid on the moving plate (Pa), per sample: the stress the plate
    /// puts into the fluid.
    moving: Vec<f64>,
    /// G* (Pa) fitted to each whole period alone, from t = 0.
    per_period: Vec<Complex64>,
}

/// The fewest samples a moduli fit is made of: three coefficients and room for residuals.
const MIN_SAMPLES: usize = 8;

/// Largest change of the stress amplitude (relative) and phase (rad) from one period to the
/// next that counts as the stationary response (–): 2 %, the accuracy the rheometer aims at.
const PERIOD_THRESHOLD: f64 = 0.02;

impl Rheometer {
    /// |G*| expected from the model parameters (Pa): Kelvin–Voigt, G_el + iωμ with G_el the
    /// lattice's affine (Born) modulus (`docs/validation.md` §4.8).
    fn expected_modulus(&self) -> f64 {
        Complex64::new(self.elastic_estimate, self.omega * self.mu).norm()
    }

    fn gap_loading(&self) -> f64 {
        oscillation::gap_loading(self.expected_modulus(), self.rho, self.omega, self.gap)
    }

    fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }

    /// The samples of whole periods `from` to `to` (exclusive), as (t, stress).
    fn periods(&self, from: usize, to: usize) -> (Vec<f64>, Vec<f64>) {
        self.periods_of(&self.stress, from, to)
    }

    /// The samples of `signal` in whole periods `from` to `to` (exclusive), as (t, signal).
    fn periods_of(&self, signal: &[f64], from: usize, to: usize) -> (Vec<f64>, Vec<f64>) {
        let period = self.period();
        let (lo, hi) = (from as f64 * period, to as f64 * period);
        (0..self.t.len())
            .filter(|&k| self.t[k] > lo && self.t[k] <= hi + 1e-12 * period)
            .map(|k| (self.t[k], signal[k]))
            .unzip()
    }

    /// The moduli of the moving plate's stress fitted over every sample from t = 0 to the
    /// run's end, whole periods or not; `None` with fewer than [`MIN_SAMPLES`] samples or
    /// under a quarter period, where sin ωt and cos ωt (strain and rate) do not yet part.
    fn moving_plate(&self) -> Option<Box<Moduli>> {
        let end = self.t.last().copied().unwrap_or(0.0);
        if self.bulk.is_some() || self.t.len() < MIN_SAMPLES || end < 0.25 * self.period() {
            return None;
        }
        let fit = oscillation::fit_moduli(&self.t, &self.moving, self.gamma0, self.omega);
        let g = Complex64::new(fit.g_storage, fit.g_loss);
        g.is_finite().then(|| Box::new(Moduli::of(g, self.omega)))
    }

    /// A bulk run's error against its exact answer at `g` (Pa), its fitted moduli: a Newtonian
    /// fluid's G* = iωμ, an elastic lattice's G′ = its affine modulus; `None` for a material
    /// with both.
    fn bulk_reference(&self, g: Complex64) -> Option<Reference> {
        if self.newtonian {
            let exact = Complex64::new(0.0, self.omega * self.mu);
            Some(Reference {
                name: "newtonian homogeneous oscillatory shear (Lees–Edwards): G* = iωμ".into(),
                error: (g - exact).norm() / exact.norm(),
            })
        } else {
            (self.mu == 0.0).then(|| Reference {
                name: "affine (Born) shear modulus of the lattice, homogeneous shear (Lees–Edwards)".into(),
                error: (g.re - self.elastic_estimate).abs() / self.elastic_estimate,
            })
        }
    }

    /// The change between the last two fitted periods after the discarded ones, or `None`
    /// with fewer than two.
    fn last_change(&self) -> Option<f64> {
        let n = self.per_period.len();
        (n >= self.discard as usize + 2).then(|| steady::period_change(self.per_period[n - 2], self.per_period[n - 1]))
    }
}

impl Probe for Rheometer {
    fn scales(&self) -> Scales {
        let gap_loading = self.bulk.is_none().then(|| self.gap_loading());
        Scales { velocity: self.gamma0 * self.gap * self.omega, gap_loading }
    }

    fn warnings(&self) -> Vec<String> {
        let q = self.gap_loading();
        if self.bulk.is_some() {
            Vec::new()
        } else if q >= oscillation::UNIQUE_GAP_LOADING {
            vec![format!(
                "gap loading |q| = {q:.3} ≥ 2: the inertia correction is not unique there and will not be reported; use a smaller gap or a lower frequency"
            )]
        } else if q > 0.5 {
            vec![format!(
                "gap loading |q| = {q:.3}: fluid inertia shapes the measured stress (the corrected moduli undo it)"
            )]
        } else {
            Vec::new()
        }
    }

    fn sample(&mut self, system: &System) {
        let t = system.time();
        if let Some((sampler, ..)) = &mut self.bulk {
            let Some(s) = sampler.sample(system) else {
                return;
            };
            let s = s.total();
            self.t.push(t);
            self.stress.push(bulk::shear(&s));
            self.normal.push(bulk::n1(&s));
        } else {
            self.t.push(t);
            let f = system.force_on(Kind::Wall);
            self.stress.push(f[0] / self.area);
            self.normal.push(f[1] / self.area);
            self.moving.push(-system.force_on(Kind::Driven)[0] / self.area);
        }
        let k = self.per_period.len();
        if t >= (k + 1) as f64 * self.period() * (1.0 - 1e-12) {
            let (t, tau) = self.periods(k, k + 1);
            let fit = oscillation::fit_moduli(&t, &tau, self.gamma0, self.omega);
            self.per_period.push(Complex64::new(fit.g_storage, fit.g_loss));
        }
    }

    fn steady(&mut self, _system: &System) -> Option<bool> {
        let enough = self.per_period.len() >= self.periods as usize;
        Some(enough && self.last_change().is_some_and(|c| c <= PERIOD_THRESHOLD))
    }

    fn finish(&mut self, _system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        // The drive starts with a velocity jump, and the response rings (viscous diffusion
        // across the gap, the lattice's elastic waves) before it is periodic: the fit starts
        // after the requested discarded periods, and later still, at the first period from
        // which every period agrees with the next.
        let discard = self.discard as usize;
        let whole = self.per_period.len();
        let from = steady::first_settled(&self.per_period[discard.min(whole)..], PERIOD_THRESHOLD)
            .map_or(discard, |k| k + discard);
        let steady_state = steady::SteadyState::judge(
            "change of the stress amplitude (relative) and phase (rad) between the last two fitted periods",
            self.last_change(),
            PERIOD_THRESHOLD,
        );
        let mut result = Result {
            strain_amplitude: self.gamma0,
            angular_frequency: self.omega,
            apparent: None,
            corrected: None,
            i3_i1: None,
            laos: None,
            normal_stress: None,
            gap_loading: None,
            fit_r2: None,
            stress_wall: if self.bulk.is_some() { bulk::STRESS_READ } else { "fixed bottom wall, +x" }.into(),
            affine_modulus: self.elastic_estimate,
            gap: self.gap,
            walls: self.walls,
            periods_fitted: 0,
            periods_requested: self.periods,
            periods_discarded: from as u32,
            clean: false,
            steady_state,
            series: downsample(&self.t, &self.stress, self.gamma0, self.omega, 400),
            moving_plate: self.moving_plate(),
            bulk: None,
        };
        let (t, tau) = self.periods(from, whole);
        let fitted = whole > from && t.len() >= MIN_SAMPLES;
        result.bulk = self.bulk.as_ref().map(|(sampler, built, start)| {
            let (gamma0, omega) = (self.gamma0, self.omega);
            let from = fitted.then(|| from as f64 * self.period());
            Box::new(Bulk::of(*built, *start, sampler, |t| gamma0 * (omega * t).sin(), from))
        });
        if !fitted {
            return (super::Result::OscillatoryShear(result), None);
        }
        let fit = oscillation::fit_moduli(&t, &tau, self.gamma0, self.omega);
        let apparent = Complex64::new(fit.g_storage, fit.g_loss);
        // Above |q| = 2 several materials show the same stress at the wall, and a root with
        // G'' < 0 is no passive material: no correction is reported then.
        let corrected = match self.bulk {
            Some(_) => None,
            None => oscillation::correct_for_inertia(apparent, self.rho, self.omega, self.gap, Wall::Fixed),
        };
        let corrected = corrected.filter(|g| {
            g.im >= 0.0
                && oscillation::gap_loading(g.norm(), self.rho, self.omega, self.gap) < oscillation::UNIQUE_GAP_LOADING
        });
        let g_abs = corrected.unwrap_or(apparent).norm();
        let se = fit.g_storage_se.zip(fit.g_loss_se);
        result.apparent = Some(Moduli::of(apparent, self.omega).with_errors(se));
        result.corrected = corrected.map(|g| {
            let se = se.map(|se| oscillation::corrected_errors(g, se, self.rho, self.omega, self.gap, Wall::Fixed));
            Moduli::of(g, self.omega).with_errors(se)
        });
        result.i3_i1 = Some(oscillation::third_harmonic_ratio(&t, &tau, self.omega));
        result.laos = laos::harmonics(&t, &tau, self.gamma0, self.omega).map(|h| {
            Box::new(match corrected {
                Some(g) => Laos { first_harmonic_corrected: true, ..Laos::of(&h.with_first(g), self.omega) },
                None => Laos::of(&h, self.omega),
            })
        });
        let (t_n, normal) = self.periods_of(&self.normal, from, whole);
        let harmonics = oscillation::mean_and_second_harmonic(&t_n, &normal, self.omega);
        let q = oscillation::gap_loading(g_abs, self.rho, self.omega, self.gap);
        if let Some(b) = &mut result.bulk {
            b.n1_second_harmonic = harmonics.map(|(_, second)| second);
            b.plate_gap_loading = Some(q);
        } else {
            result.normal_stress = harmonics
                .map(|(mean, second)| NormalStress { mean_change: mean - self.normal[0], second_harmonic: second });
            result.gap_loading = Some(q);
        }
        result.fit_r2 = Some(fit.fit_r2);
        result.periods_fitted = (whole - from) as u32;
        result.clean = complete;
        let reference = if self.bulk.is_some() {
            self.bulk_reference(apparent)
        } else if self.newtonian {
            let exact = oscillation::newtonian_apparent(self.mu, self.rho, self.omega, self.gap, Wall::Fixed);
            Some(Reference {
                name: "newtonian finite-gap oscillatory Couette, fixed wall: G* q/sinh q".into(),
                error: (apparent - exact).norm() / exact.norm(),
            })
        } else if self.mu == 0.0 {
            // Elastic only: the storage modulus against the lattice's affine modulus.
            corrected.map(|g| Reference {
                name: "affine (Born) shear modulus of the lattice".into(),
                error: (g.re - self.elastic_estimate).abs() / self.elastic_estimate,
            })
        } else {
            None
        };
        (super::Result::OscillatoryShear(result), reference)
    }
}

/// About `points` samples of (t, strain, stress) for plots (s, –, Pa).
fn downsample(t: &[f64], stress: &[f64], gamma0: f64, omega: f64, points: usize) -> StressSeries {
    let stride = (t.len() / points).max(1);
    let idx: Vec<usize> = (0..t.len()).step_by(stride).collect();
    StressSeries {
        t: idx.iter().map(|&k| t[k]).collect(),
        strain: idx.iter().map(|&k| gamma0 * (omega * t[k]).sin()).collect(),
        stress: idx.iter().map(|&k| stress[k]).collect(),
    }
}

/// A storage and loss modulus with the quantities derived from them, all of this one pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Moduli {
    /// Storage modulus G′ (Pa).
    #[serde(deserialize_with = "nan_if_null")]
    pub g_storage: f64,
    /// Loss modulus G″ (Pa).
    #[serde(deserialize_with = "nan_if_null")]
    pub g_loss: f64,
    /// Loss tangent tan δ = G″/G′ of this pair (–).
    #[serde(deserialize_with = "nan_if_null")]
    pub tan_delta: f64,
    /// Phase angle δ = atan2(G″, G′) (degrees).
    #[serde(deserialize_with = "nan_if_null")]
    pub phase_angle_deg: f64,
    /// |G*| = √(G′² + G″²) (Pa).
    #[serde(deserialize_with = "nan_if_null")]
    pub g_complex_abs: f64,
    /// |η*| = |G*|/ω (Pa s).
    #[serde(deserialize_with = "nan_if_null")]
    pub eta_complex_abs: f64,
    /// Standard error of G′ (Pa): batch means over the fitted periods, carried through the
    /// inertia correction for the corrected moduli; null with fewer than two periods.
    #[serde(default)]
    pub g_storage_se: Option<f64>,
    /// Standard error of G″ (Pa), as `g_storage_se`.
    #[serde(default)]
    pub g_loss_se: Option<f64>,
}

impl Moduli {
    /// The pair G* = G′ + iG″ (Pa) at ω (rad/s) with its derived quantities.
    pub fn of(g: Complex64, omega: f64) -> Moduli {
        let d = oscillation::derived(g.re, g.im, omega);
        Moduli {
            g_storage: g.re,
            g_loss: g.im,
            tan_delta: d.tan_delta,
            phase_angle_deg: d.phase_angle_deg,
            g_complex_abs: d.g_complex_abs,
            eta_complex_abs: d.eta_complex_abs,
            g_storage_se: None,
            g_loss_se: None,
        }
    }

    /// The same moduli with standard errors (G′, G″) in Pa.
    fn with_errors(self, se: Option<(f64, f64)>) -> Moduli {
        Moduli { g_storage_se: se.map(|s| s.0), g_loss_se: se.map(|s| s.1), ..self }
    }
}

/// The normal stress an oscillation puts on the fixed wall: F_y / A of the fluid on it. With
/// periodic x and z and a fixed gap this is the total normal stress σ_yy = −p + τ_yy on the
/// wall, not the first normal stress difference N1 = σ_xx − σ_yy (the wall cannot see σ_xx,
/// and p is set by the confined density): a proxy of the Poynting effect in the sense that a
/// sample pushing its plates apart under shear shows a negative `mean_change` (the steady-shear
/// result's `normal_stress` is the same measure under steady shear).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct NormalStress {
    /// Mean of σ_yy over the fitted periods minus its value at rest, t = 0 (Pa).
    pub mean_change: f64,
    /// Amplitude of the 2ω harmonic of σ_yy over the fitted periods (Pa), where a normal stress
    /// even in the strain oscillates.
    pub second_harmonic: f64,
}

/// The result of an oscillatory shear run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = OscillatoryShearResult)]
pub struct Result {
    /// The drive's strain amplitude γ0 (–).
    pub strain_amplitude: f64,
    /// The drive's angular frequency ω (rad/s).
    pub angular_frequency: f64,
    /// The moduli the wall stress shows, fitted over whole periods; null without one.
    pub apparent: Option<Moduli>,
    /// The moduli with fluid inertia undone; null where no unique correction exists.
    pub corrected: Option<Moduli>,
    /// Third-harmonic ratio I3/I1 (–).
    pub i3_i1: Option<f64>,
    /// The LAOS measures of the fitted periods (Ewoldt, Hosoi & McKinley 2008); null without
    /// a fit. The first harmonic is the corrected one where the correction exists, so e1 and
    /// v1 are the material's G′/1 and G″/ω with fluid inertia undone (for a Newtonian fluid
    /// v1 = µ at any gap loading below 2, where the raw G″_1/ω would be low by about
    /// 7|q|⁴/360). The higher harmonics are the raw wall stress's: inertia, being linear,
    /// makes no harmonics of its own, but it reshapes those the material makes by the
    /// finite-gap transfer at nω of a material no linear correction describes, so at non-zero
    /// gap loading e3, v3, and through them G′_M, G′_L, η′_M, η′_L, S and T, are what the
    /// wall shows. The Lissajous figures plot the raw wall stress.
    /// (Boxed: it is the largest part of the scene results' enum.)
    #[serde(default)]
    pub laos: Option<Box<Laos>>,
    /// The wall-normal stress over the fitted periods (the Poynting effect); null without a
    /// fit.
    #[serde(default)]
    pub normal_stress: Option<NormalStress>,
    /// Gap loading |q| (–) of the corrected (else apparent) |G*|.
    pub gap_loading: Option<f64>,
    /// Coefficient of determination of the fit (–).
    pub fit_r2: Option<f64>,
    /// Where and along which direction the stress is read.
    pub stress_wall: String,
    /// The lattice's affine (Born) shear modulus (Pa), 0 without elastic pairs.
    #[serde(deserialize_with = "nan_if_null")]
    pub affine_modulus: f64,
    /// The gap H the moduli are analysed with (m): the nominal one, in whole lattice cells.
    pub gap: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[serde(default = "super::walls_of_older_reports")]
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// Whole periods fitted.
    pub periods_fitted: u32,
    /// Periods the drive asked for.
    pub periods_requested: u32,
    /// Periods left out of the fit: `drive.discard_periods`, or more, up to the first period
    /// from which every period agrees with the next (the start-up has stopped ringing).
    #[serde(default)]
    pub periods_discarded: u32,
    /// Whether the run completed and its moduli were fitted.
    pub clean: bool,
    /// Whether the response is periodic: the moduli assume it.
    #[serde(default)]
    pub steady_state: steady::SteadyState,
    /// The stress and strain over time.
    pub series: StressSeries,
    /// The moduli the moving plate shows: −F_x/A of the fluid on it, fitted over the whole
    /// run from t = 0 (start-up included, whole periods or not) with no inertia correction.
    /// This is the stress the paper's set-up plots (its τ–γ figures 10, 15 and 18 are of the
    /// first instants, when nothing has crossed the gap to the fixed plate): what a run shows
    /// at the moving plate, not the material's moduli. Null without a fit (fewer than 8
    /// samples, or a run shorter than a quarter period, too short to tell sin ωt from
    /// cos ωt), and in reports older than it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving_plate: Option<Box<Moduli>>,
    /// A bulk (Lees–Edwards) run's stress tensor and normal stress differences; absent
    /// between plates. Its moduli are `apparent`, with no inertia to correct.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<Box<Bulk>>,
}

impl Result {
    /// The moduli a rheometer table shows: the corrected ones where they exist, else the
    /// apparent ones; and whether they are the corrected ones.
    pub fn table_moduli(&self) -> Option<(Moduli, bool)> {
        match (self.corrected, self.apparent) {
            (Some(c), _) => Some((c, true)),
            (None, Some(a)) => Some((a, false)),
            (None, None) => None,
        }
    }

    /// Wall stress and imposed strain over time, with the stress of the fitted (apparent)
    /// moduli.
    fn stress_figure(&self) -> Figure {
        let s = &self.series;
        let title = match self.apparent {
            Some(a) => format!(
                "Wall stress and strain; fit G′ = {} Pa, G″ = {} Pa (apparent)",
                number(a.g_storage),
                number(a.g_loss)
            ),
            None => "Wall stress and strain (no fit: too few periods)".into(),
        };
        let mut f = Figure::new("stress", &title, Axis::linear("time t (s)"), Axis::linear("shear stress σ (Pa)"));
        f.y2 = Some(Axis::linear("strain γ (–)"));
        f.series.push(Series::xy("stress σ(t)", Style::Line, s.t.iter().copied().zip(s.stress.iter().copied())));
        // σ = γ0 (G′ sin ωt + G″ cos ωt) from γ = γ0 sin ωt.
        if let (Some(a), Some(&t1)) = (self.apparent, s.t.last()) {
            let (gamma0, omega) = (self.strain_amplitude, self.angular_frequency);
            let fitted = (0..=400).map(|k| {
                let tk = t1 * k as f64 / 400.0;
                (tk, gamma0 * (a.g_storage * (omega * tk).sin() + a.g_loss * (omega * tk).cos()))
            });
            f.series.push(Series::xy("fitted moduli", Style::Dashed, fitted));
        }
        let mut strain = Series::xy("strain γ(t)", Style::Line, s.t.iter().copied().zip(s.strain.iter().copied()));
        strain.right = true;
        f.series.push(strain);
        f
    }

    /// The errors of the first harmonics of `laos`, e1 = G′_1 (Pa) and v1 = G″_1/ω (Pa s), by
    /// [`laos::first_harmonic_errors`] from the moduli they are (the corrected ones where
    /// `first_harmonic_corrected`, else the apparent ones) and the run's error against its
    /// exact solution (`reference`).
    pub fn first_harmonic_errors(&self, laos: &Laos, reference: Option<&Reference>) -> (f64, f64) {
        let moduli = if laos.first_harmonic_corrected { self.corrected } else { self.apparent };
        let Some(m) = moduli else { return (f64::NAN, f64::NAN) };
        let se = (m.g_storage_se, m.g_loss_se);
        laos::first_harmonic_errors(se, m.g_complex_abs, reference.map(|r| r.error), self.angular_frequency)
    }

    /// The elastic (σ against γ) or viscous (σ against γ̇) Lissajous–Bowditch curve of the
    /// fitted periods' wall stress, with the lines of slope G′_M and G′_L (η′_M and η′_L)
    /// through the origin. The title gives e3/e1 (v3/v1), or says it is not defined where e1
    /// (v1) is within its error of zero ([`Result::first_harmonic_errors`], knowing the run's
    /// `reference`): a ratio over noise.
    fn lissajous_figure(&self, viscous: bool, reference: Option<&Reference>) -> Figure {
        let (gamma0, omega) = (self.strain_amplitude, self.angular_frequency);
        let period = 2.0 * std::f64::consts::PI / omega;
        let from = self.periods_discarded as f64 * period;
        let to = (self.periods_discarded + self.periods_fitted) as f64 * period * (1.0 + 1e-12);
        let s = &self.series;
        let curve = (0..s.t.len()).filter(|&k| s.t[k] > from && s.t[k] <= to).map(|k| {
            let x = if viscous { gamma0 * omega * (omega * s.t[k]).cos() } else { s.strain[k] };
            (x, s.stress[k])
        });
        let (name, title, x_axis) = if viscous {
            ("lissajous-viscous", "Viscous Lissajous–Bowditch curve", "strain rate γ̇ (1/s)")
        } else {
            ("lissajous-elastic", "Elastic Lissajous–Bowditch curve", "strain γ (–)")
        };
        let laos = self.laos.as_deref().copied();
        let title = match laos {
            Some(l) => {
                let (e1_error, v1_error) = self.first_harmonic_errors(&l, reference);
                let (ratio, first, value) = if viscous {
                    ("v3/v1", "v1", laos::ratio(l.v3, l.v1, v1_error))
                } else {
                    ("e3/e1", "e1", laos::ratio(l.e3, l.e1, e1_error))
                };
                match value {
                    Some(r) => format!("{title}: {ratio} = {}", number(r)),
                    None => format!("{title}: {ratio} not defined: {first} is within its error of zero"),
                }
            }
            None => title.into(),
        };
        let mut f = Figure::new(name, &title, Axis::linear(x_axis), Axis::linear("shear stress σ (Pa)"));
        f.empty_note = "no fitted periods".into();
        f.series.push(Series::xy("wall stress, fitted periods", Style::Line, curve));
        if let Some(l) = laos {
            let x0 = if viscous { gamma0 * omega } else { gamma0 };
            let slopes = if viscous {
                [("η′_M γ̇ (minimum rate)", l.eta_m), ("η′_L γ̇ (large rate)", l.eta_l)]
            } else {
                [("G′_M γ (minimum strain)", l.g_m), ("G′_L γ (large strain)", l.g_l)]
            };
            for (label, slope) in slopes {
                f.series.push(Series::xy(label, Style::Dashed, [(-x0, -slope * x0), (x0, slope * x0)]));
            }
        }
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        let mut names = vec!["stress".to_string()];
        if self.periods_fitted > 0 {
            names.extend(["lissajous-elastic".into(), "lissajous-viscous".into()]);
        }
        if self.bulk.is_some() {
            names.push(bulk::TENSOR_FIGURE.into());
        }
        names
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        self.figure_knowing(name, None)
    }

    fn figure_knowing(&self, name: &str, reference: Option<&Reference>) -> Option<Figure> {
        match name {
            "stress" => Some(self.stress_figure()),
            bulk::TENSOR_FIGURE => self.bulk.as_ref().map(|b| b.figure()),
            "lissajous-elastic" | "lissajous-viscous" if self.periods_fitted > 0 => {
                Some(self.lissajous_figure(name == "lissajous-viscous", reference))
            }
            _ => None,
        }
    }

    fn tables(&self) -> Tables {
        let finite = |x: f64| x.is_finite().then_some(x);
        let moduli = self.table_moduli();
        let m = moduli.map(|(m, _)| m);
        let row = Modulus {
            run_id: 0,
            gamma0: self.strain_amplitude,
            omega: self.angular_frequency,
            g_storage: m.map(|m| m.g_storage),
            g_loss: m.map(|m| m.g_loss),
            g_storage_se: m.and_then(|m| m.g_storage_se),
            g_loss_se: m.and_then(|m| m.g_loss_se),
            tan_delta: m.and_then(|m| finite(m.tan_delta)),
            phase_angle_deg: m.and_then(|m| finite(m.phase_angle_deg)),
            g_complex_abs: m.and_then(|m| finite(m.g_complex_abs)),
            eta_complex_abs: m.and_then(|m| finite(m.eta_complex_abs)),
            i3_i1: self.i3_i1,
            clean: self.clean,
            corrected: moduli.is_some_and(|(_, c)| c),
            n1: self.bulk.as_ref().and_then(|b| b.n1),
            n1_second_harmonic: self.bulk.as_ref().and_then(|b| b.n1_second_harmonic),
        };
        Tables { moduli: vec![row], ..Tables::default() }
    }

    fn summary(&self) -> Vec<Fact> {
        let mut out = Vec::new();
        for (which, m) in [("apparent", self.apparent), ("corrected", self.corrected)] {
            let Some(m) = m else { continue };
            let apparent = which == "apparent";
            out.extend([
                Fact::number(if apparent { "G′ apparent" } else { "G′ corrected" }, m.g_storage, "Pa"),
                Fact::number(if apparent { "G″ apparent" } else { "G″ corrected" }, m.g_loss, "Pa"),
                Fact::number(if apparent { "tan δ apparent" } else { "tan δ corrected" }, m.tan_delta, ""),
                Fact::number(if apparent { "δ apparent" } else { "δ corrected" }, m.phase_angle_deg, "°"),
                Fact::number(if apparent { "|G*| apparent" } else { "|G*| corrected" }, m.g_complex_abs, "Pa"),
                Fact::number(if apparent { "|η*| apparent" } else { "|η*| corrected" }, m.eta_complex_abs, "Pa s"),
            ]);
        }
        // A bulk box needs no inertia correction (the streaming flow is imposed).
        if self.apparent.is_some() && self.corrected.is_none() && self.bulk.is_none() {
            out.push(Fact::text("corrected", "none (no unique inertia correction)"));
        }
        if let Some(l) = self.laos.as_deref() {
            out.extend([
                Fact::number("LAOS e1", l.e1, "Pa"),
                Fact::number("LAOS e3", l.e3, "Pa"),
                Fact::number("LAOS v1", l.v1, "Pa s"),
                Fact::number("LAOS v3", l.v3, "Pa s"),
                Fact::number("LAOS G′_M", l.g_m, "Pa"),
                Fact::number("LAOS G′_L", l.g_l, "Pa"),
                Fact::number("LAOS η′_M", l.eta_m, "Pa s"),
                Fact::number("LAOS η′_L", l.eta_l, "Pa s"),
                Fact::number("LAOS S", l.s, ""),
                Fact::number("LAOS T", l.t, ""),
            ]);
        }
        if let Some(n) = self.normal_stress {
            out.push(Fact::number("normal stress change (mean)", n.mean_change, "Pa"));
            out.push(Fact::number("normal stress, 2ω amplitude", n.second_harmonic, "Pa"));
        }
        for (name, value) in [("I3/I1", self.i3_i1), ("gap loading |q|", self.gap_loading), ("fit R²", self.fit_r2)] {
            if let Some(v) = value {
                out.push(Fact::number(name, v, ""));
            }
        }
        if let Some(b) = &self.bulk {
            for (name, value) in [("N1 (mean)", b.n1), ("N1, 2ω amplitude", b.n1_second_harmonic), ("N2 (mean)", b.n2)]
            {
                if let Some(v) = value {
                    out.push(Fact::number(name, v, "Pa"));
                }
            }
            if let Some(q) = b.plate_gap_loading {
                out.push(Fact::number("gap loading |q| plates of L_y would have", q, ""));
            }
            out.push(b.geometry_fact());
        } else {
            out.push(Fact::number("gap", self.gap, "m"));
            out.push(Fact::text("walls", self.walls.name()));
        }
        out.push(Fact::text(
            "periods fitted",
            format!("{} of {} ({} discarded)", self.periods_fitted, self.periods_requested, self.periods_discarded),
        ));
        out.push(Fact::text("clean", if self.clean { "yes" } else { "no" }));
        out.push(Fact::text("steady state", self.steady_state.summary()));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_set_of_moduli_carries_its_own_tan_delta_and_the_table_takes_the_corrected() {
        let omega = 2.0;
        let apparent = Moduli::of(Complex64::new(1.0, 3.0), omega);
        let corrected = Moduli::of(Complex64::new(2.0, 1.0), omega);
        assert_eq!((apparent.tan_delta, corrected.tan_delta), (3.0, 0.5));
        assert_eq!(corrected.eta_complex_abs, 5f64.sqrt() / omega);
        let mut r = Result {
            strain_amplitude: 0.1,
            angular_frequency: omega,
            apparent: Some(apparent),
            corrected: Some(corrected),
            i3_i1: Some(0.01),
            laos: None,
            normal_stress: None,
            gap_loading: Some(0.5),
            fit_r2: Some(1.0),
            stress_wall: String::new(),
            affine_modulus: 0.0,
            gap: 1e-3,
            walls: WallModel::NoSlip,
            periods_fitted: 1,
            periods_requested: 2,
            periods_discarded: 1,
            clean: true,
            steady_state: steady::SteadyState::default(),
            series: StressSeries { t: vec![], strain: vec![], stress: vec![] },
            moving_plate: None,
            bulk: None,
        };
        let row = r.tables().moduli[0].clone();
        assert_eq!((row.g_storage, row.g_loss, row.tan_delta, row.corrected), (Some(2.0), Some(1.0), Some(0.5), true));
        // Without a correction the table shows the apparent moduli, and says so.
        r.corrected = None;
        let row = r.tables().moduli[0].clone();
        assert_eq!((row.g_storage, row.tan_delta, row.corrected), (Some(1.0), Some(3.0), false));
    }
}
