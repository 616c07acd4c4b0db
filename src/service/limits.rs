//! The service's size limits on a run, checked on its pre-flight verdict: at submission, and
//! again by the worker for sweep points whose pre-flight was left to it; and the budget of a
//! pre-flight within a request ([`PreflightLimits`]).

use std::time::Duration;

use crate::spec::{SpecError, SpecErrors};
use crate::stability::Verdict;

/// Largest request body (bytes); larger gets 413.
pub const BODY_LIMIT: usize = 1 << 20;

/// Longest a request may take, reading its body included (SSE streams excepted); longer
/// gets 408.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(30);

/// Largest run the service takes.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Most particles (pre-flight count); default 2,000,000.
    pub max_particles: usize,
    /// Most time steps (pre-flight count); default 10,000,000.
    pub max_steps: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { max_particles: 2_000_000, max_steps: 10_000_000 }
    }
}

impl Limits {
    /// Refuses a spec estimated (before building) to exceed the particle limit.
    pub fn admit_estimate(&self, particles: f64) -> Result<(), SpecErrors> {
        if particles > self.max_particles as f64 {
            return Err(too_many(format!("about {particles:.3e}"), self.max_particles));
        }
        Ok(())
    }

    /// Refuses a pre-flight verdict over either limit.
    pub fn admit(&self, verdict: &Verdict) -> Result<(), SpecErrors> {
        if verdict.cost.particles > self.max_particles {
            return Err(too_many(verdict.cost.particles.to_string(), self.max_particles));
        }
        if verdict.cost.steps > self.max_steps {
            return Err(SpecErrors(vec![SpecError {
                field: "run.t_end".into(),
                value: format!("{} time steps", verdict.cost.steps),
                allowed: format!("at most {} time steps (pre-flight count); use a shorter run", self.max_steps),
            }]));
        }
        Ok(())
    }
}

fn too_many(value: String, max: usize) -> SpecErrors {
    SpecErrors(vec![SpecError {
        field: "lattice.dl".into(),
        value: format!("{value} particles"),
        allowed: format!("at most {max} particles (pre-flight count); use a larger lattice.dl or a smaller geometry"),
    }])
}

/// The budget of one pre-flight within a request.
#[derive(Clone, Copy, Debug)]
pub struct PreflightLimits {
    /// Most particles (estimated before building) a request may pre-flight; at about
    /// 0.56 kB a particle, the default 250,000 is about 140 MB.
    pub max_particles: usize,
    /// Longest a request waits for its pre-flight (waiting for its turn included).
    pub timeout: Duration,
}

impl Default for PreflightLimits {
    fn default() -> PreflightLimits {
        PreflightLimits { max_particles: 250_000, timeout: Duration::from_secs(10) }
    }
}

impl PreflightLimits {
    /// Whether a spec of `particles` (estimated) fits the memory budget.
    pub fn fits(&self, particles: f64) -> bool {
        particles <= self.max_particles as f64
    }
}
