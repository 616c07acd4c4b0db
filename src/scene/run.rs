//! Runs a spec: plans its steps, builds its scene, checks it before it starts, steps it under
//! the stability monitors with progress and cancellation, and turns what the scene measured
//! into a report. It knows scenes only through the [`Scene`](super::Scene) and
//! [`Probe`](super::Probe) traits, and engines through [`Stepper`]: rheolab's own step, or
//! another engine's trajectory read back frame by frame, through the same probe.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::{setup, Probe};
use crate::analysis::born;
use crate::analysis::groups::Groups;
use crate::analysis::linear_stability::{Analysis, Mode, Seed, Stability};
use crate::analysis::predicted::Predicted;
use crate::model::ViscosityModel;
use crate::model::{timestep, System};
use crate::report::{Report, Status, VERSION};
use crate::spec::{Engine, Spec, SpecErrors};
use crate::stability::{self, Monitor, Verdict};

/// How the caller follows and steers a run.
pub struct Control<'a> {
    /// Called with (step, steps) every few steps.
    pub progress: &'a (dyn Fn(u64, u64) + Sync),
    /// Set to stop the run; it ends as `cancelled` after the step under way.
    pub cancel: &'a AtomicBool,
    /// Called with the system every `run.snapshot_every` steps (and at step 0).
    pub snapshot: Option<&'a mut (dyn FnMut(&System) + Send)>,
    /// Called with the pre-flight verdict before the first step: the caller's own limits (a
    /// service's largest run); its error ends the run before it starts.
    pub admit: Option<&'a Admit<'a>>,
}

/// A caller's check of a pre-flight verdict (see [`Control::admit`]).
pub type Admit<'a> = dyn Fn(&Verdict) -> Result<(), SpecErrors> + Sync + 'a;

/// The paper's dimensionless groups that apply to the spec's scene.
pub fn groups(spec: &Spec) -> Groups {
    let alpha = match spec.fluid.viscosity {
        ViscosityModel::Artificial { alpha } => Some(alpha),
        ViscosityModel::Morris { .. } => None,
    };
    let mut g = Groups { mu: spec.dynamic_viscosity(), mu_eq17: spec.eq17_viscosity(), alpha, ..Groups::default() };
    spec.scene.groups(spec, &mut g);
    g
}

/// What moves a built system from one step to the next.
pub trait Stepper {
    /// The engine, as the report names it.
    fn engine(&self) -> Engine;
    /// Called once, with the system at t = 0, before the first of `steps` steps; an error
    /// ends the run as failed (or cancelled, when `cancel` was set).
    fn start(&mut self, _spec: &Spec, _system: &System, _steps: u64, _cancel: &AtomicBool) -> Result<(), String> {
        Ok(())
    }
    /// Advances `system` by one step; an error ends the run as failed (or cancelled, when the
    /// run's cancellation was set).
    fn advance(&mut self, system: &mut System) -> Result<(), String>;
    /// What the engine changed about the run, for the report's warnings.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
}

/// rheolab's own engine: [`System::step`].
pub struct Native;

impl Stepper for Native {
    fn engine(&self) -> Engine {
        Engine::Rheolab
    }

    fn advance(&mut self, system: &mut System) -> Result<(), String> {
        system.step();
        Ok(())
    }
}

/// The scene of a spec built at t = 0 for its run plan, its probe, and the pre-flight
/// verdict.
pub fn prepare(spec: &Spec) -> Result<(System, Box<dyn Probe>, Verdict), SpecErrors> {
    let model = setup::model(spec, spec.scene.body_force());
    let mass = setup::lattice(&spec.lattice).particle_mass(spec.fluid.rho0);
    let mut stepping = stability::plan(&model, mass, spec.run.dt, spec.run.force_dt, spec.run.t_end)?;
    let (mut system, mut probe) = spec.scene.build(spec, &stepping.plan);
    let mut prediction = predicted(spec, &system, probe.scales().velocity);
    let mut step_note = None;
    if let (None, Some(dt)) = (spec.run.dt, integrator_step(&prediction, stepping.plan.dt, spec.run.t_end)) {
        step_note = Some(format!(
            "dt = {dt:.3e} s, the largest the linear stability analysis finds stable: at the limits' {:.3e} s the time step's own instability would break the lattice at about {:.3e} s (set run.dt to run at the limits anyway)",
            stepping.plan.dt,
            prediction.stability.as_ref().and_then(|s| s.time_to_break).unwrap_or(f64::NAN)
        ));
        stepping = stability::plan(&model, mass, Some(dt), false, spec.run.t_end)?;
        stepping.limits.insert("integrator".to_string(), dt);
        stepping.limiting = "integrator".to_string();
        // The first build goes before the second: a box near the memory limit is not held twice.
        drop((system, probe));
        (system, probe) = spec.scene.build(spec, &stepping.plan);
        prediction = predicted(spec, &system, probe.scales().velocity);
    }
    let mut warnings = probe.warnings();
    warnings.extend(step_note);
    if spec.uncalibrated_viscosity() {
        warnings.push(format!(
            "no effective-viscosity calibration for the artificial viscosity on {:?}: μ is eq. 17's, unchanged (about twice what FCC and BCC show)",
            spec.lattice.kind
        ));
    }
    if let Some(warning) = prediction.stability.as_ref().and_then(|s| stability_warning(s, spec.run.t_end)) {
        warnings.push(warning);
    }
    let mut verdict = stability::preflight(stepping, system.particles.len(), spec.fluid.c, &probe.scales(), warnings);
    verdict.predicted = prediction;
    Ok((system, probe, verdict))
}

