//! The store: the only place with SQL. SQLite (WAL, the embedded default) or PostgreSQL (a
//! lab's shared database), both through sqlx's `Any` driver so that every query is written
//! once; the schema is in `migrations/sqlite` and `migrations/postgres`. The SQL is portable:
//! `$n` placeholders, no backend-only functions, optional filters cast so their type is known,
//! and booleans read as `CAST(x AS INTEGER)` (the `Any` driver cannot decode SQLite's BOOLEAN
//! columns). Only the claim differs per backend (its locking).
//!
//! Leases: a worker claims a run with its owner name and an expiry, renews the expiry with
//! every progress write, and may end the run only while it still holds it. A run whose lease
//! lapsed (its worker died) is claimed again by any worker, attempts + 1.

use std::str::FromStr;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context};
use serde::Serialize;

use super::params::Range;
use serde_json::Value;
use sqlx::any::{AnyConnectOptions, AnyPoolOptions, AnyRow};
use sqlx::AnyPool;
use sqlx::{Connection, Row};

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

/// States a run ends in.
pub const ENDED: [&str; 4] = ["completed", "unstable", "failed", "cancelled"];

/// The database behind a store.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// One file on one machine (WAL journal).
    Sqlite,
    /// A server that many machines share.
    Postgres,
}

impl Backend {
    /// The backend of a `--db` value and the URL to connect to: a `postgres://` or
    /// `postgresql://` URL, a `sqlite:` URL, or else a SQLite file path (created if missing).
    pub fn parse(db: &str) -> anyhow::Result<(Backend, String)> {
        if db.starts_with("postgres://") || db.starts_with("postgresql://") {
            return Ok((Backend::Postgres, db.to_string()));
        }
        if db.is_empty() || (db.contains("://") && !db.starts_with("sqlite:")) {
            bail!(
                "--db {:?}: not a database this build knows; allowed: a SQLite file path, a sqlite: URL, \
                 or a postgres:// (postgresql://) URL",
                redact(db)
            );
        }
        let url = match db.strip_prefix("sqlite:") {
            Some(_) if db.contains("mode=") => db.to_string(),
            Some(_) => format!("{db}{}mode=rwc", if db.contains('?') { '&' } else { '?' }),
            // A path: escape what a URL would read as its query, fragment or an escape.
            None => format!("sqlite:{}?mode=rwc", db.replace('%', "%25").replace('?', "%3F").replace('#', "%23")),
        };
        Ok((Backend::Sqlite, url))
    }
}

/// A database URL without its password, for messages.
pub fn redact(db: &str) -> String {
    match (db.find("://"), db.rfind('@')) {
        (Some(scheme), Some(at)) if at > scheme => match db[scheme + 3..at].split_once(':') {
            Some((user, _)) => format!("{}{user}:***{}", &db[..scheme + 3], &db[at..]),
            None => db.to_string(),
        },
        _ => db.to_string(),
    }
}

/// Per SQLite connection: the WAL journal (readers do not block the writer), a 10 s wait
/// for the write lock before "database is locked" (a claim or a result write holds it for
/// milliseconds), foreign keys enforced.
const SQLITE_PRAGMAS: [&str; 3] =
    ["PRAGMA journal_mode = WAL", "PRAGMA busy_timeout = 10000", "PRAGMA foreign_keys = ON"];

/// A handle on the database.
#[derive(Clone)]
pub struct Store {
    pool: AnyPool,
    backend: Backend,
    /// The database's clock minus this machine's (ms), so that the leases of workers on many
    /// machines are read against one clock; 0 for SQLite (one machine).
    clock_offset_ms: i64,
}

/// A run as the API shows it.
#[derive(Clone, Debug, Serialize)]
pub struct RunRow {
    pub id: i64,
    pub sweep_id: Option<i64>,
    pub scene: String,
    pub spec_hash: String,
    pub state: String,
    /// Fraction done (0 to 1).
    pub progress: f64,
    /// Estimated time to the end (s).
    pub eta_s: Option<f64>,
    pub created_ms: i64,
    pub started_ms: Option<i64>,
    pub finished_ms: Option<i64>,
    pub wall_time_s: Option<f64>,
    pub version: String,
    pub error: Option<String>,
    pub cancel_requested: bool,
    pub attempts: i64,
    /// The run whose report and results this one took, when it was answered from the store.
    pub cached_from: Option<i64>,
    /// The normalised spec.
    pub spec: Value,
    /// The report, once the run ended with one.
    pub report: Option<Value>,
}

