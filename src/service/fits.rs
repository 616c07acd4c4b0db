//! Constitutive-model fits to a sweep's moduli: `GET /sweeps/{id}/fit?model=NAME`.

use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::Json;
use serde::Deserialize;

use super::problem::{Problem, Query};
use super::state::{id, AppState};
use super::store::Modulus;
use crate::analysis::fit::{self, Fit, Point};
use crate::analysis::models::{self, Model};

/// The model to fit.
#[derive(Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ModelQuery {
    /// maxwell, maxwell:N (N from 1 to 8), kelvin_voigt, zener, burgers or fractional_maxwell.
    #[param(pattern = "^(maxwell(:[1-8])?|kelvin_voigt|zener|burgers|fractional_maxwell)$")]
    model: String,
}

/// The model of a `model` query parameter, or a 400 naming it and the allowed names.
pub fn model(name: &str) -> Result<Model, Problem> {
    Model::parse(name).map_err(|_| Problem::bad_query("model", name, models::NAMES))
}

/// The clean rows of a rheometer table with both moduli, as fit points.
fn points(rows: &[Modulus]) -> Vec<Point> {
    rows.iter()
        .filter(|r| r.clean)
        .filter_map(|r| Some(Point { omega: r.omega, g_storage: r.g_storage?, g_loss: r.g_loss? }))
        .collect()
}

/// `model` fitted to the clean rows of a sweep's table; a fit that cannot be made is a 422.
pub async fn of_sweep(state: &AppState, sweep: i64, model: Model) -> Result<Fit, Problem> {
    let rows = state.store.moduli(None, Some(sweep)).await?;
    fit::fit(model, &points(&rows)).map_err(|e| Problem::new(StatusCode::UNPROCESSABLE_ENTITY, "fit-failed", e.0))
}

/// A model fitted to the clean rows of a sweep's rheometer table, G′ and G″ together in log
/// space: each parameter with its standard error, the RMS log residual, AIC and BIC.
#[utoipa::path(get, path = "/api/v1/sweeps/{id}/fit", tag = "results", params(("id" = i64, Path, description = "The sweep's id"), ModelQuery),
    responses((status = 200, description = "The fit", body = Fit)))]
pub async fn sweep_fit(
    State(state): State<AppState>,
    Path(sweep): Path<String>,
    Query(q): Query<ModelQuery>,
) -> Result<Json<Fit>, Problem> {
    let sweep_id = id(&sweep)?;
    state.store.sweep(sweep_id).await?.ok_or_else(|| Problem::not_found(&format!("sweep {sweep}")))?;
    Ok(Json(of_sweep(&state, sweep_id, model(&q.model)?).await?))
}
