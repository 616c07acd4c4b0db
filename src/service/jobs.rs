//! Workers: each claims queued runs from the store and runs them, one at a time, on its own
//! rayon pool inside a blocking thread (two simulations must never share a pool: the
//! neighbour pass broadcasts with a spin barrier). Progress and ETA go to the store every
//! half second; the cancel flag is read back at the same pace.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;

use super::limits::Limits;
use super::store::{EnergySample, Modulus, Outcome, ProfileBin, Results, Store};
use rheolab::analysis::oscillation;
use rheolab::report::{Report, Status};
use rheolab::scene::run::{self, Control};
use rheolab::spec::{Scene, Spec};

/// How often a running run's progress is written and its cancel flag read.
const PROGRESS_EVERY: Duration = Duration::from_millis(500);
/// How long an idle worker waits before looking at the queue again.
const IDLE: Duration = Duration::from_millis(200);

/// Starts `workers` workers of `threads` threads each; `busy` counts those running a run.
pub fn start(
    store: Store,
    workers: usize,
    threads: usize,
    limits: Limits,
    busy: Arc<AtomicUsize>,
) -> anyhow::Result<()> {
    for k in 0..workers {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(move |t| format!("worker{k}-rayon{t}"))
            .build()?;
        let (store, busy) = (store.clone(), busy.clone());
        tokio::spawn(work(store, Arc::new(pool), limits, busy));
    }
    Ok(())
}

async fn work(store: Store, pool: Arc<rayon::ThreadPool>, limits: Limits, busy: Arc<AtomicUsize>) {
    loop {
        match store.claim().await {
            Ok(Some(claimed)) => {
                busy.fetch_add(1, Ordering::Relaxed);
                let id = claimed.id;
                if let Err(e) = execute(&store, &pool, limits, id, claimed.spec).await {
                    tracing::error!(run = id, "could not store the run's end: {e}");
                }
                busy.fetch_sub(1, Ordering::Relaxed);
            }
            Ok(None) => tokio::time::sleep(IDLE).await,
            Err(e) => {
                tracing::warn!("claiming a run: {e}");
                tokio::time::sleep(IDLE).await;
            }
        }
    }
}

/// Runs one claimed run to its end and stores the outcome. A run over the service's limits
/// (a sweep point not pre-flighted at submission) fails with the reason, before it starts.
async fn execute(
    store: &Store,
    pool: &Arc<rayon::ThreadPool>,
    limits: Limits,
    id: i64,
    spec: Value,
) -> sqlx::Result<()> {
    let spec = match Spec::from_value(spec) {
        Ok(s) => s,
        Err(e) => return store.finish(id, failed(&e.to_string())).await,
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let step = Arc::new(AtomicU64::new(0));
    let steps = Arc::new(AtomicU64::new(0));
    let task = {
        let (pool, cancel, step, steps) = (pool.clone(), cancel.clone(), step.clone(), steps.clone());
        tokio::task::spawn_blocking(move || {
            let progress = |s: u64, n: u64| {
                step.store(s, Ordering::Relaxed);
                steps.store(n, Ordering::Relaxed);
            };
            let report = pool.install(|| {
                limits.admit(&run::check(&spec)?)?;
                run::run(&spec, Control { progress: &progress, cancel: &cancel, snapshot: None })
            });
            (spec, report)
        })
    };
    let started = Instant::now();
    tokio::pin!(task);
    let joined = loop {
        tokio::select! {
            joined = &mut task => break joined,
            _ = tokio::time::sleep(PROGRESS_EVERY) => {
                let (s, n) = (step.load(Ordering::Relaxed), steps.load(Ordering::Relaxed));
                let fraction = if n == 0 { 0.0 } else { s as f64 / n as f64 };
                let eta = (fraction > 0.0).then(|| started.elapsed().as_secs_f64() * (1.0 - fraction) / fraction);
                match store.set_progress(id, fraction, eta).await {
                    Ok(true) => cancel.store(true, Ordering::Relaxed),
                    Ok(false) => {}
                    // The run goes on; its end is written when it comes.
                    Err(e) => tracing::warn!(run = id, "writing progress: {e}"),
                }
            }
        }
    };
    let error = match joined {
        Ok((spec, Ok(report))) => return store_report(store, id, &spec, &report).await,
        Ok((_, Err(e))) => e.to_string(),
        Err(e) => format!("the simulation panicked: {e}"),
    };
    store.finish(id, failed(&error)).await
}

fn failed(error: &str) -> Outcome<'_> {
    Outcome {
        state: "failed",
        report: None,
        verdict: None,
        error: Some(error),
        wall_time_s: None,
        results: Results::default(),
    }
}

async fn store_report(store: &Store, id: i64, spec: &Spec, report: &Report) -> sqlx::Result<()> {
    let state = match report.status {
        Status::Completed => "completed",
        Status::Unstable => "unstable",
        Status::Failed => "failed",
        Status::Cancelled => "cancelled",
    };
    let json = serde_json::to_value(report).unwrap_or(Value::Null);
    let verdict = serde_json::to_value(&report.stability).unwrap_or(Value::Null);
    let results = if report.status == Status::Cancelled { Results::default() } else { results(spec, report) };
    let outcome = Outcome {
        state,
        report: Some(&json),
        verdict: Some(&verdict),
        error: report.error.as_deref(),
        wall_time_s: Some(report.wall_time_s),
        results,
    };
    store.finish(id, outcome).await
}

/// The typed rows of a report: the rheometer-table row of an oscillatory run (moduli corrected
/// for fluid inertia where the correction exists, else the apparent ones), a pipe's profile, a
/// collapse's energy series.
fn results(spec: &Spec, report: &Report) -> Results {
    let r = &report.result;
    let num = |v: &Value, key: &str| v.get(key).and_then(Value::as_f64);
    let mut out = Results::default();
    if let Scene::OscillatoryShear { drive, .. } = spec.scene {
        let (g1, g2, corrected) = report.table_moduli();
        let mut row = Modulus {
            run_id: 0,
            gamma0: drive.strain_amplitude,
            omega: drive.angular_frequency,
            g_storage: g1,
            g_loss: g2,
            i3_i1: num(r, "i3_i1"),
            clean: r.get("clean").and_then(Value::as_bool).unwrap_or(false),
            corrected,
            ..Modulus::default()
        };
        if let (Some(g1), Some(g2)) = (g1, g2) {
            let d = oscillation::derived(g1, g2, drive.angular_frequency);
            let finite = |x: f64| x.is_finite().then_some(x);
            row.tan_delta = finite(d.tan_delta);
            row.phase_angle_deg = finite(d.phase_angle_deg);
            row.g_complex_abs = finite(d.g_complex_abs);
            row.eta_complex_abs = finite(d.eta_complex_abs);
        }
        out.moduli.push(row);
    }
    for b in r.get("profile").and_then(Value::as_array).into_iter().flatten() {
        if let Some(radius) = num(b, "r") {
            let n = b.get("n").and_then(Value::as_i64).unwrap_or(0);
            out.profile.push(ProfileBin { r: radius, u: num(b, "u"), u_std: num(b, "u_std"), n });
        }
    }
    for e in r.get("energy").and_then(Value::as_array).into_iter().flatten() {
        if let Some(t) = num(e, "t") {
            out.energy.push(EnergySample {
                t,
                kinetic: num(e, "kinetic"),
                gravitational: num(e, "gravitational"),
                internal: num(e, "internal"),
                elastic: num(e, "elastic"),
                total: num(e, "total"),
            });
        }
    }
    out
}
