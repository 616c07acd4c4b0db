//! `GET /runs`, `GET /runs/{id}`, `POST /runs/{id}/cancel`, `GET /runs/{id}/events` (SSE) and
//! `GET /health`.

use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::Json;
use futures_util::stream::{self, Stream};
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::params;
use super::problem::{Problem, Query};
use super::shared::page;
use super::state::{id, AppState};
use super::store::{Cancel, DbState, RunFilter, RunRow, ENDED};
use crate::report::VERSION;

/// How often the event stream looks at its run.
const EVENT_EVERY: Duration = Duration::from_millis(500);

/// What `/health` answers.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Health {
    /// `ok`, or `degraded` when the database is not `ok`.
    pub status: &'static str,
    /// Whether the database is `ok`.
    pub db: bool,
    /// The database's state.
    pub database: DbState,
    /// Runs queued (none when the database does not answer).
    pub queue_depth: Option<i64>,
    /// Workers of this process.
    pub workers: usize,
    /// Workers running a simulation now.
    pub workers_busy: usize,
    /// Threads of each worker's pool.
    pub threads_per_worker: usize,
    /// The code version.
    pub version: &'static str,
}

/// The database's state (`ok`, `locked`: its write lock held elsewhere, `unreachable`), queue
/// depth, workers busy; 503 unless the database is `ok`.
#[utoipa::path(get, path = "/api/v1/health", tag = "service", responses(
    (status = 200, description = "The database is ok", body = Health),
    (status = 503, description = "The database is locked or unreachable", body = Health),
))]
pub async fn health(State(state): State<AppState>) -> (StatusCode, Json<Health>) {
    let db = state.store.health().await;
    let queue_depth = state.store.queue_depth().await.ok();
    let ok = db == DbState::Ok;
    let body = Health {
        status: if ok { "ok" } else { "degraded" },
        db: ok,
        database: db,
        queue_depth,
        workers: state.config.jobs.workers,
        workers_busy: state.busy.load(Ordering::Relaxed),
        threads_per_worker: state.config.jobs.threads,
        version: VERSION,
    };
    (if ok { StatusCode::OK } else { StatusCode::SERVICE_UNAVAILABLE }, Json(body))
}

/// The filters and page of `GET /runs` (besides the `min.PATH` / `max.PATH` ranges).
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only the runs of this sweep.
    sweep: Option<i64>,
    /// Only runs of this scene.
    scene: Option<String>,
    /// Only runs in this state.
    state: Option<String>,
    /// Page length, 1 to 500; default 50.
    #[param(minimum = 1, maximum = 500)]
    limit: Option<i64>,
    /// Runs to skip, ≥ 0; default 0.
    #[param(minimum = 0)]
    offset: Option<i64>,
}

/// A page of runs, newest first.
#[derive(Serialize, utoipa::ToSchema)]
pub struct RunPage {
    pub runs: Vec<RunRow>,
    pub limit: i64,
    pub offset: i64,
}

/// The answer to a cancel.
#[derive(Serialize, utoipa::ToSchema)]
pub struct RunCancel {
    /// The run.
    pub id: i64,
    /// Its state now.
    pub state: String,
    /// Always true: the cancel was asked for.
    pub cancel_requested: bool,
}

/// Runs, newest first, filtered by sweep, scene, state and parameter ranges (`min.PATH`,
/// `max.PATH`: spec paths or groups, see `params`), paginated (`limit` ≤ 500).
#[utoipa::path(get, path = "/api/v1/runs", tag = "runs", params(ListQuery,
    ("min.PATH" = Option<f64>, Query, description = "Lowest value of a numeric spec path or group, e.g. `min.fluid.viscosity.mu` (its unit)"),
    ("max.PATH" = Option<f64>, Query, description = "Highest value of a numeric spec path or group (its unit)"),
), responses((status = 200, description = "A page of runs", body = RunPage)))]
pub async fn list(
    State(state): State<AppState>,
    Query(q): Query<ListQuery>,
    Query(all): Query<HashMap<String, String>>,
) -> Result<Json<RunPage>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let ranges = params::ranges(&all)?;
    let filter = RunFilter { sweep: q.sweep, scene: q.scene, state: q.state, ranges, limit, offset };
    let runs = state.store.runs(&filter).await?;
    Ok(Json(RunPage { runs, limit, offset }))
}

async fn find(state: &AppState, text: &str) -> Result<RunRow, Problem> {
    state.store.run(id(text)?).await?.ok_or_else(|| Problem::not_found(&format!("run {text}")))
}

/// One run: state, progress, ETA, and its report once it ended.
#[utoipa::path(get, path = "/api/v1/runs/{id}", tag = "runs", params(("id" = i64, Path, description = "The run's id")),
    responses((status = 200, description = "The run", body = RunRow)))]
pub async fn show(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<RunRow>, Problem> {
    Ok(Json(find(&state, &run).await?))
}

/// Cancels a run: at once if queued, within a second if running; an ended run stays as it
/// is and the answer is 409.
#[utoipa::path(post, path = "/api/v1/runs/{id}/cancel", tag = "runs", params(("id" = i64, Path, description = "The run's id")),
    request_body(content = serde_json::Value, content_type = "application/json", description = "Any JSON, e.g. `{}`: it is not read, but a write must be JSON"),
    responses(
    (status = 200, description = "Cancel asked for", body = RunCancel),
    (status = 409, description = "The run already ended", body = super::problem::Body, content_type = "application/problem+json"),
))]
pub async fn cancel(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<RunCancel>, Problem> {
    let run_id = id(&run)?;
    match state.store.request_cancel(run_id).await? {
        Cancel::Requested(now) => Ok(Json(RunCancel { id: run_id, state: now, cancel_requested: true })),
        Cancel::Ended(ended) => Err(Problem::new(
            StatusCode::CONFLICT,
            "run-ended",
            format!("run {run_id} already ended as {ended}; there is nothing to cancel"),
        )),
        Cancel::NotFound => Err(Problem::not_found(&format!("run {run}"))),
    }
}

/// Server-sent `progress` events {id, state, progress, eta_s} every half second until the run
/// ends, then one `end` event.
#[utoipa::path(get, path = "/api/v1/runs/{id}/events", tag = "runs", params(("id" = i64, Path, description = "The run's id")), responses(
    (status = 200, description = "Server-sent events: `progress` {id, state, progress (0 to 1), eta_s (s)} every half second, then one `end`", content_type = "text/event-stream", body = String),
))]
pub async fn events(
    State(state): State<AppState>,
    Path(run): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, Problem> {
    let first = find(&state, &run).await?;
    let run_id = first.id;
    let events = stream::unfold((state, Some(first), false), move |(state, row, done)| async move {
        if done {
            return None;
        }
        let row = match row {
            Some(r) => Some(r),
            None => {
                tokio::time::sleep(EVENT_EVERY).await;
                state.store.run(run_id).await.ok().flatten()
            }
        };
        let Some(row) = row else {
            return Some((Ok(Event::default().event("end").data("{}")), (state, None, true)));
        };
        let ended = ENDED.contains(&row.state.as_str());
        let data = json!({"id": row.id, "state": row.state, "progress": row.progress, "eta_s": row.eta_s});
        let event = Event::default().event(if ended { "end" } else { "progress" }).data(data.to_string());
        Some((Ok(event), (state, None, ended)))
    });
    Ok(Sse::new(events).keep_alive(KeepAlive::default()))
}
