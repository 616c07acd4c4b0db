//! The shared-database mode end to end: a real PostgreSQL server (Debian's package, started
//! here on a free loopback port), `rheolab serve --workers 0` as the front end and
//! `rheolab worker` processes claiming its runs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use crate::service::{ended, tiny, Server};

/// A PostgreSQL server of its own in a temporary directory, stopped on drop.
struct Postgres {
    bin: PathBuf,
    dir: tempfile::TempDir,
    port: u16,
    /// Whether the server's commands run as the `postgres` user (tests running as root).
    as_postgres: bool,
}

/// Debian's PostgreSQL programs (`/usr/lib/postgresql/<version>/bin`), the newest version.
fn postgres_bin() -> PathBuf {
    let mut found: Vec<PathBuf> = std::fs::read_dir("/usr/lib/postgresql")
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path().join("bin"))
        .filter(|bin| bin.join("initdb").is_file() && bin.join("pg_ctl").is_file())
        .collect();
    found.sort_by_key(|p| p.parent().and_then(|v| v.file_name()?.to_str()?.parse::<u32>().ok()));
    found.pop().unwrap_or_else(|| {
        panic!(
            "PostgreSQL is not installed: no /usr/lib/postgresql/*/bin/initdb. These tests need a real server; \
             install it with `apt-get install -y postgresql` (.ci/run does)"
        )
    })
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// A loopback port nobody listens on now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

impl Postgres {
    /// initdb's a data directory and starts the server on a free loopback port, its unix
    /// socket inside the same directory. Durability is off (`fsync`, `synchronous_commit`):
    /// a test database need not survive a power cut.
    fn start() -> Postgres {
        let bin = postgres_bin();
        let dir = tempfile::tempdir().unwrap();
        let as_postgres = is_root();
        if as_postgres {
            // initdb refuses root: the directory goes to the postgres user.
            let chown = Command::new("chown").args(["-R", "postgres:postgres"]).arg(dir.path()).status().unwrap();
            assert!(chown.success(), "chown of {} to postgres", dir.path().display());
        }
        let mut server = Postgres { bin, dir, port: 0, as_postgres };
        let data = server.dir.path().join("data");
        server.run("initdb", &["-D", data.to_str().unwrap(), "-U", "postgres", "-A", "trust", "--no-sync"]);
        server.port = free_port();
        let options = format!(
            "-p {} -k {} -c listen_addresses=127.0.0.1 -c fsync=off -c synchronous_commit=off",
            server.port,
            server.dir.path().display()
        );
        let log = server.dir.path().join("log");
        server.run(
            "pg_ctl",
            &["-D", data.to_str().unwrap(), "-o", &options, "-l", log.to_str().unwrap(), "-w", "-t", "30", "start"],
        );
        server
    }

    /// One of the server's programs, run as `postgres` if we are root.
    fn command(&self, program: &str) -> Command {
        let path = self.bin.join(program);
        if self.as_postgres {
            let mut c = Command::new("runuser");
            c.args(["-u", "postgres", "--"]).arg(&path);
            c
        } else {
            Command::new(&path)
        }
    }

    /// Runs one of the server's programs, which must succeed.
    fn run(&self, program: &str, args: &[&str]) {
        let mut command = self.command(program);
        let out = command.args(args).current_dir(self.dir.path()).output().unwrap();
        assert!(
            out.status.success(),
            "{program} {args:?}: {}\n{}",
            String::from_utf8_lossy(&out.stderr),
            std::fs::read_to_string(self.dir.path().join("log")).unwrap_or_default()
        );
    }

    /// A fresh database on this server; its URL.
    fn database(&self, name: &str) -> String {
        let port = self.port.to_string();
        self.run("createdb", &["-h", "127.0.0.1", "-p", &port, "-U", "postgres", name]);
        format!("postgres://postgres@127.0.0.1:{}/{name}", self.port)
    }
}

impl Drop for Postgres {
    fn drop(&mut self) {
        let data = self.dir.path().join("data");
        // Immediate: nothing to keep, and no waiting on clients.
        self.command("pg_ctl").args(["-D", data.to_str().unwrap(), "-m", "immediate", "-w", "stop"]).output().ok();
    }
}

/// A running `rheolab worker`, its log in a file; killed on drop.
struct Worker {
    child: Child,
    log: PathBuf,
}

