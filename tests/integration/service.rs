//! The service end to end over HTTP on a real SQLite file: in process (`rheolab::service::serve`
//! on a runtime of the test's own, on 127.0.0.1:0), and the real binary where the process
//! matters (kill -9, signals, the working directory).

use std::ffi::OsStr;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use rheolab::service::Config;
use serde_json::{json, Value};

/// How long a test waits for the service before it calls it hung, in s. A wait is a guard
/// against a hang, not a measurement of speed (benchmarks measure that): the longest, for a
/// sweep or a calibration of ten runs, is under a minute on two 2 GHz cores with another test
/// beside them, so 300 s does not mistake a slow machine for a hang. (Guards of 40 s failed
/// CI when a run took 60 s on such a machine.)
pub(crate) const HANG_S: f64 = 300.0;

/// A running server, stopped on drop: the binary (killed) or in process (shut down).
pub(crate) struct Server {
    /// The `rheolab serve` process, when it is one.
    pub(crate) child: Option<Child>,
    /// The in-process server's stop signal and thread.
    in_process: Option<(tokio::sync::oneshot::Sender<()>, std::thread::JoinHandle<anyhow::Result<()>>)>,
    pub(crate) base: String,
    pub(crate) agent: ureq::Agent,
}

fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(30)))
        .build()
        .into()
}

impl Server {
    /// Starts the binary on a free loopback port with the database `db` (a path or URL) and
    /// reads the bound address from its first line.
    pub(crate) fn start(db: &(impl AsRef<OsStr> + ?Sized), extra: &[&str]) -> Server {
        Server::start_in(db, extra, None)
    }

