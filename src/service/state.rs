//! What every handler reads: the service's [`Config`], the [`AppState`] the handlers share, and
//! a path's [`id`].

use std::net::SocketAddr;
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;
use std::time::Duration;

use super::jobs;
use super::limits::{Limits, PreflightLimits};
use super::listen::ConnectionLimits;
use super::problem::Problem;
use super::store::Store;

/// How the service runs.
#[derive(Clone, Debug)]
pub struct Config {
    /// SQLite path, `sqlite:` URL or `postgres://` URL.
    pub db: String,
    /// The workers of this process (`workers` 0: a pure front end to a shared database).
    pub jobs: jobs::Options,
    /// Bearer token every write must carry, if set.
    pub token: Option<String>,
    /// Names besides its own address and `localhost` that a loopback server answers to in
    /// the `Host` header (a name or `name:port`).
    pub allowed_hosts: Vec<String>,
    /// Most points a sweep may expand to.
    pub max_sweep: usize,
    /// The pre-flight's memory and time budget within a request.
    pub preflight: PreflightLimits,
    /// Connections open at once and their header timeout.
    pub connections: ConnectionLimits,
}

impl Config {
    /// A service on the database `db` with one worker on every core, a 10 s lease, and the
    /// limits stated in docs/limits.md (`rheolab serve` replaces the workers by its own options:
    /// by default one per core).
    pub fn new(db: impl Into<String>) -> Config {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Config {
            db: db.into(),
            jobs: jobs::Options {
                workers: 1,
                threads: cores,
                cores,
                lease: Duration::from_secs(10),
                until_empty: false,
                limits: Limits::default(),
                engine: crate::spec::Engine::Rheolab,
                lammps: None,
            },
            token: None,
            allowed_hosts: Vec::new(),
            max_sweep: crate::sweep::MAX_POINTS,
            preflight: PreflightLimits::default(),
            connections: ConnectionLimits::default(),
        }
    }
}

/// What the handlers share.
#[derive(Clone)]
pub struct AppState {
    pub(super) store: Store,
    pub(super) config: Arc<Config>,
    /// The address the server listens on.
    pub(super) local: SocketAddr,
    /// Workers running a simulation now.
    pub(super) busy: Arc<AtomicUsize>,
    /// The pre-flight builds admitted at once (see [`preflight`]).
    pub(super) preflights: Arc<tokio::sync::Semaphore>,
}

/// A path id: decimal digits alone, as the store writes ids (no sign, so that `+1` is no
/// second name of run 1), or 404.
pub(super) fn id(text: &str) -> Result<i64, Problem> {
    let shown = || Problem::not_found(&format!("resource with id {text:?}"));
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(shown());
    }
    text.parse().map_err(|_| shown())
}