/// A sweep in a list: (id, created_ms, its runs by state as (state, count, summed progress)).
pub type SweepRow = (i64, i64, Vec<(String, i64, f64)>);

/// A run claimed by a worker.
pub struct Claimed {
    pub id: i64,
    pub spec: Value,
    /// Claims of this run so far, this one included.
    pub attempts: i64,
    /// Whether its cancellation was asked before this claim (a dead worker's run).
    pub cancel_requested: bool,
}

pub use rheolab::table::{EnergySample, Modulus, ProfileBin, Tables};

/// How a run ended.
pub struct Outcome<'a> {
    pub state: &'a str,
    pub report: Option<&'a Value>,
    pub verdict: Option<&'a Value>,
    pub error: Option<&'a str>,
    /// Wall time of the simulation (s).
    pub wall_time_s: Option<f64>,
    pub results: Tables,
}

/// Filters of the run list.
#[derive(Default)]
pub struct RunFilter {
    pub sweep: Option<i64>,
    pub scene: Option<String>,
    pub state: Option<String>,
    /// Parameter ranges the run must lie in.
    pub ranges: Vec<Range>,
    pub limit: i64,
    pub offset: i64,
}

/// A run to queue: its normalised spec, canonical hash, scene name and parameters; with
/// `cached`, a finished run of the same spec whose report and results it takes instead of
/// running.
pub struct NewRun {
    pub spec: Value,
    pub spec_hash: String,
    pub scene: String,
    pub params: Vec<(String, f64)>,
    pub cached: Option<i64>,
}

/// The columns of a run, for `concat!` into static SQL.
macro_rules! run_columns {
    () => {
        "id, sweep_id, scene, spec_hash, state, progress, eta_s, created_ms, started_ms, finished_ms, wall_time_s, \
         version, error, CAST(cancel_requested AS INTEGER) AS cancel_requested, attempts, cached_from, spec, report"
    };
}

/// The claim of the oldest queued run, or of a running run whose lease lapsed, with a lock
/// clause for the subquery.
macro_rules! claim_sql {
    ($lock:literal) => {
        concat!(
            "UPDATE runs SET state = 'running', started_ms = $1, attempts = attempts + 1, progress = 0, eta_s = NULL, \
             lease_owner = $2, lease_expires_ms = $3 \
             WHERE id = (SELECT id FROM runs WHERE state = 'queued' OR (state = 'running' AND lease_expires_ms < $4) \
             ORDER BY id LIMIT 1",
            $lock,
            ") RETURNING id, spec, attempts, CAST(cancel_requested AS INTEGER) AS cancel_requested"
        )
    };
}

/// A boolean read through `CAST(x AS INTEGER)`.
fn flag(row: &AnyRow, column: &str) -> bool {
    row.get::<i64, _>(column) != 0
}

fn run_row(row: &AnyRow, with_report: bool) -> RunRow {
    let json = |text: Option<String>| text.and_then(|t| serde_json::from_str(&t).ok());
    RunRow {
        id: row.get("id"),
        sweep_id: row.get("sweep_id"),
        scene: row.get("scene"),
        spec_hash: row.get("spec_hash"),
        state: row.get("state"),
        progress: row.get("progress"),
        eta_s: row.get("eta_s"),
        created_ms: row.get("created_ms"),
        started_ms: row.get("started_ms"),
        finished_ms: row.get("finished_ms"),
        wall_time_s: row.get("wall_time_s"),
        version: row.get("version"),
        error: row.get("error"),
        cancel_requested: flag(row, "cancel_requested"),
        attempts: row.get("attempts"),
        cached_from: row.get("cached_from"),
        spec: json(row.get("spec")).unwrap_or(Value::Null),
        report: if with_report { json(row.get("report")) } else { None },
    }
}