    /// [`Server::start`] with the working directory `cwd`.
    pub(crate) fn start_in(db: &(impl AsRef<OsStr> + ?Sized), extra: &[&str], cwd: Option<&std::path::Path>) -> Server {
        let mut command = Command::new(env!("CARGO_BIN_EXE_rheolab"));
        command
            .args(["serve", "--addr", "127.0.0.1:0", "--threads", "1", "--db"])
            .arg(db.as_ref())
            .args(extra)
            .env_remove("RHEOLAB_TOKEN")
            .stdout(Stdio::piped())
            .stderr(Stdio::null());
        if let Some(dir) = cwd {
            command.current_dir(dir);
        }
        let mut child = command.spawn().expect("the rheolab binary starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let base = line.trim().strip_prefix("listening on ").unwrap_or_else(|| panic!("no address in {line:?}"));
        Server { child: Some(child), in_process: None, base: format!("{base}/api/v1"), agent: agent() }
    }

    /// Serves in this process, on a runtime of its own, the database `db` (a fresh file for
    /// each test) with one thread per worker and the defaults of [`Config::new`] as
    /// `configure` leaves them.
    pub(crate) fn spawn(db: &std::path::Path, configure: impl FnOnce(&mut Config)) -> Server {
        // The server's log goes to the test's output, shown when a test fails.
        tracing_subscriber::fmt().with_test_writer().with_env_filter("info,sqlx=warn").try_init().ok();
        let mut config = Config::new(db.to_str().unwrap());
        config.jobs.threads = 1;
        configure(&mut config);
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        listener.set_nonblocking(true).unwrap();
        let base = format!("http://{}/api/v1", listener.local_addr().unwrap());
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let thread = std::thread::spawn(move || {
            let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;
            let served = runtime.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(listener)?;
                rheolab::service::serve(listener, config, async {
                    stopped.await.ok();
                })
                .await
            });
            runtime.shutdown_timeout(Duration::from_secs(1));
            served
        });
        let server = Server { child: None, in_process: Some((stop, thread)), base, agent: agent() };
        // The store opens after the listener is bound: wait until it answers.
        server.wait("/health", |v| v["status"] == "ok");
        server
    }

    /// GET: (status, content type, body).
    pub(crate) fn get(&self, path: &str) -> (u16, String, String) {
        self.get_with(path, "application/json")
    }

    pub(crate) fn get_with(&self, path: &str, accept: &str) -> (u16, String, String) {
        let url = format!("{}{path}", self.base);
        answer("GET", &url, self.agent.get(&url).header("Accept", accept).call().unwrap())
    }

    pub(crate) fn post(&self, path: &str, body: &str, token: Option<&str>) -> (u16, String, String) {
        let url = format!("{}{path}", self.base);
        let mut request = self.agent.post(&url).header("Content-Type", "application/json");
        if let Some(t) = token {
            request = request.header("Authorization", format!("Bearer {t}"));
        }
        answer("POST", &url, request.send(body).unwrap())
    }

    pub(crate) fn json(&self, path: &str) -> Value {
        let (status, _, body) = self.get(path);
        assert_eq!(status, 200, "GET {path}: {body}");
        serde_json::from_str(&body).unwrap()
    }

    pub(crate) fn post_json(&self, path: &str, body: &Value) -> (u16, Value) {
        let (status, _, text) = self.post(path, &body.to_string(), None);
        (status, serde_json::from_str(&text).unwrap_or(Value::Null))
    }

    /// Polls `GET path` until `done` holds, and fails the test when [`HANG_S`] pass first.
    pub(crate) fn wait(&self, path: &str, done: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            let v = self.json(path);
            if done(&v) {
                return v;
            }
            assert!(start.elapsed().as_secs_f64() < HANG_S, "{path} not done after {HANG_S} s: {v}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Waits until the run at `path` is running and has made progress.
    pub(crate) fn wait_running(&self, path: &str) {
        self.wait(path, |v| v["state"] == "running" && v["progress"].as_f64().unwrap() > 0.0);
    }

    /// Cancels the running run at `path` and checks that it ends `cancelled` within 5 s (a
    /// run checks its flag every step and a worker looks at the store every 0.5 s, so 5 s
    /// leaves room for a loaded CI machine without hiding a cancel that is never seen).
    pub(crate) fn cancel_promptly(&self, path: &str) {
        let asked = Instant::now();
        let (status, _) = self.post_json(&format!("{path}/cancel"), &json!({}));
        assert_eq!(status, 200);
        let run = self.wait(path, ended);
        assert_eq!(run["state"], "cancelled", "{run}");
        assert!(asked.elapsed() < Duration::from_secs(5), "cancelled after {:?}", asked.elapsed());
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(child) = &mut self.child {
            child.kill().ok();
            child.wait().ok();
        }
        if let Some((stop, thread)) = self.in_process.take() {
            stop.send(()).ok();
            let served = thread.join();
            if !std::thread::panicking() {
                served.expect("the server thread does not panic").expect("the server ends cleanly");
            }
        }
    }
}

/// The (status, content type, body) of the answer to `method url`, checked against the
/// service's contract ([`crate::contract::check`]).
pub(crate) fn answer(method: &str, url: &str, mut response: ureq::http::Response<ureq::Body>) -> (u16, String, String) {
    let status = response.status().as_u16();
    let kind = response.headers().get("content-type").and_then(|v| v.to_str().ok()).unwrap_or("").to_string();
    let body = response.body_mut().read_to_string().unwrap();
    crate::contract::check(method, url, status, &kind, &body);
    (status, kind, body)
}

/// Status of a POST that announces a 2 MB body (over the 1 MiB limit) and sends none: the
/// server must answer before reading it.
fn announce_big_body(base: &str) -> u16 {
    use std::io::{Read, Write};
    let rest = base.strip_prefix("http://").unwrap();
    let (host, prefix) = rest.split_once('/').unwrap();
    let mut stream = std::net::TcpStream::connect(host).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let head = format!(
        "POST /{prefix}/experiments HTTP/1.1\r\nHost: {host}\r\nAuthorization: Bearer s3cret\r\n\
         Content-Type: application/json\r\nContent-Length: 2000000\r\n\r\n"
    );
    stream.write_all(head.as_bytes()).unwrap();
    let mut reply = [0u8; 12];
    stream.read_exact(&mut reply).unwrap();
    String::from_utf8_lossy(&reply[9..12]).parse().unwrap()
}

/// A small oscillatory run (about 0.5 s per period on one thread).
pub(crate) fn tiny(periods: u32, strain: f64) -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3}, "eps_cs": 1e-15},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": strain, "angular_frequency": 8.0, "periods": periods, "discard_periods": 1}
    })
}

