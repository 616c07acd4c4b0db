//! Writes a built [`System`] as a LAMMPS data file and input (`docs/lammps.md`): the same
//! particles (positions, image counts, kinds, masses, densities, energies, velocities), the
//! pair styles with the model's parameters, the walls fixed and driven, the body force, the
//! plan's time step and step count, and the output rheolab's analysis reads back.
//!
//! Types: 1 fluid (`fix sph`), 2 fixed wall (`fix sph/stationary`), 3 driven wall: on a path,
//! `fix move` on the exact path, then `fix sph` and `fix setforce 0 0 0` (see [`path`]); a
//! force-driven plate, `fix sph` with `fix setforce` giving every plate atom the plate's
//! acceleration (see [`plate`]).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context};

use super::dump::COLUMNS;
use crate::model::kernel::Shape;
use crate::model::{paper, Kind, Motion, Plate, System, ViscosityModel, WallModel};
use crate::scene::run;
use crate::spec::{Engine, Spec};

/// The data file the input reads.
pub const DATA: &str = "system.data";
/// The input.
pub const INPUT: &str = "in.lammps";
/// The per-step dump of every atom ([`COLUMNS`]).
pub const DUMP: &str = "frames.dump";
/// The per-step series: force on the fixed walls (N, x y z), fluid kinetic energy (J), total
/// internal energy (J), elastic (pair) energy (J).
pub const SERIES: &str = "series.txt";
/// LAMMPS's log.
pub const LOG: &str = "log.lammps";

/// What an export wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Exported {
    /// Atoms (–).
    pub particles: usize,
    /// Steps of the run (–).
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// What the export changed about the spec (the wall model), for the user.
    pub notes: Vec<String>,
}

/// Why a spec with no-slip walls runs LAMMPS's walls.
pub const NO_SLIP_NOTE: &str = "LAMMPS has no equivalent of rheolab's no-slip walls (Adami, Hu & Adams 2012, \
    docs/lammps.md §7.4): exported and run with run.walls = \"lammps\" (sph/stationary walls, whose no-slip plane \
    lies about 0.4 dL outside the nominal wall)";

/// The spec as LAMMPS can run it: `run.engine = lammps`, and `run.walls = lammps` with
/// [`NO_SLIP_NOTE`] where it asked for no-slip walls. A spec is converted rather than refused:
/// `no_slip` is the default of most scenes, so refusing would refuse most specs.
pub fn lammps_spec(spec: &Spec) -> (Spec, Option<&'static str>) {
    let mut s = spec.clone();
    s.run.engine = Engine::Lammps;
    let note = (s.run.walls == WallModel::NoSlip).then_some(NO_SLIP_NOTE);
    s.run.walls = WallModel::Lammps;
    (s, note)
}

/// Builds the spec's system as rheolab does (with [`lammps_spec`]) and writes its data file
/// and input into `dir`, dumping every `dump_every` steps, for the plan's steps or the first
/// `steps` of them. A run of more than `max_steps` steps is refused, as the service refuses it.
pub fn export(
    spec: &Spec,
    dir: &Path,
    dump_every: u64,
    steps: Option<u64>,
    max_steps: u64,
) -> anyhow::Result<Exported> {
    let (spec, note) = lammps_spec(spec);
    let (system, _, verdict) = run::prepare(&spec).map_err(|e| anyhow::anyhow!("{e}"))?;
    if verdict.cost.steps > max_steps {
        bail!(
            "run.t_end = {:e} s: {} time steps at dt = {:e} s; at most {max_steps} (the service's --max-steps): use a shorter run",
            spec.run.t_end,
            verdict.cost.steps,
            system.dt
        );
    }
    let steps = steps.map_or(verdict.cost.steps, |n| n.min(verdict.cost.steps));
    let mut header = vec![
        format!("scene {}, spec hash {}", spec.scene.name(), spec.canonical_hash()),
        format!(
            "{} atoms, dt = {:e} s, {steps} steps (t_end = {:e} s)",
            system.particles.len(),
            system.dt,
            spec.run.t_end
        ),
    ];
    header.extend(note.map(String::from));
    write(&system, steps, dump_every, &header, dir)?;
    Ok(Exported {
        particles: system.particles.len(),
        steps,
        dt: system.dt,
        notes: note.into_iter().map(String::from).collect(),
    })
}

