//! Inverse calibration: the material parameters of an oscillatory-shear spec — its elastic
//! modulus (`fluid.modulus`, or `fluid.eps_cs`), its viscosity (`fluid.viscosity.mu`, or α of
//! the artificial viscosity) and optionally ε_Soft/ε_CS — whose simulated G′, G″ match a
//! measured table best.
//!
//! Every evaluation is a sweep of the base spec with those parameters set, over the measured
//! ω's (a frequency sweep) or γ0's (an amplitude sweep, at the table's ω). The search starts
//! where the predicted moduli (Born G_el and the effective μ, Kelvin–Voigt) meet a Kelvin–Voigt
//! fit of the table, and goes on by Nelder–Mead in the logarithms of the parameters
//! ([`crate::analysis::calibrate`]). Once it converges or its budget is nearly spent, the
//! Jacobian of the log residuals is taken by forward differences at the optimum (one more
//! evaluation per parameter), and the standard errors are those of s² (JᵀJ)⁻¹ there.
//!
//! [`Calibration`] is asked for sweeps and told their moduli; who runs them — this process
//! ([`run_locally`]) or the service's workers — is not its concern.

use std::collections::HashMap;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::analysis::born;
use crate::analysis::calibrate::{log_residuals, misfit, standard_errors, NelderMead};
use crate::analysis::fit::{self, Point};
use crate::analysis::measured::Measured;
use crate::analysis::models::Model;
use crate::model::ViscosityModel;
use crate::report::{Report, Status};
use crate::scene::{run, setup};
use crate::spec::{Spec, SpecError, SpecErrors};
use crate::sweep;

/// Step of the first simplex in ln p (–): 25 % in each parameter, about how far the
/// Kelvin–Voigt start lies from a small system's moduli.
const FIRST_STEP: f64 = 0.223;
/// The search ends when every vertex is within this of the best in every ln p (–): 1 %.
const TOLERANCE: f64 = 0.01;
/// Forward-difference step of the Jacobian in ln p (–): 5 %, large beside the run-to-run
/// roughness of fitted moduli and small beside their curvature in the parameters.
const JACOBIAN_STEP: f64 = 0.05;
/// The default budget (runs).
pub const DEFAULT_BUDGET: usize = 60;
/// The largest budget (runs).
pub const MAX_BUDGET: usize = 2000;

/// A calibrated parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CalibratedParameter {
    /// The spec path it sets (`fluid.modulus`, `fluid.eps_cs`, `fluid.viscosity.mu`,
    /// `fluid.viscosity.alpha`), or `eps_soft_per_eps_cs` for the ratio ε_Soft/ε_CS.
    pub path: String,
    /// Its unit (`Pa`, `J`, `Pa s`, `-`).
    pub unit: String,
    /// Where the search started, in `unit`.
    pub start: f64,
    /// The best value found, in `unit`.
    pub value: f64,
    /// Its standard error, in `unit`: from s² (JᵀJ)⁻¹ with J the forward-difference Jacobian of
    /// the log residuals in ln p at the optimum; null until that Jacobian is taken, or where it
    /// is singular.
    pub standard_error: Option<f64>,
}

/// A measured point beside its simulation at the best parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CalibrationPoint {
    /// The swept variable at the point: ω (rad/s) or γ0 (–), as `Calibrated::axis` says.
    pub x: f64,
    /// Measured G′ (Pa).
    pub measured_g_storage: f64,
    /// Measured G″ (Pa).
    pub measured_g_loss: f64,
    /// Simulated G′ (Pa); null where the run gave none.
    pub g_storage: Option<f64>,
    /// Simulated G″ (Pa); null where the run gave none.
    pub g_loss: Option<f64>,
}

/// One evaluation: the parameters tried and their misfit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CalibrationEvaluation {
    /// The parameters, in the order and units of `Calibrated::parameters`.
    pub parameters: Vec<f64>,
    /// Sum of the squared log residuals of G′ and G″ (–); null where a run gave no moduli.
    pub misfit: Option<f64>,
}