fn sweep3() -> Value {
    json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01, 0.1, 1.0]}})
}

pub(crate) fn ended(v: &Value) -> bool {
    ["completed", "unstable", "failed", "cancelled"].contains(&v["state"].as_str().unwrap_or(""))
}

#[test]
fn service_runs_a_sweep_and_serves_its_tables_once() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 2);
    let started = Instant::now();
    let (status, created) = server.post_json("/sweeps", &sweep3());
    assert_eq!(status, 201, "{created}");
    let sweep = created["id"].as_i64().unwrap();
    let runs: Vec<i64> = created["runs"].as_array().unwrap().iter().map(|r| r.as_i64().unwrap()).collect();
    assert_eq!(runs.len(), 3);
    let done = server.wait(&format!("/sweeps/{sweep}"), |v| v["state"] == "completed");
    eprintln!("3-point sweep end to end: {:.2} s", started.elapsed().as_secs_f64());
    assert_eq!(done["counts"]["completed"], 3, "{done}");
    assert_eq!(done["progress"], 1.0);

    let table = server.json(&format!("/sweeps/{sweep}/moduli"));
    let rows = table["moduli"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for (row, gamma0) in rows.iter().zip([0.01, 0.1, 1.0]) {
        assert_eq!(row["gamma0"], gamma0);
        assert_eq!(row["omega"], 8.0);
        assert!(row["g_loss"].is_f64() && row["g_storage"].is_f64(), "{row}");
        // One fitted period (two, the first discarded): no batches, so no standard error.
        assert!(row["g_storage_se"].is_null() && row.get("g_loss_se").is_some(), "{row}");
    }
    let (status, kind, csv) = server.get(&format!("/sweeps/{sweep}/moduli?format=csv"));
    assert_eq!(status, 200);
    assert!(kind.starts_with("text/csv"), "{kind}");
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    for unit in ["gamma0 (-)", "omega (rad/s)", "G' (Pa)", "G'' (Pa)", "G' standard error (Pa)", "|eta*| (Pa s)"] {
        assert!(header.contains(unit), "{header}");
    }
    assert_eq!(lines.count(), 3);
    let (_, kind, one) = server.get_with(&format!("/runs/{}/moduli", runs[2]), "text/csv");
    assert!(kind.starts_with("text/csv") && one.lines().count() == 2, "{one}");

    let map = server.json(&format!("/sweeps/{sweep}/phase-map?x=drive.strain_amplitude&y=mu&color=clean"));
    let points = map["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    assert_eq!(points[1]["x"], 0.1);
    assert_eq!(points[1]["y"], 1e-3);

    let run = server.json(&format!("/runs/{}", runs[0]));
    assert_eq!(run["state"], "completed");
    assert_eq!(run["report"]["status"], "completed");
    assert!(run["report"]["result"]["apparent"]["g_loss"].is_f64());
    let (status, _, events) = server.get_with(&format!("/runs/{}/events", runs[0]), "text/event-stream");
    assert_eq!(status, 200);
    assert!(events.contains("event: end") && events.contains("\"completed\""), "{events}");
    let page = server.json(&format!("/runs?sweep={sweep}&state=completed&limit=2"));
    assert_eq!(page["runs"].as_array().unwrap().len(), 2);

    // The same spec again is served from the store, unless asked to run again.
    let (status, again) = server.post_json("/experiments", &tiny(2, 0.01));
    assert_eq!(status, 200, "{again}");
    assert_eq!(again["cached"], true);
    assert_eq!(again["id"], runs[0]);
    let (status, rerun) = server.post_json("/experiments?rerun=true", &tiny(2, 0.01));
    assert_eq!(status, 201, "{rerun}");
    assert_ne!(rerun["id"], runs[0]);

    // The same sweep again is answered from the store: ended at once, the same table.
    let (status, again) = server.post_json("/sweeps", &sweep3());
    assert_eq!((status, again["cached"].as_u64()), (201, Some(3)), "{again}");
    let copy = again["id"].as_i64().unwrap();
    assert_eq!(server.json(&format!("/sweeps/{copy}"))["state"], "completed");
    let first = server.json(&format!("/runs/{}", again["runs"][0]));
    assert_eq!((first["cached_from"].as_i64(), first["attempts"].as_i64()), (Some(runs[0]), Some(0)), "{first}");
    let copied = server.json(&format!("/sweeps/{copy}/moduli"));
    for (a, b) in copied["moduli"].as_array().unwrap().iter().zip(rows) {
        assert_eq!((&a["g_storage"], &a["g_loss"]), (&b["g_storage"], &b["g_loss"]));
    }

    // Parameter ranges: spec paths and groups.
    let within =
        server.json(&format!("/runs?sweep={sweep}&min.drive.strain_amplitude=0.05&max.drive.strain_amplitude=0.5"));
    let ids: Vec<i64> = within["runs"].as_array().unwrap().iter().map(|r| r["id"].as_i64().unwrap()).collect();
    assert_eq!(ids, vec![runs[1]]);
    assert_eq!(server.json(&format!("/runs?sweep={sweep}&max.mu=1e-3"))["runs"].as_array().unwrap().len(), 3);
    assert!(server.json(&format!("/runs?sweep={sweep}&min.mu=2e-3"))["runs"].as_array().unwrap().is_empty());
}

/// A write refused before its body is read (here a 401) answers `Connection: close`: the
/// server drops the connection after it, and a client that kept it alive lost its next request
/// (9 of 100 in the Python client's tests before this).
#[test]
fn a_refused_write_says_the_connection_closes() {
    use std::io::{Read, Write};
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.token = Some("s3cret".into()));
    let authority = server.base.trim_start_matches("http://").split('/').next().unwrap().to_string();
    let body = tiny(2, 0.01).to_string();
    let mut tcp = std::net::TcpStream::connect(&authority).unwrap();
    write!(
        tcp,
        "POST /api/v1/experiments HTTP/1.1\r\nHost: {authority}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut answer = String::new();
    tcp.read_to_string(&mut answer).unwrap();
    let head = answer.split("\r\n\r\n").next().unwrap().to_lowercase();
    assert!(head.starts_with("http/1.1 401"), "{head}");
    assert!(head.contains("connection: close"), "{head}");
}

#[test]
fn service_rejects_bad_input_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| {
        c.token = Some("s3cret".into());
        c.jobs.limits.max_particles = 1000;
    });
    let post = |path: &str, body: &Value| {
        let (status, kind, text) = server.post(path, &body.to_string(), Some("s3cret"));
        (status, kind, serde_json::from_str::<Value>(&text).unwrap_or(Value::Null))
    };
    // POSTs need the token; GETs do not.
    assert_eq!(server.post("/experiments", &tiny(2, 0.01).to_string(), None).0, 401);
    assert_eq!(server.post("/experiments", &tiny(2, 0.01).to_string(), Some("wrong")).0, 401);
    assert_eq!(server.get("/health").0, 200);

    let mut bad = tiny(2, 0.01);
    bad["fluid"]["c"] = json!(-1.0);
    let (status, kind, problem) = post("/experiments", &bad);
    assert_eq!(status, 422);
    assert_eq!(kind, "application/problem+json");
    assert_eq!(problem["field"], "fluid.c");
    assert_eq!(problem["value"], "-1");
    assert!(problem["allowed"].as_str().unwrap().contains("> 0"), "{problem}");

    let (status, _, problem) = post("/sweeps", &json!({"base": bad, "axes": {"drive.strain_amplitude": [0.1]}}));
    assert_eq!(status, 422);
    assert!(problem["field"].as_str().unwrap().contains("fluid.c"), "{problem}");

    // The tiny spec has a few hundred particles; a finer lattice is over the limit.
    let mut big = tiny(2, 0.01);
    big["lattice"]["dl"] = json!(5e-5);
    let (status, _, problem) = post("/experiments", &big);
    assert_eq!(status, 422, "{problem}");
    assert_eq!(problem["field"], "lattice.dl");

    let (status, _, verdict) = post("/check", &tiny(2, 0.01));
    assert_eq!(status, 200);
    assert!(verdict["dt"].as_f64().unwrap() > 0.0 && verdict["cost"]["particles"].as_u64().unwrap() > 0);

    let (status, _, text) = server.post("/experiments", "{not json", Some("s3cret"));
    assert_eq!(status, 400, "{text}");
    assert!(text.contains("JSON"));
    assert_eq!(announce_big_body(&server.base), 413);

    for path in ["/runs/999", "/runs/abc", "/sweeps/999", "/sweeps/999/moduli", "/no/such/route"] {
        let (status, kind, _) = server.get(path);
        assert_eq!((status, kind.as_str()), (404, "application/problem+json"), "{path}");
    }
    for (query, field) in
        [("limit=ten", "limit"), ("limit=0", "limit"), ("offset=-5", "offset"), ("min.pi1=lots", "min.pi1")]
    {
        let (status, kind, body) = server.get(&format!("/runs?{query}"));
        assert_eq!((status, kind.as_str()), (400, "application/problem+json"), "{query}: {body}");
        let problem: Value = serde_json::from_str(&body).unwrap();
        assert_eq!(problem["field"], field, "{problem}");
    }
}

