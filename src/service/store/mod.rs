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

mod calibrations;
mod catalogue;
mod datasets;
mod queue;
mod results;

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context};
use serde::Serialize;
use sqlx::any::{AnyConnectOptions, AnyPoolOptions, AnyRow};
use sqlx::migrate::{Migration, MigrationType, Migrator};
use sqlx::{AnyPool, ConnectOptions, Connection, Row, SqlSafeStr};

pub use calibrations::CalibrationRow;
pub use catalogue::{NewRun, Range, RunFilter, RunRow, StateCount, SweepLabel};
pub use queue::{Cancel, Outcome};
pub use results::{Modulus, Tables};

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

/// The file of a SQLite `--db` value (a path, or the path of a `sqlite:` URL); `None` for an
/// in-memory database or a PostgreSQL URL.
fn sqlite_file(db: &str) -> Option<PathBuf> {
    if db.contains("://") && !db.starts_with("sqlite:") {
        return None;
    }
    let path = match db.strip_prefix("sqlite:") {
        Some(rest) => {
            let rest = rest.strip_prefix("//").unwrap_or(rest);
            let path = rest.split(['?', '#']).next().unwrap_or("");
            path.replace("%3F", "?").replace("%23", "#").replace("%25", "%")
        }
        None => db.to_string(),
    };
    (!path.is_empty() && path != ":memory:" && !db.contains("mode=memory")).then(|| PathBuf::from(path))
}

/// Takes the lock file of a SQLite database (its path with `.lock` appended) for this process: one server per
/// file, since a server at start puts every run left running back in the queue.
fn lock_sole(file: &Path) -> anyhow::Result<std::fs::File> {
    let mut name = file.as_os_str().to_owned();
    name.push(".lock");
    let path = PathBuf::from(name);
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .with_context(|| format!("creating the lock file {}", path.display()))?;
    if lock.try_lock().is_err() {
        bail!(
            "--db {}: another rheolab server already serves this database (it holds {}); one SQLite file takes \
             one server, else each would take the other's running runs",
            file.display(),
            path.display()
        );
    }
    Ok(lock)
}

/// Whether a database error is the database being busy (a lock held, a pool exhausted) rather
/// than a fault: the request may succeed when retried.
pub fn is_busy(e: &sqlx::Error) -> bool {
    match e {
        sqlx::Error::PoolTimedOut => true,
        // SQLite SQLITE_BUSY, SQLITE_LOCKED, SQLITE_BUSY_SNAPSHOT; PostgreSQL lock_not_available,
        // serialization_failure, deadlock_detected.
        sqlx::Error::Database(d) => {
            matches!(d.code().as_deref(), Some("5" | "6" | "517" | "55P03" | "40001" | "40P01"))
                || d.message().contains("database is locked")
        }
        _ => false,
    }
}

/// What `/health` says of the database.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum DbState {
    /// It answers and takes writes.
    Ok,
    /// It answers but its write lock is held by someone else.
    Locked,
    /// It does not answer.
    Unreachable,
}

/// How long `/health` waits on the database.
const HEALTH_WAIT: Duration = Duration::from_secs(2);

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
    /// The lock file held while this store serves as the one server of a SQLite file.
    _sole: Option<Arc<std::fs::File>>,
}

/// The migrations of `migrations/`, embedded by `build.rs`.
mod migrations {
    include!(concat!(env!("OUT_DIR"), "/migrations.rs"));
}

/// The migrator of one backend's `(version, description, sql)` migrations.
fn migrator(migrations: &'static [(i64, &'static str, &'static str)]) -> Migrator {
    Migrator::with_migrations(
        migrations
            .iter()
            .map(|&(version, description, sql)| {
                // sqlx's own rule for a migration that must run outside a transaction.
                let no_tx = sql.starts_with("-- no-transaction");
                Migration::new(version, description.into(), MigrationType::Simple, sql.into_sql_str(), no_tx)
            })
            .collect(),
    )
}

/// A boolean read through `CAST(x AS INTEGER)`.
fn flag(row: &AnyRow, column: &str) -> bool {
    row.get::<i64, _>(column) != 0
}

