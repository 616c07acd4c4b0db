//! `rheolab bench`: particle-steps per second on the standard timing case, optionally beside
//! LAMMPS running the same case (`lammps.in`) on the same machine in the same invocation.
//!
//! The case: a fully periodic FCC box of 20³ cells (32,000 particles), dL = 2.5e-4 m,
//! h = 1.95 dL, ρ0 = 1000 kg/m³, c = 0.1 m/s, Morris μ = 1e-3 Pa s, dt = 0.1 h/c, random
//! velocities of rms speed 1e-3 m/s, 200 timed steps after 50 warm-up steps. `sph+elastic`
//! adds ε_CS = 1e-14 J with the Table 1 FCC defaults. `lees_edwards` is the `sph` box with
//! Lees–Edwards boundaries sheared at γ̇ = 0.4 /s (a streaming speed of ±1e-3 m/s at its top
//! and bottom, as the random velocities), starting on the streaming profile: what a bulk run
//! costs beside the periodic box. At c = 0.1 the box is not stable over long runs; 250 steps
//! do not reach that.

use std::process::Command;
use std::sync::Barrier;
use std::time::Instant;

use anyhow::Context;
use rand::{Rng, SeedableRng};

use crate::model::{
    paper, Domain, Elastic, Kind, Lattice, LatticeKind, Model, Motion, Particles, Region, System, Tait, ViscosityModel,
    WallModel,
};

/// The LAMMPS input of the same case.
const LAMMPS_INPUT: &str = include_str!("lammps.in");

/// One of the timing cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// SPH only (Morris viscosity).
    Sph,
    /// SPH + cosine-squared + soft.
    SphElastic,
    /// SPH only in a sheared Lees–Edwards box (no LAMMPS twin).
    LeesEdwards,
}

/// The shear rate of the `lees_edwards` case (1/s).
const SHEAR_RATE: f64 = 0.4;

impl Case {
    /// The cases a bench times when it is not asked for others.
    pub const STANDARD: [Case; 2] = [Case::Sph, Case::SphElastic];

    pub fn name(self) -> &'static str {
        match self {
            Case::Sph => "sph",
            Case::SphElastic => "sph+elastic",
            Case::LeesEdwards => "lees_edwards",
        }
    }

    /// The case of a name, as [`Case::name`] gives it.
    pub fn named(name: &str) -> Option<Case> {
        [Case::Sph, Case::SphElastic, Case::LeesEdwards].into_iter().find(|c| c.name() == name)
    }
}

/// What a configuration times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Code {
    /// One rheolab run on `threads` threads.
    Rheolab,
    /// LAMMPS on `threads` MPI ranks.
    Lammps,
    /// `threads` separate one-thread rheolab runs at once ([`time_rheolab_side_by_side`]).
    Separate,
}

impl Code {
    pub fn name(self) -> &'static str {
        match self {
            Code::Rheolab => "rheolab",
            Code::Lammps => "lammps",
            Code::Separate => "separate",
        }
    }
}

