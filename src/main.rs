//! The `rheolab` command line.

use std::io::IsTerminal;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rheolab::bench::{self, Code};
use rheolab::{paper, service, validate};

mod cli_calibrate;
mod cli_fit;
mod cli_run;

#[derive(Parser)]
#[command(name = "rheolab", version, about = "A virtual rheometer on the Discrete Multiphysics (SPH + elastic) model")]
struct Cli {
    /// What to do; none = `serve` with `./rheolab.db`.
    #[command(subcommand)]
    command: Option<Command>,
}

/// The database and the workers, shared by `serve` and `worker`.
#[derive(clap::Args)]
struct Queue {
    /// SQLite database path or `sqlite:` URL, or a PostgreSQL `postgres://user:password@host/db` URL.
    #[arg(long, default_value = "rheolab.db")]
    db: String,
    /// Most simulations run at once by this process (`serve --workers 0`: a pure front end);
    /// default: one per core of `--cores`.
    #[arg(long)]
    workers: Option<usize>,
    /// Rayon threads of a simulation of 2,048 particles or more (a smaller one runs on one);
    /// default: `--cores`.
    #[arg(long)]
    threads: Option<usize>,
    /// Cores the simulations share: a small one takes one, a larger one `--threads`, so that
    /// a sweep of small points runs them side by side, one core each; default: every core.
    #[arg(long)]
    cores: Option<usize>,
    /// Lease of a running run (s): a worker silent for this long (dead, cut off) loses its run to
    /// another worker. Heartbeats come every 0.5 s; at least 2 s, so that a slow database write
    /// or two do not cost a run.
    #[arg(long, default_value_t = 10.0, value_parser = lease_seconds)]
    lease_s: f64,
    /// Most particles a run may have (pre-flight count).
    #[arg(long, default_value_t = service::Limits::default().max_particles)]
    max_particles: usize,
    /// Most time steps a run may take.
    #[arg(long, default_value_t = service::Limits::default().max_steps)]
    max_steps: u64,
}

fn lease_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if (2.0..=86_400.0).contains(&s) => Ok(s),
        _ => Err(format!("{text:?}: allowed is a number of seconds from 2 to 86400")),
    }
}

impl Queue {
    fn jobs(&self, until_empty: bool) -> service::JobOptions {
        let cores = self.cores.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
        service::JobOptions {
            workers: self.workers.unwrap_or(cores),
            threads: self.threads.unwrap_or(cores).max(1),
            cores,
            lease: Duration::from_secs_f64(self.lease_s),
            until_empty,
            limits: service::Limits { max_particles: self.max_particles, max_steps: self.max_steps },
            engine: rheolab::spec::Engine::Rheolab,
            lammps: None,
        }
    }
}

/// Options of `rheolab serve`.
#[derive(Parser)]
struct Serve {
    #[command(flatten)]
    queue: Queue,
    /// Address to listen on (port 0 picks a free one; the bound address is printed).
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: std::net::SocketAddr,
    /// Bearer token every write (POST) must carry; without it, writes are taken only from the
    /// server's own pages (same origin).
    #[arg(long, env = "RHEOLAB_TOKEN")]
    token: Option<String>,
    /// A name (or `name:port`) the server answers to besides its address and `localhost` when
    /// bound to loopback (the `Host` check against DNS rebinding); repeatable.
    #[arg(long = "allow-host")]
    allow_hosts: Vec<String>,
    /// Most points a sweep may expand to.
    #[arg(long, default_value_t = rheolab::sweep::MAX_POINTS)]
    max_sweep: usize,
    /// Most particles (estimated) a request may pre-flight: its memory budget, about 0.56 kB
    /// a particle. A larger single run is queued and pre-flighted by its worker.
    #[arg(long, default_value_t = service::PreflightLimits::default().max_particles)]
    max_preflight_particles: usize,
    /// Longest a request waits for its pre-flight (s); then 503.
    #[arg(long, default_value_t = service::PreflightLimits::default().timeout.as_secs_f64(), value_parser = positive_seconds)]
    preflight_timeout_s: f64,
    /// Most connections open at once; more wait in the listen backlog.
    #[arg(long, default_value_t = service::ConnectionLimits::default().max_connections)]
    max_connections: usize,
    /// Longest a connection may take to send a request's headers, or stay idle between
    /// requests (s).
    #[arg(long, default_value_t = service::ConnectionLimits::default().header_timeout.as_secs_f64(), value_parser = positive_seconds)]
    header_timeout_s: f64,
}

fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err(format!("{text:?}: allowed is a number of seconds above 0, at most 86400")),
    }
}

/// The engine options of `rheolab worker`.
#[derive(clap::Args)]
struct EngineOptions {
    /// The engine of every run taken: `rheolab` (never takes a run whose spec asks for
    /// `run.engine = lammps`), or `lammps` (takes those first, then any other).
    #[arg(long, value_enum, default_value = "rheolab")]
    engine: EngineName,
    /// The LAMMPS executable; default: RHEOLAB_LAMMPS, else ~/.cache/rheolab-lammps/lmp.
    #[arg(long, env = "RHEOLAB_LAMMPS")]
    lammps: Option<std::path::PathBuf>,
    /// The MPI launcher LAMMPS runs under, e.g. "mpirun -np 4" or "srun"; default: none.
    #[arg(long, default_value = "")]
    mpi: String,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum EngineName {
    Rheolab,
    Lammps,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    Lammps,
}

impl EngineOptions {
    /// Sets the engine of `jobs`.
    fn apply(self, jobs: &mut service::JobOptions) -> Result<()> {
        jobs.engine = match self.engine {
            EngineName::Rheolab => rheolab::spec::Engine::Rheolab,
            EngineName::Lammps => rheolab::spec::Engine::Lammps,
        };
        let lmp = self.lammps.or_else(rheolab::lammps::engine::Lammps::installed);
        if matches!(self.engine, EngineName::Lammps) && lmp.is_none() {
            anyhow::bail!("--engine lammps: no LAMMPS at --lammps, RHEOLAB_LAMMPS or ~/.cache/rheolab-lammps/lmp (tools/lammps-venv.sh installs it)");
        }
        jobs.lammps = lmp.map(|l| rheolab::lammps::engine::Lammps::new(l, &self.mpi));
        Ok(())
    }
}

#[derive(Subcommand)]
enum Command {
    /// The REST service (and, later, the dashboard) on a local or shared database.
    Serve(Serve),
    /// Workers alone on a shared database: claim queued runs and run them until stopped.
    Worker {
        #[command(flatten)]
        queue: Queue,
        /// Exit (status 0) once no run is queued and no lease has lapsed.
        #[arg(long)]
        until_empty: bool,
        #[command(flatten)]
        engine: EngineOptions,
    },
    /// Write a spec's system as another engine's input: `export lammps SPEC --out DIR`
    /// writes DIR/in.lammps and DIR/system.data (docs/lammps.md).
    Export {
        format: ExportFormat,
        spec: std::path::PathBuf,
        /// Folder to write into (created if missing).
        #[arg(long)]
        out: std::path::PathBuf,
        /// Dump every atom every this many steps (rheolab's analysis reads every step).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        dump_every: u64,
        /// Only the first this many steps of the run (a short check of the input).
        #[arg(long)]
        steps: Option<u64>,
    },
    /// Particle-steps per second on the standard case (32,000 particles), optionally beside LAMMPS.
    Bench {
        /// Threads; default: 1 and then every core.
        #[arg(long)]
        threads: Option<usize>,
        /// Repeats per configuration (the median is reported).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// LAMMPS binary to time on the same case (e.g. ~/.cache/rheolab-lammps/lmp from
        /// `tools/lammps-venv.sh`); also read from RHEOLAB_LAMMPS. Ranks > 1 use `mpirun`.
        #[arg(long, env = "RHEOLAB_LAMMPS")]
        lammps: Option<String>,
        /// Also time, beside the many-thread run, as many separate one-thread runs at once:
        /// what the machine gives that many cores at that moment (code "separate").
        #[arg(long)]
        separate: bool,
        /// Print the measurements as a JSON array.
        #[arg(long)]
        json: bool,
        /// Instead: points per hour of the amplitude sweep in `cases/` on every core (or
        /// `--threads`), one point at a time on all of them and side by side, one thread each.
        #[arg(long)]
        sweep: bool,
        /// Instead: the heap and peak resident memory of the largest box the run limits allow
        /// (`sph+elastic`, 3 steps).
        #[arg(long)]
        memory: bool,
        /// The cases to time (`sph`, `sph+elastic`, `lees_edwards`); default the first two.
        /// `lees_edwards` is timed beside `sph`, and their ratio printed.
        #[arg(long, num_args = 1..)]
        case: Vec<String>,
    },
    /// Run one experiment from a spec file and print its report.
    Run {
        spec: std::path::PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Write report.json here, and particle snapshots every `run.snapshot_every` steps
        /// (`.vtu` frames and `snapshots.pvd`, or legacy `.vtk` with `run.snapshot_format`).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    },
    /// Pre-flight only: time-step limits, Mach, cost, warnings; runs nothing.
    Check {
        spec: std::path::PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Run a sweep (base spec + axes) on the local pool and print its table.
    Sweep {
        sweep: std::path::PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Draw a run's figures (by its scene) from its report as SVG files `DIR/NAME.svg`.
    Plot {
        /// A report, as `rheolab run --json` prints it or `GET /api/v1/runs/{id}` holds it
        /// under `report`.
        report: std::path::PathBuf,
        /// Folder to write into.
        #[arg(long, default_value = ".")]
        out: std::path::PathBuf,
    },
    /// Fit a constitutive model to a moduli table (CSV: rheolab's own, a bare
    /// `omega (rad/s),G' (Pa),G'' (Pa)`, or a TRIOS or RheoCompass export).
    Fit {
        table: std::path::PathBuf,
        /// maxwell, maxwell:N (N ≤ 8), kelvin_voigt, zener, burgers or fractional_maxwell.
        #[arg(long, default_value = "maxwell")]
        model: String,
        /// Print the discrete relaxation spectrum (NNLS on a log grid of τ) instead.
        #[arg(long)]
        spectrum: bool,
        #[arg(long)]
        json: bool,
    },
    /// Find the modulus (or ε_CS) and viscosity (optionally ε_Soft/ε_CS) of an oscillatory
    /// base spec whose simulated G′, G″ match a measured table (a frequency or amplitude sweep,
    /// CSV as `fit` reads it): Nelder–Mead in the log parameters from the Kelvin–Voigt start.
    Calibrate {
        measured: std::path::PathBuf,
        /// The oscillatory_shear spec whose material parameters are searched.
        #[arg(long)]
        base: std::path::PathBuf,
        /// Most simulations (runs) to spend: evaluations × measured points.
        #[arg(long, default_value_t = rheolab::calibrate::DEFAULT_BUDGET)]
        budget: usize,
        /// Also calibrate ε_Soft/ε_CS (the base must give fluid.eps_cs).
        #[arg(long)]
        soft: bool,
        #[arg(long)]
        json: bool,
        /// Write calibration.svg (measured and simulated G′, G″) here.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    },
    /// The paper's figures on reduced cases (`cases/paper/reduced/`): per figure the paper's
    /// claim, what rheolab measured, and whether the claim holds as the figure shows it, as
    /// physics, stabilised and on a twin (`docs/paper.md`).
    Paper {
        /// Fewer points per sweep and a coarser collapse.
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The full-size pipes and collapses of `cases/paper/` (the oscillatory sweeps stay
        /// reduced: their pre-flight cost is printed instead).
        #[arg(long)]
        full: bool,
        /// Print the rows as a JSON array.
        #[arg(long)]
        json: bool,
        /// Only these figures, by number (e.g. `--only 23 --only 31`).
        #[arg(long)]
        only: Vec<String>,
        /// Write every run's report here as the run ends, as `CASE[.stabilised|.twin][.LABEL].json`.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    },
    /// Print the service's OpenAPI 3.1 contract (what `GET /api/v1/openapi.json` serves), as
    /// `api/openapi.json` holds it: `rheolab openapi > api/openapi.json`.
    Openapi,
    /// The analytic validation cases at several resolutions: error against run time.
    Validate {
        /// Leave out the finest resolution.
        #[arg(long)]
        quick: bool,
        /// Set a spec field in every case that is a spec, as FIELD=JSON (repeatable), e.g.
        /// `--with fluid.density_diffusion=0.1`: a stabiliser's cost in accuracy.
        #[arg(long = "with", value_name = "FIELD=JSON")]
        with: Vec<String>,
        /// Print the rows as a JSON array.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> Result<()> {
    let command = Cli::parse().command.unwrap_or_else(|| Command::Serve(Serve::parse_from(["rheolab"])));
    match command {
        Command::Serve(options) => run_serve(options),
        Command::Worker { queue, until_empty, engine } => {
            init_tracing();
            let mut jobs = queue.jobs(until_empty);
            engine.apply(&mut jobs)?;
            runtime()?.block_on(service::worker(&queue.db, jobs))
        }
        Command::Bench { threads, sweep: true, json, .. } => run_bench_sweep(threads, json),
        Command::Bench { memory: true, json, .. } => run_bench_memory(json),
        Command::Bench { threads, repeats, lammps, separate, json, sweep: false, memory: false, case } => {
            run_bench(threads, repeats.max(1), lammps, separate, json, &case)
        }
        Command::Validate { quick, json, with } => run_validate(quick, json, &with),
        Command::Paper { quick, full, json, only, out } => {
            let size = match (quick, full) {
                (true, _) => paper::Size::Quick,
                (_, true) => paper::Size::Full,
                _ => paper::Size::Reduced,
            };
            run_paper(size, json, &only, out.as_deref())
        }
        Command::Run { spec, json, out } => cli_run::run(&spec, json, out.as_deref()),
        Command::Check { spec, json } => cli_run::check(&spec, json),
        Command::Sweep { sweep, json } => cli_run::sweep(&sweep, json),
        Command::Plot { report, out } => cli_run::plot(&report, &out),
        Command::Fit { table, model, spectrum, json } => cli_fit::run(&table, &model, spectrum, json),
        Command::Calibrate { measured, base, budget, soft, json, out } => {
            cli_calibrate::run(&measured, &base, budget, soft, json, out.as_deref())
        }
        Command::Export { format: ExportFormat::Lammps, spec, out, dump_every, steps } => {
            cli_run::export_lammps(&spec, &out, dump_every, steps)
        }
        Command::Openapi => {
            println!("{}", service::openapi::document_text());
            Ok(())
        }
    }
}

/// Logs to stderr (`RUST_LOG` filters).
fn init_tracing() {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info,sqlx=warn".into()),
        )
        .init();
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread().enable_all().build()?)
}

fn run_serve(o: Serve) -> Result<()> {
    init_tracing();
    let mut config = service::Config::new(o.queue.db.clone());
    config.jobs = o.queue.jobs(false);
    config.token = o.token.filter(|t| !t.is_empty());
    config.allowed_hosts = o.allow_hosts;
    config.max_sweep = o.max_sweep;
    config.preflight = service::PreflightLimits {
        max_particles: o.max_preflight_particles,
        timeout: Duration::from_secs_f64(o.preflight_timeout_s),
    };
    config.connections = service::ConnectionLimits {
        max_connections: o.max_connections,
        header_timeout: Duration::from_secs_f64(o.header_timeout_s),
    };
    let runtime = runtime()?;
    let served = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind(o.addr).await?;
        println!("listening on http://{}", listener.local_addr()?);
        service::serve(listener, config, service::shutdown_signal()).await
    });
    // A pre-flight still building on a blocking thread is not waited for.
    runtime.shutdown_timeout(SHUTDOWN_WAIT);
    served
}

/// How long the process waits at exit for blocking work (a pre-flight) to end.
const SHUTDOWN_WAIT: Duration = Duration::from_secs(1);

pub(crate) fn progress(len: usize) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} (ETA {eta})").expect("a valid template"));
    bar
}

/// Runs the labelled jobs in order under a progress bar and returns their results.
fn run_jobs<T>(jobs: impl ExactSizeIterator<Item = (String, impl FnOnce() -> Result<T>)>) -> Result<Vec<T>> {
    let bar = progress(jobs.len());
    let mut rows = Vec::new();
    for (label, job) in jobs {
        bar.set_message(label);
        rows.push(job()?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(rows)
}

/// [`run_jobs`]; with `json` prints the results as a JSON array and returns `None`, else
/// returns them for a table.
fn run_all<T: serde::Serialize>(
    jobs: impl ExactSizeIterator<Item = (String, impl FnOnce() -> Result<T>)>,
    json: bool,
) -> Result<Option<Vec<T>>> {
    let rows = run_jobs(jobs)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(None);
    }
    Ok(Some(rows))
}

fn run_bench_sweep(threads: Option<usize>, json: bool) -> Result<()> {
    let cores = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let t = bench::time_sweep(serde_json::from_str(bench::SWEEP)?, cores)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&t)?);
        return Ok(());
    }
    println!(
        "cases/amplitude_sweep.json: {} points of at most {} particles, on {} cores",
        t.points, t.particles, t.cores
    );
    println!(
        "  one at a time, every core each: {:8.1} s  {:8.0} points/hour",
        t.one_at_a_time_s, t.one_at_a_time_per_hour
    );
    println!(
        "  side by side, one thread each:  {:8.1} s  {:8.0} points/hour",
        t.side_by_side_s, t.side_by_side_per_hour
    );
    println!("  side by side / one at a time: {:.2}", t.one_at_a_time_s / t.side_by_side_s);
    Ok(())
}

