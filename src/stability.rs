//! The stability verdict of a run: pre-flight limits before it starts, monitors while it runs.
//!
//! Pre-flight ([`plan`], [`preflight`]): every time-step limit by name, the dt used, the
//! expected Mach number from the scene's velocity scale, the cost, the scene's own warnings.
//! Run time ([`Monitor`]): numerical failure stops the run as `unstable` (non-finite values,
//! particles leaving the domain, densities running away, the lattice coming apart, total
//! energy growing); a flow outside weak compressibility (Mach, density deviation) is an
//! accuracy warning carrying the worst value seen, and the run completes.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::predicted::Predicted;
use crate::model::{timestep, Kind, Model, System};
use crate::spec::{SpecError, SpecErrors};

/// Weak compressibility wants the flow speed below this fraction of c.
pub const MACH_WARN: f64 = 0.1;
/// Relative density deviation |ρ/ρ0 − 1| past which weak compressibility is strained (it keeps
/// the deviation near Ma² ≲ 1 %): an accuracy warning, not a failure. LAMMPS runs the paper's
/// own collapse stably to ρ/ρ0 = 1.31.
pub const DENSITY_WARN: f64 = 0.1;
/// Relative density deviation that stops a run as densities running away: at ρ/ρ0 = 2 the Tait
/// pressure B((ρ/ρ0)⁷ − 1) is 127 B, and at 0 the pressure can no longer resist any tension; no
/// stable weakly compressible run gets there (the paper's collapse stays below 0.31).
pub const DENSITY_RUNAWAY: f64 = 1.0;
/// Fraction of fluid particles with fewer than half the initial median neighbour count that
/// marks a disrupted lattice (voids).
pub const VOID_FRACTION_STOP: f64 = 0.02;
/// A fluid particle whose nearest neighbour is closer than this fraction of the lattice's
/// nearest-neighbour distance has left its site: the lattice is clustering.
pub const CLUSTER_DISTANCE: f64 = 0.5;
/// Fraction of such particles that marks a lattice come apart.
pub const CLUSTER_FRACTION_STOP: f64 = 0.02;
/// Growth of the total energy, relative to the scene's energy scale, that stops an undriven
/// run: energy created by the integrator is the mark of a numerical instability (a stable run
/// of the paper's collapse conserves it to 2e-5 in LAMMPS and here). A loss of the same size is
/// an accuracy warning.
pub const DRIFT_STOP: f64 = 0.2;

/// Why and when a run became unstable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Unstable {
    pub reason: String,
    pub step: u64,
    pub time_s: f64,
}

/// Estimated cost of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Cost {
    pub particles: usize,
    pub steps: u64,
    pub particle_steps: f64,
    /// At 1e6 particle-steps per second per thread (`rheolab bench` on this machine class).
    pub estimated_seconds: f64,
}

/// The stability verdict of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Verdict {
    /// Time step used (s).
    pub dt: f64,
    /// The limiting term of the stable time step.
    pub limiting: String,
    /// Every time-step limit by name (s).
    pub limits: BTreeMap<String, f64>,
    /// Expected Mach number from the scene's velocity scale (–).
    #[serde(deserialize_with = "crate::analysis::numbers::number")]
    pub mach: f64,
    /// Gap loading |q| of an oscillatory run.
    pub gap_loading: Option<f64>,
    pub cost: Cost,
    pub warnings: Vec<String>,
    /// Set when a monitor stopped the run.
    pub unstable: Option<Unstable>,
    /// What the model's parameters predict the run will measure.
    #[serde(default)]
    pub predicted: Predicted,
}

/// What a scene tells the pre-flight about itself.
pub struct Scales {
    /// Expected largest flow speed (m/s).
    pub velocity: f64,
    /// Gap loading |q| (–) of an oscillatory scene.
    pub gap_loading: Option<f64>,
}

/// The plan of a run, decided once before its scene is built: the time step, shrunk so that
/// whole steps end on `run.t_end`, and their number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// Time step (s).
    pub dt: f64,
    /// Steps to `run.t_end`.
    pub steps: u64,
}

