//! The catalogue: sweeps and runs as submitted and as the API lists them.

use serde::Serialize;
use serde_json::Value;
use sqlx::any::AnyRow;
use sqlx::Row;

use super::{flag, now_ms, results, Store};
use crate::spec::Engine;

/// A closed range on one parameter; either end may be open.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub path: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// A run as the API shows it.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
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
    /// When it was submitted (ms since the Unix epoch).
    pub created_ms: i64,
    /// When a worker last started it (ms since the Unix epoch).
    pub started_ms: Option<i64>,
    /// When it ended (ms since the Unix epoch).
    pub finished_ms: Option<i64>,
    /// Wall time of the simulation (s).
    pub wall_time_s: Option<f64>,
    /// The code version that runs it.
    pub version: String,
    /// Why it failed, for a failed run.
    pub error: Option<String>,
    /// Whether a cancel was asked for.
    pub cancel_requested: bool,
    /// How many times a worker claimed it.
    pub attempts: i64,
    /// The run whose report and results this one took, when it was answered from the store.
    pub cached_from: Option<i64>,
    /// The normalised spec, every default resolved.
    #[schema(value_type = crate::service::spec_schema::StoredSpec)]
    pub spec: Value,
    /// The report, once the run ended with one.
    #[schema(value_type = Option<crate::report::Report>)]
    pub report: Option<Value>,
}

/// A sweep in a list: (id, created_ms, its label, its runs by state).
pub type SweepRow = (i64, i64, SweepLabel, Vec<StateCount>);

/// A sweep's runs in one state.
#[derive(Clone, Debug, PartialEq)]
pub struct StateCount {
    /// `queued`, `running`, `completed` …
    pub state: String,
    /// How many runs are in it.
    pub runs: i64,
    /// Their summed progress (runs; each 0 to 1).
    pub progress: f64,
    /// When the first of them started (ms since the Unix epoch); `None` if none has.
    pub started_ms: Option<i64>,
}

impl StateCount {
    fn of(row: &AnyRow) -> StateCount {
        StateCount {
            state: row.get("state"),
            runs: row.get("n"),
            progress: row.get::<Option<f64>, _>("p").unwrap_or(0.0),
            started_ms: row.get("s"),
        }
    }
}

/// What a sweep is called in the lists, as its submitter gave it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepLabel {
    pub name: Option<String>,
    pub note: Option<String>,
    /// The LVE tolerance of its amplitude-sweep analysis (–, a fraction); `None`: the default.
    pub lve_tolerance: Option<f64>,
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

/// A run to queue: its normalised spec, canonical hash, scene name, the engine it asks for
/// and its parameters; with `cached`, a finished run of the same spec whose report and
/// results it takes instead of running.
pub struct NewRun {
    pub spec: Value,
    pub spec_hash: String,
    pub scene: String,
    /// `run.engine`: which workers may claim it ([`Store::claim`]).
    pub engine: Engine,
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
    /// Queues one run outside a sweep, unless the same spec (hash and code version) is queued
    /// or running outside a sweep already: then that run. Returns (id, state, whether it is
    /// new). The unique index `runs_live_spec` makes the second insert of a live spec a no-op
    /// and the run it met is read in the same transaction, so concurrent submissions of one
    /// spec make one run.
    pub async fn insert_run(&self, run: &NewRun, version: &str) -> sqlx::Result<(i64, String, bool)> {
        // The live run met may end before it is read; then the insert is tried again.
        for _ in 0..3 {
            let mut tx = self.pool.begin().await?;
            if let Some(id) = insert(&mut tx, None, run, version).await? {
                tx.commit().await?;
                return Ok((id, "queued".into(), true));
            }
            let live = sqlx::query(
                "SELECT id, state FROM runs WHERE spec_hash = $1 AND version = $2 AND sweep_id IS NULL \
                 AND state IN ('queued', 'running') ORDER BY id LIMIT 1",
            )
            .bind(&run.spec_hash)
            .bind(version)
            .fetch_optional(&mut *tx)
            .await?;
            tx.commit().await?;
            if let Some(row) = live {
                return Ok((row.get("id"), row.get("state"), false));
            }
        }
        Err(sqlx::Error::Protocol("a live run of this spec kept appearing and ending".into()))
    }

