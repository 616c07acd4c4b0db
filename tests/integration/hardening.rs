//! The service under hostile or careless input (issue 22): each test is an attack or a misuse
//! that broke the service before, answered now with a documented 4xx and the server still up.

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use crate::service::{raw_status, tiny, Server};

/// A fresh database in a temporary directory.
fn fresh() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("r.db");
    (dir, db)
}

/// An oscillatory spec with an 11.1 m gap: about 1.6e6 particles (under the 2e6 run limit),
/// the pre-flight that took 77 s and 901 MB.
fn huge_gap() -> Value {
    let mut spec = tiny(2, 0.01);
    spec["geometry"]["gap"] = json!(11.1);
    spec
}

#[test]
fn a_26_kb_axis_path_is_refused_and_the_server_stays_up() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let path = vec!["a"; 13_000].join(".");
    let body = json!({"base": {}, "axes": {path: [1]}});
    let (status, problem) = server.post_json("/sweeps", &body);
    assert!((400..500).contains(&status), "{status}: {problem}");
    assert_eq!(server.get("/health").0, 200);
}

#[test]
fn a_preflight_over_its_memory_budget_is_refused_at_once_naming_the_limit() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let asked = Instant::now();
    let (status, kind, text) = server.post("/check", &huge_gap().to_string(), None);
    // Refused on the estimate, before anything is built: well under a second of work; 5 s
    // leaves room for a loaded machine and is far below the 77 s the build took.
    assert!(asked.elapsed() < Duration::from_secs(5), "answered after {:?}", asked.elapsed());
    assert_eq!((status, kind.as_str()), (422, "application/problem+json"), "{text}");
    let problem: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(problem["type"], "/problems/preflight-budget", "{problem}");
    assert_eq!(problem["field"], "lattice.dl");
    assert!(problem["allowed"].as_str().unwrap().contains("250000 particles in a pre-flight"), "{problem}");
    // As a run it is queued, for its worker to pre-flight.
    let (status, queued) = server.post_json("/experiments", &huge_gap());
    assert_eq!((status, &queued["preflighted"]), (201, &json!(false)), "{queued}");
}

#[test]
fn a_preflight_over_its_time_budget_is_answered_503_holds_its_permit_and_sigterm_still_stops_the_server() {
    let (_dir, db) = fresh();
    let server =
        Server::start(&db, &["--workers", "0", "--max-preflight-particles", "2000000", "--preflight-timeout-s", "1"]);
    let asked = Instant::now();
    let (status, _, text) = server.post("/check", &huge_gap().to_string(), None);
    // The budget is 1 s; 4 s allows for a loaded machine.
    assert!(asked.elapsed() < Duration::from_secs(4), "answered after {:?}", asked.elapsed());
    assert_eq!(status, 503, "{text}");
    let problem: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(problem["type"], "/problems/preflight-timeout", "{problem}");
    // The build goes on and keeps the one pre-flight permit: the next pre-flight, however
    // small, waits its budget out too.
    let (status, _, text) = server.post("/check", &tiny(2, 0.01).to_string(), None);
    assert_eq!(status, 503, "{text}");
    let mut server = server;
    let child = server.child.as_mut().unwrap();
    let signalled = Instant::now();
    assert!(Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap().success());
    loop {
        if let Some(exit) = child.try_wait().unwrap() {
            assert!(exit.success(), "{exit}");
            break;
        }
        // A few seconds: the grace period of open requests is 3 s and the exit waits 1 s for
        // blocking work; the build itself would take more than a minute.
        assert!(signalled.elapsed() < Duration::from_secs(8), "still running {:?} after SIGTERM", signalled.elapsed());
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn too_many_range_filters_get_400_naming_the_limit() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let query: Vec<String> = (0..999).map(|k| format!("min.p{k}=1")).collect();
    let (status, kind, text) = server.get(&format!("/runs?{}", query.join("&")));
    assert_eq!((status, kind.as_str()), (400, "application/problem+json"), "{text}");
    assert!(text.contains("at most 32 parameter ranges"), "{text}");
    let query: Vec<String> = (0..32).map(|k| format!("min.p{k}=1")).collect();
    assert_eq!(server.get(&format!("/runs?{}", query.join("&"))).0, 200);
}

#[test]
fn fifty_simultaneous_submissions_of_a_new_spec_make_one_run() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let spec = tiny(3, 0.02).to_string();
    let answers: Vec<(u16, Value)> = std::thread::scope(|scope| {
        let threads: Vec<_> = (0..50)
            .map(|_| {
                scope.spawn(|| {
                    let (status, _, text) = server.post("/experiments", &spec, None);
                    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
                })
            })
            .collect();
        threads.into_iter().map(|t| t.join().unwrap()).collect()
    });
    let created = answers.iter().filter(|a| a.0 == 201).count();
    assert_eq!(created, 1, "{answers:?}");
    assert!(answers.iter().all(|a| a.0 == 201 || a.0 == 200), "{answers:?}");
    let id = &answers.iter().find(|a| a.0 == 201).unwrap().1["id"];
    assert!(answers.iter().all(|a| &a.1["id"] == id), "every answer names the one run: {answers:?}");
    assert_eq!(server.json("/runs")["runs"].as_array().unwrap().len(), 1);
}