/// Where a calibration stands, or its result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Calibrated {
    /// The parameters, best so far.
    pub parameters: Vec<CalibratedParameter>,
    /// The best misfit (–): the sum of the squared log residuals of G′ and G″; null before any
    /// evaluation gave moduli.
    pub misfit: Option<f64>,
    /// The RMS log residual at the best (–): about the relative misfit.
    pub rms_log_residual: Option<f64>,
    /// The swept spec path: `drive.angular_frequency` or `drive.strain_amplitude`.
    pub axis: String,
    /// Measured points.
    pub points: usize,
    /// Evaluations made (each one sweep of `points` runs).
    pub evaluations: usize,
    /// Runs asked for: evaluations × points (a run the store already held is served from it).
    pub runs: usize,
    /// The budget (runs).
    pub budget: usize,
    /// Whether the search met its tolerance (1 % in every parameter) before its budget.
    pub converged: bool,
    /// Whether the calibration is over (searched and its Jacobian taken, or out of budget).
    pub done: bool,
    /// Which evaluation is the best (0-based, in `history`); null before one gave moduli.
    pub best_evaluation: Option<usize>,
    /// The best parameters' evaluation as a sweep (base spec and axes), to run or look at.
    #[schema(value_type = Object)]
    pub best_sweep: Option<Value>,
    /// Measured against simulated at the best parameters.
    pub overlay: Vec<CalibrationPoint>,
    /// Every evaluation in order.
    pub history: Vec<CalibrationEvaluation>,
}

/// A parameter the search moves.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Knob {
    /// `fluid.modulus` (Pa).
    Modulus,
    /// `fluid.eps_cs` (J), ε_Soft held at its ratio to ε_CS.
    EpsCs,
    /// `fluid.viscosity.mu` (Pa s), Morris.
    Mu,
    /// `fluid.viscosity.alpha` (–), artificial.
    Alpha,
    /// ε_Soft/ε_CS (–).
    SoftRatio,
}

impl Knob {
    fn path(self) -> &'static str {
        match self {
            Knob::Modulus => "fluid.modulus",
            Knob::EpsCs => "fluid.eps_cs",
            Knob::Mu => "fluid.viscosity.mu",
            Knob::Alpha => "fluid.viscosity.alpha",
            Knob::SoftRatio => "eps_soft_per_eps_cs",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Knob::Modulus => "Pa",
            Knob::EpsCs => "J",
            Knob::Mu => "Pa s",
            Knob::Alpha | Knob::SoftRatio => "-",
        }
    }
}

/// What the calibration is doing.
#[derive(Clone, Debug)]
enum Stage {
    Search,
    /// The forward differences at `centre` (ln p) whose residuals are `residuals`; `columns`
    /// holds the residuals of the steps taken so far.
    Jacobian {
        centre: Vec<f64>,
        residuals: Vec<f64>,
        columns: Vec<Vec<f64>>,
    },
    Done {
        converged: bool,
        jacobian: Option<DMatrix<f64>>,
        residuals: Option<Vec<f64>>,
    },
}

/// An inverse calibration, asked for sweeps ([`Calibration::ask`]) and told their moduli
/// ([`Calibration::tell`]).
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The base spec as given (not normalised: ε_Soft follows ε_CS unless given).
    base: Value,
    knobs: Vec<Knob>,
    /// The base's ε_Soft/ε_CS where the base gives ε_Soft with ε_CS (else the default holds).
    soft_ratio: Option<f64>,
    axis: &'static str,
    /// The swept values, one per measured point.
    xs: Vec<f64>,
    /// The measured (G′, G″) (Pa), one per point.
    measured: Vec<(f64, f64)>,
    budget: usize,
    start: Vec<f64>,
    search: NelderMead,
    stage: Stage,
    /// (ln p, residuals or none) of every evaluation.
    evaluations: Vec<(Vec<f64>, Option<Vec<f64>>)>,
    /// Simulated moduli of every evaluation.
    simulated: Vec<Vec<Option<(f64, f64)>>>,
    name: String,
}