impl Worker {
    fn start(db: &str, dir: &Path, name: &str, extra: &[&str]) -> Worker {
        let log = dir.join(format!("{name}.log"));
        let child = Command::new(env!("CARGO_BIN_EXE_rheolab"))
            .args(["worker", "--db", db, "--threads", "1"])
            .args(extra)
            // Plain log lines, read back by `claimed`.
            .env("NO_COLOR", "1")
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .expect("the rheolab binary starts");
        Worker { child, log }
    }

    /// Runs this worker claimed (the `claimed run=N` lines of its log).
    fn claimed(&self) -> Vec<i64> {
        let log = std::fs::read_to_string(&self.log).unwrap();
        log.lines().filter(|l| l.contains("claimed")).filter_map(|l| field(l, "run")).collect()
    }

    /// Waits for the process to exit, for at most `seconds`.
    fn wait(&mut self, seconds: f64) -> ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(start.elapsed().as_secs_f64() < seconds, "worker still running after {seconds} s");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn signal(&self, name: &str) {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill").args([name, &pid]).status().unwrap().success());
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

/// `key=N` in a log line.
fn field(line: &str, key: &str) -> Option<i64> {
    let at = line.find(&format!(" {key}="))? + key.len() + 2;
    line[at..].split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}

fn runs_of(created: &Value) -> Vec<i64> {
    created["runs"].as_array().unwrap().iter().map(|r| r.as_i64().unwrap()).collect()
}

#[test]
fn postgres_sweep_is_drained_by_three_workers_each_run_once() {
    let pg = Postgres::start();
    let db = pg.database("sweep");
    let server = Server::start(&db, &["--workers", "0"]);
    assert_eq!(server.json("/health")["workers"], 0);
    let strains: Vec<f64> = (1..=20).map(|k| k as f64 * 0.01).collect();
    let sweep = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": strains}});
    let (status, created) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 201, "{created}");
    let (sweep_id, runs) = (created["id"].as_i64().unwrap(), runs_of(&created));
    assert_eq!(runs.len(), 20);

    let started = Instant::now();
    let mut workers: Vec<Worker> =
        (0..3).map(|k| Worker::start(&db, pg.dir.path(), &format!("w{k}"), &["--until-empty"])).collect();
    for w in &mut workers {
        let status = w.wait(120.0);
        assert!(status.success(), "{status}: {}", std::fs::read_to_string(&w.log).unwrap());
    }
    eprintln!("20-point sweep, 3 worker processes: {:.2} s", started.elapsed().as_secs_f64());

    let done = server.json(&format!("/sweeps/{sweep_id}"));
    assert_eq!(done["state"], "completed", "{done}");
    assert_eq!(done["counts"]["completed"], 20, "{done}");
    for id in &runs {
        let run = server.json(&format!("/runs/{id}"));
        assert_eq!((run["state"].as_str(), run["attempts"].as_i64()), (Some("completed"), Some(1)), "run {id}");
    }
    // Each run claimed once, over all the workers, and more than one worker took part.
    let mut claimed: Vec<i64> = workers.iter().flat_map(Worker::claimed).collect();
    claimed.sort();
    assert_eq!(claimed, runs, "claims over the workers");
    assert!(workers.iter().filter(|w| !w.claimed().is_empty()).count() >= 2, "one worker did all the runs");
    // One rheometer-table row per run: no run's results were written twice.
    assert_eq!(server.json(&format!("/sweeps/{sweep_id}/moduli"))["moduli"].as_array().unwrap().len(), 20);
}

#[test]
fn postgres_run_of_a_dead_worker_is_finished_by_another_and_ends_once() {
    let pg = Postgres::start();
    let db = pg.database("kill");
    let server = Server::start(&db, &["--workers", "0"]);
    // A 3 s lease keeps the test short; the default is 10 s.
    let lease = ["--lease-s", "3"];
    let (_, created) = server.post_json("/experiments", &tiny(4, 0.05));
    let run = format!("/runs/{}", created["id"]);
    let mut first = Worker::start(&db, pg.dir.path(), "first", &lease);
    server.wait_running(&run);
    let second = Worker::start(&db, pg.dir.path(), "second", &lease);
    first.signal("-KILL");
    let killed = Instant::now();
    first.wait(10.0);
    let taken = server.wait(&run, |v| v["attempts"] == 2);
    let takeover = killed.elapsed().as_secs_f64();
    eprintln!("takeover of a killed worker's run, lease 3 s: {takeover:.2} s");
    assert_eq!(taken["state"], "running", "{taken}");
    // The lease was held until it lapsed (heartbeats every 0.5 s), then taken at once.
    assert!((2.0..6.0).contains(&takeover), "taken over after {takeover} s");
    let done = server.wait(&run, ended);
    assert_eq!((done["state"].as_str(), done["attempts"].as_i64()), (Some("completed"), Some(2)), "{done}");
    assert_eq!(second.claimed(), vec![created["id"].as_i64().unwrap()]);
    assert_eq!(server.json(&format!("{run}/moduli"))["moduli"].as_array().unwrap().len(), 1);

    // A worker frozen past its lease (SIGSTOP) loses its run; woken up, it drops its result.
    let (_, created) = server.post_json("/experiments", &tiny(4, 0.06));
    let run = format!("/runs/{}", created["id"]);
    server.wait_running(&run);
    let third = Worker::start(&db, pg.dir.path(), "third", &lease);
    second.signal("-STOP");
    server.wait(&run, |v| v["attempts"] == 2);
    second.signal("-CONT");
    let done = server.wait(&run, ended);
    assert_eq!((done["state"].as_str(), done["attempts"].as_i64()), (Some("completed"), Some(2)), "{done}");
    assert_eq!(third.claimed(), vec![created["id"].as_i64().unwrap()]);
    let start = Instant::now();
    while !std::fs::read_to_string(&second.log).unwrap().contains("result dropped") {
        assert!(start.elapsed() < Duration::from_secs(10), "the woken worker did not drop its result");
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_eq!(server.json(&format!("{run}/moduli"))["moduli"].as_array().unwrap().len(), 1);
}

#[test]
fn postgres_cancel_reaches_a_worker_process_and_a_stopped_worker_gives_its_run_back() {
    let pg = Postgres::start();
    let db = pg.database("cancel");
    let server = Server::start(&db, &["--workers", "0"]);
    let (_, long) = server.post_json("/experiments", &tiny(200, 0.05));
    let long = format!("/runs/{}", long["id"]);
    let mut worker = Worker::start(&db, pg.dir.path(), "w", &[]);
    server.wait_running(&long);
    server.cancel_promptly(&long);

    // SIGTERM mid-run: the worker puts its run back in the queue and exits cleanly.
    let (_, next) = server.post_json("/experiments", &tiny(201, 0.05));
    let next = format!("/runs/{}", next["id"]);
    server.wait_running(&next);
    worker.signal("-TERM");
    let status = worker.wait(10.0);
    assert!(status.success(), "{status}: {}", std::fs::read_to_string(&worker.log).unwrap());
    let back = server.json(&next);
    assert_eq!((back["state"].as_str(), back["attempts"].as_i64()), (Some("queued"), Some(1)), "{back}");
}

#[test]
fn postgres_routes_runs_to_the_engine_their_spec_asks_for() {
    let pg = Postgres::start();
    let db = pg.database("engines");
    let server = Server::start(&db, &["--workers", "0"]);
    crate::lammps_engine::routing(&server, &db);
}

#[test]
fn postgres_identical_sweeps_posted_at_once_to_two_front_ends_make_one() {
    let pg = Postgres::start();
    let db = pg.database("dedupe");
    let fronts = [Server::start(&db, &["--workers", "0"]), Server::start(&db, &["--workers", "0"])];
    let sweep = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.02, 0.03]}});
    let answers: Vec<(u16, Value)> = std::thread::scope(|s| {
        let posts: Vec<_> = (0..10)
            .map(|k| {
                s.spawn({
                    let (front, sweep) = (&fronts[k % 2], &sweep);
                    move || front.post_json("/sweeps", sweep)
                })
            })
            .collect();
        posts.into_iter().map(|p| p.join().unwrap()).collect()
    });
    let ids: std::collections::BTreeSet<i64> = answers.iter().map(|(_, v)| v["id"].as_i64().unwrap()).collect();
    assert_eq!(ids.len(), 1, "{answers:?}");
    assert_eq!(answers.iter().filter(|(status, _)| *status == 201).count(), 1, "{answers:?}");
    assert_eq!(fronts[0].json("/runs?limit=100")["runs"].as_array().unwrap().len(), 3);
}

#[test]
fn a_database_url_of_an_unknown_kind_is_refused_by_name() {
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab"))
        .args(["worker", "--db", "mysql://lab@db/rheolab", "--until-empty"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mysql://lab@db/rheolab") && err.contains("postgres://"), "{err}");

    // SQLite serves as a pure front end too.
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(&dir.path().join("r.db"), &["--workers", "0"]);
    let health = server.json("/health");
    assert_eq!((health["status"].as_str(), health["workers"].as_i64()), (Some("ok"), Some(0)), "{health}");
}
