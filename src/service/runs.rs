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
use serde::Deserialize;
use serde_json::{json, Value};

use super::problem::{Problem, Query};
use super::store::{Cancel, DbState, RunFilter, RunRow, ENDED};
use super::{id, params, AppState};
use crate::report::VERSION;

/// How often the event stream looks at its run.
const EVENT_EVERY: Duration = Duration::from_millis(500);
/// Longest page of a list.
const MAX_LIMIT: i64 = 500;

/// The `limit` (1 to [`MAX_LIMIT`], default 50) and `offset` (≥ 0, default 0) of a list page.
pub fn page(limit: Option<i64>, offset: Option<i64>) -> Result<(i64, i64), Problem> {
    let limit = limit.unwrap_or(50);
    if !(1..=MAX_LIMIT).contains(&limit) {
        return Err(Problem::bad_query("limit", &limit.to_string(), &format!("an integer from 1 to {MAX_LIMIT}")));
    }
    let offset = offset.unwrap_or(0);
    if offset < 0 {
        return Err(Problem::bad_query("offset", &offset.to_string(), "an integer ≥ 0"));
    }
    Ok((limit, offset))
}

/// The database's state (`ok`, `locked`: its write lock held elsewhere, `unreachable`), queue
/// depth, workers busy; 503 unless the database is `ok`.
pub async fn health(State(state): State<AppState>) -> (StatusCode, Json<Value>) {
    let db = state.store.health().await;
    let queue_depth = state.store.queue_depth().await.ok();
    let ok = db == DbState::Ok;
    let body = json!({
        "status": if ok { "ok" } else { "degraded" },
        "db": ok,
        "database": db,
        "queue_depth": queue_depth,
        "workers": state.config.jobs.workers,
        "workers_busy": state.busy.load(Ordering::Relaxed),
        "threads_per_worker": state.config.jobs.threads,
        "version": VERSION,
    });
    (if ok { StatusCode::OK } else { StatusCode::SERVICE_UNAVAILABLE }, Json(body))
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
    let (limit, offset) = page(q.limit, q.offset)?;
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

/// Cancels a run: at once if queued, within a second if running; an ended run stays as it
/// is and the answer is 409.
pub async fn cancel(State(state): State<AppState>, Path(run): Path<String>) -> Result<Json<Value>, Problem> {
    let run_id = id(&run)?;
    match state.store.request_cancel(run_id).await? {
        Cancel::Requested(now) => Ok(Json(json!({"id": run_id, "state": now, "cancel_requested": true}))),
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