impl Store {
    /// Opens the database of a `--db` value (see [`Backend::parse`]; a SQLite file is created
    /// if missing) and migrates it.
    pub async fn open(db: &str) -> anyhow::Result<Store> {
        sqlx::any::install_default_drivers();
        let (backend, url) = Backend::parse(db)?;
        let options = AnyConnectOptions::from_str(&url).with_context(|| format!("--db {:?}", redact(db)))?;
        let pool = AnyPoolOptions::new()
            .max_connections(8)
            .after_connect(move |conn, _| {
                Box::pin(async move {
                    if backend == Backend::Sqlite {
                        for pragma in SQLITE_PRAGMAS {
                            sqlx::query(pragma).execute(&mut *conn).await?;
                        }
                    }
                    Ok(())
                })
            })
            .connect_with(options)
            .await
            .with_context(|| format!("opening the database {:?}", redact(db)))?;
        // Several processes may start on a fresh database at once: the migrator locks it.
        let mut clock_offset_ms = 0;
        match backend {
            Backend::Sqlite => sqlx::migrate!("./migrations/sqlite").run(&pool).await?,
            Backend::Postgres => {
                sqlx::migrate!("./migrations/postgres").run(&pool).await?;
                let before = now_ms();
                let row = sqlx::query("SELECT CAST(EXTRACT(EPOCH FROM clock_timestamp()) * 1000 AS BIGINT) AS ms")
                    .fetch_one(&pool)
                    .await?;
                clock_offset_ms = row.get::<i64, _>("ms") - (before + now_ms()) / 2;
            }
        }
        Ok(Store { pool, backend, clock_offset_ms })
    }

    /// The database's backend.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// Now on the database's clock (ms since the Unix epoch), for leases.
    fn lease_now(&self) -> i64 {
        now_ms() + self.clock_offset_ms
    }