fn invalid(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> SpecErrors {
    SpecErrors(vec![SpecError { field: field.into(), value: value.to_string(), allowed: allowed.into() }])
}

fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

fn set(v: &mut Value, path: &str, value: Value) {
    let mut node = v;
    let parts: Vec<&str> = path.split('.').collect();
    for part in &parts[..parts.len() - 1] {
        if !node.get(part).is_some_and(Value::is_object) {
            node[part] = json!({});
        }
        node = &mut node[part];
    }
    node[parts[parts.len() - 1]] = value;
}

/// The values a measured table sweeps: (axis path, the values, the other variable's single
/// value if the table has it).
fn sweep_axis(rows: &[Measured]) -> Result<(&'static str, Vec<f64>, Option<f64>), SpecErrors> {
    let distinct = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(b.abs()));
        s
    };
    let omegas: Option<Vec<f64>> = rows.iter().map(|r| r.omega).collect();
    let strains: Option<Vec<f64>> = rows.iter().map(|r| r.gamma0).collect();
    let Some(omegas) = omegas else {
        return Err(invalid(
            "measured",
            "(a row without a frequency)",
            "every row needs its angular frequency or frequency (an amplitude sweep too: the drive's ω)",
        ));
    };
    let strain_values = strains.as_deref().map(distinct);
    if distinct(&omegas).len() > 1 {
        if strain_values.as_ref().is_some_and(|s| s.len() > 1) {
            return Err(invalid(
                "measured",
                "(both ω and γ0 vary)",
                "a frequency sweep (one γ0) or an amplitude sweep (one ω)",
            ));
        }
        return Ok(("drive.angular_frequency", omegas, strain_values.map(|s| s[0])));
    }
    match strains {
        Some(s) if strain_values.as_ref().is_some_and(|v| v.len() > 1) => {
            Ok(("drive.strain_amplitude", s, Some(omegas[0])))
        }
        _ => Ok(("drive.angular_frequency", omegas, strain_values.map(|s| s[0]))),
    }
}