/// Sockets a process holds open (its descriptors that are sockets).
fn sockets(pid: u32) -> usize {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .unwrap()
        .filter_map(|fd| std::fs::read_link(fd.ok()?.path()).ok())
        .filter(|target| target.to_string_lossy().starts_with("socket:"))
        .count()
}

#[test]
fn half_sent_requests_are_capped_and_timed_out() {
    use std::io::{Read, Write};
    let (_dir, db) = fresh();
    let server = Server::start(&db, &["--workers", "0", "--max-connections", "20", "--header-timeout-s", "1"]);
    let pid = server.child.as_ref().unwrap().id();
    // Serving (its signal handlers and store set up), before counting.
    assert_eq!(server.get("/health").0, 200);
    let before = sockets(pid);
    let host = server.base.strip_prefix("http://").unwrap().split('/').next().unwrap().to_string();
    let slow: Vec<std::net::TcpStream> = (0..100)
        .map(|_| {
            let mut s = std::net::TcpStream::connect(&host).unwrap();
            s.write_all(b"GET /api/v1/health HTTP/1.1\r\nHost: ").unwrap();
            s
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    let held = sockets(pid) - before;
    // The cap is 20 connections: one socket each, the rest wait in the kernel's backlog.
    assert!(held <= 20, "{held} sockets held by 100 half-sent requests");
    // Each round of 20 half-sent requests is dropped after the 1 s header timeout, so a whole
    // request queued behind the 100 is answered after about 5 s; 20 s allows a loaded machine.
    let started = Instant::now();
    assert_eq!(server.get("/health").0, 200);
    assert!(started.elapsed() < Duration::from_secs(20), "answered after {:?}", started.elapsed());
    let mut first = &slow[0];
    first.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut rest = Vec::new();
    // Closed by the server: end of stream (or a reset), never a 200.
    let read = first.read_to_end(&mut rest);
    assert!(read.is_err() || !String::from_utf8_lossy(&rest).contains("200 OK"), "{rest:?}");
}

#[test]
fn a_locked_database_gives_503_with_retry_after_and_health_says_so() {
    use sqlx::{Connection, Executor};
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let mut holder = runtime.block_on(async {
        let mut conn = sqlx::SqliteConnection::connect(&format!("sqlite:{}", db.display())).await.unwrap();
        conn.execute("BEGIN IMMEDIATE").await.unwrap();
        conn
    });
    let (status, kind, text) = server.get("/health");
    assert_eq!((status, kind.as_str()), (503, "application/json"), "{text}");
    let health: Value = serde_json::from_str(&text).unwrap();
    assert_eq!((&health["database"], &health["status"]), (&json!("locked"), &json!("degraded")), "{health}");
    let url = format!("{}/experiments", server.base);
    let response =
        server.agent.post(&url).header("Content-Type", "application/json").send(tiny(2, 0.01).to_string()).unwrap();
    assert_eq!(response.status().as_u16(), 503);
    assert_eq!(response.headers().get("retry-after").and_then(|v| v.to_str().ok()), Some("5"));
    let (_, _, text) = crate::service::answer("POST", &url, response);
    // The cause stays in the log: no SQLite error text in the answer.
    assert!(text.contains("database-busy") && !text.contains("error returned from database"), "{text}");
    runtime.block_on(async { holder.execute("ROLLBACK").await.unwrap() });
    assert_eq!(server.json("/health")["database"], "ok");
}

/// What `serve` on the database `db` answers at once (it must not start).
fn refused_start(db: &std::path::Path) -> String {
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let started = Instant::now();
    let error = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let config = rheolab::service::Config::new(db.to_str().unwrap());
        rheolab::service::serve(listener, config, std::future::pending()).await.unwrap_err()
    });
    // At once: not the pool's acquire timeout (30 s before).
    assert!(started.elapsed() < Duration::from_secs(5), "refused after {:?}", started.elapsed());
    format!("{error:#}")
}

