//! The REST service under `/api/v1` (see `api/openapi.yaml`): the router, its layers, the
//! token check on POSTs, `serve`, which opens the store, starts the workers and listens, and
//! `worker`, the workers alone on a shared database.

use std::net::SocketAddr;
use std::path::Path;
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{header, Method, StatusCode};
use axum::middleware::{self, Next};
use axum::response::Response;
use axum::routing::{get, post};
use axum::Router;
use tower_http::compression::CompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::services::ServeDir;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

mod csv;
mod experiments;
mod jobs;
mod limits;
mod params;
mod plots;
mod problem;
mod results;
mod runs;
mod store;
mod sweeps;

pub use jobs::Options as JobOptions;
pub use limits::Limits;
use problem::Problem;
use store::{Backend, Store};

/// Largest request body (bytes); larger gets 413.
const BODY_LIMIT: usize = 1 << 20;
/// Longest a request may take (SSE streams excepted).
const REQUEST_TIMEOUT: Duration = Duration::from_secs(30);

/// How the service runs.
pub struct Config {
    /// SQLite path, `sqlite:` URL or `postgres://` URL.
    pub db: String,
    pub addr: SocketAddr,
    /// The workers of this process (`workers` 0: a pure front end to a shared database).
    pub jobs: jobs::Options,
    /// Bearer token every POST must carry, if set.
    pub token: Option<String>,
    /// Most points a sweep may expand to.
    pub max_sweep: usize,
}

/// What the handlers share.
#[derive(Clone)]
pub struct AppState {
    pub store: Store,
    pub config: Arc<Config>,
    /// Workers running a simulation now.
    pub busy: Arc<AtomicUsize>,
}

/// Opens the store, starts the workers, and serves until interrupted. Prints `listening on
/// http://ADDR` on stdout once bound.
/// On SIGTERM or SIGINT (ctrl-c), stops the workers. SQLite keeps a crashed server's runs
/// for its next start; a shared database puts them back in the queue for any worker.
pub async fn serve(config: Config) -> anyhow::Result<()> {
    let store = Store::open(&config.db).await?;
    if store.backend() == Backend::Sqlite {
        // One machine: a run left running is a crashed server's.
        store.requeue_running().await?;
    }
    let busy = Arc::new(AtomicUsize::new(0));
    let workers = jobs::start(store.clone(), config.jobs.clone(), busy.clone())?;
    let listener = tokio::net::TcpListener::bind(config.addr).await?;
    let state = AppState { store, config: Arc::new(config), busy };
    let app = router(state, Path::new("web"));
    println!("listening on http://{}", listener.local_addr()?);
    axum::serve(listener, app).with_graceful_shutdown(shutdown_signal()).await?;
    workers.stop();
    workers.join().await;
    Ok(())
}

/// Runs workers on the database `db` until stopped (SIGTERM, SIGINT) or, with
/// `until_empty`, until nothing is left to claim. A stopped worker puts its run back in the
/// queue.
pub async fn worker(db: &str, options: jobs::Options) -> anyhow::Result<()> {
    let store = Store::open(db).await?;
    let workers = jobs::start(store, options.clone(), Arc::new(AtomicUsize::new(0)))?;
    println!(
        "worker on {}: {} worker(s) of {} thread(s), lease {} s",
        store::redact(db),
        options.workers,
        options.threads,
        options.lease.as_secs_f64()
    );
    let stop = workers.stopper();
    let signal = tokio::spawn(async move {
        shutdown_signal().await;
        tracing::info!("stopping");
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
    });
    workers.join().await;
    signal.abort();
    Ok(())
}

/// Resolves on SIGTERM (a batch system's or `kill`'s stop) or SIGINT (ctrl-c).
async fn shutdown_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = term.recv() => {}
                    _ = tokio::signal::ctrl_c() => {}
                }
            }
            Err(_) => {
                tokio::signal::ctrl_c().await.ok();
            }
        }
    }
    #[cfg(not(unix))]
    tokio::signal::ctrl_c().await.ok();
}

/// The whole application: the API under `/api/v1`, and `web/` at `/` if that folder exists.
pub fn router(state: AppState, web: &Path) -> Router {
    let api = Router::new()
        .route("/health", get(runs::health))
        .route("/experiments", post(experiments::submit))
        .route("/check", post(experiments::check))
        .route("/sweeps", post(sweeps::submit).get(sweeps::list))
        .route("/sweeps/{id}", get(sweeps::show))
        .route("/sweeps/{id}/moduli", get(results::sweep_moduli))
        .route("/sweeps/{id}/phase-map", get(sweeps::phase_map))
        .route("/runs", get(runs::list))
        .route("/runs/{id}", get(runs::show))
        .route("/runs/{id}/cancel", post(runs::cancel))
        .route("/runs/{id}/moduli", get(results::run_moduli))
        .route("/runs/{id}/profile", get(results::profile))
        .route("/runs/{id}/energy", get(results::energy))
        .route("/runs/{id}/plots", get(plots::run_names))
        .route("/runs/{id}/plots/{name}", get(plots::run_plot))
        .route("/sweeps/{id}/plots/{name}", get(plots::sweep_plot))
        .layer(CompressionLayer::new())
        .layer(TimeoutLayer::with_status_code(StatusCode::REQUEST_TIMEOUT, REQUEST_TIMEOUT))
        // The event stream lasts as long as its run: no timeout, no compression buffering.
        .route("/runs/{id}/events", get(runs::events))
        .fallback(not_found);
    let mut app = Router::new().nest("/api/v1", api);
    app = if web.is_dir() {
        app.fallback_service(ServeDir::new(web).fallback(axum::routing::any(not_found).with_state(())))
    } else {
        app.fallback(not_found)
    };
    app.layer(middleware::from_fn_with_state(state.clone(), authorize))
        .layer(DefaultBodyLimit::disable())
        .layer(RequestBodyLimitLayer::new(BODY_LIMIT))
        .layer(TraceLayer::new_for_http())
        .with_state(state)
}

async fn not_found() -> Problem {
    Problem::not_found("such resource")
}

/// With a token configured, every POST needs `Authorization: Bearer <token>`.
async fn authorize(State(state): State<AppState>, request: Request, next: Next) -> Result<Response, Problem> {
    if let (Some(token), &Method::POST) = (&state.config.token, request.method()) {
        let given = request.headers().get(header::AUTHORIZATION).and_then(|v| v.to_str().ok());
        if given.and_then(|v| v.strip_prefix("Bearer ")) != Some(token.as_str()) {
            return Err(Problem::new(
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "POST needs Authorization: Bearer <token>",
            ));
        }
    }
    Ok(next.run(request).await)
}

/// A path id, or 404.
fn id(text: &str) -> Result<i64, Problem> {
    text.parse().map_err(|_| Problem::not_found(&format!("resource with id {text:?}")))
}