/// One measured configuration, the median over repeats.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Measurement {
    pub case: String,
    /// [`Code::name`]: "rheolab", "lammps" or "separate".
    pub code: String,
    /// Threads (rheolab), MPI ranks (LAMMPS) or one-thread runs side by side (separate).
    pub threads: usize,
    /// Particles of the run, or of all the separate runs together.
    pub particles: usize,
    pub steps: u64,
    /// Median wall time of the timed steps (s).
    pub seconds: f64,
    /// The least and the greatest wall time over the repeats (s): their spread is the
    /// machine's, the code does the same work every time.
    pub seconds_min: f64,
    pub seconds_max: f64,
    pub particle_steps_per_s: f64,
    /// Listed pairs per particle: each pair once, within h + skin, as LAMMPS's "Ave
    /// neighs/atom".
    pub neighbours_per_particle: f64,
    /// Wall time per listed pair and step, times the threads (ns): the cost of a pair on one
    /// core, everything of the step included.
    pub ns_per_pair: f64,
    /// rheolab: the f64 SIMD lanes of its pair pass.
    pub simd_lanes: Option<usize>,
    /// rheolab: pair-law evaluations (lane pairs) per pair within h, at the end of the run:
    /// the cluster scheme's waste (lane pairs beyond the pruning reach in the vectors it
    /// evaluates) and that of evaluating pairs out to the pruning reach.
    pub lanes_per_useful_pair: Option<f64>,
    /// rheolab: an estimate of the fraction of the cores' peak flop rate the pairs within h
    /// reach ([`FLOPS_PER_PAIR`] each, against [`PEAK_FLOPS_PER_CYCLE`] at the clock
    /// /proc/cpuinfo states); none where it states none.
    pub peak_flop_fraction: Option<f64>,
    /// rheolab: heap bytes per particle (particles, lists, scratch).
    pub bytes_per_particle: Option<f64>,
    /// rheolab: the wall time of one neighbour-list build (the clusters and the pair pass's
    /// lists, on the run's threads; the case's passes never ask for particle lists; the
    /// median over the repeats) over that of one step: what a list rebuilt every step would
    /// add.
    pub rebuild_per_step: Option<f64>,
}

const CELLS: usize = 20;
/// Particles of the case: an FCC lattice has 4 per cell.
const PARTICLES: usize = 4 * CELLS * CELLS * CELLS;
const DL: f64 = 2.5e-4;
const WARMUP: u64 = 50;
const STEPS: u64 = 200;

/// Builds the timing case at t = 0.
pub fn build(case: Case) -> System {
    build_cells(case, CELLS)
}

/// The timing case at t = 0 on a periodic box of `cells`³ FCC cells (4 particles each).
fn build_cells(case: Case, cells: usize) -> System {
    let l = cells as f64 * DL;
    let lattice = Lattice { kind: LatticeKind::Fcc, dl: DL, origin: [0.0; 3] };
    let sliding = case == Case::LeesEdwards;
    let domain = Domain { lo: [0.0; 3], hi: [l; 3], periodic: [true; 3], sliding };
    let rate = if sliding { SHEAR_RATE } else { 0.0 };
    let (rho0, c, h) = (1000.0, 0.1, paper::H_PER_DL * DL);
    let mass = lattice.particle_mass(rho0);
    let mut particles = Particles::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for x in lattice.fill(&Region::Box { lo: [0.0; 3], hi: [l; 3] }) {
        particles.push(Kind::Fluid, x, mass, rho0);
        // Uniform components in ±1e-3 m/s: an rms speed of 1e-3 m/s, as the LAMMPS input.
        let mut v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1e-3..1e-3));
        v[0] += rate * (x[1] - 0.5 * l);
        *particles.v.last_mut().unwrap() = v;
    }
    let motion = if sliding { Motion::Steady { velocity: [rate * l, 0.0, 0.0] } } else { Motion::Still };
    let elastic = (case == Case::SphElastic).then(|| Elastic::paper_fcc(1e-14, DL, false));
    let model = Model {
        eos: Tait::new(rho0, c),
        h,
        kernel: crate::model::kernel::Shape::Lucy,
        viscosity: ViscosityModel::Morris { mu: 1e-3 },
        elastic,
        body_force: [0.0; 3],
        density_sum_every: 0,
        density_diffusion: 0.0,
        walls: WallModel::Lammps,
    };
    System::new(particles, domain, model, motion, 0.1 * h / c, paper::SKIN_PER_H * h)
        .expect("the bench box fits its cutoff")
}

/// One timing of one configuration.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    pub particles: usize,
    /// As in [`Measurement::neighbours_per_particle`] (LAMMPS: its "Ave neighs/atom").
    pub neighbours: f64,
    /// rheolab's pair work and memory at the end of the run (of one copy, for side-by-side
    /// runs); none for LAMMPS.
    pub work: Option<PairWork>,
}