#[test]
fn a_corrupt_or_empty_database_or_a_second_server_is_refused_at_start_with_its_cause() {
    let dir = tempfile::tempdir().unwrap();
    let corrupt = dir.path().join("corrupt.db");
    std::fs::write(&corrupt, vec![0x5a; 8192]).unwrap();
    let message = refused_start(&corrupt);
    assert!(message.contains("not a usable SQLite database"), "{message}");
    let empty = dir.path().join("empty.db");
    std::fs::write(&empty, b"").unwrap();
    let message = refused_start(&empty);
    assert!(message.contains("exists and is empty"), "{message}");
    // A new file is created and taken; a second server on it is refused.
    let db = dir.path().join("new.db");
    let first = Server::spawn(&db, |c| c.jobs.workers = 0);
    let message = refused_start(&db);
    assert!(message.contains("another rheolab server"), "{message}");
    drop(first);
    drop(Server::spawn(&db, |c| c.jobs.workers = 0));
}

#[test]
fn contract_drifts_get_documented_4xx_problems() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let (_, created) = server.post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.periods": [2]}}));
    let sweep = created["id"].as_i64().unwrap();
    for (path, status, field) in [
        ("/runs?limit=0".to_string(), 400, "limit"),
        ("/sweeps?offset=-5".to_string(), 400, "offset"),
        ("/runs?sweep=99999999999999999999".to_string(), 400, "sweep"),
        (format!("/sweeps/{sweep}/moduli?format=null&format=null"), 400, "format"),
        (format!("/sweeps/{sweep}/moduli?format=xml"), 400, "format"),
        (format!("/sweeps/{sweep}/phase-map?x=&y=fluid.c"), 400, "x"),
    ] {
        let (got, kind, text) = server.get(&path);
        assert_eq!((got, kind.as_str()), (status, "application/problem+json"), "{path}: {text}");
        let problem: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(problem["field"], field, "{path}: {problem}");
    }
    let (status, kind, text) = server.post("/experiments", "{}", None);
    assert_eq!((status, kind.as_str()), (422, "application/problem+json"), "{text}");
    assert!(text.contains("scene"), "{text}");
}

#[test]
fn answers_carry_security_headers_and_errors_are_problems() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    for path in ["/", "/index.html", "/api/v1/health", "/api/v1/runs/999"] {
        let url = format!("{}{path}", server.base.trim_end_matches("/api/v1"));
        let response = server.agent.get(&url).call().unwrap();
        let header = |name: &str| response.headers().get(name).and_then(|v| v.to_str().ok()).unwrap_or("").to_string();
        assert_eq!(header("x-content-type-options"), "nosniff", "{path}");
        assert_eq!(header("x-frame-options"), "DENY", "{path}");
        let policy = header("content-security-policy");
        assert!(policy.contains("frame-ancestors 'none'") && policy.contains("script-src 'self' 'sha256-"), "{policy}");
        crate::service::answer("GET", &url, response);
    }
    // 405: a problem, the allowed methods still named.
    let url = format!("{}/experiments", server.base);
    let response = server.agent.get(&url).call().unwrap();
    assert_eq!(response.status().as_u16(), 405);
    assert!(response.headers().get("allow").is_some());
    let (_, kind, text) = crate::service::answer("GET", &url, response);
    assert_eq!(kind, "application/problem+json", "{text}");
    // A key given twice in one object.
    let (status, _, text) = server.post("/check", r#"{"scene":"pipe","scene":"oscillatory_shear"}"#, None);
    assert_eq!(status, 400, "{text}");
    assert!(text.contains("twice"), "{text}");
    // A sweep's base is validated before it is stored, even where an axis overrides it.
    let mut base = tiny(2, 0.01);
    base["drive"]["strain_amplitude"] = json!(-1.0);
    let (status, problem) =
        server.post_json("/sweeps", &json!({"base": base, "axes": {"drive.strain_amplitude": [0.01]}}));
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["field"], "base.drive.strain_amplitude", "{problem}");
}

#[test]
fn cancelling_an_ended_run_or_sweep_is_409_and_a_sweep_cancels_all_its_runs() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let (_, created) = server
        .post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.1, 1.0]}}));
    let sweep = created["id"].as_i64().unwrap();
    let (status, asked) = server.post_json(&format!("/sweeps/{sweep}/cancel"), &json!({}));
    assert_eq!((status, &asked["cancel_requested"]), (200, &json!(3)), "{asked}");
    let summary = server.json(&format!("/sweeps/{sweep}"));
    assert_eq!((&summary["state"], &summary["counts"]["cancelled"]), (&json!("completed"), &json!(3)), "{summary}");
    assert_eq!(server.post_json(&format!("/sweeps/{sweep}/cancel"), &json!({})).0, 409);
    let run = created["runs"][0].as_i64().unwrap();
    let (status, problem) = server.post_json(&format!("/runs/{run}/cancel"), &json!({}));
    assert_eq!(status, 409, "{problem}");
    assert_eq!(server.post_json("/sweeps/999/cancel", &json!({})).0, 404);
}