impl Calibration {
    /// A calibration of the spec `base` (JSON, an `oscillatory_shear` spec with an elastic part)
    /// against the `measured` rows (those with G′ and G″ positive), within `budget` runs;
    /// `soft` also calibrates ε_Soft/ε_CS (the base must give `fluid.eps_cs`). `name` labels
    /// its sweeps. Errors name the field, the value and what is allowed.
    pub fn new(base: Value, measured: &[Measured], budget: usize, soft: bool, name: &str) -> Result<Self, SpecErrors> {
        let spec = Spec::from_value(base.clone()).map_err(|mut e| {
            for err in &mut e.0 {
                err.field = format!("base.{}", err.field);
            }
            e
        })?;
        if spec.scene.name() != "oscillatory_shear" {
            return Err(invalid(
                "base.scene",
                spec.scene.name(),
                "\"oscillatory_shear\": a calibration matches G′, G″",
            ));
        }
        let rows: Vec<Measured> = measured.iter().copied().filter(|r| r.g_storage > 0.0 && r.g_loss > 0.0).collect();
        if rows.len() < 2 {
            return Err(invalid(
                "measured",
                format!("{} usable points", rows.len()),
                "at least 2 points with G′ and G″ > 0",
            ));
        }
        let (axis, xs, other) = sweep_axis(&rows)?;
        let mut base = base;
        if let Some(v) = other {
            let other_path =
                if axis == "drive.angular_frequency" { "drive.strain_amplitude" } else { "drive.angular_frequency" };
            set(&mut base, other_path, json!(v));
        }
        let given = |path: &str| at(&base, path).and_then(Value::as_f64);
        let elastic = if given("fluid.modulus").is_some() {
            Knob::Modulus
        } else if spec.fluid.eps_cs > 0.0 {
            Knob::EpsCs
        } else {
            return Err(invalid(
                "base.fluid.eps_cs",
                0,
                "a calibration needs an elastic part: fluid.modulus or fluid.eps_cs > 0",
            ));
        };
        let viscosity = match spec.fluid.viscosity {
            ViscosityModel::Morris { mu } if mu > 0.0 => Knob::Mu,
            ViscosityModel::Morris { mu } => {
                return Err(invalid("base.fluid.viscosity.mu", mu, "> 0: a calibration scales the viscosity"))
            }
            ViscosityModel::Artificial { .. } => Knob::Alpha,
        };
        let mut knobs = vec![elastic, viscosity];
        let ratio = spec.fluid.eps_soft / spec.fluid.eps_cs;
        if soft {
            if elastic == Knob::Modulus {
                return Err(invalid(
                    "soft",
                    true,
                    "calibrating ε_Soft/ε_CS needs fluid.eps_cs in the base (fluid.modulus converts at a fixed ε_Soft)",
                ));
            }
            knobs.push(Knob::SoftRatio);
        }
        let soft_ratio = (elastic == Knob::EpsCs && (soft || given("fluid.eps_soft").is_some())).then_some(ratio);
        let value_of = |k: Knob| match k {
            Knob::Modulus => given("fluid.modulus").unwrap_or(f64::NAN),
            Knob::EpsCs => spec.fluid.eps_cs,
            Knob::Mu | Knob::Alpha => match spec.fluid.viscosity {
                ViscosityModel::Morris { mu } => mu,
                ViscosityModel::Artificial { alpha } => alpha,
            },
            Knob::SoftRatio => ratio,
        };
        // The predicted moduli of the base (Kelvin–Voigt: G′ = G_el, G″ = ωμ) against a
        // Kelvin–Voigt fit of the table: each parameter scaled by the ratio of the two.
        let points: Vec<Point> = rows
            .iter()
            .map(|r| Point { omega: r.omega.unwrap_or(f64::NAN), g_storage: r.g_storage, g_loss: r.g_loss })
            .collect();
        let kv = fit::fit(Model::KelvinVoigt, &points).map_err(|e| invalid("measured", "(table)", e.to_string()))?;
        let (g_kv, eta_kv) = (kv.parameters[0].value, kv.parameters[1].value);
        let g_el = setup::model(&spec, [0.0; 3])
            .elastic
            .map_or(f64::NAN, |e| born::elastic_modulus(&setup::lattice(&spec.lattice), &e));
        let mu = spec.dynamic_viscosity();
        let start: Vec<f64> = knobs
            .iter()
            .map(|&k| {
                let scale = match k {
                    Knob::Modulus | Knob::EpsCs => g_kv / g_el,
                    Knob::Mu | Knob::Alpha => eta_kv / mu,
                    Knob::SoftRatio => 1.0,
                };
                (value_of(k) * scale).ln()
            })
            .collect();
        if let Some(bad) = start.iter().position(|t| !t.is_finite()) {
            let k = knobs[bad];
            return Err(invalid(&format!("base.{}", k.path()), value_of(k), "a positive value the search can scale"));
        }
        let per_evaluation = xs.len();
        // The first simplex (k + 1 evaluations) and the Jacobian (k more).
        let least = (2 * knobs.len() + 1) * per_evaluation;
        if !(least..=MAX_BUDGET).contains(&budget) {
            return Err(invalid(
                "budget",
                budget,
                format!(
                    "{least} to {MAX_BUDGET} runs: {} evaluations of {per_evaluation} points at least (a first simplex and a Jacobian)",
                    2 * knobs.len() + 1
                ),
            ));
        }
        let search = NelderMead::new(start.clone(), FIRST_STEP, TOLERANCE);
        Ok(Calibration {
            base,
            knobs,
            soft_ratio,
            axis,
            xs,
            measured: rows.iter().map(|r| (r.g_storage, r.g_loss)).collect(),
            budget,
            start,
            search,
            stage: Stage::Search,
            evaluations: Vec::new(),
            simulated: Vec::new(),
            name: name.to_string(),
        })
    }

    /// Points of each evaluation (runs per sweep).
    pub fn points(&self) -> usize {
        self.xs.len()
    }

    /// Evaluations the budget allows.
    fn allowed(&self) -> usize {
        self.budget / self.points()
    }

    /// ln p of the next evaluation; `None` once done.
    fn next_theta(&self) -> Option<Vec<f64>> {
        match &self.stage {
            Stage::Search => self.search.ask().map(<[f64]>::to_vec),
            Stage::Jacobian { centre, columns, .. } => {
                let mut t = centre.clone();
                t[columns.len()] += JACOBIAN_STEP;
                Some(t)
            }
            Stage::Done { .. } => None,
        }
    }

