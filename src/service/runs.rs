//! `GET /runs`, `GET /runs/{id}`, `POST /runs/{id}/cancel`, `GET /runs/{id}/events` (SSE) and
//! `GET /health`.

use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::extract::{Path, State};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::Json;
use futures_util::stream::{self, Stream};
use serde::Deserialize;
use serde_json::{json, Value};

use super::problem::{Problem, Query};
use super::store::{RunFilter, RunRow, ENDED};
use super::{id, params, AppState};
use rheolab::report::VERSION;

/// How often the event stream looks at its run.
const EVENT_EVERY: Duration = Duration::from_millis(500);
/// Longest page of `GET /runs`.
const MAX_LIMIT: i64 = 500;

/// Database reachable, queue depth, workers busy.
pub async fn health(State(state): State<AppState>) -> Json<Value> {
    let db = state.store.ping().await;
    let queue_depth = state.store.queue_depth().await.ok();
    Json(json!({
        "status": if db { "ok" } else { "degraded" },
        "db": db,
        "queue_depth": queue_depth,
        "workers": state.config.jobs.workers,
        "workers_busy": state.busy.load(Ordering::Relaxed),
        "threads_per_worker": state.config.jobs.threads,
        "version": VERSION,
    }))
}

#[derive(Deserialize)]
pub struct ListQuery {
    sweep: Option<i64>,
    scene: Option<String>,
    state: Option<String>,
    limit: Option<i64>,
    offset: Option<i64>,
}

/// Runs, newest first, filtered by sweep, scene, state and parameter ranges (`min.PATH`,
/// `max.PATH`: spec paths or groups, see `params`), paginated (`limit` ≤ 500).
pub async fn list(
    State(state): State<AppState>,
    Query(q): Query<ListQuery>,
    Query(all): Query<HashMap<String, String>>,
) -> Result<Json<Value>, Problem> {
    let limit = q.limit.unwrap_or(50);
    if !(1..=MAX_LIMIT).contains(&limit) {
        return Err(Problem::invalid("limit", limit, format!("1 to {MAX_LIMIT}")));
    }
    let offset = q.offset.unwrap_or(0).max(0);
    let ranges = params::ranges(&all)?;
    let filter = RunFilter { sweep: q.sweep, scene: q.scene, state: q.state, ranges, limit, offset };
    let runs = state.store.runs(&filter).await?;
    Ok(Json(json!({"runs": runs, "limit": limit, "offset": offset})))
}

async fn find(state: &AppState, text: &str) -> Result<RunRow, Problem> {
    state.store.run(id(text)?).await?.ok_or_else(|| Problem::not_found(&format!("run {text}")))
}

/// One run: state, progress, ETA, and its report once it ended.
pub async fn show(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<RunRow>, Problem> {
    Ok(Json(find(&state, &run).await?))
}

/// Cancels a run: at once if queued, within a second if running; an ended run stays as it is.
pub async fn cancel(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<Value>, Problem> {
    let run_id = id(&run)?;
    let now = state.store.request_cancel(run_id).await?.ok_or_else(|| Problem::not_found(&format!("run {run}")))?;
    Ok(Json(json!({"id": run_id, "state": now, "cancel_requested": true})))
}

/// Server-sent `progress` events {id, state, progress, eta_s} every half second until the run
/// ends, then one `end` event.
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
