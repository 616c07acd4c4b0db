//! Runs a spec on LAMMPS: the spec's system is built as rheolab builds it, exported
//! ([`super::export`]), run by the LAMMPS executable (under an MPI launcher when given), and
//! its dump read back frame by frame into the system as LAMMPS writes it, through the scene's
//! own probe and the runner's monitors ([`run::run_on`]): the report has the native fields and
//! names the engine, and the run's progress follows LAMMPS's steps.

use std::fs::File;
use std::io::{BufReader, Read};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::dump::{self, Frames};
use super::export::{self, lammps_spec};
use crate::model::System;
use crate::report::Report;
use crate::scene::run::{self, Control, Stepper};
use crate::spec::{Engine, Spec, SpecErrors};

/// Styles every export may use, as `lmp -h` names them.
const REQUIRED_STYLES: [&str; 3] = ["sph/taitwater/morris", "cosine/squared", "sph/stationary"];

/// Where to find LAMMPS and how to launch it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lammps {
    /// The `lmp` executable.
    pub lmp: PathBuf,
    /// The MPI launcher and its arguments before `lmp` (`mpirun -np 4`, `srun`); empty: one
    /// process.
    pub launcher: Vec<String>,
}

impl Lammps {
    /// LAMMPS at `lmp`, launched by `launcher` (split at white space; empty for none).
    pub fn new(lmp: impl Into<PathBuf>, launcher: &str) -> Self {
        Lammps { lmp: lmp.into(), launcher: launcher.split_whitespace().map(String::from).collect() }
    }

    /// The LAMMPS of `RHEOLAB_LAMMPS`, else the one `tools/lammps-venv.sh` installs
    /// (`~/.cache/rheolab-lammps/lmp`), if it exists.
    pub fn installed() -> Option<PathBuf> {
        let lmp = std::env::var_os("RHEOLAB_LAMMPS")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/rheolab-lammps/lmp")))?;
        lmp.is_file().then_some(lmp)
    }

    /// Checks that this LAMMPS starts and has the styles an export uses (`lmp -h` lists the
    /// styles it was built with), so that a worker on a missing or wrong LAMMPS stops at its
    /// start, with the reason, instead of failing every run it claims. The launcher is not
    /// used: the help of one process says what every rank has.
    pub fn probe(&self) -> Result<(), String> {
        let out = Command::new(&self.lmp)
            .arg("-h")
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .output()
            .map_err(|e| format!("LAMMPS at {} does not start: {e}", self.lmp.display()))?;
        let help = String::from_utf8_lossy(&out.stdout);
        let missing: Vec<&str> = REQUIRED_STYLES.iter().copied().filter(|s| !help.contains(s)).collect();
        if !missing.is_empty() {
            return Err(format!(
                "LAMMPS at {} lacks the styles {} (its SPH and EXTRA-PAIR packages): install it with tools/lammps-venv.sh",
                self.lmp.display(),
                missing.join(", ")
            ));
        }
        Ok(())
    }

    /// Runs `spec` on LAMMPS (as [`lammps_spec`] converts it) and analyses its trajectory.
    pub fn run(&self, spec: &Spec, control: Control<'_>) -> Result<Report, SpecErrors> {
        let (spec, note) = lammps_spec(spec);
        let cancel = control.cancel;
        let mut stepper = Stepping { lammps: self, cancel, steps: 0, frames: None, dir: None, note };
        run::run_on(&spec, control, &mut stepper)
    }
}

/// One run's LAMMPS: its dump as it is written, and its working directory (removed at the
/// end, after LAMMPS is stopped: the fields drop in this order).
struct Stepping<'a> {
    lammps: &'a Lammps,
    /// The run's cancellation, also looked at while LAMMPS is waited for.
    cancel: &'a AtomicBool,
    /// The run's step count: after the last frame, LAMMPS's end is awaited.
    steps: u64,
    frames: Option<Frames<BufReader<Follow<'a>>>>,
    dir: Option<tempfile::TempDir>,
    note: Option<&'static str>,
}

/// How long a read of the dump waits for LAMMPS before it looks again at LAMMPS's end and
/// the run's cancellation (ms): the wait returns at once when data comes.
const POLL_MS: i32 = 50;

/// How long LAMMPS may write nothing before the run fails as hung: far more than the setup
/// or one step of the largest run one machine takes (the full-size collapse's setup, 190,944
/// atoms, takes seconds), and a bound on how long a hung LAMMPS holds its worker.
const STALL: Duration = Duration::from_secs(600);

/// The dump of a running LAMMPS, streamed through a named pipe (nothing of it is stored: a
/// frame of every atom every step would be about 235 bytes an atom a step on disk). A read
/// waits for more while LAMMPS runs, and ends (0 bytes) once LAMMPS has exited and all it
/// wrote was read; it fails when the run is cancelled or LAMMPS writes nothing for [`STALL`].
/// Dropped while LAMMPS runs (a run stopped early), it stops LAMMPS.
struct Follow<'a> {
    /// The pipe, opened for reading and writing (so that it never reads as ended while
    /// LAMMPS has yet to open it or between its runs) and non-blocking.
    pipe: File,
    child: Child,
    /// How LAMMPS ended, once it has.
    status: Option<ExitStatus>,
    cancel: &'a AtomicBool,
    /// When LAMMPS last wrote.
    last: Instant,
}

