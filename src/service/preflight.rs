//! The pre-flight within a request: it builds the whole system (about 0.56 kB a particle), so
//! it runs one at a time, on a blocking thread with a one-thread pool of its own, and within
//! a budget: a spec estimated over [`super::limits::PreflightLimits::max_particles`] is refused before
//! anything is built (the memory budget), and a pre-flight that has not ended within
//! [`super::limits::PreflightLimits::timeout`] is answered 503 (the time budget). The one-at-a-time permit
//! is held by the blocking work itself, so it is released when that work ends, not when the
//! request gives up on it.

use std::sync::Arc;

use tokio::sync::Semaphore;

use super::limits::PreflightLimits;
use super::problem::Problem;
use super::state::AppState;
use crate::scene::run;
use crate::spec::{Spec, SpecError, SpecErrors};
use crate::stability::Verdict;

/// Seconds a client should wait after a pre-flight ran out of time.
const RETRY_AFTER_S: u64 = 10;

/// Refuses a spec estimated over the memory budget, naming the limit.
fn admit(limits: &PreflightLimits, particles: f64) -> Result<(), Problem> {
    if limits.fits(particles) {
        return Ok(());
    }
    let mut p: Problem = SpecErrors(vec![SpecError {
        field: "lattice.dl".into(),
        value: format!("about {particles:.3e} particles"),
        allowed: format!(
            "at most {} particles in a pre-flight within a request (the pre-flight memory budget, about \
             {:.0} MB; the server's --max-preflight-particles); a larger run can be submitted as a sweep \
             point, which its worker pre-flights",
            limits.max_particles,
            limits.max_particles as f64 * BYTES_PER_PARTICLE / 1e6
        ),
    }])
    .into();
    p.0.kind = "/problems/preflight-budget".into();
    Err(p)
}

/// Memory of a built system per particle (B), measured on an oscillatory build of 1.6e6
/// particles (901 MB).
const BYTES_PER_PARTICLE: f64 = 563.0;

/// Pre-flights a valid spec within the budget and checks its verdict against the service's
/// particle and step limits.
pub async fn preflight(state: &AppState, spec: Spec) -> Result<(Spec, Verdict), Problem> {
    let limits = state.config.preflight;
    admit(&limits, spec.estimated_particles())?;
    let (spec, verdict) =
        tokio::time::timeout(limits.timeout, build(state.preflights.clone(), spec)).await.map_err(|_| {
            Problem::unavailable(
                "preflight-timeout",
                format!(
                    "the pre-flight did not end within its budget of {} s (the server's --preflight-timeout-s); \
                     the server is busy with other pre-flights or the system is too large",
                    limits.timeout.as_secs_f64()
                ),
                RETRY_AFTER_S,
            )
        })??;
    state.config.jobs.limits.admit(&verdict)?;
    Ok((spec, verdict))
}

/// Builds the spec's system and reads its verdict, once `permits` has one for it; the permit
/// goes with the blocking work and is released when it ends.
async fn build(permits: Arc<Semaphore>, spec: Spec) -> Result<(Spec, Verdict), Problem> {
    let permit = permits.acquire_owned().await.map_err(Problem::internal)?;
    tokio::task::spawn_blocking(move || {
        let _permit = permit;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(Problem::internal)?;
        let verdict = pool.install(|| run::check(&spec))?;
        Ok::<_, Problem>((spec, verdict))
    })
    .await
    .map_err(Problem::internal)?
}