    /// The sweep of the parameters `theta` (ln p): the base with them set, over the measured
    /// points; its name tells the calibration and the evaluation.
    fn sweep_of(&self, theta: &[f64], evaluation: usize) -> Value {
        let mut spec = self.base.clone();
        let p: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        let mut ratio = self.soft_ratio;
        for (k, &knob) in self.knobs.iter().enumerate() {
            match knob {
                Knob::Modulus | Knob::EpsCs => set(&mut spec, knob.path(), json!(p[k])),
                Knob::Mu => set(&mut spec, "fluid.viscosity", json!({"model": "morris", "mu": p[k]})),
                Knob::Alpha => set(&mut spec, "fluid.viscosity", json!({"model": "artificial", "alpha": p[k]})),
                Knob::SoftRatio => ratio = Some(p[k]),
            }
        }
        if let (Some(r), Some(k)) = (ratio, self.knobs.iter().position(|&k| k == Knob::EpsCs)) {
            set(&mut spec, "fluid.eps_soft", json!(r * p[k]));
        }
        json!({
            "base": spec,
            "axes": {self.axis: self.xs},
            "name": format!("{}: evaluation {}", self.name, evaluation + 1),
        })
    }

    /// The next sweep to run, `None` once the calibration is done.
    pub fn ask(&self) -> Option<Value> {
        self.next_theta().map(|t| self.sweep_of(&t, self.evaluations.len()))
    }

    /// Takes the moduli (G′, G″) (Pa) of the sweep [`ask`](Self::ask) gave, point by point in
    /// its order; `None` for a run that gave none (failed, unstable, or no fit).
    pub fn tell(&mut self, simulated: &[Option<(f64, f64)>]) {
        let Some(theta) = self.next_theta() else { return };
        let residuals = log_residuals(simulated, &self.measured);
        let value = misfit(residuals.as_deref());
        self.evaluations.push((theta, residuals.clone()));
        self.simulated.push(simulated.to_vec());
        let left = self.allowed().saturating_sub(self.evaluations.len());
        let k = self.knobs.len();
        let stage = std::mem::replace(&mut self.stage, Stage::Search);
        self.stage = match stage {
            Stage::Search => {
                self.search.tell(value);
                let converged = self.search.converged();
                if converged || left <= k {
                    self.jacobian_or_done(converged)
                } else {
                    Stage::Search
                }
            }
            Stage::Jacobian { centre, residuals: centre_r, mut columns } => match residuals {
                Some(r) => {
                    columns.push(r);
                    if columns.len() < k {
                        Stage::Jacobian { centre, residuals: centre_r, columns }
                    } else {
                        let j =
                            DMatrix::from_fn(centre_r.len(), k, |i, c| (columns[c][i] - centre_r[i]) / JACOBIAN_STEP);
                        Stage::Done { converged: self.search.converged(), jacobian: Some(j), residuals: Some(centre_r) }
                    }
                }
                None => Stage::Done { converged: self.search.converged(), jacobian: None, residuals: Some(centre_r) },
            },
            done @ Stage::Done { .. } => done,
        };
    }

    /// The Jacobian stage at the best point, or done if the best has no residuals.
    fn jacobian_or_done(&self, converged: bool) -> Stage {
        match self.best() {
            Some(b) => match &self.evaluations[b].1 {
                Some(r) => {
                    Stage::Jacobian { centre: self.evaluations[b].0.clone(), residuals: r.clone(), columns: Vec::new() }
                }
                None => Stage::Done { converged, jacobian: None, residuals: None },
            },
            None => Stage::Done { converged, jacobian: None, residuals: None },
        }
    }

    /// The evaluation of least misfit made during the search (the Jacobian's steps are not
    /// candidates: the standard errors belong to the point they were taken at).
    fn best(&self) -> Option<usize> {
        let searched = match &self.stage {
            Stage::Jacobian { columns, .. } => self.evaluations.len() - columns.len(),
            Stage::Done { jacobian: Some(j), .. } => self.evaluations.len() - j.ncols(),
            _ => self.evaluations.len(),
        };
        (0..searched).filter(|&i| self.evaluations[i].1.is_some()).min_by(|&a, &b| {
            misfit(self.evaluations[a].1.as_deref()).total_cmp(&misfit(self.evaluations[b].1.as_deref()))
        })
    }