#[test]
fn service_cancels_and_finishes_a_run_after_a_kill() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("r.db");
    let server = Server::start(&db, &["--workers", "1"]);
    // A long run, cancelled once it runs; a second one, queued behind it, cancelled at once.
    let (_, long) = server.post_json("/experiments", &tiny(200, 0.05));
    let (_, queued) = server.post_json("/experiments", &tiny(201, 0.05));
    let long = format!("/runs/{}", long["id"]);
    server.wait_running(&long);
    // Follow the long run's events until it ends.
    let events = {
        let (agent, url) = (server.agent.clone(), format!("{}{long}/events", server.base));
        std::thread::spawn(move || answer("GET", &url, agent.get(&url).call().unwrap()).2)
    };
    let (status, cancelled) = server.post_json(&format!("/runs/{}/cancel", queued["id"]), &json!({}));
    assert_eq!((status, cancelled["state"].as_str()), (200, Some("cancelled")), "{cancelled}");
    server.cancel_promptly(&long);
    let events = events.join().unwrap();
    assert!(events.contains("event: progress") && events.contains("\"running\""), "{events}");
    assert!(events.trim_end().ends_with("\"state\":\"cancelled\"}"), "{events}");

    // Killed mid-run, the server requeues the run on restart and finishes it.
    let (_, next) = server.post_json("/experiments", &tiny(8, 0.05));
    let next = format!("/runs/{}", next["id"]);
    server.wait_running(&next);
    let mut server = server;
    let child = server.child.as_mut().unwrap();
    assert!(Command::new("kill").args(["-9", &child.id().to_string()]).status().unwrap().success());
    child.wait().unwrap();
    drop(server);
    let server = Server::start(&db, &["--workers", "1"]);
    let run = server.wait(&next, ended);
    assert_eq!(run["state"], "completed", "{run}");
    assert_eq!(run["attempts"], 2);
}

