//! The store: the only place with SQL. SQLite (WAL) through sqlx; the schema is in
//! `migrations/`. The SQL is kept portable for PostgreSQL later: `$n` placeholders, no
//! SQLite-only functions, optional filters cast so their type is known.

use std::str::FromStr;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::Serialize;

use super::params::Range;
use serde_json::Value;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteRow};
use sqlx::{Connection, Row};

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

/// States a run ends in.
pub const ENDED: [&str; 4] = ["completed", "unstable", "failed", "cancelled"];

/// A handle on the database.
#[derive(Clone)]
pub struct Store {
    pool: SqlitePool,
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
}

/// One row of the rheometer table.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Modulus {
    pub run_id: i64,
    /// Strain amplitude γ0 (–).
    pub gamma0: f64,
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Storage modulus G′ (Pa).
    pub g_storage: Option<f64>,
    /// Loss modulus G″ (Pa).
    pub g_loss: Option<f64>,
    pub tan_delta: Option<f64>,
    /// Phase angle δ (degrees).
    pub phase_angle_deg: Option<f64>,
    /// |G*| (Pa).
    pub g_complex_abs: Option<f64>,
    /// |η*| (Pa s).
    pub eta_complex_abs: Option<f64>,
    /// Third-harmonic ratio I3/I1 (–).
    pub i3_i1: Option<f64>,
    /// Whether the run was clean (linear, stable, well resolved).
    pub clean: bool,
    /// Whether G′, G″ are corrected for fluid inertia (else apparent).
    pub corrected: bool,
}

/// One bin of a pipe's velocity profile.
#[derive(Clone, Debug, Serialize)]
pub struct ProfileBin {
    /// Radius (m).
    pub r: f64,
    /// Mean axial velocity (m/s).
    pub u: Option<f64>,
    /// Its standard deviation (m/s).
    pub u_std: Option<f64>,
    /// Particles in the bin.
    pub n: i64,
}

/// One sample of a collapse's energy series (J).
#[derive(Clone, Debug, Serialize)]
pub struct EnergySample {
    /// Time (s).
    pub t: f64,
    pub kinetic: Option<f64>,
    pub gravitational: Option<f64>,
    pub internal: Option<f64>,
    pub elastic: Option<f64>,
    pub total: Option<f64>,
}

/// The typed results of a finished run, written with it.
#[derive(Default)]
pub struct Results {
    pub moduli: Vec<Modulus>,
    pub profile: Vec<ProfileBin>,
    pub energy: Vec<EnergySample>,
}

/// How a run ended.
pub struct Outcome<'a> {
    pub state: &'a str,
    pub report: Option<&'a Value>,
    pub verdict: Option<&'a Value>,
    pub error: Option<&'a str>,
    /// Wall time of the simulation (s).
    pub wall_time_s: Option<f64>,
    pub results: Results,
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
         version, error, cancel_requested, attempts, cached_from, spec, report"
    };
}

fn run_row(row: &SqliteRow, with_report: bool) -> RunRow {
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
        cancel_requested: row.get("cancel_requested"),
        attempts: row.get("attempts"),
        cached_from: row.get("cached_from"),
        spec: json(row.get("spec")).unwrap_or(Value::Null),
        report: if with_report { json(row.get("report")) } else { None },
    }
}

impl Store {
    /// Opens (creating) the database at a path or `sqlite:` URL, migrates it, and puts runs
    /// left `running` by a crash back in the queue (or ends them as cancelled, if that was
    /// asked).
    pub async fn open(db: &str) -> anyhow::Result<Store> {
        let url = if db.starts_with("sqlite:") { db.to_string() } else { format!("sqlite://{db}") };
        let options = SqliteConnectOptions::from_str(&url)?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .busy_timeout(Duration::from_secs(10))
            .foreign_keys(true);
        let pool = SqlitePoolOptions::new().max_connections(8).connect_with(options).await?;
        sqlx::migrate!("./migrations/sqlite").run(&pool).await?;
        sqlx::query(
            "UPDATE runs SET progress = 0, eta_s = NULL, \
             state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END WHERE state = 'running'",
        )
        .execute(&pool)
        .await?;
        Ok(Store { pool })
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

    /// Claims the oldest queued run for a worker (SQLite: one writer, `BEGIN IMMEDIATE`).
    pub async fn claim(&self) -> sqlx::Result<Option<Claimed>> {
        let mut conn = self.pool.acquire().await?;
        let mut tx = conn.begin_with("BEGIN IMMEDIATE").await?;
        let row = sqlx::query(
            "UPDATE runs SET state = 'running', started_ms = $1, attempts = attempts + 1, progress = 0 \
             WHERE id = (SELECT id FROM runs WHERE state = 'queued' ORDER BY id LIMIT 1) RETURNING id, spec",
        )
        .bind(now_ms())
        .fetch_optional(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(row.map(|r| {
            let spec: String = r.get("spec");
            Claimed { id: r.get("id"), spec: serde_json::from_str(&spec).unwrap_or(Value::Null) }
        }))
    }

    /// Writes a running run's progress (0 to 1) and ETA (s); returns whether cancellation was
    /// requested.
    pub async fn set_progress(&self, id: i64, progress: f64, eta_s: Option<f64>) -> sqlx::Result<bool> {
        let row = sqlx::query(
            "UPDATE runs SET progress = $1, eta_s = $2 WHERE id = $3 AND state = 'running' RETURNING cancel_requested",
        )
        .bind(progress)
        .bind(eta_s)
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.is_none_or(|r| r.get::<bool, _>("cancel_requested")))
    }

    /// Ends a run and writes its typed results, in one transaction.
    pub async fn finish(&self, id: i64, outcome: Outcome<'_>) -> sqlx::Result<()> {
        let mut tx = self.pool.begin().await?;
        let progress = if outcome.state == "completed" || outcome.state == "unstable" { 1.0 } else { 0.0 };
        sqlx::query(
            "UPDATE runs SET state = $1, report = $2, verdict = $3, error = $4, wall_time_s = $5, finished_ms = $6, \
             eta_s = NULL, progress = CASE WHEN $7 > progress THEN $7 ELSE progress END WHERE id = $8",
        )
        .bind(outcome.state)
        .bind(outcome.report.map(Value::to_string))
        .bind(outcome.verdict.map(Value::to_string))
        .bind(outcome.error)
        .bind(outcome.wall_time_s)
        .bind(now_ms())
        .bind(progress)
        .bind(id)
        .execute(&mut *tx)
        .await?;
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
        tx.commit().await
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
            "SELECT m.* FROM moduli m JOIN runs r ON r.id = m.run_id \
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
                clean: r.get("clean"),
                corrected: r.get("corrected"),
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

    /// Runs waiting for a worker.
    pub async fn queue_depth(&self) -> sqlx::Result<i64> {
        let row = sqlx::query("SELECT COUNT(*) AS n FROM runs WHERE state = 'queued'").fetch_one(&self.pool).await?;
        Ok(row.get("n"))
    }
}

/// Inserts one run of a transaction: queued, or, when `cached`, a copy of that run's end and
/// typed results. Returns its id.
async fn insert(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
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
