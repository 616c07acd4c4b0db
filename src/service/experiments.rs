//! `POST /experiments` (one spec, de-duplicated by its canonical hash) and `POST /check` (the
//! pre-flight verdict alone).

use axum::body::Bytes;
use axum::extract::{Query, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};

use super::problem::Problem;
use super::AppState;
use rheolab::report::VERSION;
use rheolab::scene::run;
use rheolab::spec::Spec;
use rheolab::stability::Verdict;

/// Parses a JSON body.
pub fn parse(body: &Bytes) -> Result<Value, Problem> {
    serde_json::from_slice(body).map_err(|e| Problem::bad_json(&e))
}

/// Validates a spec and its pre-flight against the service's particle and step limits. The
/// pre-flight builds the system, so it runs on a blocking thread with a pool of its own.
pub async fn admit(state: &AppState, value: Value) -> Result<(Spec, Verdict), Problem> {
    let spec = Spec::from_value(value)?;
    let (spec, verdict) = tokio::task::spawn_blocking(move || {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(Problem::internal)?;
        let verdict = pool.install(|| run::check(&spec))?;
        Ok::<_, Problem>((spec, verdict))
    })
    .await
    .map_err(Problem::internal)??;
    let (max_particles, max_steps) = (state.config.max_particles, state.config.max_steps);
    if verdict.cost.particles > max_particles {
        let allowed = format!(
            "at most {max_particles} particles (pre-flight count); use a larger lattice.dl or a smaller geometry"
        );
        return Err(Problem::invalid("lattice.dl", verdict.cost.particles, allowed));
    }
    if verdict.cost.steps > max_steps {
        let allowed = format!("at most {max_steps} time steps (pre-flight count); use a shorter run");
        return Err(Problem::invalid("run.t_end", verdict.cost.steps, allowed));
    }
    Ok((spec, verdict))
}

#[derive(Deserialize)]
pub struct Rerun {
    #[serde(default)]
    rerun: bool,
}

/// Queues one spec: 201 {id, state, spec_hash}, or 200 with `"cached": true` when the same
/// spec already completed at this code version (unless `?rerun=true`).
pub async fn submit(State(state): State<AppState>, Query(q): Query<Rerun>, body: Bytes) -> Result<Response, Problem> {
    let (spec, _) = admit(&state, parse(&body)?).await?;
    let hash = spec.canonical_hash();
    if !q.rerun {
        if let Some(run) = state.store.find_cached(&hash, VERSION).await? {
            let body = json!({"id": run.id, "state": run.state, "spec_hash": hash, "cached": true});
            return Ok((StatusCode::OK, Json(body)).into_response());
        }
    }
    let id = state.store.insert_run(&spec.to_value(), &hash, spec.scene.name(), VERSION).await?;
    let body = json!({"id": id, "state": "queued", "spec_hash": hash, "cached": false});
    Ok((StatusCode::CREATED, Json(body)).into_response())
}

/// The pre-flight verdict of a spec; runs nothing.
pub async fn check(State(state): State<AppState>, body: Bytes) -> Result<Json<Verdict>, Problem> {
    let (_, verdict) = admit(&state, parse(&body)?).await?;
    Ok(Json(verdict))
}
