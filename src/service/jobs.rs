//! Workers: each claims runs from the store and runs them, one at a time, on its own rayon
//! pool inside a blocking thread (a run's passes keep all of its pool's threads, so runs do not
//! share one). Every half second a heartbeat writes progress and ETA, renews the run's lease
//! and reads the cancel flag back. The same loop serves `rheolab serve` and `rheolab worker`,
//! on one machine or many.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio::task::JoinHandle;

use super::limits::Limits;
use super::store::{Outcome, Store, Tables};
use crate::lammps::engine::Lammps;
use crate::report::{Report, Status};
use crate::scene::run::{self, Control};
use crate::spec::{Engine, Spec, SpecErrors};
use crate::stability::Verdict;

/// How often a running run's heartbeat is written (progress, lease, cancel flag): the latency
/// of a cancellation, and the granularity of a lease.
const PROGRESS_EVERY: Duration = Duration::from_millis(500);
/// How long an idle worker waits before looking at the queue again.
const IDLE: Duration = Duration::from_millis(200);

/// What workers are given.
#[derive(Clone, Debug)]
pub struct Options {
    /// Workers, each running one simulation at a time.
    pub workers: usize,
    /// Rayon threads per simulation.
    pub threads: usize,
    /// The cores the workers share. A run of fewer than
    /// [`SERIAL_BELOW`](crate::model::parallel::SERIAL_BELOW) particles (estimated from its
    /// spec) runs on one thread and takes one core; a larger run takes `threads` of them
    /// (at most all). So a sweep of small points runs its points side by side, one core each,
    /// and a large point waits for the cores and has them to itself.
    pub cores: usize,
    /// How long a run stays a worker's without a heartbeat; after that another worker takes it.
    pub lease: Duration,
    /// Stop once nothing is claimable (no queued run, no lapsed lease), instead of waiting.
    pub until_empty: bool,
    /// Largest run taken: a run over it (a sweep point not pre-flighted at submission) fails
    /// with the reason before it starts.
    pub limits: Limits,
    /// The engine of every run taken (`rheolab worker --engine`). A worker on rheolab's engine
    /// never claims a run whose spec asks for `run.engine = lammps` (it waits for a LAMMPS
    /// worker); a LAMMPS worker claims those first, then the others, and runs all on LAMMPS.
    pub engine: Engine,
    /// The LAMMPS to run on (`--lammps`, `--mpi`); `None`: [`Lammps::installed`], one process.
    pub lammps: Option<Lammps>,
}

impl Options {
    /// The LAMMPS this worker's runs go to, `None` for rheolab's engine; an error when it runs
    /// LAMMPS and there is none.
    fn lammps(&self) -> Result<Option<Lammps>, String> {
        if self.engine != Engine::Lammps {
            return Ok(None);
        }
        self.lammps.clone().or_else(|| Lammps::installed().map(|lmp| Lammps::new(lmp, ""))).map(Some).ok_or_else(|| {
            "engine lammps: this worker has no LAMMPS (start it with --lammps PATH, or install \
             ~/.cache/rheolab-lammps/lmp with tools/lammps-venv.sh)"
                .to_string()
        })
    }
}

/// The cores of `cores` a run of about `particles` takes when large runs use `threads`.
fn cores_taken(particles: f64, threads: usize, cores: usize) -> usize {
    if particles < crate::model::parallel::SERIAL_BELOW as f64 {
        1
    } else {
        threads.clamp(1, cores.max(1))
    }
}

/// Started workers.
pub struct Workers {
    stop: Arc<AtomicBool>,
    tasks: Vec<JoinHandle<()>>,
}