/// The time-step limits of a model and the plan they give a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Stepping {
    pub plan: Plan,
    /// The limiting term of the stable time step.
    pub limiting: String,
    /// Every time-step limit by name (s).
    pub limits: BTreeMap<String, f64>,
    /// Warnings about the step (a forced dt above a limit).
    pub warnings: Vec<String>,
}

/// The plan of a run of `t_end` (s) with `model`, `mass` (kg) the fluid particle mass: the
/// `requested` dt unless it exceeds a limit without `force`, else the smallest limit; an error
/// for a requested dt above a limit.
pub fn plan(model: &Model, mass: f64, requested: Option<f64>, force: bool, t_end: f64) -> Result<Stepping, SpecErrors> {
    let limits = timestep::limits(model, mass);
    let stable = timestep::stable_dt(&limits);
    let limiting = limits.iter().find(|l| l.seconds == stable).map_or("none", |l| l.name).to_string();
    let mut warnings = Vec::new();
    let dt = match requested {
        Some(dt) if dt > stable && !force => {
            return Err(SpecErrors(vec![SpecError {
                field: "run.dt".into(),
                value: format!("{dt:e}"),
                allowed: format!("must be ≤ the {limiting} limit {stable:e} s (set run.force_dt to run it anyway)"),
            }]));
        }
        Some(dt) => {
            if dt > stable {
                warnings.push(format!("run.dt = {dt:e} s exceeds the {limiting} limit {stable:e} s (forced)"));
            }
            dt
        }
        None => stable,
    };
    let steps = (t_end / dt).ceil() as u64;
    // The last step lands exactly on t_end.
    let plan = Plan { dt: t_end / steps as f64, steps };
    let limits = limits.into_iter().map(|l| (l.name.to_string(), l.seconds)).collect();
    Ok(Stepping { plan, limiting, limits, warnings })
}

/// Memory of a particle in a run (B): the system and its lists, about 1 kB.
const BYTES_PER_PARTICLE: f64 = 1e3;
/// The run time (s) past which the pre-flight suggests LAMMPS under MPI: a day.
const ONE_MACHINE_SECONDS: f64 = 86_400.0;
/// The memory (B) past which it does: 4 GB, a modest node's share for one run.
const ONE_MACHINE_BYTES: f64 = 4e9;

/// The pre-flight verdict of a run planned by `stepping` on `particles` particles at sound
/// speed `c` (m/s), with the scene's `scales` and its own `warnings`.
pub fn preflight(stepping: Stepping, particles: usize, c: f64, scales: &Scales, warnings: Vec<String>) -> Verdict {
    let Stepping { plan, limiting, limits, warnings: mut all } = stepping;
    let mach = scales.velocity / c;
    if mach > MACH_WARN {
        all.push(format!(
            "expected Mach number {mach:.3} exceeds {MACH_WARN} (weak compressibility): fluid.c ≥ {:.4e} m/s would do",
            scales.velocity / MACH_WARN
        ));
    }
    all.extend(warnings);
    let particle_steps = particles as f64 * plan.steps as f64;
    let threads = rayon::current_num_threads().max(1) as f64;
    let cost =
        Cost { particles, steps: plan.steps, particle_steps, estimated_seconds: particle_steps / (1e6 * threads) };
    let memory = particles as f64 * BYTES_PER_PARTICLE;
    if cost.estimated_seconds > ONE_MACHINE_SECONDS || memory > ONE_MACHINE_BYTES {
        all.push(format!(
            "about {:.1} h on this machine's {threads} threads and {:.1} GB: beyond what one machine should take \
             ({:.0} h, {:.0} GB); run.engine = \"lammps\" runs it on LAMMPS under MPI across machines \
             (rheolab worker --engine lammps --mpi \"srun\")",
            cost.estimated_seconds / 3600.0,
            memory / 1e9,
            ONE_MACHINE_SECONDS / 3600.0,
            ONE_MACHINE_BYTES / 1e9
        ));
    }
    Verdict {
        dt: plan.dt,
        limiting,
        limits,
        mach,
        gap_loading: scales.gap_loading,
        cost,
        warnings: all,
        unstable: None,
        predicted: Predicted::default(),
    }
}

