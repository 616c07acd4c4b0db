//! Runs a spec: builds its scene, checks it before it starts, steps it under the stability
//! monitors with progress and cancellation, and turns what the scene measured into a report.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde_json::Value;

use super::{channel, collapse, oscillatory, pipe};
use crate::analysis::groups;
use crate::model::{CosineSquared, Elastic, Lattice, Model, Soft, System, Tait, ViscosityModel};
use crate::report::{Groups, Reference, Report, Status, VERSION};
use crate::spec::{Scene, Spec, SpecErrors, Viscosity};
use crate::stability::{self, Monitor, Scales, Verdict};

/// What a scene does between the steps and at the end.
pub trait Experiment {
    /// Velocity scale and gap loading for the pre-flight.
    fn scales(&self) -> Scales;
    /// Energy scale (J) of the drift monitor; `None` for scenes that put energy in.
    fn energy_scale(&self, _system: &System) -> Option<f64> {
        None
    }
    /// Whether the lattice-disruption monitor applies.
    fn watch_voids(&self) -> bool {
        true
    }
    /// Called after every step; samples what the scene needs.
    fn sample(&mut self, system: &System);
    /// The scene's result (JSON) and its error against an exact solution, from what was
    /// sampled; `complete` is false when the run stopped early.
    fn finish(&mut self, system: &System, complete: bool) -> (Value, Option<Reference>);
}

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

/// The model of a spec with body acceleration `g` (m/s²).
pub fn model(spec: &Spec, g: [f64; 3]) -> Model {
    let f = &spec.fluid;
    Model {
        eos: Tait::new(f.rho0, f.c),
        h: spec.lattice.h,
        viscosity: match f.viscosity {
            Viscosity::Morris { mu } => ViscosityModel::Morris { mu },
            Viscosity::Artificial { alpha } => ViscosityModel::Artificial { alpha },
        },
        elastic: (f.eps_cs > 0.0).then(|| Elastic {
            cs: CosineSquared::new(f.eps_cs, f.sigma, f.rc_cs),
            soft: Soft::new(f.eps_soft, f.rc_soft),
            walls: f.elastic_walls,
        }),
        body_force: g,
        density_sum_every: 0,
    }
}

/// The spec's lattice, its sites a quarter cell off the origin planes.
pub fn lattice(spec: &Spec) -> Lattice {
    let dl = spec.lattice.dl;
    Lattice { kind: spec.lattice.kind, dl, origin: [0.25 * dl; 3] }
}

/// A length rounded to whole lattice cells (at least one), so periodic images tile (m).
pub fn whole_cells(length: f64, dl: f64) -> f64 {
    (length / dl).round().max(1.0) * dl
}

/// The scene of a spec, built at t = 0.
fn build(spec: &Spec) -> (System, Box<dyn Experiment>) {
    match spec.scene {
        Scene::OscillatoryShear { geometry, drive } => oscillatory::build(spec, geometry, drive),
        Scene::Pipe { geometry, drive } => pipe::build(spec, geometry, drive),
        Scene::Collapse { geometry, drive } => collapse::build(spec, geometry, drive),
        Scene::Channel { geometry, drive } => channel::build(spec, geometry, drive),
    }
}

/// The paper's dimensionless groups that apply to the scene.
pub fn groups(spec: &Spec) -> Groups {
    let mu = spec.dynamic_viscosity();
    let alpha = match spec.fluid.viscosity {
        Viscosity::Artificial { alpha } => Some(alpha),
        Viscosity::Morris { .. } => None,
    };
    let (rho, h) = (spec.fluid.rho0, spec.lattice.h);
    let mut g = Groups { mu, alpha, ..Groups::default() };
    match spec.scene {
        Scene::Pipe { drive, .. } => {
            let fx = drive.body_force.abs();
            g.pi1 = Some(groups::pi1(fx, rho, h, mu));
            g.pi1_units = Some("m^4 (the paper's definition with mu in Pa s)");
            g.ga = Some(groups::galileo(fx, h, mu / rho));
        }
        Scene::Collapse { drive, .. } => {
            g.pi2 = Some(groups::pi2(mu, h, spec.fluid.c, drive.gravity, spec.fluid.eps_cs));
        }
        _ => {}
    }
    g
}

/// The pre-flight verdict of a spec without running it.
pub fn check(spec: &Spec) -> Result<Verdict, SpecErrors> {
    let (system, scene) = build(spec);
    stability::preflight(&system, spec.run.dt, spec.run.force_dt, spec.run.t_end, &scene.scales())
}

/// How often the lattice and energy monitors look (steps): often enough to stop within 1 %
/// of a run.
const MONITOR_EVERY: u64 = 20;

/// Runs a spec to its end, or until a monitor, the caller or a failure stops it.
pub fn run(spec: &Spec, control: Control<'_>) -> Result<Report, SpecErrors> {
    let started = Instant::now();
    let (mut system, mut scene) = build(spec);
    let mut verdict = stability::preflight(&system, spec.run.dt, spec.run.force_dt, spec.run.t_end, &scene.scales())?;
    if let Some(admit) = control.admit {
        admit(&verdict)?;
    }
    let steps = verdict.cost.steps;
    // The last step lands exactly on t_end.
    system.dt = spec.run.t_end / steps as f64;
    verdict.dt = system.dt;
    let nearest = spec.lattice.kind.nearest() * spec.lattice.dl;
    let mut monitor = Monitor::new(&system, scene.energy_scale(&system), scene.watch_voids(), nearest);
    let mut status = Status::Completed;
    let mut error = None;
    let Control { progress, cancel, mut snapshot, .. } = control;
    let every = spec.run.snapshot_every;
    if let Some(shot) = snapshot.as_mut() {
        shot(&system);
    }
    scene.sample(&system);
    let report_every = (steps / 200).max(1);
    for step in 1..=steps {
        system.step();
        scene.sample(&system);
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
    let (result, reference) = scene.finish(&system, status == Status::Completed);
    let wall_time_s = started.elapsed().as_secs_f64();
    let particles = system.particles.len();
    Ok(Report {
        status,
        scene: spec.scene.name().into(),
        spec_hash: spec.canonical_hash(),
        version: VERSION.into(),
        spec: spec.to_value(),
        particles,
        steps: system.steps(),
        wall_time_s,
        particle_steps_per_s: particles as f64 * system.steps() as f64 / wall_time_s,
        stability: verdict,
        reference,
        groups: groups(spec),
        result,
        error,
    })
}