impl Workers {
    /// Asks every worker to stop: a running simulation is interrupted and its run goes back to
    /// the queue.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// A handle that asks the workers to stop, for a signal handler.
    pub fn stopper(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// Waits until every worker has ended (stopped, or found nothing left with `until_empty`).
    pub async fn join(self) {
        for task in self.tasks {
            if let Err(e) = task.await {
                tracing::error!("a worker ended abnormally: {e}");
            }
        }
    }
}

/// One worker's share.
struct Worker {
    store: Store,
    pool: Arc<rayon::ThreadPool>,
    /// Its name in leases: `host:pid:index:nonce`, unique across machines and restarts.
    owner: String,
    options: Options,
    stop: Arc<AtomicBool>,
    busy: Arc<AtomicUsize>,
    /// [`Options::cores`], one permit a core.
    cores: Arc<Semaphore>,
}

/// This machine's name, for lease owners.
fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// Starts the workers; `busy` counts those running a run.
pub fn start(store: Store, options: Options, busy: Arc<AtomicUsize>) -> anyhow::Result<Workers> {
    // A worker that cannot start its engine fails itself, before it claims anything.
    if let Some(lammps) = options.lammps().map_err(anyhow::Error::msg)? {
        lammps.probe().map_err(anyhow::Error::msg)?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    let prefix = format!("{}:{}", hostname(), std::process::id());
    let nonce: u32 = rand::random();
    let cores = Arc::new(Semaphore::new(options.cores.max(1)));
    let mut tasks = Vec::with_capacity(options.workers);
    for k in 0..options.workers {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads)
            .thread_name(move |t| format!("worker{k}-rayon{t}"))
            .build()?;
        let worker = Worker {
            store: store.clone(),
            pool: Arc::new(pool),
            owner: format!("{prefix}:{k}:{nonce:08x}"),
            options: options.clone(),
            stop: stop.clone(),
            busy: busy.clone(),
            cores: cores.clone(),
        };
        tasks.push(tokio::spawn(Arc::new(worker).work()));
    }
    Ok(Workers { stop, tasks })
}

impl Worker {
    fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    async fn work(self: Arc<Self>) {
        while !self.stopping() {
            match self.store.claim(&self.owner, self.options.lease, self.options.engine).await {
                Ok(Some(claimed)) => {
                    self.busy.fetch_add(1, Ordering::Relaxed);
                    let id = claimed.id;
                    tracing::info!(run = id, attempt = claimed.attempts, owner = %self.owner, "claimed");
                    if let Err(e) = self.execute(claimed.id, claimed.spec, claimed.cancel_requested).await {
                        tracing::error!(run = id, "could not store the run's end: {e}");
                    }
                    self.busy.fetch_sub(1, Ordering::Relaxed);
                }
                // A claim can miss a run another claimer was taking: ask again before leaving.
                Ok(None)
                    if self.options.until_empty && matches!(self.store.claimable(self.options.engine).await, Ok(0)) =>
                {
                    tracing::info!(owner = %self.owner, "nothing left to claim");
                    return;
                }
                Ok(None) => tokio::time::sleep(IDLE).await,
                Err(e) => {
                    tracing::warn!("claiming a run: {e}");
                    tokio::time::sleep(IDLE).await;
                }
            }
        }
    }

    /// Ends a run this worker holds, logging a result dropped because the run was taken over.
    async fn finish(&self, id: i64, outcome: Outcome<'_>) -> sqlx::Result<()> {
        let state = outcome.state.to_string();
        if self.store.finish(id, &self.owner, outcome).await? {
            tracing::info!(run = id, state, "ended");
        } else {
            tracing::warn!(run = id, state, "result dropped: the run is no longer this worker's (its lease lapsed)");
        }
        Ok(())
    }