impl Read for Follow<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        use std::io::{Error, ErrorKind};
        loop {
            match self.pipe.read(buf) {
                Ok(n) if n > 0 => {
                    self.last = Instant::now();
                    return Ok(n);
                }
                Ok(_) => {}
                Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
            // Empty, after LAMMPS's end: all it wrote has been read.
            if self.status.is_some() {
                return Ok(0);
            }
            if self.cancel.load(Ordering::Relaxed) {
                return Err(Error::other("cancelled while waiting for LAMMPS"));
            }
            if self.last.elapsed() > STALL {
                return Err(Error::new(
                    ErrorKind::TimedOut,
                    format!("LAMMPS wrote nothing for {} s: stopped as hung", STALL.as_secs()),
                ));
            }
            // On its end, read once more: what it wrote before it exited.
            if let Some(status) = self.child.try_wait()? {
                self.status = Some(status);
                continue;
            }
            let mut ready = libc::pollfd { fd: self.pipe.as_raw_fd(), events: libc::POLLIN, revents: 0 };
            // SAFETY: one valid pollfd, the pipe's open descriptor, for the call's length.
            unsafe { libc::poll(&mut ready, 1, POLL_MS) };
        }
    }
}

impl Follow<'_> {
    /// Waits for LAMMPS's end, once its last frame is read; an error when it failed (with
    /// the end of its log in `dir`).
    fn wait(&mut self, dir: &Path) -> Result<(), String> {
        let status = match self.status {
            Some(status) => status,
            None => self.child.wait().map_err(|e| format!("waiting for LAMMPS: {e}"))?,
        };
        self.status = Some(status);
        if status.success() {
            Ok(())
        } else {
            Err(failure(status, dir))
        }
    }
}

impl Drop for Follow<'_> {
    fn drop(&mut self) {
        if self.status.is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Makes the named pipe `path` (mode 0600) and opens it for reading, not blocking.
fn pipe(path: &Path) -> Result<File, String> {
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::fs::OpenOptionsExt;
    let name = std::ffi::CString::new(path.as_os_str().as_bytes()).map_err(|e| format!("the dump's path: {e}"))?;
    // SAFETY: a NUL-terminated path that outlives the call.
    if unsafe { libc::mkfifo(name.as_ptr(), 0o600) } != 0 {
        return Err(format!("making the pipe {}: {}", path.display(), std::io::Error::last_os_error()));
    }
    std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| format!("opening the pipe {}: {e}", path.display()))
}

/// Why LAMMPS failed: its exit status and the end of its log in `dir`.
fn failure(status: ExitStatus, dir: &Path) -> String {
    let log = std::fs::read_to_string(dir.join(export::LOG)).unwrap_or_default();
    let tail: Vec<&str> = log.lines().rev().take(8).collect();
    let tail: Vec<&str> = tail.into_iter().rev().collect();
    format!("LAMMPS ended with {status}; the end of its log:\n{}", tail.join("\n"))
}

impl Stepper for Stepping<'_> {
    fn engine(&self) -> Engine {
        Engine::Lammps
    }

    fn start(&mut self, _spec: &Spec, system: &System, steps: u64, cancel: &AtomicBool) -> Result<(), String> {
        let dir = tempfile::Builder::new()
            .prefix("rheolab-lammps-")
            .tempdir()
            .map_err(|e| format!("a working directory: {e}"))?;
        let header = vec!["run by a rheolab worker (--engine lammps)".to_string()];
        export::write(system, steps, 1, &header, dir.path()).map_err(|e| format!("exporting: {e:#}"))?;
        let (program, args) = match self.lammps.launcher.split_first() {
            Some((launcher, rest)) => (PathBuf::from(launcher), rest.to_vec()),
            None => (self.lammps.lmp.clone(), Vec::new()),
        };
        let mut command = Command::new(&program);
        command.args(&args);
        if !self.lammps.launcher.is_empty() {
            command.arg(&self.lammps.lmp);
        }
        // The dump is a pipe, made before LAMMPS opens it; its frames are read as they come.
        let pipe = pipe(&dir.path().join(export::DUMP))?;
        if cancel.load(Ordering::Relaxed) {
            return Err("cancelled before LAMMPS started".into());
        }
        let child = command
            .args(["-in", export::INPUT, "-log", export::LOG, "-screen", "none", "-nocite"])
            .current_dir(dir.path())
            .env("OMP_NUM_THREADS", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("starting {}: {e}", program.display()))?;
        self.steps = steps;
        let follow = Follow { pipe, child, status: None, cancel: self.cancel, last: Instant::now() };
        self.frames = Some(Frames::new(BufReader::new(follow)));
        self.dir = Some(dir);
        Ok(())
    }

    fn advance(&mut self, system: &mut System) -> Result<(), String> {
        let frames = self.frames.as_mut().ok_or("LAMMPS was not started")?;
        let next = system.steps() + 1;
        // The setups of `run 0` and `run N` both write step 0.
        loop {
            match frames.next_frame()? {
                Some(frame) if frame.step < next => continue,
                Some(frame) if frame.step == next => {
                    dump::load(&frame, system)?;
                    // The last frame: LAMMPS ends (its log and output complete) before the run does.
                    return match &self.dir {
                        Some(dir) if next == self.steps => frames.reader_mut().get_mut().wait(dir.path()),
                        _ => Ok(()),
                    };
                }
                Some(frame) => return Err(format!("the dump jumps from step {} to {}", next - 1, frame.step)),
                None => {
                    return Err(match (frames.reader_mut().get_ref().status, &self.dir) {
                        (Some(status), Some(dir)) if !status.success() => failure(status, dir.path()),
                        _ => format!("the LAMMPS dump ends before step {next}"),
                    })
                }
            }
        }
    }

    fn warnings(&self) -> Vec<String> {
        self.note.iter().map(|n| n.to_string()).collect()
    }
}