/// What one step of a rheolab run computes of its pairs, and the memory it holds.
#[derive(Clone, Copy, Debug)]
pub struct PairWork {
    /// Lane pairs the pair law is evaluated on per step (the vectors of the cluster pairs it
    /// does not skip).
    pub evaluated: usize,
    /// Listed pairs within the SPH cutoff h (the elastic cutoff is shorter).
    pub useful: usize,
    /// The f64 lanes of the vectors the pair pass ran on.
    pub lanes: usize,
    /// Heap bytes of the system ([`System::heap_bytes`]).
    pub bytes: usize,
    /// Wall time of one list build at the end of the run (s), the median of five after one
    /// untimed.
    pub rebuild_seconds: f64,
}

impl PairWork {
    fn of(system: &System) -> Self {
        let (list, x) = (system.list(), &system.particles.x);
        // Before `useful` reads the particle lists, which the run itself never holds.
        let bytes = system.heap_bytes();
        let lanes = list.clusters().width();
        let hsq = (paper::H_PER_DL * DL).powi(2);
        let (mut evaluated, mut useful) = (0, 0);
        evaluated += list.clusters().lane_pairs_evaluated();
        for i in 0..list.particles() {
            useful += list
                .neighbours(i)
                .iter()
                .filter(|&&entry| {
                    let (j, s) = list.decode(entry);
                    let d: [f64; 3] = std::array::from_fn(|a| x[i][a] - x[j][a] - s[a]);
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < hsq
                })
                .count();
        }
        // Rebuilt on a copy, once untimed and then five times, as a list rebuilt every step
        // is: into the buffers of the last build (a copy's buffers hold only what it holds,
        // and the first rebuild may grow them). Five, since a build is short and one burst
        // of the machine's other load moves a median of three.
        let (mut copy, mut particles) = (list.clone(), system.particles.clone());
        copy.rebuild(&system.domain, &mut particles);
        let rebuild_seconds = Spread::of(
            (0..5)
                .map(|_| {
                    let clock = Instant::now();
                    copy.rebuild(&system.domain, &mut particles);
                    clock.elapsed().as_secs_f64()
                })
                .collect(),
        )
        .median;
        Self { evaluated, useful, lanes, bytes, rebuild_seconds }
    }
}

/// Floating-point operations of one SPH pair within h (Morris), as the pair pass evaluates
/// it: x_ij and v_ij (9), r² and r (6), ∇W (3), v_ij·x_ij (5), m_i m_j ∇W and the pressure
/// factors (3), the pair law with its work rate (18), the two density rates (3) and the sums
/// into i and j (10); a division or a square root counts one.
const FLOPS_PER_PAIR: f64 = 57.0;

/// Double-precision operations per cycle a core can start: two 256-bit FMA pipes, each 4
/// lanes × 2 operations (current x86-64 cores, whose AVX-512 runs on the same pipes).
const PEAK_FLOPS_PER_CYCLE: f64 = 16.0;

/// The clock of the first core (Hz) as /proc/cpuinfo states it, where it does.
fn clock_hz() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let mhz = info.lines().find_map(|l| l.strip_prefix("cpu MHz")?.split(':').nth(1)?.trim().parse::<f64>().ok())?;
    Some(mhz * 1e6)
}

/// Times rheolab once on `threads` threads: 200 steps after 50.
pub fn time_rheolab(case: Case, threads: usize) -> Timing {
    timed_run(case, threads, &Barrier::new(1))
}

/// Times `copies` independent one-thread runs at once, each with its own pool and system, their
/// timed steps started together. Runs that share nothing show what `copies` cores of this
/// machine give at this moment: the reference for one run on `copies` threads, timed in the
/// same round (it is not a bound: the threads of one run share its particles' cache lines,
/// while independent runs need `copies` times the cache). The timing is of all copies
/// together: their particles over the longest of their wall times.
pub fn time_rheolab_side_by_side(case: Case, copies: usize) -> Timing {
    let start = Barrier::new(copies);
    let runs: Vec<Timing> = std::thread::scope(|s| {
        let runs: Vec<_> = (0..copies).map(|_| s.spawn(|| timed_run(case, 1, &start))).collect();
        runs.into_iter().map(|run| run.join().expect("a bench run")).collect()
    });
    Timing {
        seconds: runs.iter().map(|t| t.seconds).fold(0.0, f64::max),
        particles: runs.iter().map(|t| t.particles).sum(),
        neighbours: runs[0].neighbours,
        work: runs[0].work,
    }
}

