//! `POST /sweeps` (a base spec and axes, expanded to queued runs), `GET /sweeps/{id}` and
//! `GET /sweeps/{id}/phase-map`.

use std::collections::BTreeMap;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::body::parse;
use super::experiments::Rerun;
use super::problem::{Problem, Query};
#[cfg(doc)]
use super::shared::PREFLIGHT_BUDGET;
use super::shared::{page, queue, runs_of, Page, SweepCreated};
use super::state::{id, AppState};
use super::store::{now_ms, RunRow, StateCount, SweepLabel, ENDED};

/// Expands and queues a sweep: 201 {id, runs: [ids], cached, preflighted}. Every point is
/// validated; points within the pre-flight memory budget are pre-flighted in order until
/// [`PREFLIGHT_BUDGET`]; points whose spec already completed at this code version take that
/// run's results (unless `?rerun=true`).
#[utoipa::path(post, path = "/api/v1/sweeps", tag = "sweeps", params(Rerun),
    request_body(content = crate::sweep::RawSweep, content_type = "application/json"),
    responses(
        (status = 201, description = "Queued", body = SweepCreated),
        (status = 200, description = "The same sweep, submitted before and still queued or running", body = SweepCreated),
    ))]
pub async fn submit(
    State(state): State<AppState>,
    Query(q): Query<Rerun>,
    body: Bytes,
) -> Result<(StatusCode, Json<SweepCreated>), Problem> {
    let (created, new) = queue(&state, parse(&body)?, q.rerun).await?;
    Ok((if new { StatusCode::CREATED } else { StatusCode::OK }, Json(created)))
}

/// A sweep in a list.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Summary {
    /// The sweep.
    pub id: i64,
    /// When it was submitted (ms since the Unix epoch).
    pub created_ms: i64,
    /// Its name, as submitted; null without one.
    pub name: Option<String>,
    /// Its free-text note, as submitted; null without one.
    pub note: Option<String>,
    /// How far G′ may leave its plateau inside the linear region (–, a fraction) in its
    /// amplitude-sweep analysis (the moduli figure's linear limit): as submitted, else 0.05.
    pub lve_tolerance: f64,
    /// `queued`, `running`, or `completed` once every run ended.
    pub state: &'static str,
    /// How many runs it has.
    pub runs: i64,
    /// Its runs by state.
    pub counts: BTreeMap<String, i64>,
    /// Fraction done (0 to 1).
    pub progress: f64,
    /// Time left (s) at the pace so far: the time since its first run started times the
    /// fraction left over the fraction done; null before any progress and once it ended.
    pub eta_s: Option<f64>,
}

/// A sweep: its summary, base spec and axes.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Sweep {
    #[serde(flatten)]
    pub summary: Summary,
    /// The base spec, normalised.
    #[schema(value_type = super::spec_schema::StoredSpec)]
    pub base: Value,
    /// The axes as submitted.
    pub axes: Value,
}

/// A sweep's summary: its state, run count, counts by state, progress and ETA, from its runs
/// by state at `now_ms` (ms since the Unix epoch).
fn summary(id: i64, created_ms: i64, label: SweepLabel, counts: &[StateCount], now_ms: i64) -> Summary {
    let ended_state = |c: &StateCount| ENDED.contains(&c.state.as_str());
    let total: i64 = counts.iter().map(|c| c.runs).sum();
    let ended: i64 = counts.iter().filter(|c| ended_state(c)).map(|c| c.runs).sum();
    let done: f64 = counts.iter().map(|c| if ended_state(c) { c.runs as f64 } else { c.progress }).sum();
    let running = counts.iter().any(|c| c.state == "running");
    let progress = if total == 0 { 1.0 } else { done / total as f64 };
    let started_ms = counts.iter().filter_map(|c| c.started_ms).min();
    let eta_s = match started_ms {
        Some(start) if ended < total && progress > 0.0 => {
            Some((now_ms - start).max(0) as f64 / 1e3 * (1.0 - progress) / progress)
        }
        _ => None,
    };
    let sweep_state = if ended == total {
        "completed"
    } else if running || ended > 0 {
        "running"
    } else {
        "queued"
    };
    Summary {
        id,
        created_ms,
        name: label.name,
        note: label.note,
        lve_tolerance: label.lve_tolerance.unwrap_or(crate::analysis::sweep::LINEAR_TOLERANCE),
        state: sweep_state,
        runs: total,
        counts: counts.iter().map(|c| (c.state.clone(), c.runs)).collect(),
        progress,
        eta_s,
    }
}

