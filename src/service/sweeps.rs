//! `POST /sweeps` (a base spec and axes, expanded to queued runs), `GET /sweeps/{id}` and
//! `GET /sweeps/{id}/phase-map`.

use std::collections::BTreeMap;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};

use super::body::parse;
use super::experiments::{new_run, validate, Rerun};
use super::preflight::preflight;
use super::problem::{Problem, Query};
use super::runs::page;
use super::store::{RunRow, ENDED};
use super::{id, AppState};
use crate::report::VERSION;
use crate::spec::Spec;
use crate::sweep;

/// Total estimated particles of the sweep points pre-flighted within the request (building
/// takes about 1.5 µs a particle, so this is about 3 s); the workers pre-flight the rest when
/// they claim them, and a point over the limits then fails with the same message.
const PREFLIGHT_BUDGET: f64 = 2e6;

/// Expands and queues a sweep: 201 {id, runs: [ids], cached, preflighted}. Every point is
/// validated; points within the pre-flight memory budget are pre-flighted in order until
/// [`PREFLIGHT_BUDGET`]; points whose spec already completed at this code version take that
/// run's results (unless `?rerun=true`).
pub async fn submit(
    State(state): State<AppState>,
    Query(q): Query<Rerun>,
    body: Bytes,
) -> Result<(StatusCode, Json<Value>), Problem> {
    let value = parse(&body)?;
    let axes = value.get("axes").cloned().unwrap_or(Value::Null);
    let points = sweep::expand(value.clone())?;
    // The base is stored as its normalised spec, so it must be one on its own.
    let base = value.get("base").cloned().unwrap_or(Value::Null);
    let base = Spec::from_value(base).map_err(|e| within("base", e.into()))?.to_value();
    let max = state.config.max_sweep;
    if points.len() > max {
        return Err(Problem::invalid("axes", points.len(), format!("a sweep may have at most {max} points")));
    }
    let at_point = |k: usize| move |p: Problem| within(&format!("point {k}:"), p);
    let specs = points
        .into_iter()
        .enumerate()
        .map(|(k, point)| validate(&state, point.spec.to_value()).map_err(at_point(k)))
        .collect::<Result<Vec<_>, _>>()?;
    let (mut runs, mut built, mut preflighted) = (Vec::with_capacity(specs.len()), 0.0, 0);
    for (k, spec) in specs.into_iter().enumerate() {
        let particles = spec.estimated_particles();
        let spec = if built + particles <= PREFLIGHT_BUDGET && state.config.preflight.fits(particles) {
            built += particles;
            preflighted += 1;
            preflight(&state, spec).await.map_err(at_point(k))?.0
        } else {
            spec
        };
        runs.push(new_run(&state, &spec, q.rerun).await?);
    }
    let cached = runs.iter().filter(|r| r.cached.is_some()).count();
    let (sweep_id, ids) = state.store.insert_sweep(&base, &axes, &runs, VERSION).await?;
    let body = json!({"id": sweep_id, "runs": ids, "cached": cached, "preflighted": preflighted});
    Ok((StatusCode::CREATED, Json(body)))
}

/// A problem of a part of the sweep request: its field prefixed with `part` (`base`,
/// `point 3:`).
fn within(part: &str, mut p: Problem) -> Problem {
    let sep = if part.ends_with(':') { " " } else { "." };
    p.0.field = p.0.field.take().map(|f| format!("{part}{sep}{f}"));
    for e in &mut p.0.errors {
        e.field = format!("{part}{sep}{}", e.field);
    }
    p
}

/// A sweep's id and runs (with reports), or 404.
pub async fn runs_of(state: &AppState, text: &str) -> Result<(i64, Vec<RunRow>), Problem> {
    let sweep_id = id(text)?;
    if state.store.sweep(sweep_id).await?.is_none() {
        return Err(Problem::not_found(&format!("sweep {text}")));
    }
    Ok((sweep_id, state.store.sweep_runs(sweep_id).await?))
}

/// A sweep's state (`completed` once every run ended), run count, counts by state and
/// progress (0 to 1), from its (state, count, summed progress) rows.
fn summary(counts: &[(String, i64, f64)]) -> Value {
    let total: i64 = counts.iter().map(|c| c.1).sum();
    let ended: i64 = counts.iter().filter(|c| ENDED.contains(&c.0.as_str())).map(|c| c.1).sum();
    let done: f64 = counts.iter().map(|c| if ENDED.contains(&c.0.as_str()) { c.1 as f64 } else { c.2 }).sum();
    let running = counts.iter().any(|c| c.0 == "running");
    let sweep_state = if ended == total {
        "completed"
    } else if running || ended > 0 {
        "running"
    } else {
        "queued"
    };
    let by_state: BTreeMap<&str, i64> = counts.iter().map(|c| (c.0.as_str(), c.1)).collect();
    json!({
        "state": sweep_state,
        "runs": total,
        "counts": by_state,
        "progress": if total == 0 { 1.0 } else { done / total as f64 },
    })
}