    /// Puts every run left `running` back in the queue (or ends it as cancelled, if that was
    /// asked). For a SQLite server at start: one machine, so a running run is a crashed one.
    /// Shared databases rely on leases instead.
    pub async fn requeue_running(&self) -> sqlx::Result<u64> {
        let done = sqlx::query(
            "UPDATE runs SET progress = 0, eta_s = NULL, lease_owner = NULL, lease_expires_ms = NULL, \
             state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END WHERE state = 'running'",
        )
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Whether the database answers.
    pub async fn ping(&self) -> bool {
        sqlx::query("SELECT 1").execute(&self.pool).await.is_ok()
    }

    /// Queues one run outside a sweep; returns its id.
    pub async fn insert_run(&self, run: &NewRun, version: &str) -> sqlx::Result<i64> {
        let mut tx = self.pool.begin().await?;
        let id = insert(&mut tx, None, run, version).await?;
        tx.commit().await?;
        Ok(id)
    }

    /// Stores a sweep and its runs in one transaction: (sweep id, run ids).
    pub async fn insert_sweep(
        &self,
        base: &Value,
        axes: &Value,
        runs: &[NewRun],
        version: &str,
    ) -> sqlx::Result<(i64, Vec<i64>)> {
        let mut tx = self.pool.begin().await?;
        let row = sqlx::query("INSERT INTO sweeps (base, axes, created_ms) VALUES ($1, $2, $3) RETURNING id")
            .bind(base.to_string())
            .bind(axes.to_string())
            .bind(now_ms())
            .fetch_one(&mut *tx)
            .await?;
        let sweep: i64 = row.get("id");
        let mut ids = Vec::with_capacity(runs.len());
        for run in runs {
            ids.push(insert(&mut tx, Some(sweep), run, version).await?);
        }
        tx.commit().await?;
        Ok((sweep, ids))
    }

    /// A completed or unstable run of the same spec at the same code version.
    pub async fn find_cached(&self, spec_hash: &str, version: &str) -> sqlx::Result<Option<RunRow>> {
        let sql = concat!(
            "SELECT ",
            run_columns!(),
            " FROM runs WHERE spec_hash = $1 AND version = $2 AND state IN ('completed', 'unstable') ORDER BY id LIMIT 1"
        );
        let row = sqlx::query(sql).bind(spec_hash).bind(version).fetch_optional(&self.pool).await?;
        Ok(row.map(|r| run_row(&r, false)))
    }

    /// Claims, for the worker `owner`, the oldest queued run or a running run whose lease
    /// lapsed, holding it for `lease`. SQLite has one writer: `BEGIN IMMEDIATE` takes the
    /// write lock first, so claimers queue up instead of failing to upgrade a read lock.
    /// PostgreSQL locks the chosen row and skips rows other claimers hold.
    pub async fn claim(&self, owner: &str, lease: Duration) -> sqlx::Result<Option<Claimed>> {
        let (begin, sql) = match self.backend {
            Backend::Sqlite => ("BEGIN IMMEDIATE", claim_sql!("")),
            Backend::Postgres => ("BEGIN", claim_sql!(" FOR UPDATE SKIP LOCKED")),
        };
        let mut conn = self.pool.acquire().await?;
        let mut tx = conn.begin_with(begin).await?;
        let now = self.lease_now();
        let row = sqlx::query(sql)
            .bind(now_ms())
            .bind(owner)
            .bind(now + lease.as_millis() as i64)
            .bind(now)
            .fetch_optional(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(row.map(|r| {
            let spec: String = r.get("spec");
            Claimed {
                id: r.get("id"),
                spec: serde_json::from_str(&spec).unwrap_or(Value::Null),
                attempts: r.get("attempts"),
                cancel_requested: flag(&r, "cancel_requested"),
            }
        }))
    }

    /// The heartbeat of a run `owner` holds: writes its progress (0 to 1) and ETA (s) and
    /// renews the lease for `lease`. Returns whether the run should stop: cancellation was
    /// requested, or the run is no longer this worker's (its lease lapsed and another took it).
    pub async fn set_progress(
        &self,
        id: i64,
        owner: &str,
        lease: Duration,
        progress: f64,
        eta_s: Option<f64>,
    ) -> sqlx::Result<bool> {
        let row = sqlx::query(
            "UPDATE runs SET progress = $1, eta_s = $2, lease_expires_ms = $3 \
             WHERE id = $4 AND state = 'running' AND lease_owner = $5 \
             RETURNING CAST(cancel_requested AS INTEGER) AS cancel_requested",
        )
        .bind(progress)
        .bind(eta_s)
        .bind(self.lease_now() + lease.as_millis() as i64)
        .bind(id)
        .bind(owner)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.is_none_or(|r| flag(&r, "cancel_requested")))
    }

    /// Gives a run `owner` holds back to the queue (a worker stopping mid-run), or ends it as
    /// cancelled if that was asked. Returns whether the run was still this worker's.
    pub async fn release(&self, id: i64, owner: &str) -> sqlx::Result<bool> {
        let done = sqlx::query(
            "UPDATE runs SET progress = 0, eta_s = NULL, lease_owner = NULL, lease_expires_ms = NULL, \
             finished_ms = CASE WHEN cancel_requested THEN $1 ELSE NULL END, \
             state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END \
             WHERE id = $2 AND state = 'running' AND lease_owner = $3",
        )
        .bind(now_ms())
        .bind(id)
        .bind(owner)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Ends a run `owner` holds and writes its typed results, in one transaction. Returns
    /// false, writing nothing, if the run is no longer running under this worker's lease (it
    /// was taken over): a run never ends twice.
    pub async fn finish(&self, id: i64, owner: &str, outcome: Outcome<'_>) -> sqlx::Result<bool> {
        let mut tx = self.pool.begin().await?;
        let progress = if outcome.state == "completed" || outcome.state == "unstable" { 1.0 } else { 0.0 };
        let done = sqlx::query(
            "UPDATE runs SET state = $1, report = $2, verdict = $3, error = $4, wall_time_s = $5, finished_ms = $6, \
             eta_s = NULL, progress = CASE WHEN $7 > progress THEN $7 ELSE progress END, \
             lease_owner = NULL, lease_expires_ms = NULL \
             WHERE id = $8 AND state = 'running' AND lease_owner = $9",
        )
        .bind(outcome.state)
        .bind(outcome.report.map(Value::to_string))
        .bind(outcome.verdict.map(Value::to_string))
        .bind(outcome.error)
        .bind(outcome.wall_time_s)
        .bind(now_ms())
        .bind(progress)
        .bind(id)
        .bind(owner)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            tx.rollback().await?;
            return Ok(false);
        }
        for m in &outcome.results.moduli {
            sqlx::query(
                "INSERT INTO moduli (run_id, gamma0, omega, g_storage, g_loss, tan_delta, phase_angle_deg, \
                 g_complex_abs, eta_complex_abs, i3_i1, clean, corrected) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12)",
            )
            .bind(id)
            .bind(m.gamma0)
            .bind(m.omega)
            .bind(m.g_storage)
            .bind(m.g_loss)
            .bind(m.tan_delta)
            .bind(m.phase_angle_deg)
            .bind(m.g_complex_abs)
            .bind(m.eta_complex_abs)
            .bind(m.i3_i1)
            .bind(m.clean)
            .bind(m.corrected)
            .execute(&mut *tx)
            .await?;
        }
        for b in &outcome.results.profile {
            sqlx::query("INSERT INTO profile (run_id, r, u, u_std, n) VALUES ($1, $2, $3, $4, $5)")
                .bind(id)
                .bind(b.r)
                .bind(b.u)
                .bind(b.u_std)
                .bind(b.n)
                .execute(&mut *tx)
                .await?;
        }
        for e in &outcome.results.energy {
            sqlx::query(
                "INSERT INTO energy (run_id, t, kinetic, gravitational, internal, elastic, total) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7)",
            )
            .bind(id)
            .bind(e.t)
            .bind(e.kinetic)
            .bind(e.gravitational)
            .bind(e.internal)
            .bind(e.elastic)
            .bind(e.total)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(true)
    }

    /// Requests cancellation: a queued run is cancelled at once, a running one when its worker
    /// sees the flag. Returns the run's state after the request, `None` for an unknown id.
    pub async fn request_cancel(&self, id: i64) -> sqlx::Result<Option<String>> {
        let row = sqlx::query(
            "UPDATE runs SET cancel_requested = TRUE, \
             finished_ms = CASE WHEN state = 'queued' THEN $1 ELSE finished_ms END, \
             error = CASE WHEN state = 'queued' THEN 'cancelled before it started' ELSE error END, \
             state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END \
             WHERE id = $2 RETURNING state",
        )
        .bind(now_ms())
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.map(|r| r.get("state")))
    }

    /// One run, with its report.
    pub async fn run(&self, id: i64) -> sqlx::Result<Option<RunRow>> {
        let sql = concat!("SELECT ", run_columns!(), " FROM runs WHERE id = $1");
        let row = sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?;
        Ok(row.map(|r| run_row(&r, true)))
    }

    /// Runs by filter, newest first, without their reports.
    pub async fn runs(&self, f: &RunFilter) -> sqlx::Result<Vec<RunRow>> {
        let mut sql = concat!(
            "SELECT ",
            run_columns!(),
            " FROM runs WHERE (CAST($1 AS BIGINT) IS NULL OR sweep_id = $1) \
             AND (CAST($2 AS TEXT) IS NULL OR scene = $2) AND (CAST($3 AS TEXT) IS NULL OR state = $3)"
        )
        .to_string();
        // One sub-select per range, its three placeholders numbered after the fixed ones.
        for k in 0..f.ranges.len() {
            let p = 4 + 3 * k;
            sql += &format!(
                " AND id IN (SELECT run_id FROM run_params WHERE path = ${p} \
                 AND (CAST(${} AS DOUBLE PRECISION) IS NULL OR value >= ${0}) \
                 AND (CAST(${} AS DOUBLE PRECISION) IS NULL OR value <= ${1}))",
                p + 1,
                p + 2
            );
        }
        let p = 4 + 3 * f.ranges.len();
        sql += &format!(" ORDER BY id DESC LIMIT ${p} OFFSET ${}", p + 1);
        // Safe: only placeholders are formatted in; every value is bound.
        let mut query =
            sqlx::query(sqlx::AssertSqlSafe(sql)).bind(f.sweep).bind(f.scene.as_deref()).bind(f.state.as_deref());
        for r in &f.ranges {
            query = query.bind(r.path.as_str()).bind(r.min).bind(r.max);
        }
        let rows = query.bind(f.limit).bind(f.offset).fetch_all(&self.pool).await?;
        Ok(rows.iter().map(|r| run_row(r, false)).collect())
    }

    /// Every run of a sweep in submission order, with reports.
    pub async fn sweep_runs(&self, sweep: i64) -> sqlx::Result<Vec<RunRow>> {
        let sql = concat!("SELECT ", run_columns!(), " FROM runs WHERE sweep_id = $1 ORDER BY id");
        let rows = sqlx::query(sql).bind(sweep).fetch_all(&self.pool).await?;
        Ok(rows.iter().map(|r| run_row(r, true)).collect())
    }

    /// A sweep's base and axes.
    pub async fn sweep(&self, id: i64) -> sqlx::Result<Option<(Value, Value, i64)>> {
        let row = sqlx::query("SELECT base, axes, created_ms FROM sweeps WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|r| {
            let parse = |s: String| serde_json::from_str(&s).unwrap_or(Value::Null);
            (parse(r.get("base")), parse(r.get("axes")), r.get("created_ms"))
        }))
    }

    /// The newest sweeps, newest first.
    pub async fn sweeps(&self, limit: i64, offset: i64) -> sqlx::Result<Vec<SweepRow>> {
        let rows = sqlx::query(
            "SELECT s.id AS id, s.created_ms AS created_ms, r.state AS state, COUNT(r.id) AS n, SUM(r.progress) AS p \
             FROM sweeps s LEFT JOIN runs r ON r.sweep_id = s.id \
             WHERE s.id IN (SELECT id FROM sweeps ORDER BY id DESC LIMIT $1 OFFSET $2) \
             GROUP BY s.id, s.created_ms, r.state ORDER BY s.id DESC",
        )
        .bind(limit)
        .bind(offset)
        .fetch_all(&self.pool)
        .await?;
        let mut out: Vec<SweepRow> = Vec::new();
        for r in &rows {
            let id: i64 = r.get("id");
            if out.last().is_none_or(|s| s.0 != id) {
                out.push((id, r.get("created_ms"), Vec::new()));
            }
            if let Some(state) = r.get::<Option<String>, _>("state") {
                let p = r.get::<Option<f64>, _>("p").unwrap_or(0.0);
                out.last_mut().expect("pushed above").2.push((state, r.get("n"), p));
            }
        }
        Ok(out)
    }

    /// Per state of a sweep's runs: (state, count, summed progress).
    pub async fn sweep_counts(&self, id: i64) -> sqlx::Result<Vec<(String, i64, f64)>> {
        let rows =
            sqlx::query("SELECT state, COUNT(*) AS n, SUM(progress) AS p FROM runs WHERE sweep_id = $1 GROUP BY state")
                .bind(id)
                .fetch_all(&self.pool)
                .await?;
        Ok(rows.iter().map(|r| (r.get("state"), r.get("n"), r.get::<Option<f64>, _>("p").unwrap_or(0.0))).collect())
    }

    /// Rheometer-table rows of one run or of a whole sweep, in run order.
    pub async fn moduli(&self, run: Option<i64>, sweep: Option<i64>) -> sqlx::Result<Vec<Modulus>> {
        let rows = sqlx::query(
            "SELECT m.run_id, m.gamma0, m.omega, m.g_storage, m.g_loss, m.tan_delta, m.phase_angle_deg, \
             m.g_complex_abs, m.eta_complex_abs, m.i3_i1, CAST(m.clean AS INTEGER) AS clean, \
             CAST(m.corrected AS INTEGER) AS corrected FROM moduli m JOIN runs r ON r.id = m.run_id \
             WHERE (CAST($1 AS BIGINT) IS NULL OR m.run_id = $1) AND (CAST($2 AS BIGINT) IS NULL OR r.sweep_id = $2) \
             ORDER BY m.run_id",
        )
        .bind(run)
        .bind(sweep)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| Modulus {
                run_id: r.get("run_id"),
                gamma0: r.get("gamma0"),
                omega: r.get("omega"),
                g_storage: r.get("g_storage"),
                g_loss: r.get("g_loss"),
                tan_delta: r.get("tan_delta"),
                phase_angle_deg: r.get("phase_angle_deg"),
                g_complex_abs: r.get("g_complex_abs"),
                eta_complex_abs: r.get("eta_complex_abs"),
                i3_i1: r.get("i3_i1"),
                clean: flag(r, "clean"),
                corrected: flag(r, "corrected"),
            })
            .collect())
    }

    /// A pipe run's velocity profile.
    pub async fn profile(&self, run: i64) -> sqlx::Result<Vec<ProfileBin>> {
        let rows = sqlx::query("SELECT r, u, u_std, n FROM profile WHERE run_id = $1 ORDER BY r")
            .bind(run)
            .fetch_all(&self.pool)
            .await?;
        Ok(rows
            .iter()
            .map(|r| ProfileBin { r: r.get("r"), u: r.get("u"), u_std: r.get("u_std"), n: r.get("n") })
            .collect())
    }

    /// A collapse run's energy series.
    pub async fn energy(&self, run: i64) -> sqlx::Result<Vec<EnergySample>> {
        let rows = sqlx::query(
            "SELECT t, kinetic, gravitational, internal, elastic, total FROM energy WHERE run_id = $1 ORDER BY t",
        )
        .bind(run)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| EnergySample {
                t: r.get("t"),
                kinetic: r.get("kinetic"),
                gravitational: r.get("gravitational"),
                internal: r.get("internal"),
                elastic: r.get("elastic"),
                total: r.get("total"),
            })
            .collect())
    }

    /// Runs a worker could claim now: queued, or running on a lapsed lease.
    pub async fn claimable(&self) -> sqlx::Result<i64> {
        let row = sqlx::query(
            "SELECT COUNT(*) AS n FROM runs WHERE state = 'queued' OR (state = 'running' AND lease_expires_ms < $1)",
        )
        .bind(self.lease_now())
        .fetch_one(&self.pool)
        .await?;
        Ok(row.get("n"))
    }

    /// Runs waiting for a worker.
    pub async fn queue_depth(&self) -> sqlx::Result<i64> {
        let row = sqlx::query("SELECT COUNT(*) AS n FROM runs WHERE state = 'queued'").fetch_one(&self.pool).await?;
        Ok(row.get("n"))
    }
}