/// One run on its own pool of `threads` threads: 50 warm-up steps, then `start` is waited for,
/// then 200 timed steps.
fn timed_run(case: Case, threads: usize, start: &Barrier) -> Timing {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a rayon pool");
    pool.install(|| {
        let mut system = build(case);
        for _ in 0..WARMUP {
            system.step();
        }
        start.wait();
        let clock = Instant::now();
        for _ in 0..STEPS {
            system.step();
        }
        let seconds = clock.elapsed().as_secs_f64();
        let neighbours = system.list().pairs_per_particle();
        Timing { seconds, particles: system.particles.len(), neighbours, work: Some(PairWork::of(&system)) }
    })
}

/// Times LAMMPS (`lmp`, on `ranks` MPI ranks through `mpirun` when ranks > 1) once on the
/// same case.
pub fn time_lammps(lmp: &str, case: Case, ranks: usize) -> anyhow::Result<Timing> {
    let dir = std::env::temp_dir().join(format!("rheolab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("bench.in"), LAMMPS_INPUT)?;
    let mut cmd = if ranks > 1 {
        let mut c = Command::new("mpirun");
        c.args(["-np", &ranks.to_string(), lmp]);
        c
    } else {
        Command::new(lmp)
    };
    anyhow::ensure!(case != Case::LeesEdwards, "LAMMPS is not timed on the lees_edwards case: it has no twin input");
    let elastic = if case == Case::SphElastic { "1" } else { "0" };
    let out = cmd
        .current_dir(&dir)
        .args(["-in", "bench.in", "-log", "none", "-var", "elastic", elastic])
        .args(["-var", "warmup", &WARMUP.to_string(), "-var", "steps", &STEPS.to_string()])
        .env("OMP_NUM_THREADS", "1")
        .output()
        .with_context(|| format!("starting {:?} (mpirun comes with Debian's mpich)", cmd.get_program()))?;
    std::fs::remove_dir_all(&dir).ok();
    let text = String::from_utf8_lossy(&out.stdout);
    anyhow::ensure!(out.status.success(), "LAMMPS failed: {}", String::from_utf8_lossy(&out.stderr));
    let seconds = parse_loop_time(&text).ok_or_else(|| anyhow::anyhow!("no Loop time in LAMMPS output"))?;
    let neighbours = text
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("Ave neighs/atom = "))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(f64::NAN);
    Ok(Timing { seconds, particles: PARTICLES, neighbours, work: None })
}

/// The measurement of one configuration from its timings: the median wall time.
pub fn measurement(case: Case, code: Code, threads: usize, timings: &[Timing]) -> Measurement {
    let seconds = Spread::of(timings.iter().map(|t| t.seconds).collect());
    let last = timings.last().expect("at least one timing");
    Measurement {
        case: case.name().into(),
        code: code.name().into(),
        threads,
        particles: last.particles,
        steps: STEPS,
        seconds: seconds.median,
        seconds_min: seconds.min,
        seconds_max: seconds.max,
        particle_steps_per_s: last.particles as f64 * STEPS as f64 / seconds.median,
        neighbours_per_particle: last.neighbours,
        ns_per_pair: seconds.median * threads as f64 * 1e9 / (STEPS as f64 * last.particles as f64 * last.neighbours),
        simd_lanes: last.work.map(|w| w.lanes),
        lanes_per_useful_pair: last.work.map(|w| w.evaluated as f64 / w.useful as f64),
        peak_flop_fraction: last.work.zip(clock_hz()).map(|(w, hz)| {
            // `particles` counts every copy of a side-by-side run.
            let copies = last.particles / PARTICLES;
            let pairs_per_s = (w.useful * copies) as f64 * STEPS as f64 / seconds.median;
            pairs_per_s * FLOPS_PER_PAIR / (threads as f64 * hz * PEAK_FLOPS_PER_CYCLE)
        }),
        bytes_per_particle: last.work.map(|w| w.bytes as f64 / PARTICLES as f64),
        rebuild_per_step: rebuild_seconds(timings).map(|build| build / (seconds.median / STEPS as f64)),
    }
}

/// The wall time of one list build (s): the median over the timings of each one's
/// [`PairWork::rebuild_seconds`], so that a burst of the machine's other load during one
/// timing's builds does not set it; none without rheolab timings.
fn rebuild_seconds(timings: &[Timing]) -> Option<f64> {
    let builds: Vec<f64> = timings.iter().filter_map(|t| t.work.map(|w| w.rebuild_seconds)).collect();
    (!builds.is_empty()).then(|| Spread::of(builds).median)
}

/// The median, least and greatest of some values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// Of at least one value.
    pub fn of(mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let median = if n % 2 == 1 { values[n / 2] } else { 0.5 * (values[n / 2 - 1] + values[n / 2]) };
        Self { median, min: values[0], max: values[n - 1] }
    }

    /// The particle-steps per second of `fast` over those of `base`, round by round: the two
    /// of a repeat round were timed a few seconds apart, so that a slow spell of the machine
    /// that lasts a round cancels.
    pub fn round_speedups(fast: &[Timing], base: &[Timing]) -> Self {
        let rate = |t: &Timing| t.particles as f64 / t.seconds;
        Self::of(fast.iter().zip(base).map(|(f, b)| rate(f) / rate(b)).collect())
    }
}