/// Every operation of the generated contract, called once on a server holding a completed
/// sweep: none is missing from the router, and every answer conforms to the contract (the
/// check of [`answer`]).
#[test]
fn service_answers_every_operation_of_its_contract() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |_| {});
    let doc = server.json("/openapi.json");
    let sweep = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.02]}});
    let (_, created) = server.post_json("/sweeps", &sweep);
    let (sweep_id, run_id) = (created["id"].as_i64().unwrap(), created["runs"][0].as_i64().unwrap());
    server.wait(&format!("/sweeps/{sweep_id}"), |v| v["state"] == "completed");
    let dataset = json!({"name": "d", "csv": "omega (rad/s),G' (Pa),G'' (Pa)\n1,2,3\n"});
    let dataset_id = server.post_json("/datasets", &dataset).1["id"].as_i64().unwrap();
    let two = json!({"name": "two", "csv": "omega (rad/s),G' (Pa),G'' (Pa)\n8,2e-3,1e-2\n16,2e-3,2e-2\n"});
    let two = server.post_json("/datasets", &two).1["id"].as_i64().unwrap();
    let (status, calibration) =
        server.post_json("/calibrations", &json!({"dataset": two, "base": tiny(2, 0.01), "budget": 10}));
    assert_eq!(status, 201, "{calibration}");

    for (path, item) in doc["paths"].as_object().unwrap() {
        let path = path.strip_prefix("/api/v1").unwrap_or_else(|| panic!("{path} is not under /api/v1"));
        let id = match path {
            p if p.starts_with("/sweeps/") => sweep_id,
            p if p.starts_with("/datasets/") => dataset_id,
            p if p.starts_with("/calibrations/") => calibration["id"].as_i64().unwrap(),
            _ => run_id,
        };
        let figure = if path.starts_with("/sweeps/") { "moduli" } else { "stress" };
        let mut url = path.replace("{id}", &id.to_string()).replace("{name}", figure);
        if path.ends_with("phase-map") {
            url.push_str("?x=drive.strain_amplitude&y=fluid.c");
        }
        for method in item.as_object().unwrap().keys() {
            let (status, _, body) = match method.as_str() {
                "get" => server.get(&url),
                "post" if path == "/sweeps" => server.post(&url, &sweep.to_string(), None),
                "post" => server.post(&url, &tiny(2, 0.01).to_string(), None),
                other => panic!("unexpected method {other} of {path}"),
            };
            assert!(status != 404 && status != 405, "{method} {url}: {status} {body}");
        }
    }
}

