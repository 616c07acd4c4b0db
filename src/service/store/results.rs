//! The typed result tables of ended runs: the rheometer table, pipe profiles, energy series.

use sqlx::Row;

use super::{flag, Store};

pub use crate::table::{EnergySample, Modulus, ProfileBin, Tables};

impl Store {
    /// Rheometer-table rows of one run or of a whole sweep, in run order.
    pub async fn moduli(&self, run: Option<i64>, sweep: Option<i64>) -> sqlx::Result<Vec<Modulus>> {
        let rows = sqlx::query(
            "SELECT m.run_id, m.gamma0, m.omega, m.g_storage, m.g_loss, m.g_storage_se, m.g_loss_se, m.tan_delta, m.phase_angle_deg, \
             m.g_complex_abs, m.eta_complex_abs, m.i3_i1, CAST(m.clean AS INTEGER) AS clean, \
             CAST(m.corrected AS INTEGER) AS corrected, m.n1, m.n1_second_harmonic FROM moduli m JOIN runs r ON r.id = m.run_id \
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
                g_storage_se: r.get("g_storage_se"),
                g_loss_se: r.get("g_loss_se"),
                tan_delta: r.get("tan_delta"),
                phase_angle_deg: r.get("phase_angle_deg"),
                g_complex_abs: r.get("g_complex_abs"),
                eta_complex_abs: r.get("eta_complex_abs"),
                i3_i1: r.get("i3_i1"),
                clean: flag(r, "clean"),
                corrected: flag(r, "corrected"),
                n1: r.get("n1"),
                n1_second_harmonic: r.get("n1_second_harmonic"),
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
}

/// Writes a run's typed results inside the transaction that ends it.
pub(super) async fn write(tx: &mut sqlx::Transaction<'_, sqlx::Any>, id: i64, results: &Tables) -> sqlx::Result<()> {
    for m in &results.moduli {
        sqlx::query(
            "INSERT INTO moduli (run_id, gamma0, omega, g_storage, g_loss, g_storage_se, g_loss_se, tan_delta, \
                 phase_angle_deg, g_complex_abs, eta_complex_abs, i3_i1, clean, corrected, n1, n1_second_harmonic) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16)",
        )
        .bind(id)
        .bind(m.gamma0)
        .bind(m.omega)
        .bind(m.g_storage)
        .bind(m.g_loss)
        .bind(m.g_storage_se)
        .bind(m.g_loss_se)
        .bind(m.tan_delta)
        .bind(m.phase_angle_deg)
        .bind(m.g_complex_abs)
        .bind(m.eta_complex_abs)
        .bind(m.i3_i1)
        .bind(m.clean)
        .bind(m.corrected)
        .bind(m.n1)
        .bind(m.n1_second_harmonic)
        .execute(&mut **tx)
        .await?;
    }
    for b in &results.profile {
        sqlx::query("INSERT INTO profile (run_id, r, u, u_std, n) VALUES ($1, $2, $3, $4, $5)")
            .bind(id)
            .bind(b.r)
            .bind(b.u)
            .bind(b.u_std)
            .bind(b.n)
            .execute(&mut **tx)
            .await?;
    }
    for e in &results.energy {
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
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

/// Copies the typed results of run `from` to run `to` (a run answered from the store).
pub(super) async fn copy(tx: &mut sqlx::Transaction<'_, sqlx::Any>, from: i64, to: i64) -> sqlx::Result<()> {
    for copy in [
        "INSERT INTO moduli (run_id, gamma0, omega, g_storage, g_loss, g_storage_se, g_loss_se, tan_delta, \
             phase_angle_deg, g_complex_abs, eta_complex_abs, i3_i1, clean, corrected, n1, n1_second_harmonic) \
             SELECT $1, gamma0, omega, g_storage, g_loss, g_storage_se, g_loss_se, tan_delta, phase_angle_deg, \
             g_complex_abs, eta_complex_abs, i3_i1, clean, corrected, n1, n1_second_harmonic FROM moduli WHERE run_id = $2",
        "INSERT INTO profile (run_id, r, u, u_std, n) SELECT $1, r, u, u_std, n FROM profile WHERE run_id = $2",
        "INSERT INTO energy (run_id, t, kinetic, gravitational, internal, elastic, total) \
             SELECT $1, t, kinetic, gravitational, internal, elastic, total FROM energy WHERE run_id = $2",
    ] {
        sqlx::query(copy).bind(to).bind(from).execute(&mut **tx).await?;
    }
    Ok(())
}
