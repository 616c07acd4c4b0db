//! Measured sweeps as named datasets: `POST /datasets` (a CSV as a `text/csv` body with
//! `?name=`, or JSON `{name, csv}`), `GET /datasets`, `GET /datasets/{id}`.

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::Json;
use serde::{Deserialize, Serialize};

use super::body::parse;
use super::problem::{Problem, Query};
use super::shared::{page, points_of, Page};
use super::state::AppState;
use crate::analysis::measured::{self, Measured};

/// CSV files parsed at once (each on a blocking thread): a file of the most lines allowed
/// takes some tens of milliseconds, and two keep a core free on a small machine.
static PARSES: tokio::sync::Semaphore = tokio::sync::Semaphore::const_new(2);

/// Longest dataset name (characters).
const MAX_NAME: usize = 200;

/// The name of a CSV upload.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Name {
    /// The dataset's name (1 to 200 characters), for a `text/csv` body; a JSON body carries it.
    name: Option<String>,
}

/// A dataset as JSON: its name and the CSV text.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Upload {
    /// 1 to 200 characters.
    pub name: String,
    /// The measured sweep as CSV (see `POST /datasets`).
    pub csv: String,
}

/// The answer to an import.
#[derive(Serialize, utoipa::ToSchema)]
pub struct DatasetCreated {
    pub id: i64,
    pub name: String,
    /// Points read.
    pub points: usize,
}

/// A dataset in a list.
#[derive(Serialize, utoipa::ToSchema)]
pub struct DatasetSummary {
    pub id: i64,
    pub name: String,
    /// When it was imported (ms since the Unix epoch).
    pub created_ms: i64,
    /// How many points it has.
    pub points: i64,
}

/// A page of datasets, newest first.
#[derive(Serialize, utoipa::ToSchema)]
pub struct DatasetPage {
    pub datasets: Vec<DatasetSummary>,
    pub limit: i64,
    pub offset: i64,
}

/// A dataset with its points.
#[derive(Serialize, utoipa::ToSchema)]
pub struct Dataset {
    pub id: i64,
    pub name: String,
    /// When it was imported (ms since the Unix epoch).
    pub created_ms: i64,
    /// Its points in file order.
    pub points: Vec<Measured>,
}

fn valid_name(name: &str) -> Result<(), Problem> {
    let n = name.chars().count();
    if name.trim().is_empty() || n > MAX_NAME {
        return Err(Problem::invalid("name", name, format!("1 to {MAX_NAME} characters, not all blank")));
    }
    Ok(())
}

/// Imports a measured frequency or amplitude sweep: rheolab's own moduli CSV, a bare
/// `omega (rad/s),G' (Pa),G'' (Pa)` table, or a TA TRIOS or Anton Paar RheoCompass export
/// (tabs, semicolons or commas; units in the header or in a row under it; ω in rad/s or f in
/// Hz, strain in % or as a fraction, moduli in Pa, kPa or MPa). A bad file is a 422 naming
/// the row and column.
#[utoipa::path(post, path = "/api/v1/datasets", tag = "datasets", params(Name),
    request_body(description = "The CSV as `text/csv` (with `?name=`), or JSON `{name, csv}`", content(
        (String = "text/csv"), (Upload = "application/json"))),
    responses((status = 201, description = "Imported", body = DatasetCreated)))]
pub async fn create(
    State(state): State<AppState>,
    Query(q): Query<Name>,
    headers: HeaderMap,
    body: Bytes,
) -> Result<(StatusCode, Json<DatasetCreated>), Problem> {
    let kind = headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
    let is_csv = kind.split(';').next().unwrap_or("").trim().eq_ignore_ascii_case("text/csv");
    let (name, text) = if is_csv {
        let name = q
            .name
            .ok_or_else(|| Problem::invalid("name", "(none)", "a ?name= of 1 to 200 characters with a CSV body"))?;
        let text = String::from_utf8(body.to_vec())
            .map_err(|e| Problem::invalid("csv", format!("byte {}", e.utf8_error().valid_up_to()), "UTF-8 text"))?;
        (name, text)
    } else {
        let upload: Upload = serde_json::from_value(parse(&body)?).map_err(|e| {
            Problem::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-dataset",
                format!("the body: {e}; allowed: {{name, csv}}"),
            )
        })?;
        if let Some(name) = q.name {
            return Err(Problem::invalid("name", name, "no ?name= with a JSON body (the body carries the name)"));
        }
        (upload.name, upload.csv)
    };
    valid_name(&name)?;
    // Off the async threads, a bounded number at a time: thirty uploads at once then queue
    // here instead of holding the runtime (and /health) for seconds.
    let parsed = {
        let _turn = PARSES.acquire().await.map_err(Problem::internal)?;
        tokio::task::spawn_blocking(move || measured::parse(&text)).await.map_err(Problem::internal)?
    };
    let points = parsed.map_err(|e| {
        let mut p = Problem::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid-csv", e.to_string());
        p.0.field = Some(match (&e.line, &e.column) {
            (Some(l), Some(c)) => format!("csv row {l}, column {c}"),
            (Some(l), None) => format!("csv row {l}"),
            _ => "csv".into(),
        });
        p
    })?;
    let id = state.store.insert_dataset(&name, &points).await?;
    Ok((StatusCode::CREATED, Json(DatasetCreated { id, name, points: points.len() })))
}

/// The datasets, newest first, paginated (`limit` ≤ 500).
#[utoipa::path(get, path = "/api/v1/datasets", tag = "datasets", params(Page),
    responses((status = 200, description = "A page of datasets", body = DatasetPage)))]
pub async fn list(State(state): State<AppState>, Query(q): Query<Page>) -> Result<Json<DatasetPage>, Problem> {
    let (limit, offset) = page(q.limit, q.offset)?;
    let datasets = state
        .store
        .datasets(limit, offset)
        .await?
        .into_iter()
        .map(|d| DatasetSummary { id: d.id, name: d.name, created_ms: d.created_ms, points: d.points })
        .collect();
    Ok(Json(DatasetPage { datasets, limit, offset }))
}

/// A dataset with its points.
#[utoipa::path(get, path = "/api/v1/datasets/{id}", tag = "datasets", params(("id" = i64, Path, description = "The dataset's id")),
    responses((status = 200, description = "The dataset", body = Dataset)))]
pub async fn show(State(state): State<AppState>, Path(dataset): Path<String>) -> Result<Json<Dataset>, Problem> {
    let (id, name, created_ms, points) = points_of(&state, &dataset).await?;
    Ok(Json(Dataset { id, name, created_ms, points }))
}