fn run_bench_memory(json: bool) -> Result<()> {
    let m = bench::largest_memory(3);
    if json {
        println!("{}", serde_json::to_string_pretty(&m)?);
        return Ok(());
    }
    let mb = |b: f64| b / 1e6;
    println!("sph+elastic box of {} particles after {} steps:", m.particles, m.steps);
    println!(
        "  heap: {:.0} MB, {:.0} bytes/particle",
        mb(m.heap_bytes as f64),
        m.heap_bytes as f64 / m.particles as f64
    );
    match m.peak_resident_bytes {
        Some(b) => {
            println!("  peak resident: {:.0} MB, {:.0} bytes/particle", mb(b as f64), b as f64 / m.particles as f64)
        }
        None => println!("  peak resident: not known (no /proc/self/status)"),
    }
    Ok(())
}

fn run_bench(
    threads: Option<usize>,
    repeats: usize,
    lammps: Option<String>,
    separate: bool,
    json: bool,
    case_names: &[String],
) -> Result<()> {
    let mut cases = Vec::new();
    for name in case_names {
        let case = bench::Case::named(name)
            .with_context(|| format!("--case {name}: not a case (sph, sph+elastic or lees_edwards)"))?;
        // The bulk case is timed beside the periodic one it is measured against.
        if case == bench::Case::LeesEdwards && !cases.contains(&bench::Case::Sph) {
            cases.push(bench::Case::Sph);
        }
        if !cases.contains(&case) {
            cases.push(case);
        }
    }
    if cases.is_empty() {
        cases = bench::Case::STANDARD.to_vec();
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let counts: Vec<usize> = match threads {
        Some(n) => vec![n.max(1)],
        None if cores > 1 => vec![1, cores],
        None => vec![1],
    };
    let mut configs = Vec::new();
    for &case in &cases {
        for &n in &counts {
            configs.push((case, n, Code::Rheolab));
            if separate && n > 1 {
                configs.push((case, n, Code::Separate));
            }
            if lammps.is_some() && case != bench::Case::LeesEdwards {
                configs.push((case, n, Code::Lammps));
            }
        }
    }
    // Repeats go round the configurations, rheolab and LAMMPS back to back, so that a slow
    // spell of the machine falls on all of them alike rather than on one configuration.
    let timings = (0..repeats).flat_map(|r| configs.iter().map(move |&c| (r, c))).map(|(r, (case, n, code))| {
        let lammps = lammps.clone();
        let job = move || match code {
            Code::Rheolab => Ok(bench::time_rheolab(case, n)),
            Code::Separate => Ok(bench::time_rheolab_side_by_side(case, n)),
            Code::Lammps => bench::time_lammps(lammps.as_deref().expect("configured with a LAMMPS binary"), case, n),
        };
        (format!("{} {} x{n}, repeat {} of {repeats}", case.name(), code.name(), r + 1), job)
    });
    let timings = run_jobs(timings.collect::<Vec<_>>().into_iter())?;
    // The timings of each configuration, one per round.
    let own: Vec<Vec<bench::Timing>> =
        (0..configs.len()).map(|k| timings.iter().skip(k).step_by(configs.len()).copied().collect()).collect();
    let rows: Vec<bench::Measurement> =
        configs.iter().zip(&own).map(|(&(case, n, code), own)| bench::measurement(case, code, n, own)).collect();
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "{:<12} {:<8} {:>7} {:>9} {:>6} {:>10} {:>17} {:>16} {:>11}",
        "case", "code", "threads", "particles", "steps", "seconds", "min–max s", "particle-steps/s", "neighbours"
    );
    for r in &rows {
        println!(
            "{:<12} {:<8} {:>7} {:>9} {:>6} {:>10.3} {:>17} {:>16.4e} {:>11.1}",
            r.case,
            r.code,
            r.threads,
            r.particles,
            r.steps,
            r.seconds,
            format!("{:.3}–{:.3}", r.seconds_min, r.seconds_max),
            r.particle_steps_per_s,
            r.neighbours_per_particle
        );
    }
    println!(
        "\n{:<12} {:<8} {:>7} {:>11} {:>10} {:>17} {:>11} {:>15} {:>16}",
        "case",
        "code",
        "threads",
        "ns/pair",
        "SIMD lanes",
        "lanes/useful pair",
        "% of peak",
        "bytes/particle",
        "rebuild % of step"
    );
    let or_dash = |v: Option<String>| v.unwrap_or_else(|| "–".into());
    for r in &rows {
        println!(
            "{:<12} {:<8} {:>7} {:>11.2} {:>10} {:>17} {:>11} {:>15} {:>16}",
            r.case,
            r.code,
            r.threads,
            r.ns_per_pair,
            or_dash(r.simd_lanes.map(|l| l.to_string())),
            or_dash(r.lanes_per_useful_pair.map(|w| format!("{w:.2}"))),
            or_dash(r.peak_flop_fraction.map(|f| format!("{:.1}", 100.0 * f))),
            or_dash(r.bytes_per_particle.map(|b| format!("{b:.0}"))),
            or_dash(r.rebuild_per_step.map(|f| format!("{:.0}", 100.0 * f)))
        );
    }
    // Ratios of the medians, and beside them the spread of the same ratio taken round by
    // round, where the two timings were a few seconds apart.
    let find = |case, code, t| configs.iter().position(|&c| c == (case, t, code));
    let ratio = |label: String, fast: usize, base: usize| {
        let per_round = bench::Spread::round_speedups(&own[fast], &own[base]);
        println!(
            "{label}: {:.2} (round by round {:.2}, {:.2}–{:.2})",
            rows[fast].particle_steps_per_s / rows[base].particle_steps_per_s,
            per_round.median,
            per_round.min,
            per_round.max
        );
    };
    for &case in &cases {
        let name = case.name();
        for &n in &counts {
            if let (Some(ours), Some(theirs)) = (find(case, Code::Rheolab, n), find(case, Code::Lammps, n)) {
                ratio(format!("{name}: rheolab/LAMMPS at {n} thread(s)/rank(s)"), ours, theirs);
            }
            let periodic = find(bench::Case::Sph, Code::Rheolab, n);
            if let (bench::Case::LeesEdwards, Some(bulk), Some(periodic)) =
                (case, find(case, Code::Rheolab, n), periodic)
            {
                ratio(format!("lees_edwards/sph particle-steps per second at {n} thread(s)"), bulk, periodic);
            }
        }
        // What the machine gave: separate runs side by side, and LAMMPS's own scaling, timed
        // in the same rounds.
        let Some(&n) = counts.last().filter(|&&n| n > 1) else { continue };
        for (code, unit) in [
            (Code::Rheolab, format!("rheolab {n} threads / 1 thread")),
            (Code::Separate, format!("{n} separate one-thread runs / 1 run")),
            (Code::Lammps, format!("lammps {n} ranks / 1 rank")),
        ] {
            let base = if code == Code::Lammps { Code::Lammps } else { Code::Rheolab };
            if let (Some(many), Some(one)) = (find(case, code, n), find(case, base, 1)) {
                ratio(format!("{name}: {unit}"), many, one);
            }
        }
        if let (Some(ours), Some(separate)) = (find(case, Code::Rheolab, n), find(case, Code::Separate, n)) {
            ratio(format!("{name}: rheolab {n} threads / {n} separate runs"), ours, separate);
        }
    }
    Ok(())
}