/// What the spec's parameters predict: G_el and the affine yield point of its lattice, the
/// effective μ, the linear stability of its lattice and step with the flow's velocity scale
/// `velocity` (m/s) seeding it, and the scene's own predictions.
fn predicted(spec: &Spec, system: &System, velocity: f64) -> Predicted {
    let lattice = setup::lattice(&spec.lattice);
    let elastic = system.model.elastic;
    let yield_point = elastic.and_then(|e| born::affine_yield(&lattice, &e));
    let mass = lattice.particle_mass(spec.fluid.rho0);
    let cap = timestep::stable_dt(&timestep::limits(&system.model, mass));
    let seed = Seed { nearest: spec.lattice.kind.nearest(), velocity };
    let mut p = Predicted {
        elastic_modulus: elastic.map_or(0.0, |e| born::elastic_modulus(&lattice, &e)),
        mu: spec.dynamic_viscosity(),
        eps_cs: spec.fluid.eps_cs,
        yield_strain: yield_point.map(|y| y.0),
        yield_stress: yield_point.map(|y| y.1),
        stability: Some(Analysis::new(&system.model, &lattice, mass).stability(system.dt, cap, seed)),
        ..Predicted::default()
    };
    spec.scene.predict(spec, &mut p);
    p
}

/// How many times the steps of the limits' dt a run may take to stay clear of the integrator's
/// instability by its time step alone (–). Past that, the density diffusion the warning
/// advises is the cheaper cure (it costs nothing measurable per step, `docs/stability.md`).
const MAX_STEP_FACTOR: f64 = 8.0;

/// The time step (s) the linear analysis sets where the spec gives none: its largest stable
/// dt, where at the limits' `dt` (s) the integrator's own mode would break the lattice before
/// `t_end` (s) and the stable dt costs at most [`MAX_STEP_FACTOR`] times the steps.
fn integrator_step(p: &Predicted, dt: f64, t_end: f64) -> Option<f64> {
    let s = p.stability.as_ref()?;
    let breaks = s.mode == Mode::Integrator && s.time_to_break.is_some_and(|t| t < t_end);
    let stable = s.largest_stable_dt?;
    (breaks && stable < dt && stable >= dt / MAX_STEP_FACTOR).then_some(stable)
}

/// The pre-flight's warning when the linear analysis has the lattice break before `t_end` (s).
fn stability_warning(s: &Stability, t_end: f64) -> Option<String> {
    let t = s.time_to_break.filter(|&t| t < t_end)?;
    let k = s.wave_vector;
    let advice = match s.smallest_density_diffusion {
        Some(delta) => format!("fluid.density_diffusion ≥ {delta:.3} removes it"),
        None => "no density diffusion up to 1 removes it".to_string(),
    };
    let what = match s.mode {
        Mode::Integrator => format!(
            "the time step's own instability (stable in continuous time; the step is stable up to run.dt = {:.3e} s; {advice})",
            s.largest_stable_dt.unwrap_or(0.0)
        ),
        Mode::Elastic => format!(
            "the elastic lattice's instability (a negative stiffness of its pairs, which no time step removes; {advice}: lower fluid.eps_soft against fluid.eps_cs, or move fluid.sigma off the nearest neighbours)"
        ),
        Mode::Pairing => "the pairing instability (positive pressure on the kernel)".to_string(),
        Mode::Tensile => "the tensile instability (negative pressure)".to_string(),
        Mode::Acoustic | Mode::Stable => "an acoustic mode".to_string(),
    };
    Some(format!(
        "the linear stability analysis has a {:?} mode growing at λ = {:.3e} /s (k = [{:.3e}, {:.3e}, {:.3e}] 1/m), {what}: \
         expect the lattice to come apart at about {t:.3e} s of the run's {t_end:.3e} s ({:.1} e-folds from the flow's round-off; the walls and the drive are not in the analysis)",
        s.mode, s.growth_rate, k[0], k[1], k[2], s.efolds
    ))
}