#[test]
fn service_stores_an_unstable_pipe_run_and_a_collapse_with_their_tables() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |_| {});
    // The paper's pipe pushed to f = 50 m/s²: stopped by a monitor within 200 steps.
    let pipe = crate::experiments::quickly_unstable_pipe();
    let (status, created) = server
        .post_json("/sweeps", &json!({"base": pipe, "axes": {"drive.body_force": [pipe["drive"]["body_force"]]}}));
    assert_eq!(status, 201, "{created}");
    let (sweep, run) = (created["id"].as_i64().unwrap(), created["runs"][0].as_i64().unwrap());
    let ran = server.wait(&format!("/runs/{run}"), ended);
    assert_eq!(ran["state"], "unstable", "{}", ran["error"]);
    assert_eq!(ran["report"]["status"], "unstable");
    assert!(ran["report"]["stability"]["unstable"]["reason"].is_string());
    let profile = server.json(&format!("/runs/{run}/profile"));
    let bins = profile["profile"].as_array().unwrap();
    assert!(!bins.is_empty() && bins.iter().all(|b| b["r"].is_f64() && b["n"].is_u64()), "{profile}");
    let map = server.json(&format!("/sweeps/{sweep}/phase-map?x=pi1&y=ga&color=regime"));
    let point = &map["points"][0];
    assert!(point["x"].is_f64() && point["y"].is_f64(), "{map}");
    assert_eq!(point["color"], ran["report"]["result"]["regime"]);
    assert_eq!(server.json(&format!("/sweeps/{sweep}"))["state"], "completed");

    // A fluid column's first 10 ms (16,368 particles, 381 steps): its energy series.
    let mut collapse: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/fluid_collapse.json")).unwrap(),
    )
    .unwrap();
    collapse["run"]["t_end"] = json!(0.01);
    let (status, created) = server.post_json("/experiments", &collapse);
    assert_eq!(status, 201, "{created}");
    let ran = server.wait(&format!("/runs/{}", created["id"]), ended);
    assert_eq!(ran["state"], "completed", "{}", ran["error"]);
    let energy = server.json(&format!("/runs/{}/energy", created["id"]));
    let series = energy["energy"].as_array().unwrap();
    assert_eq!(series.len(), ran["report"]["result"]["energy"].as_array().unwrap().len());
    let last = series.last().unwrap();
    for key in ["t", "kinetic", "gravitational", "internal", "elastic", "total"] {
        assert!(last[key].is_f64(), "{key} in {last}");
    }
    assert!(last["kinetic"].as_f64().unwrap() > 0.0, "the column moves: {last}");
}

