//! `POST /experiments` (one spec, de-duplicated by its canonical hash) and `POST /check` (the
//! pre-flight verdict alone).

use axum::body::Bytes;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};
use tokio::sync::Semaphore;

use super::problem::{Problem, Query};
use super::store::NewRun;
use super::{params, AppState};
use rheolab::report::VERSION;
use rheolab::scene::run;
use rheolab::spec::Spec;
use rheolab::stability::Verdict;

/// Parses a JSON body.
pub fn parse(body: &Bytes) -> Result<Value, Problem> {
    serde_json::from_slice(body).map_err(|e| Problem::bad_json(&e))
}

/// One pre-flight build at a time: it holds the whole system (about 0.5 kB a particle), so
/// concurrent requests cannot add up to more than one largest allowed system.
static PREFLIGHT: Semaphore = Semaphore::const_new(1);

/// Validates a spec against the service's particle limit, estimated without building it.
pub fn validate(state: &AppState, value: Value) -> Result<Spec, Problem> {
    let spec = Spec::from_value(value)?;
    state.config.jobs.limits.admit_estimate(spec.estimated_particles())?;
    Ok(spec)
}

/// Pre-flights a valid spec (it builds the system, so on a blocking thread with a pool of its
/// own) and checks the verdict against the service's particle and step limits.
pub async fn preflight(state: &AppState, spec: Spec) -> Result<(Spec, Verdict), Problem> {
    let _permit = PREFLIGHT.acquire().await.map_err(Problem::internal)?;
    let (spec, verdict) = tokio::task::spawn_blocking(move || {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(Problem::internal)?;
        let verdict = pool.install(|| run::check(&spec))?;
        Ok::<_, Problem>((spec, verdict))
    })
    .await
    .map_err(Problem::internal)??;
    state.config.jobs.limits.admit(&verdict)?;
    Ok((spec, verdict))
}

/// A run to queue for a spec, answered from the store when the same spec already completed
/// at this code version, unless `rerun`.
pub async fn new_run(state: &AppState, spec: &Spec, rerun: bool) -> Result<NewRun, Problem> {
    let spec_hash = spec.canonical_hash();
    let cached = if rerun { None } else { state.store.find_cached(&spec_hash, VERSION).await?.map(|r| r.id) };
    Ok(NewRun { spec: spec.to_value(), spec_hash, scene: spec.scene.name().into(), params: params::of(spec), cached })
}

#[derive(Deserialize)]
pub struct Rerun {
    #[serde(default)]
    pub rerun: bool,
}

/// Queues one spec: 201 {id, state, spec_hash}, or 200 with `"cached": true` and the earlier
/// run's id when the same spec already completed at this code version (unless `?rerun=true`).
pub async fn submit(State(state): State<AppState>, Query(q): Query<Rerun>, body: Bytes) -> Result<Response, Problem> {
    let (spec, _) = preflight(&state, validate(&state, parse(&body)?)?).await?;
    let run = new_run(&state, &spec, q.rerun).await?;
    if let Some(id) = run.cached {
        let state = state.store.run(id).await?.map_or_else(|| "completed".into(), |r| r.state);
        let body = json!({"id": id, "state": state, "spec_hash": run.spec_hash, "cached": true});
        return Ok((StatusCode::OK, Json(body)).into_response());
    }
    let id = state.store.insert_run(&run, VERSION).await?;
    let body = json!({"id": id, "state": "queued", "spec_hash": run.spec_hash, "cached": false});
    Ok((StatusCode::CREATED, Json(body)).into_response())
}

/// The pre-flight verdict of a spec; runs nothing.
pub async fn check(State(state): State<AppState>, body: Bytes) -> Result<Json<Verdict>, Problem> {
    let (_, verdict) = preflight(&state, validate(&state, parse(&body)?)?).await?;
    Ok(Json(verdict))
}