/// The pre-flight verdict of a spec without running it.
pub fn check(spec: &Spec) -> Result<Verdict, SpecErrors> {
    Ok(prepare(spec)?.2)
}

/// How often the lattice and energy monitors look (steps): often enough to stop within 1 %
/// of a run.
const MONITOR_EVERY: u64 = 20;

/// Runs a spec to its end (or its stop) with no one watching: no progress, no cancel, no
/// snapshots, no admission check.
pub fn unattended(spec: &Spec) -> Result<Report, SpecErrors> {
    let cancel = AtomicBool::new(false);
    run(spec, Control { progress: &|_, _| {}, cancel: &cancel, snapshot: None, admit: None })
}

/// Runs a spec on rheolab's engine: [`run_on`] with [`Native`].
pub fn run(spec: &Spec, control: Control<'_>) -> Result<Report, SpecErrors> {
    run_on(spec, control, &mut Native)
}

/// Runs a spec on `engine` to its end (with `run.until_steady`, to where the scene's
/// steady-state criterion first holds, checked every few steps), or until a monitor, the
/// caller or a failure stops it.
pub fn run_on(spec: &Spec, control: Control<'_>, engine: &mut dyn Stepper) -> Result<Report, SpecErrors> {
    let started = Instant::now();
    let (mut system, mut probe, mut verdict) = prepare(spec)?;
    if let Some(admit) = control.admit {
        admit(&verdict)?;
    }
    let steps = verdict.cost.steps;
    let nearest = spec.lattice.kind.nearest() * spec.lattice.dl;
    let mut monitor = Monitor::new(&system, probe.energy_scale(&system), probe.watch_voids(), nearest);
    let mut status = Status::Completed;
    let mut error = None;
    let Control { progress, cancel, mut snapshot, .. } = control;
    let every = spec.run.snapshot_every;
    if let Some(shot) = snapshot.as_mut() {
        shot(&system);
    }
    probe.sample(&system);
    let report_every = (steps / 200).max(1);
    if let Err(e) = engine.start(spec, &system, steps, cancel) {
        status = if cancel.load(Ordering::Relaxed) { Status::Cancelled } else { Status::Failed };
        error = Some(e);
    }
    for step in (1..=steps).take_while(|_| status == Status::Completed) {
        if let Err(e) = engine.advance(&mut system) {
            // An engine waiting on another program (LAMMPS) stops its wait when cancelled.
            status = if cancel.load(Ordering::Relaxed) { Status::Cancelled } else { Status::Failed };
            error = Some(format!("step {step} of {steps}: {e}"));
            break;
        }
        probe.sample(&system);
        if let (Some(shot), Some(n)) = (snapshot.as_mut(), every) {
            if step % n == 0 {
                shot(&system);
            }
        }
        if let Some(reason) = monitor.check(&system, step % MONITOR_EVERY == 0 || step == steps) {
            verdict.unstable = Some(stability::Unstable { reason, step, time_s: system.time() });
            status = Status::Unstable;
            break;
        }
        if spec.run.until_steady && step % MONITOR_EVERY == 0 && probe.steady(&system) == Some(true) {
            break;
        }
        if step % report_every == 0 {
            progress(step, steps);
        }
        if cancel.load(Ordering::Relaxed) {
            status = Status::Cancelled;
            error = Some(format!("cancelled at step {step} of {steps}"));
            break;
        }
    }
    verdict.warnings.extend(monitor.warnings());
    verdict.warnings.extend(engine.warnings());
    let (result, reference) = probe.finish(&system, status == Status::Completed);
    let wall_time_s = started.elapsed().as_secs_f64();
    let particles = system.particles.len();
    Ok(Report {
        status,
        result,
        spec_hash: spec.canonical_hash(),
        version: VERSION.into(),
        engine: engine.engine(),
        spec: spec.to_value(),
        particles,
        steps: system.steps(),
        wall_time_s,
        particle_steps_per_s: particles as f64 * system.steps() as f64 / wall_time_s,
        stability: verdict,
        reference,
        groups: groups(spec),
        error,
    })
}