/// A sweep: its summary (see [`summary`]), base and axes.
pub async fn show(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<Value>, Problem> {
    let sweep_id = id(&sweep)?;
    let (base, axes, created_ms) =
        state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    let mut body = summary(&state.store.sweep_counts(sweep_id).await?);
    body["id"] = sweep_id.into();
    body["base"] = base;
    body["axes"] = axes;
    body["created_ms"] = created_ms.into();
    Ok(Json(body))
}

#[derive(Deserialize)]
pub struct Page {
    limit: Option<i64>,
    offset: Option<i64>,
}

/// Cancels every queued or running run of a sweep (see `POST /runs/{id}/cancel`): {id,
/// cancel_requested: how many runs were asked}; 409 if every run had ended.
pub async fn cancel(State(state): State<AppState>, Path(sweep): Path<String>) -> Result<Json<Value>, Problem> {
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
    Ok(Json(json!({"id": sweep_id, "cancel_requested": asked})))
}

/// The newest sweeps with their summaries, paginated (`limit` ≤ 500).
pub async fn list(State(state): State<AppState>, Query(q): Query<Page>) -> Result<Json<Value>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let sweeps: Vec<Value> = state
        .store
        .sweeps(limit, offset)
        .await?
        .into_iter()
        .map(|(id, created_ms, counts)| {
            let mut s = summary(&counts);
            s["id"] = id.into();
            s["created_ms"] = created_ms.into();
            s
        })
        .collect();
    Ok(Json(json!({"sweeps": sweeps, "limit": limit, "offset": offset})))
}

#[derive(Deserialize)]
pub struct MapQuery {
    x: String,
    y: String,
    color: Option<String>,
}

/// The dimensionless groups a map axis may name.
const GROUPS: [&str; 4] = ["pi1", "pi2", "ga", "mu"];

/// The value at a dotted path of JSON.
fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

/// An axis value of a run: a group from its report, or a dotted path of its spec.
fn axis(run: &RunRow, path: &str) -> Value {
    let found = if GROUPS.contains(&path) {
        run.report.as_ref().and_then(|r| at(r, &format!("groups.{path}")))
    } else {
        at(&run.spec, path)
    };
    found.cloned().unwrap_or(Value::Null)
}

/// The points of a sweep's phase map: x and y are dotted spec paths (`fluid.eps_cs`) or groups
/// (`pi1`, `pi2`, `ga`, `mu`); color is `status`, `regime` or a result field. Each is
/// (run, x, y, colour) as JSON values (null where a run has none).
pub fn map_points(runs: &[RunRow], x: &str, y: &str, color: &str) -> Result<Vec<(i64, Value, Value, Value)>, Problem> {
    for (name, path) in [("x", x), ("y", y)] {
        if path.is_empty() {
            return Err(Problem::bad_query(
                name,
                path,
                "a dotted spec path (e.g. fluid.eps_cs) or one of pi1, pi2, ga, mu",
            ));
        }
        let known = GROUPS.contains(&path) || runs.iter().any(|r| at(&r.spec, path).is_some());
        if !known && !runs.is_empty() {
            return Err(Problem::invalid(
                name,
                path,
                "a dotted spec path (e.g. fluid.eps_cs) or one of pi1, pi2, ga, mu",
            ));
        }
    }
    Ok(runs
        .iter()
        .map(|r| {
            let c = match color {
                "status" => Value::from(r.state.clone()),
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
pub async fn phase_map(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<MapQuery>,
) -> Result<Json<Value>, Problem> {
    let (sweep_id, runs) = runs_of(&state, &sweep).await?;
    let color = q.color.unwrap_or_else(|| "status".into());
    let points: Vec<Value> = map_points(&runs, &q.x, &q.y, &color)?
        .into_iter()
        .zip(&runs)
        .map(|((id, x, y, c), r)| json!({"run_id": id, "x": x, "y": y, "color": c, "state": r.state}))
        .collect();
    Ok(Json(json!({"sweep_id": sweep_id, "x": q.x, "y": q.y, "color": color, "points": points})))
}