/// The last "Loop time of X on N procs for S steps" of a LAMMPS log (s).
fn parse_loop_time(log: &str) -> Option<f64> {
    log.lines().rev().find_map(|l| l.strip_prefix("Loop time of "))?.split_whitespace().next()?.parse().ok()
}

/// The memory of the largest timing box the run limits allow.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct MemoryUse {
    /// Particles: the largest FCC box of whole cells within
    /// [`Limits::max_particles`](crate::service::Limits).
    pub particles: usize,
    /// Steps taken before the reading.
    pub steps: u64,
    /// Heap bytes of the system ([`System::heap_bytes`]).
    pub heap_bytes: usize,
    /// The process's peak resident memory (bytes, VmHWM of /proc/self/status), building and
    /// neighbour-list rebuilds included; none where /proc gives none.
    pub peak_resident_bytes: Option<u64>,
}

/// Builds the `sph+elastic` case on the largest box the run limits allow, takes `steps`
/// steps and reads the memory.
pub fn largest_memory(steps: u64) -> MemoryUse {
    let max = crate::service::Limits::default().max_particles;
    let cells = (1..).take_while(|&c: &usize| 4 * c.pow(3) <= max).last().expect("room for one cell");
    let mut system = build_cells(Case::SphElastic, cells);
    for _ in 0..steps {
        system.step();
    }
    MemoryUse {
        particles: system.particles.len(),
        steps,
        heap_bytes: system.heap_bytes(),
        peak_resident_bytes: peak_resident_bytes(),
    }
}

/// VmHWM of /proc/self/status (bytes).
fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: u64 =
        status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?.trim().strip_suffix("kB")?.trim().parse().ok()?;
    Some(kb * 1024)
}

/// The sweep `rheolab bench --sweep` times: the amplitude sweep of `cases/`.
pub const SWEEP: &str = include_str!("../../cases/amplitude_sweep.json");

/// A sweep's points timed two ways on `cores` cores.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SweepTiming {
    pub points: usize,
    pub cores: usize,
    /// Particles of the largest point.
    pub particles: usize,
    /// Wall time (s) of the points one after the other, each on a pool of every core.
    pub one_at_a_time_s: f64,
    /// Wall time (s) of the points side by side, `cores` at once, one thread each.
    pub side_by_side_s: f64,
    /// Points per hour both ways.
    pub one_at_a_time_per_hour: f64,
    pub side_by_side_per_hour: f64,
}

