//! The pre-flight within a request: it builds the whole system (about 0.56 kB a particle), so
//! it runs one at a time, on a blocking thread with a one-thread pool of its own, and within
//! a budget: a spec estimated over [`super::limits::PreflightLimits::max_particles`] is refused before
//! anything is built (the memory budget), and a pre-flight that has not ended within
//! [`super::limits::PreflightLimits::timeout`] is answered 503 (the time budget). The one-at-a-time permit
//! is held by the blocking work itself, so it is released when that work ends, not when the
//! request gives up on it.

use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Semaphore;

use super::problem::Problem;
use super::state::AppState;
use crate::scene::run;
use crate::spec::{Spec, SpecError, SpecErrors};
use crate::stability::Verdict;

/// Seconds a client should wait after a pre-flight ran out of time.
const RETRY_AFTER_S: u64 = 10;

/// Pre-flights a valid spec within the budget and checks its verdict against the service's
/// particle and step limits.
pub async fn preflight(state: &AppState, spec: Spec) -> Result<(Spec, Verdict), Problem> {
    let limits = state.config.preflight;
    limits.admit(spec.estimated_particles())?;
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
