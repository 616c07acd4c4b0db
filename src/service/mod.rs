//! The REST service under `/api/v1` (its contract: [`openapi`], served at `/api/v1/openapi.json`) and its workers: the router and
//! its layers, [`serve`], which opens the store, starts the workers and serves a bound
//! listener until a shutdown future resolves, and [`worker`], the workers alone on a shared
//! database.
//!
//! ```no_run
//! # async fn f() -> anyhow::Result<()> {
//! let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
//! let config = rheolab::service::Config::new("lab.db");
//! rheolab::service::serve(listener, config, rheolab::service::shutdown_signal()).await
//! # }
//! ```

use std::future::Future;
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use axum::extract::DefaultBodyLimit;
use axum::handler::Handler;
use axum::http::StatusCode;
use axum::middleware;
use axum::routing::{get, post};
use axum::Router;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

mod body;
mod calibrations;
mod csv;
mod datasets;
mod experiments;
mod fits;
mod flow_curve;
mod guard;
mod jobs;
mod limits;
mod listen;
pub mod openapi;
mod paper;
mod params;
mod plots;
mod preflight;
mod problem;
mod results;
mod runs;
mod shared;
mod spec_schema;
mod state;
mod store;
mod sweeps;
mod web;

pub use jobs::Options as JobOptions;
pub use limits::Limits;
pub use limits::{PreflightLimits, BODY_LIMIT, REQUEST_TIMEOUT};
pub use listen::ConnectionLimits;
use problem::Problem;
use state::AppState;
pub use state::Config;
use store::{Backend, Store};

/// Opens the store, starts the workers, and serves `listener` until `shutdown` resolves,
/// then stops the workers (a running run goes back to the queue). On SQLite, the server
/// holds the database's lock file, so that a second server on it refuses to start, and
/// puts runs a crashed server left running back in the queue; a shared database relies on
/// leases instead.
pub async fn serve(
    listener: tokio::net::TcpListener,
    config: Config,
    shutdown: impl Future<Output = ()>,
) -> anyhow::Result<()> {
    let store = Store::open(&config.db, true).await?;
    let sole = store.backend() == Backend::Sqlite;
    if sole {
        store.requeue_running().await?;
    }
    let busy = Arc::new(AtomicUsize::new(0));
    let workers = jobs::start(store.clone(), config.jobs.clone(), busy.clone())?;
    let local = listener.local_addr()?;
    let connections = config.connections;
    let preflights = Arc::new(tokio::sync::Semaphore::new(1));
    let state = AppState { store, config: Arc::new(config), local, busy, preflights };
    if sole {
        calibrations::resume(state.clone()).await?;
    }
    listen::run(listener, router(state), connections, shutdown).await?;
    workers.stop();
    workers.join().await;
    Ok(())
}

/// Runs workers on the database `db` until stopped (SIGTERM, SIGINT) or, with
/// `until_empty`, until nothing is left to claim. A stopped worker puts its run back in the
/// queue.
pub async fn worker(db: &str, options: jobs::Options) -> anyhow::Result<()> {
    let store = Store::open(db, false).await?;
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
pub async fn shutdown_signal() {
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

/// The whole application: the API under `/api/v1` and the embedded dashboard at `/`.
fn router(state: AppState) -> Router {
    // The write rules wrap the writing handlers themselves, so that a method a route lacks
    // gets the router's 405 and an unknown path its 404, whatever their headers.
    let write = || middleware::from_fn_with_state(state.clone(), guard::writes);
    // A dataset may also come as its CSV file (see `guard::csv_writes`).
    let csv_write = || middleware::from_fn_with_state(state.clone(), guard::csv_writes);
    let api = Router::new()
        .route("/health", get(runs::health))
        .route("/openapi.json", get(openapi::document))
        .route("/paper", get(paper::cases))
        .route("/experiments", post(experiments::submit.layer(write())))
        .route("/check", post(experiments::check.layer(write())))
        .route("/sweeps", post(sweeps::submit.layer(write())).get(sweeps::list))
        .route("/sweeps/{id}", get(sweeps::show))
        .route("/sweeps/{id}/cancel", post(sweeps::cancel.layer(write())))
        .route("/sweeps/{id}/moduli", get(results::sweep_moduli).layer(middleware::from_fn(known_format)))
        .route("/sweeps/{id}/flow-curve", get(flow_curve::flow_curve).layer(middleware::from_fn(known_format)))
        .route("/sweeps/{id}/phase-map", get(sweeps::phase_map))
        .route("/sweeps/{id}/fit", get(fits::sweep_fit))
        .route("/datasets", post(datasets::create.layer(csv_write())).get(datasets::list))
        .route("/datasets/{id}", get(datasets::show))
        .route("/calibrations", post(calibrations::submit.layer(write())).get(calibrations::list))
        .route("/calibrations/{id}", get(calibrations::show))
        .route("/calibrations/{id}/cancel", post(calibrations::cancel.layer(write())))
        .route("/runs", get(runs::list))
        .route("/runs/{id}", get(runs::show))
        .route("/runs/{id}/cancel", post(runs::cancel.layer(write())))
        .route("/runs/{id}/moduli", get(results::run_moduli).layer(middleware::from_fn(known_format)))
        .route("/runs/{id}/summary", get(results::summary))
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
    Router::new()
        .nest("/api/v1", api)
        .fallback(web::file)
        .layer(middleware::from_fn_with_state(state.clone(), guard::guard))
        .layer(DefaultBodyLimit::disable())
        .layer(RequestBodyLimitLayer::new(BODY_LIMIT))
        .layer(CatchPanicLayer::custom(problem::panicked))
        // Every error answer, the body limit's and the timeout's included, as problem+json.
        .layer(middleware::from_fn(problem::as_problems))
        .layer(middleware::from_fn(web::security_headers))
        .layer(TraceLayer::new_for_http())
        .with_state(state)
}

async fn not_found() -> Problem {
    Problem::not_found("such resource")
}

/// Refuses a table's `format` query parameter unless it is `json` or `csv` (given once), so
/// that `format=xml` is not answered as JSON.
async fn known_format(request: axum::extract::Request, next: middleware::Next) -> axum::response::Response {
    use axum::response::IntoResponse;
    let formats: Vec<&str> = request
        .uri()
        .query()
        .into_iter()
        .flat_map(|q| q.split('&'))
        .filter_map(|pair| pair.strip_prefix("format="))
        .collect();
    match formats[..] {
        [] | ["json" | "csv"] => next.run(request).await,
        [one] => Problem::bad_query("format", one, "json or csv").into_response(),
        _ => Problem::bad_query("format", &formats.join(","), "json or csv, given once").into_response(),
    }
}