/// Times the points of `sweep` (a sweep file's JSON) on `cores` cores, one at a time and then
/// side by side (the service's choice for points under
/// [`SERIAL_BELOW`](crate::model::parallel::SERIAL_BELOW) particles).
pub fn time_sweep(sweep: serde_json::Value, cores: usize) -> anyhow::Result<SweepTiming> {
    let points = crate::sweep::expand(sweep)?;
    let particles = points.iter().map(|p| p.spec.estimated_particles()).fold(0.0, f64::max) as usize;
    let run = |spec: &crate::spec::Spec| crate::scene::run::unattended(spec).map(|_| ()).map_err(anyhow::Error::from);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(cores).build()?;
    let clock = Instant::now();
    pool.install(|| points.iter().try_for_each(|p| run(&p.spec)))?;
    let one_at_a_time_s = clock.elapsed().as_secs_f64();

    let next = std::sync::atomic::AtomicUsize::new(0);
    let clock = Instant::now();
    std::thread::scope(|s| {
        let lanes: Vec<_> = (0..cores)
            .map(|_| {
                s.spawn(|| -> anyhow::Result<()> {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(point) = points.get(k) else { return Ok(()) };
                        pool.install(|| run(&point.spec))?;
                    }
                })
            })
            .collect();
        lanes.into_iter().try_for_each(|lane| lane.join().expect("a sweep lane"))
    })?;
    let side_by_side_s = clock.elapsed().as_secs_f64();
    let per_hour = |s: f64| points.len() as f64 * 3600.0 / s;
    Ok(SweepTiming {
        points: points.len(),
        cores,
        particles,
        one_at_a_time_s,
        side_by_side_s,
        one_at_a_time_per_hour: per_hour(one_at_a_time_s),
        side_by_side_per_hour: per_hour(side_by_side_s),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_last_loop_time() {
        let log = "Loop time of 1.5 on 1 procs for 50 steps with 32000 atoms\n\nLoop time of 6.25 on 1 procs for 200 steps with 32000 atoms\n";
        assert_eq!(parse_loop_time(log), Some(6.25));
    }

    #[test]
    fn spreads_are_medians_with_their_extremes_and_speed_ups_go_round_by_round() {
        assert_eq!(Spread::of(vec![3.0, 1.0, 2.0]), Spread { median: 2.0, min: 1.0, max: 3.0 });
        assert_eq!(Spread::of(vec![4.0, 1.0, 2.0, 3.0]).median, 2.5);
        let timing = |seconds| Timing { seconds, particles: 1, neighbours: 0.0, work: None };
        // Round 2 is a slow spell for both: its speed-up is still 2.
        let (base, fast) = ([timing(4.0), timing(8.0), timing(4.0)], [timing(2.5), timing(4.0), timing(2.0)]);
        assert_eq!(Spread::round_speedups(&fast, &base), Spread { median: 2.0, min: 1.6, max: 2.0 });
        // Twice the particles in the same time is twice the rate.
        let two = |seconds| Timing { seconds, particles: 2, neighbours: 0.0, work: None };
        assert_eq!(Spread::round_speedups(&[two(4.0)], &[timing(4.0)]).median, 2.0);
    }

    #[test]
    fn a_build_timed_in_a_slow_spell_does_not_set_the_rebuild_figure() {
        let timing = |rebuild_seconds| Timing {
            seconds: 2.0,
            particles: PARTICLES,
            neighbours: 1.0,
            work: Some(PairWork { evaluated: 1, useful: 1, lanes: 4, bytes: 0, rebuild_seconds }),
        };
        // Steps of 2 s / STEPS; the last timing's builds ran in a spell 10 times slower.
        let m = measurement(Case::Sph, Code::Rheolab, 1, &[timing(0.001), timing(0.002), timing(0.02)]);
        let step = 2.0 / STEPS as f64;
        assert_eq!(m.rebuild_per_step, Some(0.002 / step));
        let lammps = Timing { seconds: 2.0, particles: PARTICLES, neighbours: 1.0, work: None };
        assert_eq!(measurement(Case::Sph, Code::Lammps, 1, &[lammps]).rebuild_per_step, None);
    }
}