    /// Runs one claimed run to its end and stores the outcome, or gives it back to the queue
    /// if the worker is stopping.
    async fn execute(&self, id: i64, spec: Value, cancel_requested: bool) -> sqlx::Result<()> {
        let spec = match Spec::from_value(spec) {
            Ok(s) => s,
            Err(e) => return self.finish(id, failed(&e.to_string())).await,
        };
        let lammps = match self.options.lammps() {
            Ok(l) => l,
            Err(e) => return self.finish(id, failed(&e)).await,
        };
        let (cores, asked_waiting) = self.take_cores(id, &spec).await;
        let cancel_requested = cancel_requested || asked_waiting;
        let cancel = Arc::new(AtomicBool::new(cancel_requested));
        let step = Arc::new(AtomicU64::new(0));
        let steps = Arc::new(AtomicU64::new(0));
        let task = {
            let (cancel, step, steps) = (cancel.clone(), step.clone(), steps.clone());
            let (pool, limits) = (self.pool.clone(), self.options.limits);
            tokio::task::spawn_blocking(move || {
                let progress = |s: u64, n: u64| {
                    step.store(s, Ordering::Relaxed);
                    steps.store(n, Ordering::Relaxed);
                };
                let admit = |verdict: &Verdict| limits.admit(verdict);
                let control = Control { progress: &progress, cancel: &cancel, snapshot: None, admit: Some(&admit) };
                let report: Result<Report, SpecErrors> = pool.install(|| match &lammps {
                    Some(l) => l.run(&spec, control),
                    None => run::run(&spec, control),
                });
                (spec, report)
            })
        };
        let started = Instant::now();
        // Whether the store asked this run to stop (cancelled, or taken over), as opposed to
        // this worker stopping.
        let mut asked = cancel_requested;
        tokio::pin!(task);
        let joined = loop {
            tokio::select! {
                joined = &mut task => break joined,
                _ = tokio::time::sleep(PROGRESS_EVERY) => {
                    if self.stopping() {
                        cancel.store(true, Ordering::Relaxed);
                    }
                    let (s, n) = (step.load(Ordering::Relaxed), steps.load(Ordering::Relaxed));
                    let fraction = if n == 0 { 0.0 } else { s as f64 / n as f64 };
                    let eta = (fraction > 0.0).then(|| started.elapsed().as_secs_f64() * (1.0 - fraction) / fraction);
                    match self.store.set_progress(id, &self.owner, self.options.lease, fraction, eta).await {
                        Ok(true) => {
                            asked = true;
                            cancel.store(true, Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        // The run goes on; its end is written when it comes.
                        Err(e) => tracing::warn!(run = id, "writing progress: {e}"),
                    }
                }
            }
        };
        drop(cores);
        let error = match joined {
            Ok((_, Ok(report))) if !asked && self.stopping() && report.status == Status::Cancelled => {
                let held = self.store.release(id, &self.owner).await?;
                tracing::info!(run = id, held, "stopping: the run goes back to the queue");
                return Ok(());
            }
            Ok((_, Ok(report))) => return self.store_report(id, &report).await,
            Ok((_, Err(e))) => e.to_string(),
            Err(e) => format!("the simulation panicked: {e}"),
        };
        self.finish(id, failed(&error)).await
    }

    /// Waits for the cores a run of `spec` takes ([`Options::cores`]), keeping the run's
    /// lease alive meanwhile; also says whether the store asked the run to stop while it
    /// waited (it then starts, sees the request and ends at once).
    async fn take_cores(&self, id: i64, spec: &Spec) -> (OwnedSemaphorePermit, bool) {
        let needed = cores_taken(spec.estimated_particles(), self.options.threads, self.options.cores);
        let mut asked = false;
        let take = self.cores.clone().acquire_many_owned(needed as u32);
        tokio::pin!(take);
        loop {
            tokio::select! {
                permit = &mut take => return (permit.expect("the core semaphore is never closed"), asked),
                _ = tokio::time::sleep(PROGRESS_EVERY) => {
                    match self.store.set_progress(id, &self.owner, self.options.lease, 0.0, None).await {
                        Ok(true) => asked = true,
                        Ok(false) => {}
                        Err(e) => tracing::warn!(run = id, "writing progress while waiting for cores: {e}"),
                    }
                }
            }
        }
    }

    async fn store_report(&self, id: i64, report: &Report) -> sqlx::Result<()> {
        let state = match report.status {
            Status::Completed => "completed",
            Status::Unstable => "unstable",
            Status::Failed => "failed",
            Status::Cancelled => "cancelled",
        };
        let json = serde_json::to_value(report).unwrap_or(Value::Null);
        let verdict = serde_json::to_value(&report.stability).unwrap_or(Value::Null);
        let results =
            if report.status == Status::Cancelled { Tables::default() } else { report.result.readout().tables() };
        let outcome = Outcome {
            state,
            report: Some(&json),
            verdict: Some(&verdict),
            error: report.error.as_deref(),
            wall_time_s: Some(report.wall_time_s),
            results,
        };
        self.finish(id, outcome).await
    }
}

fn failed(error: &str) -> Outcome<'_> {
    Outcome {
        state: "failed",
        report: None,
        verdict: None,
        error: Some(error),
        wall_time_s: None,
        results: Tables::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::cores_taken;

    #[test]
    fn small_runs_take_one_core_and_large_ones_their_threads_at_most_all() {
        assert_eq!(cores_taken(288.0, 2, 2), 1);
        assert_eq!(cores_taken(2047.0, 8, 8), 1);
        assert_eq!(cores_taken(32_000.0, 2, 2), 2);
        assert_eq!(cores_taken(32_000.0, 4, 2), 2);
        assert_eq!(cores_taken(32_000.0, 1, 2), 1);
    }
}