/// Run-time monitors.
pub struct Monitor {
    /// Initial median neighbour count of fluid particles; `None`: no void check (free-surface
    /// flows thin out by design).
    median_neighbours: Option<usize>,
    /// The lattice's nearest-neighbour distance (m).
    nearest: f64,
    /// Energy scale of the drift check (J); `None` for driven scenes, where energy is put in.
    energy_scale: Option<f64>,
    initial_energy: f64,
    /// Largest Mach number seen (–).
    max_mach: f64,
    /// Largest relative density deviation |ρ/ρ0 − 1| seen (–).
    max_density_deviation: f64,
    /// Largest loss of total energy seen, relative to the energy scale (–).
    max_energy_loss: f64,
}

impl Monitor {
    /// Monitors for `system` at its start. `energy_scale` (J) enables the drift check,
    /// `voids` the lattice-disruption checks; `nearest` (m) is the lattice's nearest-neighbour
    /// distance.
    pub fn new(system: &System, energy_scale: Option<f64>, voids: bool, nearest: f64) -> Self {
        let median_neighbours = voids.then(|| {
            let mut counts = fluid_neighbour_counts(system);
            counts.sort_unstable();
            counts.get(counts.len() / 2).copied().unwrap_or(0)
        });
        let initial_energy = if energy_scale.is_some() { system.energies().total } else { 0.0 };
        Self {
            median_neighbours,
            nearest,
            energy_scale,
            initial_energy,
            max_mach: 0.0,
            max_density_deviation: 0.0,
            max_energy_loss: 0.0,
        }
    }

    /// The accuracy warnings of what the monitors saw so far, each with the worst value.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.max_mach > MACH_WARN {
            warnings.push(format!(
                "the Mach number reached {:.3} during the run (weak compressibility wants < {MACH_WARN})",
                self.max_mach
            ));
        }
        if self.max_density_deviation > DENSITY_WARN {
            warnings.push(format!(
                "the density deviated by up to {:.3} of ρ0 during the run (weak compressibility wants < {DENSITY_WARN}): raise fluid.c for accuracy",
                self.max_density_deviation
            ));
        }
        if self.max_energy_loss > DRIFT_STOP {
            warnings.push(format!("the total energy fell by up to {:.3} of the energy scale", self.max_energy_loss));
        }
        warnings
    }

    /// Checks the system; the reason if it must stop. The per-particle checks (non-finite
    /// values, leaving the domain, densities running away) are cheap and run on every call;
    /// with `full`, the lattice and energy checks too. Call it every step, `full` every few:
    /// a run blown up by an oversize time step flings particles out within a few steps.
    pub fn check(&mut self, system: &System, full: bool) -> Option<String> {
        let p = &system.particles;
        let (rho0, c) = (system.model.eos.rho0, system.model.eos.c0);
        let d = &system.domain;
        let mut max_speed: f64 = 0.0;
        let mut max_dev: f64 = 0.0;
        for i in p.of_kind(Kind::Fluid) {
            let (x, v, rho) = (p.x[i], p.v[i], p.rho[i]);
            if !(x.iter().chain(&v).all(|a| a.is_finite()) && rho.is_finite()) {
                return Some(format!("non-finite position, velocity or density (particle {})", p.id[i]));
            }
            max_speed = max_speed.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            max_dev = max_dev.max((rho / rho0 - 1.0).abs());
            for a in 0..3 {
                if !d.periodic[a] && (x[a] < d.lo[a] || x[a] > d.hi[a]) {
                    return Some(format!("fluid particle {} left the domain through a wall (axis {a})", p.id[i]));
                }
            }
        }
        self.max_mach = self.max_mach.max(max_speed / c);
        self.max_density_deviation = self.max_density_deviation.max(max_dev);
        if max_dev > DENSITY_RUNAWAY {
            return Some(format!("densities running away: deviation {max_dev:.3} > {DENSITY_RUNAWAY} of ρ0"));
        }
        if !full {
            return None;
        }
        if let Some(median) = self.median_neighbours {
            let close = (CLUSTER_DISTANCE * self.nearest).powi(2);
            let nearest = fluid_nearest_sq(system);
            let clustered = nearest.iter().filter(|&&r| r < close).count() as f64 / nearest.len().max(1) as f64;
            if clustered > CLUSTER_FRACTION_STOP {
                return Some(format!(
                    "lattice come apart: {:.1} % of fluid particles are closer than {CLUSTER_DISTANCE} of the lattice spacing to a neighbour",
                    100.0 * clustered
                ));
            }
            let counts = fluid_neighbour_counts(system);
            let voids = counts.iter().filter(|&&n| 2 * n < median).count();
            let fraction = voids as f64 / counts.len().max(1) as f64;
            if fraction > VOID_FRACTION_STOP {
                return Some(format!(
                    "lattice disrupted: {:.1} % of fluid particles have fewer than half the initial median of {median} neighbours",
                    100.0 * fraction
                ));
            }
        }
        if let Some(scale) = self.energy_scale {
            let drift = (system.energies().total - self.initial_energy) / scale;
            self.max_energy_loss = self.max_energy_loss.max(-drift);
            if drift > DRIFT_STOP {
                return Some(format!("total energy grew by {drift:.3} of the energy scale"));
            }
        }
        None
    }
}

