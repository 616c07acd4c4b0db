//! `POST /experiments` (one spec, de-duplicated by its canonical hash) and `POST /check` (the
//! pre-flight verdict alone, within the pre-flight budget).

use axum::body::Bytes;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::body::parse;
use super::params;
use super::preflight::preflight;
use super::problem::{Problem, Query};
use super::state::AppState;
use super::store::NewRun;
use crate::report::VERSION;
use crate::spec::Spec;
use crate::stability::Verdict;

/// Validates a spec against the service's particle limit, estimated without building it.
pub fn validate(state: &AppState, value: Value) -> Result<Spec, Problem> {
    let spec = Spec::from_value(value)?;
    state.config.jobs.limits.admit_estimate(spec.estimated_particles())?;
    Ok(spec)
}

/// A run to queue for a spec, answered from the store when the same spec already completed
/// at this code version, unless `rerun`.
pub async fn new_run(state: &AppState, spec: &Spec, rerun: bool) -> Result<NewRun, Problem> {
    let spec_hash = spec.canonical_hash();
    let cached = if rerun { None } else { state.store.find_cached(&spec_hash, VERSION).await?.map(|r| r.id) };
    Ok(NewRun {
        spec: spec.to_value(),
        spec_hash,
        scene: spec.scene.name().into(),
        engine: spec.run.engine,
        params: params::of(spec),
        cached,
    })
}

/// `?rerun=true` runs a spec again even when it already completed at this code version.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Rerun {
    /// Run again instead of answering from the store; default false.
    #[serde(default)]
    pub rerun: bool,
}

/// The answer to a submitted spec.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Submitted {
    /// The run.
    pub id: i64,
    /// Its state now (`queued`, `running`, `completed` …).
    pub state: String,
    /// The canonical hash of its normalised spec.
    pub spec_hash: String,
    /// Whether the answer is an earlier completed run of the same spec.
    pub cached: bool,
    /// Whether the pre-flight ran within the request (else its worker makes it).
    pub preflighted: bool,
}

/// Queues one spec: 201 {id, state, spec_hash, cached, preflighted}, or 200 with the earlier
/// run's id when the same spec already completed at this code version (`"cached": true`,
/// unless `?rerun=true`) or is queued or running now (`"cached": false`). A spec over the
/// pre-flight budget is queued without its pre-flight, which its worker makes.
#[utoipa::path(post, path = "/api/v1/experiments", tag = "runs", params(Rerun),
    request_body(content = crate::spec::Spec, content_type = "application/json"),
    responses(
        (status = 201, description = "Queued", body = Submitted),
        (status = 200, description = "The same spec's earlier run (completed, queued or running)", body = Submitted),
    ))]
pub async fn submit(State(state): State<AppState>, Query(q): Query<Rerun>, body: Bytes) -> Result<Response, Problem> {
    let spec = validate(&state, parse(&body)?)?;
    let preflighted = state.config.preflight.fits(spec.estimated_particles());
    let spec = if preflighted { preflight(&state, spec).await?.0 } else { spec };
    let run = new_run(&state, &spec, q.rerun).await?;
    if let Some(id) = run.cached {
        let state = state.store.run(id).await?.map_or_else(|| "completed".into(), |r| r.state);
        let body = Submitted { id, state, spec_hash: run.spec_hash, cached: true, preflighted };
        return Ok((StatusCode::OK, Json(body)).into_response());
    }
    let (id, state, new) = state.store.insert_run(&run, VERSION).await?;
    let body = Submitted { id, state, spec_hash: run.spec_hash, cached: false, preflighted };
    let status = if new { StatusCode::CREATED } else { StatusCode::OK };
    Ok((status, Json(body)).into_response())
}

/// The pre-flight verdict of a spec; runs nothing.
#[utoipa::path(post, path = "/api/v1/check", tag = "runs",
    request_body(content = crate::spec::Spec, content_type = "application/json"),
    responses((status = 200, description = "The pre-flight verdict", body = Verdict)))]
pub async fn check(State(state): State<AppState>, body: Bytes) -> Result<Json<Verdict>, Problem> {
    let (_, verdict) = preflight(&state, validate(&state, parse(&body)?)?).await?;
    Ok(Json(verdict))
}