/// A sweep: its summary (see [`summary`]), base and axes.
#[utoipa::path(get, path = "/api/v1/sweeps/{id}", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id")),
    responses((status = 200, description = "The sweep", body = Sweep)))]
pub async fn show(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<Sweep>, Problem> {
    let sweep_id = id(&sweep)?;
    let (base, axes, created_ms, label) =
        state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    let summary = summary(sweep_id, created_ms, label, &state.store.sweep_counts(sweep_id).await?, now_ms());
    Ok(Json(Sweep { summary, base, axes }))
}

/// The answer to a sweep's cancel.
#[derive(Serialize, utoipa::ToSchema)]
pub struct SweepCancel {
    /// The sweep.
    pub id: i64,
    /// How many of its runs were asked to cancel.
    pub cancel_requested: u64,
}

/// A page of sweeps, newest first.
#[derive(Serialize, utoipa::ToSchema)]
pub struct SweepPage {
    pub sweeps: Vec<Summary>,
    pub limit: i64,
    pub offset: i64,
}

/// Cancels every queued or running run of a sweep (see `POST /runs/{id}/cancel`): {id,
/// cancel_requested: how many runs were asked}; 409 if every run had ended.
#[utoipa::path(post, path = "/api/v1/sweeps/{id}/cancel", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id")),
    request_body(content = serde_json::Value, content_type = "application/json", description = "Any JSON, e.g. `{}`: it is not read, but a write must be JSON"),
    responses(
    (status = 200, description = "Cancel asked for", body = SweepCancel),
    (status = 409, description = "Every run already ended", body = super::problem::Body, content_type = "application/problem+json"),
))]
pub async fn cancel(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<SweepCancel>, Problem> {
    let sweep_id = id(&sweep)?;
    state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    let asked = state.store.cancel_sweep(sweep_id).await?;
    if asked == 0 {
        return Err(Problem::new(
            StatusCode::CONFLICT,
            "sweep-ended",
            format!("every run of sweep {sweep_id} already ended; there is nothing to cancel"),
        ));
    }
    Ok(Json(SweepCancel { id: sweep_id, cancel_requested: asked }))
}

/// The newest sweeps with their summaries, paginated (`limit` ≤ 500).
#[utoipa::path(get, path = "/api/v1/sweeps", tag = "sweeps", params(Page),
    responses((status = 200, description = "A page of sweeps", body = SweepPage)))]
pub async fn list(State(state): State<AppState>, Query(q): Query<Page>) -> Result<Json<SweepPage>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let sweeps = state
        .store
        .sweeps(limit, offset)
        .await?
        .into_iter()
        .map(|(id, created_ms, label, counts)| summary(id, created_ms, label, &counts, now_ms()))
        .collect();
    Ok(Json(SweepPage { sweeps, limit, offset }))
}

/// The axes and colour of a phase map.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct MapQuery {
    /// A dotted spec path (e.g. `fluid.eps_cs`), one of pi1, pi2, ga, mu, or a `result.` field.
    x: String,
    /// A dotted spec path, one of pi1, pi2, ga, mu, or a `result.` field.
    y: String,
    /// `status` (the default), a result field (`regime`) or a dotted spec path (`fluid.eps_cs`).
    color: Option<String>,
}

/// A sweep's phase map.
#[derive(Serialize, utoipa::ToSchema)]
pub struct PhaseMap {
    pub sweep_id: i64,
    pub x: String,
    pub y: String,
    pub color: String,
    pub points: Vec<MapPointBody>,
}

/// One run of a phase map: its x, y and colour (JSON values in the units of what they name;
/// null where the run has none) and state.
#[derive(Serialize, utoipa::ToSchema)]
pub struct MapPointBody {
    pub run_id: i64,
    pub x: Value,
    pub y: Value,
    pub color: Value,
    pub state: String,
}

/// The prefixes of a colour that names a spec path (`fluid.eps_cs`: Figure 29's series)
/// rather than a result field.
const SPEC_PARTS: [&str; 5] = ["fluid.", "lattice.", "geometry.", "drive.", "run."];

/// The dimensionless groups a map axis may name.
const GROUPS: [&str; 4] = ["pi1", "pi2", "ga", "mu"];

/// The value at a dotted path of JSON.
fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

/// What a map axis may name.
pub const MAP_AXES: &str =
    "a dotted spec path (e.g. fluid.eps_cs), one of pi1, pi2, ga, mu, or a result field (e.g. result.bingham.yield_stress)";