impl Store {
    /// Opens the database of a `--db` value (see [`Backend::parse`]; a SQLite file is created
    /// if missing) and migrates it. With `sole`, the process takes the lock file of a SQLite
    /// database, so that a second server on the same file refuses to start. An existing empty
    /// file is refused (it is not a database, and taking it as a new one would hide a lost
    /// one), and a file that is not a SQLite database fails at once with that cause.
    pub async fn open(db: &str, sole: bool) -> anyhow::Result<Store> {
        sqlx::any::install_default_drivers();
        let (backend, url) = Backend::parse(db)?;
        let file = if backend == Backend::Sqlite { sqlite_file(db) } else { None };
        let lock = match &file {
            Some(file) if sole => Some(Arc::new(lock_sole(file)?)),
            _ => None,
        };
        if let Some(file) = &file {
            if std::fs::metadata(file).is_ok_and(|m| m.len() == 0) {
                bail!(
                    "--db {}: the file exists and is empty, so it is not a rheolab database; remove it to start a \
                     new database there",
                    file.display()
                );
            }
        }
        let options = AnyConnectOptions::from_str(&url).with_context(|| format!("--db {:?}", redact(db)))?;
        // One connection first, so that a file that is no database fails now with its cause
        // rather than after the pool's acquire timeout.
        let probe = async {
            let mut conn = options.connect().await?;
            if backend == Backend::Sqlite {
                sqlx::query("SELECT COUNT(*) FROM sqlite_master").execute(&mut conn).await?;
            }
            conn.close().await
        };
        probe.await.with_context(|| match backend {
            Backend::Sqlite => {
                format!("--db {:?} is not a usable SQLite database (corrupt, or another kind of file)", redact(db))
            }
            Backend::Postgres => format!("opening the database {:?}", redact(db)),
        })?;
        let pool = AnyPoolOptions::new()
            .max_connections(8)
            .acquire_timeout(POOL_WAIT)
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
            Backend::Sqlite => migrator(migrations::SQLITE).run(&pool).await?,
            Backend::Postgres => {
                migrator(migrations::POSTGRES).run(&pool).await?;
                let before = now_ms();
                let row = sqlx::query("SELECT CAST(EXTRACT(EPOCH FROM clock_timestamp()) * 1000 AS BIGINT) AS ms")
                    .fetch_one(&pool)
                    .await?;
                clock_offset_ms = row.get::<i64, _>("ms") - (before + now_ms()) / 2;
            }
        }
        Ok(Store { pool, backend, clock_offset_ms, _sole: lock })
    }

    /// The database's backend.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// Now on the database's clock (ms since the Unix epoch), for leases.
    fn lease_now(&self) -> i64 {
        now_ms() + self.clock_offset_ms
    }

    /// Whether the database answers and takes writes: on SQLite, a write transaction begun
    /// and rolled back with a short busy timeout, on a connection of its own.
    pub async fn health(&self) -> DbState {
        let probe = async {
            let mut conn = self.pool.acquire().await?;
            if self.backend == Backend::Postgres {
                sqlx::query("SELECT 1").execute(&mut *conn).await?;
                return Ok(DbState::Ok);
            }
            // Its busy timeout changed, the connection is closed after the probe.
            conn.close_on_drop();
            sqlx::query("PRAGMA busy_timeout = 100").execute(&mut *conn).await?;
            let state = match conn.begin_with("BEGIN IMMEDIATE").await {
                Ok(tx) => tx.rollback().await.map(|()| DbState::Ok),
                Err(e) if is_busy(&e) => Ok(DbState::Locked),
                Err(e) => Err(e),
            };
            state
        };
        match tokio::time::timeout(HEALTH_WAIT, probe).await {
            Ok(Ok(state)) => state,
            Ok(Err(e)) if is_busy(&e) => DbState::Locked,
            _ => DbState::Unreachable,
        }
    }
}

/// Longest a query waits for a free connection of the pool.
const POOL_WAIT: Duration = Duration::from_secs(10);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_of_a_sqlite_db_value() {
        assert_eq!(sqlite_file("lab.db"), Some(PathBuf::from("lab.db")));
        assert_eq!(sqlite_file("sqlite:///tmp/a%3Fb.db?mode=rwc"), Some(PathBuf::from("/tmp/a?b.db")));
        assert_eq!(sqlite_file("sqlite:lab.db"), Some(PathBuf::from("lab.db")));
        assert_eq!(sqlite_file("sqlite::memory:"), None);
        assert_eq!(sqlite_file("postgres://u:p@h/db"), None);
    }
}