    /// Stores a sweep and its runs in one transaction: (sweep id, run ids, whether it is new).
    /// With a `live_key` (the sweep's identity while any of its runs may run), a sweep of the
    /// same key that still has a queued or running run is returned instead, so concurrent
    /// submissions of one sweep make one: the unique index `sweeps_live_key` turns the second
    /// insert into a no-op, and a key met on a sweep that has ended is cleared and the insert
    /// tried again.
    pub async fn insert_sweep(
        &self,
        base: &Value,
        axes: &Value,
        label: &SweepLabel,
        runs: &[NewRun],
        version: &str,
        live_key: Option<&str>,
    ) -> sqlx::Result<(i64, Vec<i64>, bool)> {
        // Each retry follows a live sweep that ended in between: two are a race lost twice.
        for _ in 0..3 {
            let mut tx = self.pool.begin().await?;
            let row = sqlx::query(
                "INSERT INTO sweeps (base, axes, created_ms, name, note, lve_tolerance, live_key) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7) ON CONFLICT (live_key) DO NOTHING RETURNING id",
            )
            .bind(base.to_string())
            .bind(axes.to_string())
            .bind(now_ms())
            .bind(label.name.as_deref())
            .bind(label.note.as_deref())
            .bind(label.lve_tolerance)
            .bind(live_key)
            .fetch_optional(&mut *tx)
            .await?;
            if let Some(row) = row {
                let sweep: i64 = row.get("id");
                let mut ids = Vec::with_capacity(runs.len());
                for run in runs {
                    // A run of a sweep is no live duplicate of anything: the insert always happens.
                    ids.push(insert(&mut tx, Some(sweep), run, version).await?.ok_or(sqlx::Error::RowNotFound)?);
                }
                tx.commit().await?;
                return Ok((sweep, ids, true));
            }
            let met: i64 = sqlx::query("SELECT id FROM sweeps WHERE live_key = $1")
                .bind(live_key)
                .fetch_one(&mut *tx)
                .await?
                .get("id");
            let ids: Vec<i64> = sqlx::query("SELECT id FROM runs WHERE sweep_id = $1 ORDER BY id")
                .bind(met)
                .fetch_all(&mut *tx)
                .await?
                .iter()
                .map(|r| r.get("id"))
                .collect();
            let live: i64 =
                sqlx::query("SELECT COUNT(*) AS n FROM runs WHERE sweep_id = $1 AND state IN ('queued', 'running')")
                    .bind(met)
                    .fetch_one(&mut *tx)
                    .await?
                    .get("n");
            if live > 0 {
                tx.commit().await?;
                return Ok((met, ids, false));
            }
            sqlx::query("UPDATE sweeps SET live_key = NULL WHERE id = $1").bind(met).execute(&mut *tx).await?;
            tx.commit().await?;
        }
        Err(sqlx::Error::Protocol("a live sweep of this key kept appearing and ending".into()))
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

    /// A sweep's base, axes, creation time (ms since the Unix epoch) and label.
    pub async fn sweep(&self, id: i64) -> sqlx::Result<Option<(Value, Value, i64, SweepLabel)>> {
        let row = sqlx::query("SELECT base, axes, created_ms, name, note, lve_tolerance FROM sweeps WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|r| {
            let parse = |s: String| serde_json::from_str(&s).unwrap_or(Value::Null);
            let label = SweepLabel { name: r.get("name"), note: r.get("note"), lve_tolerance: r.get("lve_tolerance") };
            (parse(r.get("base")), parse(r.get("axes")), r.get("created_ms"), label)
        }))
    }

    /// The newest sweeps, newest first.
    pub async fn sweeps(&self, limit: i64, offset: i64) -> sqlx::Result<Vec<SweepRow>> {
        let rows = sqlx::query(
            "SELECT s.id AS id, s.created_ms AS created_ms, s.name AS name, s.note AS note, \
             s.lve_tolerance AS lve_tolerance, r.state AS state, \
             COUNT(r.id) AS n, SUM(r.progress) AS p, MIN(r.started_ms) AS s \
             FROM sweeps s LEFT JOIN runs r ON r.sweep_id = s.id \
             WHERE s.id IN (SELECT id FROM sweeps ORDER BY id DESC LIMIT $1 OFFSET $2) \
             GROUP BY s.id, s.created_ms, s.name, s.note, s.lve_tolerance, r.state ORDER BY s.id DESC",
        )
        .bind(limit)
        .bind(offset)
        .fetch_all(&self.pool)
        .await?;
        let mut out: Vec<SweepRow> = Vec::new();
        for r in &rows {
            let id: i64 = r.get("id");
            if out.last().is_none_or(|s| s.0 != id) {
                let label =
                    SweepLabel { name: r.get("name"), note: r.get("note"), lve_tolerance: r.get("lve_tolerance") };
                out.push((id, r.get("created_ms"), label, Vec::new()));
            }
            if r.get::<Option<String>, _>("state").is_some() {
                out.last_mut().expect("pushed above").3.push(StateCount::of(r));
            }
        }
        Ok(out)
    }

    /// A sweep's runs by state.
    pub async fn sweep_counts(&self, id: i64) -> sqlx::Result<Vec<StateCount>> {
        let rows = sqlx::query(
            "SELECT state, COUNT(*) AS n, SUM(progress) AS p, MIN(started_ms) AS s FROM runs \
             WHERE sweep_id = $1 GROUP BY state",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows.iter().map(StateCount::of).collect())
    }
}