/// An axis value of a run: a group or a `result.` field from its report, or a dotted path of
/// its spec.
fn axis(run: &RunRow, path: &str) -> Value {
    let found = if GROUPS.contains(&path) {
        run.report.as_ref().and_then(|r| at(r, &format!("groups.{path}")))
    } else if path.starts_with("result.") {
        run.report.as_ref().and_then(|r| at(r, path))
    } else {
        at(&run.spec, path)
    };
    found.cloned().unwrap_or(Value::Null)
}

/// The points of a sweep's phase map: x and y are dotted spec paths (`fluid.eps_cs`), groups
/// (`pi1`, `pi2`, `ga`, `mu`) or result fields (`result.bingham.yield_stress`: the paper's
/// Figure 29 draws τ0 against π1); color is `status`, a result field (`regime`) or a dotted
/// spec path (`fluid.eps_cs`). Each is
/// (run, x, y, colour) as JSON values (null where a run has none).
pub fn map_points(runs: &[RunRow], x: &str, y: &str, color: &str) -> Result<Vec<(i64, Value, Value, Value)>, Problem> {
    for (name, path) in [("x", x), ("y", y)] {
        if path.is_empty() {
            return Err(Problem::bad_query(name, path, MAP_AXES));
        }
        // A result field may be absent from every run so far (none finished, or none with a
        // Bingham fit): it is known by its prefix, not by the reports.
        let known =
            GROUPS.contains(&path) || path.starts_with("result.") || runs.iter().any(|r| at(&r.spec, path).is_some());
        if !known && !runs.is_empty() {
            return Err(Problem::invalid(name, path, MAP_AXES));
        }
    }
    Ok(runs
        .iter()
        .map(|r| {
            let c = match color {
                "status" => Value::from(r.state.clone()),
                path if SPEC_PARTS.iter().any(|part| path.starts_with(part)) => axis(r, path),
                field => r
                    .report
                    .as_ref()
                    .and_then(|rep| at(rep, &format!("result.{field}")))
                    .cloned()
                    .unwrap_or(Value::Null),
            };
            (r.id, axis(r, x), axis(r, y), c)
        })
        .collect())
}

/// Points {run_id, x, y, color, state} of a sweep (see [`map_points`]; color defaults to
/// `status`).
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/phase-map", tag = "sweeps", params(("id" = i64, Path, description = "The sweep's id"), MapQuery),
    responses((status = 200, description = "The points", body = PhaseMap)))]
pub async fn phase_map(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<MapQuery>,
) -> Result<Json<PhaseMap>, Problem> {
    let (sweep_id, runs) = runs_of(&state, &sweep).await?;
    let color = q.color.unwrap_or_else(|| "status".into());
    let points = map_points(&runs, &q.x, &q.y, &color)?
        .into_iter()
        .zip(&runs)
        .map(|((run_id, x, y, color), r)| MapPointBody { run_id, x, y, color, state: r.state.clone() })
        .collect();
    Ok(Json(PhaseMap { sweep_id, x: q.x, y: q.y, color, points }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(state: &str, runs: i64, progress: f64, started_ms: Option<i64>) -> StateCount {
        StateCount { state: state.into(), runs, progress, started_ms }
    }

    #[test]
    fn a_sweep_s_eta_is_its_pace_so_far_and_null_before_and_after() {
        let label = SweepLabel::default;
        // One of four runs done and a second half done, 10 s after the first started: 1.5 of
        // 4 runs in 10 s leaves 2.5 runs, 16.7 s at that pace.
        let counts =
            [count("completed", 1, 1.0, Some(0)), count("running", 1, 0.5, Some(5_000)), count("queued", 2, 0.0, None)];
        let s = summary(1, 0, label(), &counts, 10_000);
        assert_eq!((s.state, s.progress), ("running", 1.5 / 4.0));
        let eta = s.eta_s.unwrap();
        assert!((eta - 10.0 * 2.5 / 1.5).abs() < 1e-12, "{eta}");
        // Queued, nothing started: no pace yet.
        assert_eq!(summary(1, 0, label(), &[count("queued", 4, 0.0, None)], 10_000).eta_s, None);
        // Ended: nothing left.
        let ended = [count("completed", 3, 3.0, Some(0)), count("failed", 1, 0.2, Some(0))];
        assert_eq!(summary(1, 0, label(), &ended, 10_000).eta_s, None);
    }
}