/// A number as LAMMPS should read it: the shortest decimal that parses back to the same
/// double (`docs/lammps.md` §8).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The LAMMPS type of a kind.
fn type_of(kind: Kind) -> usize {
    match kind {
        Kind::Fluid => 1,
        Kind::Wall => 2,
        Kind::Driven => 3,
    }
}

/// Writes the data file and input of `system` run for `steps` steps into `dir` (created if
/// missing), dumping every `dump_every` steps; `header` lines open the input's comment.
pub fn write(system: &System, steps: u64, dump_every: u64, header: &[String], dir: &Path) -> anyhow::Result<()> {
    if system.model.walls == WallModel::NoSlip {
        bail!("a system with no-slip walls has no LAMMPS equivalent: build it with run.walls = \"lammps\"");
    }
    if system.domain.sliding {
        bail!(
            "geometry.kind = \"lees_edwards\": LAMMPS's SPH pair styles read the extrapolated velocity vest, which \
             atom_style sph communicates to ghost atoms as a plain per-atom field; fix deform's remap v adds the \
             velocity jump to v only, so the pairs across the sliding boundary would miss it (docs/lammps.md)"
        );
    }
    let m = &system.model;
    if m.eos.background != 0.0 {
        bail!(
            "fluid.background_pressure = {:e} Pa: LAMMPS's sph/taitwater has no background pressure (0 exports)",
            m.eos.background
        );
    }
    if m.kernel != Shape::Lucy {
        bail!("lattice.kernel = \"wendland_c2\": LAMMPS's SPH pair styles use Lucy's kernel only (\"lucy\" exports)");
    }
    if m.density_diffusion != 0.0 {
        bail!(
            "fluid.density_diffusion = {:e}: LAMMPS's SPH package has no δ-SPH density diffusion (0 exports)",
            m.density_diffusion
        );
    }
    if dump_every == 0 {
        bail!("dump_every = 0: must be at least 1 step");
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let masses = masses(system)?;
    write_new(&dir.join(DATA), &data(system, &masses))?;
    write_new(&dir.join(INPUT), &input(system, steps, dump_every, &masses, header))?;
    Ok(())
}

/// Writes `text` to a new file at `path`, replacing a regular file there but refusing a
/// symbolic link: a link planted in the output directory would otherwise have the export
/// overwrite whatever it points at. The file is created exclusively (`O_CREAT | O_EXCL`,
/// which follows no link), so a link put in its place after the check fails the write too.
fn write_new(path: &Path, text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            bail!(
                "{} is a symbolic link: the export writes no file through one (remove it, or choose another --out)",
                path.display()
            )
        }
        Ok(m) if m.is_file() => std::fs::remove_file(path).with_context(|| format!("replacing {}", path.display()))?,
        Ok(_) => bail!("{} exists and is not a regular file", path.display()),
        Err(_) => {}
    }
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .with_context(|| format!("creating {}", path.display()))?;
    file.write_all(text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

/// The mass (kg) of each LAMMPS type (`atom_style sph` has per-type masses): the fluid's for a
/// type no particle has.
fn masses(system: &System) -> anyhow::Result<[f64; 3]> {
    let p = &system.particles;
    let mut mass = [None; 3];
    for i in 0..p.len() {
        let t = type_of(p.kind[i]) - 1;
        match mass[t] {
            None => mass[t] = Some(p.mass[i]),
            Some(m) if m != p.mass[i] => {
                bail!("particles of kind {:?} have masses {m:e} kg and {:e} kg: LAMMPS's atom_style sph takes one mass per type", p.kind[i], p.mass[i])
            }
            Some(_) => {}
        }
    }
    let fluid = mass[0].or(mass[1]).or(mass[2]).context("a system without particles")?;
    Ok(mass.map(|m| m.unwrap_or(fluid)))
}

/// The box of the data file (m): the domain along periodic axes; along the others the domain
/// and every particle, with h to spare (those axes shrink-wrap, LAMMPS `m`).
fn bounds(system: &System) -> ([f64; 3], [f64; 3]) {
    let d = &system.domain;
    let (mut lo, mut hi) = (d.lo, d.hi);
    for a in (0..3).filter(|&a| !d.periodic[a]) {
        for x in &system.particles.x {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
        lo[a] -= system.model.h;
        hi[a] += system.model.h;
    }
    (lo, hi)
}

fn data(system: &System, masses: &[f64; 3]) -> String {
    let p = &system.particles;
    let (lo, hi) = bounds(system);
    let mut s = String::new();
    let _ = writeln!(s, "LAMMPS data file written by rheolab {} (rheolab export lammps)\n", crate::report::VERSION);
    let _ = writeln!(s, "{} atoms\n3 atom types\n", p.len());
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{} {} {name}lo {name}hi", num(lo[a]), num(hi[a]));
    }
    s.push_str("\nMasses\n\n");
    for (t, m) in masses.iter().enumerate() {
        let _ = writeln!(s, "{} {}", t + 1, num(*m));
    }
    // In id order, so that atom id = rheolab id + 1 whatever order the lists sorted them in.
    let index = p.index_by_id();
    s.push_str("\nAtoms # sph\n\n");
    for (id, &i) in index.iter().enumerate() {
        let (x, im) = (p.x[i], p.image[i]);
        let _ = writeln!(
            s,
            "{} {} {} {} 1 {} {} {} {} {} {}",
            id + 1,
            type_of(p.kind[i]),
            num(p.rho[i]),
            num(p.e[i]),
            num(x[0]),
            num(x[1]),
            num(x[2]),
            im[0],
            im[1],
            im[2]
        );
    }
    s.push_str("\nVelocities\n\n");
    for (id, &i) in index.iter().enumerate() {
        let v = p.v[i];
        let _ = writeln!(s, "{} {} {} {}", id + 1, num(v[0]), num(v[1]), num(v[2]));
    }
    s
}

/// The fixes of driven walls on a path: (those before the force call, those after it).
/// LAMMPS's `fix move` runs before `fix sph` in the step, and `fix sph` then adds dt v to x; so
/// the displacement given is d(t) − dt d′(t) and the velocity d′(t), at t = tⁿ⁺¹: the wall is
/// at x_ref + d(tⁿ⁺¹) with v = vest = d′(tⁿ⁺¹) at the force call, as in rheolab (none of the
/// one-step leads and lags of `docs/lammps.md` §7.5). `fix setforce 0 0 0` keeps `fix sph`
/// from accelerating it. A wall that stands still, or a plate (whose path is not prescribed),
/// is given none.
fn path(motion: &Motion, dt: f64) -> (String, String) {
    let t = format!("(step*{})", num(dt));
    let axis = |a: usize| match *motion {
        Motion::Still | Motion::ForceDriven(_) => ("0.0".to_string(), "0.0".to_string()),
        Motion::Steady { velocity } => {
            let u = format!("({})", num(velocity[a]));
            (format!("{u}*{t}-{}*{u}", num(dt)), u)
        }
        Motion::Sinusoid { amplitude, omega } => {
            let (amp, w) = (format!("({})", num(amplitude[a])), format!("({})", num(omega)));
            let v = format!("{amp}*{w}*cos({w}*{t})");
            (format!("{amp}*sin({w}*{t})-{}*({v})", num(dt)), v)
        }
        Motion::Ramp { displacement, rise } => {
            // LAMMPS's (x<y) is 1 or 0: the cosine ramp while t < rise, then held.
            let (d, r) = (format!("({})", num(displacement[a])), format!("({})", num(rise)));
            let on = format!("({t}<{r})");
            let v = format!("{d}*0.5*PI/{r}*sin(PI*{t}/{r})*{on}");
            (format!("{d}*(0.5*(1-cos(PI*{t}/{r}))*{on}+(1-{on}))-{}*({v})", num(dt)), v)
        }
    };
    let mut before = String::new();
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let (d, v) = axis(a);
        let _ = writeln!(before, "variable d{name} equal \"{d}\"\nvariable v{name} equal \"{v}\"");
    }
    before.push_str("fix drive driven move variable v_dx v_dy v_dz v_vx v_vy v_vz\nfix integ_driven driven sph\n");
    (before, "fix hold driven setforce 0.0 0.0 0.0\n".into())
}