#[test]
fn a_run_whose_cancel_was_asked_before_a_kill_ends_cancelled_with_its_finish_time() {
    use sqlx::{Connection, Executor};
    let (_dir, db) = fresh();
    let server = Server::start(&db, &["--workers", "1"]);
    let (_, run) = server.post_json("/experiments", &tiny(200, 0.05));
    let path = format!("/runs/{}", run["id"]);
    server.wait_running(&path);
    let mut server = server;
    let child = server.child.as_mut().unwrap();
    assert!(Command::new("kill").args(["-9", &child.id().to_string()]).status().unwrap().success());
    child.wait().unwrap();
    drop(server);
    // The cancel reached the database, the worker died before it saw it.
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    runtime.block_on(async {
        let mut conn = sqlx::SqliteConnection::connect(&format!("sqlite:{}", db.display())).await.unwrap();
        conn.execute("UPDATE runs SET cancel_requested = TRUE").await.unwrap();
    });
    let server = Server::start(&db, &["--workers", "0"]);
    let ended = server.json(&path);
    assert_eq!(ended["state"], "cancelled", "{ended}");
    assert!(ended["finished_ms"].as_i64().is_some_and(|t| t >= ended["created_ms"].as_i64().unwrap()), "{ended}");
}

#[test]
fn the_binary_serves_its_dashboard_from_any_working_directory() {
    let (dir, db) = fresh();
    let server = Server::start_in(&db, &["--workers", "0"], Some(dir.path()));
    let site = server.base.trim_end_matches("/api/v1").to_string();
    let host = site.strip_prefix("http://").unwrap().to_string();
    assert_eq!(raw_status(&server.base, &format!("GET / HTTP/1.1\r\nHost: {host}"), ""), 200);
    let page = server.agent.get(format!("{site}/")).call().unwrap().body_mut().read_to_string().unwrap();
    assert!(page.contains("<script src=\"/app.js\"></script>"), "{page}");
    let script = server.agent.get(format!("{site}/app.js")).call().unwrap().body_mut().read_to_string().unwrap();
    assert!(script.contains("async function api("), "{script}");
}

#[test]
fn a_spec_whose_lengths_round_below_the_cutoff_is_a_422_naming_the_field_not_a_panic() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    // dL = 5e-4 m, h = 1.95 dL: 1.1e-3 m passes "≥ 1.1 h" (1.07e-3 m) but rounds to two whole
    // cells, 1.0e-3 m, shorter than cutoff + skin; the pre-flight panicked in the slab layout.
    let plate = json!({
        "scene": "oscillatory_shear",
        "lattice": {"kind": "fcc", "dl": 5e-4},
        "geometry": {"gap": 5e-3, "length_x": 1.1e-3, "length_z": 1.1e-3},
        "drive": {"strain_amplitude": 0.05, "angular_frequency": 2.0}
    });
    let pipe = json!({
        "scene": "pipe",
        "lattice": {"kind": "fcc", "dl": 5e-4},
        "geometry": {"radius": 3e-3, "length": 1.1 * 1.95 * 5e-4},
        "drive": {"body_force": 0.01}
    });
    for (spec, field) in [(plate, "geometry.length_x"), (pipe, "geometry.length")] {
        for route in ["/check", "/experiments"] {
            let (status, kind, text) = server.post(route, &spec.to_string(), None);
            assert_eq!((status, kind.as_str()), (422, "application/problem+json"), "{route}: {text}");
            let problem: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(problem["field"], field, "{route}: {problem}");
        }
    }
}

#[test]
fn a_wrongly_typed_field_is_named_with_its_value() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| c.jobs.workers = 0);
    let mut spec = tiny(2, 0.01);
    spec["fluid"] = json!({"rho0": "1000"});
    let (status, problem) = server.post_json("/check", &spec);
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["field"], "fluid.rho0", "{problem}");
    assert!(problem["value"].as_str().unwrap().contains("1000"), "{problem}");
}

#[test]
fn a_method_no_route_takes_is_405_whatever_its_headers_and_a_post_still_needs_the_token() {
    let (_dir, db) = fresh();
    let server = Server::spawn(&db, |c| {
        c.jobs.workers = 0;
        c.token = Some("s3cret".into());
    });
    let host = server.base.strip_prefix("http://").unwrap().split('/').next().unwrap().to_string();
    for method in ["PUT", "DELETE", "PATCH", "TRACE", "QUERY"] {
        let head = format!("{method} /api/v1/experiments HTTP/1.1\r\nHost: {host}");
        assert_eq!(raw_status(&server.base, &head, ""), 405, "{method}");
    }
    let head = format!("POST /api/v1/health HTTP/1.1\r\nHost: {host}");
    assert_eq!(raw_status(&server.base, &head, ""), 405, "a POST to a route that takes none");
    let head = format!("POST /api/v1/experiments HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json");
    assert_eq!(raw_status(&server.base, &head, &tiny(2, 0.01).to_string()), 401);
}
