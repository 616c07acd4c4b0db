//! The queue: claims, leases, heartbeats, cancellation, and a run's end.

use std::time::Duration;

use serde_json::Value;
use sqlx::{Connection, Row};

use super::{flag, now_ms, results, Backend, Store, Tables};
use crate::spec::Engine;

/// A run claimed by a worker.
pub struct Claimed {
    pub id: i64,
    pub spec: Value,
    /// Claims of this run so far, this one included.
    pub attempts: i64,
    /// Whether its cancellation was asked before this claim (a dead worker's run).
    pub cancel_requested: bool,
}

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

/// What a cancellation found.
#[derive(Debug, PartialEq, Eq)]
pub enum Cancel {
    /// No such run.
    NotFound,
    /// The run had ended in this state; nothing changed.
    Ended(String),
    /// Asked: the run's state now (`cancelled` if it was queued, else `running`).
    Requested(String),
}

/// The assignments of a cancellation request, `$1` the time (ms): a queued run ends as
/// cancelled at once, a running one is flagged for its worker.
macro_rules! cancel_sql {
    () => {
        "cancel_requested = TRUE, \
         finished_ms = CASE WHEN state = 'queued' THEN $1 ELSE finished_ms END, \
         error = CASE WHEN state = 'queued' THEN 'cancelled before it started' ELSE error END, \
         state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END"
    };
}

/// The runs a claimer could take now, `$1` the lease clock (ms): queued, or running on a
/// lapsed lease; with `$2` = 0 (a worker on rheolab's engine) not those whose spec asks for
/// LAMMPS, with `$2` = 1 (a LAMMPS worker) every one.
macro_rules! claimable_sql {
    ($now:literal, $lammps:literal) => {
        concat!(
            "(state = 'queued' OR (state = 'running' AND lease_expires_ms < ",
            $now,
            ")) AND (engine <> 'lammps' OR CAST(",
            $lammps,
            " AS BIGINT) = 1)"
        )
    };
}

/// The claim of the first claimable run, with a lock clause for the subquery: those that ask
/// for LAMMPS first (only a LAMMPS worker sees them), then by age.
macro_rules! claim_sql {
    ($lock:literal) => {
        concat!(
            "UPDATE runs SET state = 'running', started_ms = $1, attempts = attempts + 1, progress = 0, eta_s = NULL, \
             lease_owner = $2, lease_expires_ms = $3 \
             WHERE id = (SELECT id FROM runs WHERE ",
            claimable_sql!("$4", "$5"),
            " ORDER BY CASE WHEN engine = 'lammps' THEN 0 ELSE 1 END, id LIMIT 1",
            $lock,
            ") RETURNING id, spec, attempts, CAST(cancel_requested AS INTEGER) AS cancel_requested"
        )
    };
}

/// 1 for a worker on LAMMPS, 0 for one on rheolab's engine (the claim's `$lammps`).
fn on_lammps(engine: Engine) -> i64 {
    i64::from(engine == Engine::Lammps)
}

impl Store {
    /// Puts every run left `running` back in the queue (or ends it as cancelled, if that was
    /// asked). For a SQLite server at start: one machine, so a running run is a crashed one.
    /// Shared databases rely on leases instead.
    pub async fn requeue_running(&self) -> sqlx::Result<u64> {
        let done = sqlx::query(
            "UPDATE runs SET progress = 0, eta_s = NULL, lease_owner = NULL, lease_expires_ms = NULL, \
             finished_ms = CASE WHEN cancel_requested THEN $1 ELSE NULL END, \
             state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END WHERE state = 'running'",
        )
        .bind(now_ms())
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Claims, for the worker `owner` running `engine`, the oldest queued run or a running run
    /// whose lease lapsed, holding it for `lease`. Routing by `run.engine`: a worker on
    /// rheolab's engine never takes a run that asks for LAMMPS (it waits for a LAMMPS
    /// worker); a LAMMPS worker takes those first, then any other (it runs them on LAMMPS).
    /// SQLite has one writer: `BEGIN IMMEDIATE` takes the write lock first, so claimers queue
    /// up instead of failing to upgrade a read lock. PostgreSQL locks the chosen row and
    /// skips rows other claimers hold.
    pub async fn claim(&self, owner: &str, lease: Duration, engine: Engine) -> sqlx::Result<Option<Claimed>> {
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
            .bind(on_lammps(engine))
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
        results::write(&mut tx, id, &outcome.results).await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Requests cancellation: a queued run is cancelled at once, a running one when its worker
    /// sees the flag; an ended run is left as it is.
    pub async fn request_cancel(&self, id: i64) -> sqlx::Result<Cancel> {
        let row = sqlx::query(concat!(
            "UPDATE runs SET ",
            cancel_sql!(),
            " WHERE id = $2 AND state IN ('queued', 'running') RETURNING state"
        ))
        .bind(now_ms())
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        if let Some(row) = row {
            return Ok(Cancel::Requested(row.get("state")));
        }
        let row = sqlx::query("SELECT state FROM runs WHERE id = $1").bind(id).fetch_optional(&self.pool).await?;
        Ok(row.map_or(Cancel::NotFound, |r| Cancel::Ended(r.get("state"))))
    }

    /// Requests cancellation of every queued or running run of a sweep (as
    /// [`Store::request_cancel`]); returns how many were asked.
    pub async fn cancel_sweep(&self, sweep: i64) -> sqlx::Result<u64> {
        let done = sqlx::query(concat!(
            "UPDATE runs SET ",
            cancel_sql!(),
            " WHERE sweep_id = $2 AND state IN ('queued', 'running')"
        ))
        .bind(now_ms())
        .bind(sweep)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Runs a worker running `engine` could claim now: queued, or running on a lapsed lease,
    /// and routed to it (as [`Store::claim`]).
    pub async fn claimable(&self, engine: Engine) -> sqlx::Result<i64> {
        let row = sqlx::query(concat!("SELECT COUNT(*) AS n FROM runs WHERE ", claimable_sql!("$1", "$2")))
            .bind(self.lease_now())
            .bind(on_lammps(engine))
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