/// The fixes of a force-driven plate of `steps` steps of `dt` (s), whose atoms have mass
/// `atom_mass` (kg): (those before the force call, those after it). rheolab integrates the
/// plate's x by velocity Verlet from the applied force plus the fluid's reaction, over the
/// plate's mass M ([`crate::model::Plate`]); here `fix sph` integrates every plate atom with
/// the same scheme and `fix setforce` sets each atom's force, after the force call, to
/// m (F_fluid + F_applied)/M, F_fluid the sum of the plate atoms' x forces (taken by `compute
/// reduce` before the reset) and F_applied on at the steps rheolab applies it: every atom
/// then takes the plate's acceleration, and they move as one rigid plate along x.
fn plate(plate: &Plate, steps: u64, dt: f64, atom_mass: f64) -> (String, String) {
    // The applied force acts on steps 0..=last (none when `last` is None).
    let last = (0..=steps).take_while(|&k| plate.applied_on(k as f64 * dt, dt)).last();
    let on = last.map_or("0".to_string(), |k| format!("(step<={k})"));
    let mut before = String::from("compute plate_fx driven reduce sum fx\n");
    let _ = writeln!(
        before,
        "variable plate_f equal \"{}*(c_plate_fx+{}*{on})/{}\"",
        num(atom_mass),
        num(plate.applied),
        num(plate.mass)
    );
    before.push_str("fix integ_driven driven sph\n");
    (before, "fix plate driven setforce v_plate_f 0.0 0.0\n".into())
}