    /// Whether the calibration is over.
    pub fn done(&self) -> bool {
        matches!(self.stage, Stage::Done { .. })
    }

    /// Where it stands: the best parameters so far, their standard errors once done.
    pub fn result(&self) -> Calibrated {
        let best = self.best();
        let theta = best.map_or(&self.start, |b| &self.evaluations[b].0);
        let errors = match &self.stage {
            Stage::Done { jacobian: Some(j), residuals: Some(r), .. } => standard_errors(j, r),
            _ => vec![None; self.knobs.len()],
        };
        let parameters = self
            .knobs
            .iter()
            .enumerate()
            .map(|(k, knob)| {
                let value = theta[k].exp();
                CalibratedParameter {
                    path: knob.path().into(),
                    unit: knob.unit().into(),
                    start: self.start[k].exp(),
                    value,
                    // p = e^θ: dp = p dθ.
                    standard_error: errors[k].map(|se| value * se),
                }
            })
            .collect();
        let best_misfit = best.map(|b| misfit(self.evaluations[b].1.as_deref()));
        let overlay = (0..self.points())
            .map(|i| {
                let s = best.and_then(|b| self.simulated[b][i]);
                CalibrationPoint {
                    x: self.xs[i],
                    measured_g_storage: self.measured[i].0,
                    measured_g_loss: self.measured[i].1,
                    g_storage: s.map(|s| s.0),
                    g_loss: s.map(|s| s.1),
                }
            })
            .collect();
        let history = self
            .evaluations
            .iter()
            .map(|(t, r)| CalibrationEvaluation {
                parameters: t.iter().map(|x| x.exp()).collect(),
                misfit: r.as_ref().map(|r| misfit(Some(r))),
            })
            .collect();
        Calibrated {
            parameters,
            misfit: best_misfit,
            rms_log_residual: best_misfit.map(|m| (m / (2 * self.points()) as f64).sqrt()),
            axis: self.axis.into(),
            points: self.points(),
            evaluations: self.evaluations.len(),
            runs: self.evaluations.len() * self.points(),
            budget: self.budget,
            converged: matches!(self.stage, Stage::Done { converged: true, .. }),
            done: self.done(),
            best_evaluation: best,
            best_sweep: best.map(|b| self.sweep_of(&self.evaluations[b].0, b)),
            overlay,
            history,
        }
    }
}

/// The moduli (G′, G″) (Pa) of an oscillatory run's report: its rheometer row (corrected
/// where a correction exists), `None` if it gave none or did not complete (an unstable run's
/// moduli are not the material's).
pub fn moduli_of(report: &Report) -> Option<(f64, f64)> {
    if report.status != Status::Completed {
        return None;
    }
    let row = report.result.readout().tables().moduli.into_iter().next()?;
    Some((row.g_storage?, row.g_loss?))
}

/// Runs a calibration to its end in this process, point by point, each spec run once (by its
/// canonical hash: a point asked again is taken from the earlier run); `each` is called after
/// every evaluation. Errors are a sweep that does not expand (a base that cannot take a
/// parameter's value).
pub fn run_locally(calibration: &mut Calibration, mut each: impl FnMut(&Calibration)) -> Result<(), SpecErrors> {
    let mut cache: HashMap<String, Option<(f64, f64)>> = HashMap::new();
    while let Some(sweep) = calibration.ask() {
        let mut moduli = Vec::new();
        for point in sweep::expand(sweep)? {
            let hash = point.spec.canonical_hash();
            let m = match cache.get(&hash) {
                Some(m) => *m,
                None => {
                    let m = run::unattended(&point.spec).ok().and_then(|r| moduli_of(&r));
                    cache.insert(hash, m);
                    m
                }
            };
            moduli.push(m);
        }
        calibration.tell(&moduli);
        each(calibration);
    }
    Ok(())
}