/// Inserts one run of a transaction: queued, or, when `cached`, a copy of that run's end and
/// typed results. Returns its id, or `None` when a run outside a sweep met a live run of the
/// same spec (the unique index `runs_live_spec`).
async fn insert(
    tx: &mut sqlx::Transaction<'_, sqlx::Any>,
    sweep: Option<i64>,
    run: &NewRun,
    version: &str,
) -> sqlx::Result<Option<i64>> {
    let now = now_ms();
    let row = match run.cached {
        None => {
            sqlx::query(
                "INSERT INTO runs (sweep_id, spec, spec_hash, scene, state, created_ms, version, engine) \
                 VALUES ($1, $2, $3, $4, 'queued', $5, $6, $7) ON CONFLICT (spec_hash, version) \
                 WHERE sweep_id IS NULL AND state IN ('queued', 'running') DO NOTHING RETURNING id",
            )
            .bind(sweep)
            .bind(run.spec.to_string())
            .bind(&run.spec_hash)
            .bind(&run.scene)
            .bind(now)
            .bind(version)
            .bind(run.engine.name())
            .fetch_optional(&mut **tx)
            .await?
        }
        Some(from) => {
            sqlx::query(
                "INSERT INTO runs (sweep_id, spec, spec_hash, scene, state, progress, created_ms, started_ms, \
                 finished_ms, wall_time_s, report, verdict, version, error, attempts, cached_from, engine) \
                 SELECT $1, $2, spec_hash, scene, state, progress, $3, started_ms, finished_ms, wall_time_s, report, \
                 verdict, version, error, 0, id, $5 FROM runs WHERE id = $4 RETURNING id",
            )
            .bind(sweep)
            .bind(run.spec.to_string())
            .bind(now)
            .bind(from)
            .bind(run.engine.name())
            .fetch_optional(&mut **tx)
            .await?
        }
    };
    let Some(row) = row else { return Ok(None) };
    let id: i64 = row.get("id");
    if let Some(from) = run.cached {
        results::copy(tx, from, id).await?;
    }
    for (path, value) in &run.params {
        sqlx::query("INSERT INTO run_params (run_id, path, value) VALUES ($1, $2, $3)")
            .bind(id)
            .bind(path)
            .bind(value)
            .execute(&mut **tx)
            .await?;
    }
    Ok(Some(id))
}