/// The status of a raw HTTP/1.1 request `head` (its lines, without the blank line ending
/// it) with `body`, sent to the server at `base`.
pub(crate) fn raw_status(base: &str, head: &str, body: &str) -> u16 {
    use std::io::{Read, Write};
    let host = base.strip_prefix("http://").unwrap().split('/').next().unwrap();
    let mut stream = std::net::TcpStream::connect(host).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let request = format!("{head}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}", body.len());
    stream.write_all(request.as_bytes()).unwrap();
    let mut reply = String::new();
    stream.read_to_string(&mut reply).ok();
    let status = reply.get(9..12).and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("no status in {reply:?}"));
    let (head_of_reply, content) = reply.split_once("\r\n\r\n").unwrap_or((&reply, ""));
    let header = |name: &str| {
        head_of_reply.lines().find_map(|l| {
            l.split_once(':').filter(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.trim().to_string())
        })
    };
    let content = if header("transfer-encoding").is_some_and(|v| v.eq_ignore_ascii_case("chunked")) {
        dechunk(content)
    } else {
        content.to_string()
    };
    let mut request_line = head.split_whitespace();
    let (method, target) = (request_line.next().unwrap_or(""), request_line.next().unwrap_or(""));
    crate::contract::check(method, target, status, &header("content-type").unwrap_or_default(), &content);
    status
}

/// The body of a chunked HTTP/1.1 answer.
fn dechunk(mut chunked: &str) -> String {
    let mut body = String::new();
    while let Some((size, rest)) = chunked.split_once("\r\n") {
        let size = usize::from_str_radix(size.split(';').next().unwrap_or("").trim(), 16).unwrap_or(0);
        if size == 0 || rest.len() < size {
            break;
        }
        body.push_str(&rest[..size]);
        chunked = rest[size..].strip_prefix("\r\n").unwrap_or(&rest[size..]);
    }
    body
}

#[test]
fn service_refuses_cross_site_and_non_json_writes_and_foreign_hosts() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| {
        c.jobs.workers = 0;
        c.allowed_hosts = vec!["lab.example".into()];
    });
    let host = server.base.strip_prefix("http://").unwrap().split('/').next().unwrap().to_string();
    let spec = tiny(2, 0.01).to_string();
    let post = |path: &str, headers: &str| {
        raw_status(&server.base, &format!("POST /api/v1{path} HTTP/1.1\r\nHost: {host}{headers}"), &spec)
    };
    // What a page on another site can send without asking: a text/plain or form POST.
    assert_eq!(post("/experiments", "\r\nContent-Type: text/plain\r\nOrigin: http://evil.example"), 403);
    assert_eq!(post("/experiments", "\r\nContent-Type: application/x-www-form-urlencoded"), 415);
    assert_eq!(post("/experiments", "\r\nContent-Type: application/json\r\nSec-Fetch-Site: cross-site"), 403);
    assert_eq!(post("/runs/1/cancel", "\r\nContent-Type: text/plain"), 415);
    assert_eq!(post("/sweeps", "\r\nContent-Type: application/json\r\nOrigin: http://evil.example"), 403);
    assert!(server.json("/runs")["runs"].as_array().unwrap().is_empty(), "nothing was queued");
    // The dashboard's own requests: JSON from the same origin.
    let same = format!("\r\nContent-Type: application/json\r\nOrigin: http://{host}\r\nSec-Fetch-Site: same-origin");
    assert_eq!(post("/experiments", &same), 201);
    // DNS rebinding: a foreign name in Host is refused, reads included; a configured one is not.
    let get = |name: &str| raw_status(&server.base, &format!("GET /api/v1/health HTTP/1.1\r\nHost: {name}"), "");
    assert_eq!(get("evil.example"), 403);
    assert_eq!(get(&format!("evil.example:{}", host.rsplit(':').next().unwrap())), 403);
    assert_eq!(get("lab.example"), 200);
    assert_eq!(get(&host), 200);
}