/// Inserts one run of a transaction: queued, or, when `cached`, a copy of that run's end and
/// typed results. Returns its id.
async fn insert(
    tx: &mut sqlx::Transaction<'_, sqlx::Any>,
    sweep: Option<i64>,
    run: &NewRun,
    version: &str,
) -> sqlx::Result<i64> {
    let now = now_ms();
    let row = match run.cached {
        None => {
            sqlx::query(
                "INSERT INTO runs (sweep_id, spec, spec_hash, scene, state, created_ms, version) \
                 VALUES ($1, $2, $3, $4, 'queued', $5, $6) RETURNING id",
            )
            .bind(sweep)
            .bind(run.spec.to_string())
            .bind(&run.spec_hash)
            .bind(&run.scene)
            .bind(now)
            .bind(version)
            .fetch_one(&mut **tx)
            .await?
        }
        Some(from) => {
            sqlx::query(
                "INSERT INTO runs (sweep_id, spec, spec_hash, scene, state, progress, created_ms, started_ms, \
                 finished_ms, wall_time_s, report, verdict, version, error, attempts, cached_from) \
                 SELECT $1, $2, spec_hash, scene, state, progress, $3, started_ms, finished_ms, wall_time_s, report, \
                 verdict, version, error, 0, id FROM runs WHERE id = $4 RETURNING id",
            )
            .bind(sweep)
            .bind(run.spec.to_string())
            .bind(now)
            .bind(from)
            .fetch_one(&mut **tx)
            .await?
        }
    };
    let id: i64 = row.get("id");
    if let Some(from) = run.cached {
        for copy in [
            "INSERT INTO moduli (run_id, gamma0, omega, g_storage, g_loss, tan_delta, phase_angle_deg, g_complex_abs, \
             eta_complex_abs, i3_i1, clean, corrected) SELECT $1, gamma0, omega, g_storage, g_loss, tan_delta, \
             phase_angle_deg, g_complex_abs, eta_complex_abs, i3_i1, clean, corrected FROM moduli WHERE run_id = $2",
            "INSERT INTO profile (run_id, r, u, u_std, n) SELECT $1, r, u, u_std, n FROM profile WHERE run_id = $2",
            "INSERT INTO energy (run_id, t, kinetic, gravitational, internal, elastic, total) \
             SELECT $1, t, kinetic, gravitational, internal, elastic, total FROM energy WHERE run_id = $2",
        ] {
            sqlx::query(copy).bind(id).bind(from).execute(&mut **tx).await?;
        }
    }
    for (path, value) in &run.params {
        sqlx::query("INSERT INTO run_params (run_id, path, value) VALUES ($1, $2, $3)")
            .bind(id)
            .bind(path)
            .bind(value)
            .execute(&mut **tx)
            .await?;
    }
    Ok(id)
}