/// The squared distance (m²) from every fluid particle to its nearest neighbour.
fn fluid_nearest_sq(system: &System) -> Vec<f64> {
    let p = &system.particles;
    let list = system.list();
    let mut nearest = vec![f64::INFINITY; p.len()];
    for i in 0..p.len() {
        for &e in list.neighbours(i) {
            let (j, s) = list.decode(e);
            let d: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - s[a]);
            let rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            nearest[i] = nearest[i].min(rsq);
            nearest[j] = nearest[j].min(rsq);
        }
    }
    p.of_kind(Kind::Fluid).map(|i| nearest[i]).collect()
}

/// The number of neighbours within h of every fluid particle (both directions counted).
fn fluid_neighbour_counts(system: &System) -> Vec<usize> {
    let p = &system.particles;
    let list = system.list();
    let hsq = system.model.h * system.model.h;
    let mut counts = vec![0usize; p.len()];
    for i in 0..p.len() {
        for &e in list.neighbours(i) {
            let (j, s) = list.decode(e);
            let d: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - s[a]);
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < hsq {
                counts[i] += 1;
                counts[j] += 1;
            }
        }
    }
    p.of_kind(Kind::Fluid).map(|i| counts[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdict(particles: usize, steps: u64) -> Verdict {
        let stepping = Stepping {
            plan: Plan { dt: 1e-5, steps },
            limiting: "acoustic".into(),
            limits: BTreeMap::new(),
            warnings: Vec::new(),
        };
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| preflight(stepping, particles, 1.0, &Scales { velocity: 0.0, gap_loading: None }, Vec::new()))
    }

    #[test]
    fn the_preflight_suggests_lammps_for_a_run_beyond_one_machine() {
        let suggests = |v: &Verdict| v.warnings.iter().any(|w| w.contains("run.engine = \"lammps\""));
        // 1e5 particles × 1e4 steps at 2e6 particle-steps/s: 500 s, 0.1 GB.
        assert!(!suggests(&verdict(100_000, 10_000)));
        // 1e5 × 1e7 steps: 5e5 s, beyond a day.
        assert!(suggests(&verdict(100_000, 10_000_000)));
        // 5e6 particles: 5 GB, beyond 4 GB, in 10 steps.
        assert!(suggests(&verdict(5_000_000, 10)));
    }
}