#[test]
fn service_takes_the_bearer_scheme_in_any_case_and_writes_from_anywhere_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| {
        c.jobs.workers = 0;
        c.token = Some("s3cret".into());
    });
    let host = server.base.strip_prefix("http://").unwrap().split('/').next().unwrap().to_string();
    let post = |auth: &str| {
        let head = format!(
            "POST /api/v1/check HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n\
             Origin: http://elsewhere.example\r\nAuthorization: {auth}"
        );
        raw_status(&server.base, &head, &tiny(2, 0.01).to_string())
    };
    assert_eq!(post("bearer s3cret"), 200);
    assert_eq!(post("BEARER s3cret"), 200);
    assert_eq!(post("Bearer wrong"), 401);
    assert_eq!(post("Basic s3cret"), 401);
}

#[test]
fn the_generated_contract_is_served_and_describes_the_fluid_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let doc = server.json("/openapi.json");
    assert_eq!(doc["openapi"], "3.1.0", "{}", doc["openapi"]);
    let fluid = &doc["components"]["schemas"]["Fluid"]["properties"];
    for field in ["rho0", "c", "viscosity", "eps_cs", "eps_soft", "sigma", "rc_cs", "rc_soft"] {
        assert!(fluid.get(field).is_some(), "Fluid lacks {field}: {fluid}");
    }
    assert!(fluid["rho0"]["description"].as_str().unwrap_or("").contains("kg/m³"), "{}", fluid["rho0"]);
    // Every route of the router is in it, under the /api/v1 prefix.
    let paths = doc["paths"].as_object().unwrap();
    for path in
        ["/api/v1/experiments", "/api/v1/sweeps/{id}/cancel", "/api/v1/runs/{id}/plots/{name}", "/api/v1/openapi.json"]
    {
        assert!(paths.contains_key(path), "{path} missing: {:?}", paths.keys().collect::<Vec<_>>());
    }
}

#[test]
fn a_sweep_keeps_its_name_and_note_and_the_lists_show_them() {
    let dir = tempfile::tempdir().unwrap();
    // No workers: the sweep is only stored and listed.
    let server = Server::spawn(&dir.path().join("r.db"), |c| c.jobs.workers = 0);
    let mut sweep = json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.01]},
        "name": "Carbopol 0.2 % amplitude sweep", "note": "Second batch.\nGap 1 mm, 20 °C."});
    let (status, created) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_i64().unwrap();
    let shown = server.json(&format!("/sweeps/{id}"));
    assert_eq!((&shown["name"], &shown["note"]), (&sweep["name"], &sweep["note"]), "{shown}");
    let listed = server.json("/sweeps");
    assert_eq!((&listed["sweeps"][0]["name"], &listed["sweeps"][0]["note"]), (&sweep["name"], &sweep["note"]));
    // A name over the bound is refused, naming the field, its length and the bound.
    sweep["name"] = json!("x".repeat(rheolab::sweep::MAX_NAME + 1));
    let (status, problem) = server.post_json("/sweeps", &sweep);
    assert_eq!(status, 422, "{problem}");
    assert_eq!((problem["field"].as_str(), problem["value"].as_str()), (Some("name"), Some("(201 characters)")));
    assert!(problem["allowed"].as_str().unwrap().contains("at most 200"), "{problem}");
    // Without a name and a note, both are null.
    let (_, plain) =
        server.post_json("/sweeps", &json!({"base": tiny(2, 0.01), "axes": {"drive.strain_amplitude": [0.1]}}));
    let shown = server.json(&format!("/sweeps/{}", plain["id"]));
    assert!(shown["name"].is_null() && shown["note"].is_null(), "{shown}");
}