fn run_paper(size: paper::Size, json: bool, only: &[String], out: Option<&std::path::Path>) -> Result<()> {
    if size == paper::Size::Full {
        for (case, points, seconds) in paper::reduced_only_cost(only) {
            eprintln!("{case}: stays reduced; at full size its {points} points would take about {seconds:.0} s by the pre-flight's estimate");
        }
    }
    let points = paper::points(size, only).map_err(anyhow::Error::msg)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    }
    // Each report is written as its run ends: a long full-size command stopped part-way keeps
    // what it finished.
    let jobs = points.into_iter().map(|p| {
        (format!("{} {:?} {}", p.case, p.variant, p.label), move || {
            let outcome = paper::run(p);
            if let Some((dir, (name, report))) = out.zip(outcome.file_name().zip(outcome.report.as_ref())) {
                let path = dir.join(name);
                std::fs::write(&path, serde_json::to_string_pretty(report)?)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            Ok(outcome)
        })
    });
    let outcomes = run_jobs(jobs)?;
    let rows = paper::judge(&outcomes, only);
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let show = |v: &paper::Verdict| match v.holds {
        Some(true) => "holds",
        Some(false) => "fails",
        None => "–",
    };
    for r in &rows {
        println!("{:<8} {} ({:.0} s)", r.figure, r.claim, r.wall_time_s);
        for (column, v) in
            [("as shown", &r.as_shown), ("as physics", &r.as_physics), ("stabilised", &r.stabilised), ("twin", &r.twin)]
        {
            println!("  {column:<11} {:<5} {}", show(v), v.criterion);
            if !v.measured.is_empty() {
                println!("  {:17} measured: {}", "", v.measured);
            }
        }
    }
    for (column, pick) in paper::COLUMNS {
        let held = rows.iter().filter(|r| pick(r).holds == Some(true)).count();
        let judged = rows.iter().filter(|r| pick(r).holds.is_some()).count();
        println!("{column}: {held} of {judged} judged claims hold");
    }
    Ok(())
}

fn run_validate(quick: bool, json: bool, with: &[String]) -> Result<()> {
    let with = with
        .iter()
        .map(|w| {
            let (field, value) = w.split_once('=').with_context(|| format!("--with {w}: must be FIELD=JSON"))?;
            let value = serde_json::from_str(value).with_context(|| format!("--with {w}: the value is not JSON"))?;
            Ok((field.to_string(), value))
        })
        .collect::<Result<Vec<_>>>()?;
    let jobs = validate::cases(quick, &with)?
        .into_iter()
        .map(|(name, resolution, run)| (format!("{name} at {resolution}"), move || Ok(run())));
    let Some(rows) = run_all(jobs, json)? else {
        return Ok(());
    };
    println!(
        "{:<22} {:>10} {:>9} {:>8} {:>10} {:>12}",
        "case", "resolution", "particles", "walls", "error", "wall_time_s"
    );
    for r in &rows {
        let walls = r.walls.map_or("-", |w| w.name());
        println!(
            "{:<22} {:>10} {:>9} {:>8} {:>10.3e} {:>12.3}",
            r.case, r.resolution, r.particles, walls, r.error, r.wall_time_s
        );
    }
    Ok(())
}