fn input(system: &System, steps: u64, dump_every: u64, masses: &[f64; 3], header: &[String]) -> String {
    let m = &system.model;
    let p = &system.particles;
    let has = |k: Kind| p.kind.contains(&k);
    let mut s = String::new();
    let _ = writeln!(s, "# LAMMPS input written by rheolab {} (rheolab export lammps).", crate::report::VERSION);
    for line in header {
        let _ = writeln!(s, "# {line}");
    }
    s.push_str(
        "# Types: 1 fluid, 2 fixed wall, 3 driven wall. Writes frames.dump (every atom, every dump step),\n\
         # series.txt (each step: force on the fixed walls x y z (N), fluid kinetic energy, internal energy,\n\
         # elastic pair energy (J)) and log.lammps. One `run N` after `run 0` (docs/lammps.md §7.2).\n\n",
    );
    let periodic = system.domain.periodic.map(|p| if p { "p" } else { "m" });
    let _ = writeln!(s, "units si\ndimension 3\nboundary {} {} {}", periodic[0], periodic[1], periodic[2]);
    let _ = writeln!(s, "atom_style sph\nnewton on\natom_modify map array\nread_data {DATA}\n");
    let _ = writeln!(s, "group fluid type 1\ngroup wall type 2\ngroup driven type 3\n");

    let (sph, visc) = match m.viscosity {
        ViscosityModel::Morris { mu } => ("sph/taitwater/morris", mu),
        ViscosityModel::Artificial { alpha } => ("sph/taitwater", alpha),
    };
    let mut styles = String::from("pair_style hybrid/overlay");
    if m.density_sum_every > 0 {
        let _ = write!(styles, " sph/rhosum {}", m.density_sum_every);
    }
    let _ = write!(styles, " {sph}");
    if let Some(e) = &m.elastic {
        let _ = write!(styles, " cosine/squared {} soft {}", num(e.cs.rc), num(e.soft.rc));
    }
    let _ = writeln!(s, "{styles}");
    let _ = writeln!(s, "pair_coeff * * {sph} {} {} {} {}", num(m.eos.rho0), num(m.eos.c0), num(visc), num(m.h));
    if m.density_sum_every > 0 {
        let _ = writeln!(s, "pair_coeff 1 1 sph/rhosum {}", num(m.h));
    }
    if let Some(e) = &m.elastic {
        let partners: &[usize] = if e.walls { &[1, 2, 3] } else { &[1] };
        for j in partners {
            let _ =
                writeln!(s, "pair_coeff 1 {j} cosine/squared {} {} {}", num(e.cs.eps), num(e.cs.sigma), num(e.cs.rc));
        }
        for j in partners {
            let _ = writeln!(s, "pair_coeff 1 {j} soft {} {}", num(e.soft.eps), num(e.soft.rc));
        }
    }
    let _ = writeln!(s, "\nneighbor {} bin", num(paper::SKIN_PER_H * m.h));
    s.push_str("neigh_modify every 1 delay 0 check yes\n");
    s.push_str("neigh_modify exclude type 2 2\nneigh_modify exclude type 2 3\nneigh_modify exclude type 3 3\n\n");

    s.push_str("fix integ_fluid fluid sph\nfix integ_wall wall sph/stationary\n");
    // The driven walls' fixes before the force call, and their force set after it.
    let (before, after) = match &system.motion {
        _ if !has(Kind::Driven) => (String::new(), String::new()),
        Motion::Still => ("fix integ_driven driven sph/stationary\n".into(), String::new()),
        Motion::ForceDriven(p) => plate(p, steps, system.dt, masses[2]),
        motion => path(motion, system.dt),
    };
    s.push_str(&before);
    // The post-force fixes act in the order defined: the body force, then the store of every
    // atom's force (what the dump writes: rheolab's f, before a driven wall's force is set),
    // then the driven walls' setforce.
    if m.body_force != [0.0; 3] {
        // The force per particle m g, as rheolab adds it (fix gravity would normalise g).
        let f = m.body_force.map(|g| num(masses[0] * g));
        let _ = writeln!(s, "fix body fluid addforce {} {} {}", f[0], f[1], f[2]);
    }
    s.push_str("fix force all store/force\n");
    s.push_str(&after);
    let _ = writeln!(s, "timestep {}\n", num(system.dt));

    s.push_str("compute props all property/atom rho esph\n");
    s.push_str("compute fwall wall reduce sum fx fy fz\ncompute ke fluid ke\n");
    s.push_str("compute eatom all sph/e/atom\ncompute esph all reduce sum c_eatom\ncompute epair all pe pair\n");
    let _ = writeln!(
        s,
        "fix series all ave/time 1 1 1 c_fwall[1] c_fwall[2] c_fwall[3] c_ke c_esph c_epair file {SERIES} format \" %.17g\""
    );
    let _ = writeln!(s, "dump frames all custom {dump_every} {DUMP} {COLUMNS}");
    s.push_str("dump_modify frames sort id format float %.17g\n");
    let _ = writeln!(
        s,
        "thermo {}\nthermo_style custom step time c_ke c_esph c_epair\nthermo_modify norm no\n",
        steps.max(1)
    );
    let _ = writeln!(s, "run 0\nrun {steps}");
    s
}
