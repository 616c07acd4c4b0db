//! Inverse calibrations: their request, state, result and evaluation sweeps.

use serde_json::Value;
use sqlx::Row;

use super::{now_ms, Store};

/// A calibration as stored.
pub struct CalibrationRow {
    pub id: i64,
    pub name: Option<String>,
    pub dataset_id: i64,
    /// The base spec as submitted.
    pub base: Value,
    /// Most runs (simulations) to spend.
    pub budget: i64,
    /// Whether ε_Soft/ε_CS is calibrated too.
    pub soft: bool,
    /// `running`, `completed`, `cancelled` or `failed`.
    pub state: String,
    /// The latest result (`crate::calibrate::Calibrated` as JSON); null before the first
    /// evaluation.
    pub result: Option<Value>,
    /// The sweeps of its evaluations, in order.
    pub sweeps: Vec<i64>,
    /// Why it failed.
    pub error: Option<String>,
    /// When it was submitted and when it ended (ms since the Unix epoch).
    pub created_ms: i64,
    pub finished_ms: Option<i64>,
}

/// The columns [`row`] reads (a macro, so that the queries stay literals).
macro_rules! columns {
    () => {
        "id, name, dataset_id, base, budget, CAST(soft AS INTEGER) AS soft, state, result, sweeps, error, created_ms, \
         finished_ms"
    };
}

fn row(r: &sqlx::any::AnyRow) -> CalibrationRow {
    let json = |s: Option<String>| s.and_then(|s| serde_json::from_str(&s).ok());
    CalibrationRow {
        id: r.get("id"),
        name: r.get("name"),
        dataset_id: r.get("dataset_id"),
        base: json(r.get("base")).unwrap_or(Value::Null),
        budget: r.get("budget"),
        soft: r.get::<i64, _>("soft") != 0,
        state: r.get("state"),
        result: json(r.get("result")),
        sweeps: json(r.get("sweeps")).and_then(|v: Value| serde_json::from_value(v).ok()).unwrap_or_default(),
        error: r.get("error"),
        created_ms: r.get("created_ms"),
        finished_ms: r.get("finished_ms"),
    }
}

impl Store {
    /// Stores a new running calibration: (its id, whether it is new). A running calibration
    /// of the same `live_key` (its identity, see `service::calibrations`) is returned instead,
    /// so concurrent submissions of one calibration make one: the unique index
    /// `calibrations_live_key` makes the second insert a no-op, and a key met on a calibration
    /// that has ended is cleared and the insert tried again.
    pub async fn insert_calibration(
        &self,
        name: Option<&str>,
        dataset: i64,
        base: &Value,
        budget: i64,
        soft: bool,
        live_key: &str,
    ) -> sqlx::Result<(i64, bool)> {
        for _ in 0..3 {
            let mut tx = self.pool.begin().await?;
            let row = sqlx::query(
                "INSERT INTO calibrations (name, dataset_id, base, budget, soft, state, sweeps, created_ms, live_key) \
                 VALUES ($1, $2, $3, $4, $5, 'running', '[]', $6, $7) ON CONFLICT (live_key) DO NOTHING RETURNING id",
            )
            .bind(name)
            .bind(dataset)
            .bind(base.to_string())
            .bind(budget)
            .bind(soft)
            .bind(now_ms())
            .bind(live_key)
            .fetch_optional(&mut *tx)
            .await?;
            if let Some(row) = row {
                tx.commit().await?;
                return Ok((row.get("id"), true));
            }
            let met = sqlx::query("SELECT id, state FROM calibrations WHERE live_key = $1")
                .bind(live_key)
                .fetch_one(&mut *tx)
                .await?;
            let (id, state): (i64, String) = (met.get("id"), met.get("state"));
            if state == "running" {
                tx.commit().await?;
                return Ok((id, false));
            }
            sqlx::query("UPDATE calibrations SET live_key = NULL WHERE id = $1").bind(id).execute(&mut *tx).await?;
            tx.commit().await?;
        }
        Err(sqlx::Error::Protocol("a running calibration of this key kept appearing and ending".into()))
    }

    /// Asks a running calibration to stop: its state (`running` when asked; an ended
    /// calibration's state, unchanged), or `None` if there is none.
    pub async fn request_calibration_cancel(&self, id: i64) -> sqlx::Result<Option<String>> {
        let asked = sqlx::query(
            "UPDATE calibrations SET cancel_requested = TRUE WHERE id = $1 AND state = 'running' RETURNING state",
        )
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        if let Some(r) = asked {
            return Ok(Some(r.get("state")));
        }
        let row =
            sqlx::query("SELECT state FROM calibrations WHERE id = $1").bind(id).fetch_optional(&self.pool).await?;
        Ok(row.map(|r| r.get("state")))
    }

    /// Whether a calibration's cancellation has been asked.
    pub async fn calibration_cancel_requested(&self, id: i64) -> sqlx::Result<bool> {
        let row = sqlx::query("SELECT CAST(cancel_requested AS INTEGER) AS c FROM calibrations WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.is_some_and(|r| r.get::<i64, _>("c") != 0))
    }

    /// The calibrations still running, oldest first.
    pub async fn running_calibrations(&self) -> sqlx::Result<Vec<CalibrationRow>> {
        let sql = concat!("SELECT ", columns!(), " FROM calibrations WHERE state = 'running' ORDER BY id");
        Ok(sqlx::query(sql).fetch_all(&self.pool).await?.iter().map(row).collect())
    }

    /// Writes a calibration's progress: its result so far and its sweeps; with `end`, its
    /// final state (`completed`, `cancelled` or `failed`) and error.
    pub async fn update_calibration(
        &self,
        id: i64,
        result: Option<&Value>,
        sweeps: &[i64],
        end: Option<(&str, Option<&str>)>,
    ) -> sqlx::Result<()> {
        let sweeps = Value::from(sweeps.to_vec()).to_string();
        let result = result.map(Value::to_string);
        match end {
            None => {
                sqlx::query("UPDATE calibrations SET result = $1, sweeps = $2 WHERE id = $3")
                    .bind(result)
                    .bind(sweeps)
                    .bind(id)
                    .execute(&self.pool)
                    .await?
            }
            Some((state, error)) => {
                sqlx::query(
                    "UPDATE calibrations SET result = $1, sweeps = $2, state = $3, error = $4, finished_ms = $5, \
                     live_key = NULL WHERE id = $6",
                )
                .bind(result)
                .bind(sweeps)
                .bind(state)
                .bind(error)
                .bind(now_ms())
                .bind(id)
                .execute(&self.pool)
                .await?
            }
        };
        Ok(())
    }

    /// A calibration, or `None`.
    pub async fn calibration(&self, id: i64) -> sqlx::Result<Option<CalibrationRow>> {
        let sql = concat!("SELECT ", columns!(), " FROM calibrations WHERE id = $1");
        Ok(sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?.as_ref().map(row))
    }

    /// A page of calibrations, newest first.
    pub async fn calibrations(&self, limit: i64, offset: i64) -> sqlx::Result<Vec<CalibrationRow>> {
        let sql = concat!("SELECT ", columns!(), " FROM calibrations ORDER BY id DESC LIMIT $1 OFFSET $2");
        let rows = sqlx::query(sql).bind(limit).bind(offset).fetch_all(&self.pool).await?;
        Ok(rows.iter().map(row).collect())
    }
}
