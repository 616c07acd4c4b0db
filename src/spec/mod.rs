//! Experiment specs: the JSON a user submits (`scene`, `fluid`, `lattice`, `geometry`,
//! `drive`, `run`), validated, with the paper's defaults filled in, and a canonical hash of the
//! normalised form. The common parts (fluid, lattice, run) are parsed here; the scene parts
//! (geometry, drive) by the scene the spec names ([`crate::scene::SCENES`]).
//!
//! Unknown fields are an error; null or absent means the default. Every numeric field is
//! checked, and an error names the dotted field, the value and the allowed range.

mod errors;

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

pub use errors::{Checker, SpecError, SpecErrors};

use crate::analysis::{born, effective_viscosity};
use crate::model::kernel::Shape;
use crate::model::{paper, CosineSquared, Elastic, LatticeKind, Soft, WallModel};
use crate::scene::{self, Scene};

/// The SPH viscosity of the fluid. Default: Morris, μ = 1e-3 Pa s (water).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum Viscosity {
    /// Morris laminar viscosity, dynamic viscosity μ (Pa s).
    Morris { mu: f64 },
    /// Monaghan artificial viscosity, dissipation factor α (–); μ = α c h ρ / 10 (eq. 17).
    Artificial { alpha: f64 },
}

impl Default for Viscosity {
    fn default() -> Self {
        Viscosity::Morris { mu: 1e-3 }
    }
}

/// The fluid, with every default resolved (SI units). The defaults of the elastic lengths
/// depend on the lattice ([`Fluid::on`]); [`Fluid::default`] is the fluid on the default
/// lattice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Fluid {
    /// Reference density ρ0 (kg/m³); default 1000.
    pub rho0: f64,
    /// Numerical speed of sound c (m/s); default 1.
    pub c: f64,
    /// The SPH viscosity; default Morris, μ = 1e-3 Pa s.
    pub viscosity: Viscosity,
    /// Depth of the cosine-squared well ε_CS (J); default 0: a purely viscous fluid. Give it
    /// or `modulus`, not both.
    pub eps_cs: f64,
    /// The elastic modulus G_el asked for (Pa), instead of `eps_cs`: ε_CS = G_el dL³ / C, C the
    /// affine (Born) modulus of the lattice per ε_CS/dL³ at the spec's elastic lengths and
    /// ε_Soft/ε_CS, so one material runs at several resolutions; null when `eps_cs` is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modulus: Option<f64>,
    /// Soft prefactor ε_Soft (J); default 0.4 ε_CS (the paper's runs; Table 1 says 1.25–4.0
    /// ε_CS for FCC, see `docs/model.md`).
    pub eps_soft: f64,
    /// Activation distance σ (m); default √2 dL/2 (FCC), √3 dL/2 (BCC), dL (SC) (Table 1).
    pub sigma: f64,
    /// Cosine-squared cutoff rc_CS (m); default dL (FCC, BCC), 1.2 dL (SC) (Table 1).
    pub rc_cs: f64,
    /// Soft cutoff rc_Soft (m); default 0.955 rc_CS (FCC, SC), 1.05 rc_CS (BCC) (Table 1).
    pub rc_soft: f64,
    /// Whether the elastic pairs act between fluid and wall particles; default by scene (true
    /// where the sample adheres to its walls, false for the collapse).
    pub elastic_walls: bool,
    /// Density summation (LAMMPS `sph/rhosum N`, paper eq. 11 with f = ρ) every this many steps
    /// (steps), the continuity equation between; default 0: never, continuity only.
    pub density_sum_every: u64,
    /// A stabiliser: the background pressure p_b (Pa) added to the Tait pressure (Morris, Fox &
    /// Zhu 1997); default 0 (LAMMPS has none), 0 to ρ0 c².
    #[serde(skip_serializing_if = "is_zero")]
    pub background_pressure: f64,
    /// A stabiliser: δ of δ-SPH (–), the density diffusion 2δ h c Σ_j (m_j/ρ_j)(ρ_j − ρ_i)(−∇W·x̂/r)
    /// in the continuity equation (Molteni & Colagrossi 2009; 0.1 is their value); default 0
    /// (LAMMPS has none), 0 to 1.
    #[serde(skip_serializing_if = "is_zero")]
    pub density_diffusion: f64,
}

/// Whether a stabiliser is off (0): it is left out of the spec's canonical form, so that the
/// hashes of specs written before it existed stay as they were.
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Fluid {
    /// The default fluid on `lattice`, with the Table 1 lengths of that lattice and
    /// `elastic_walls` as given.
    pub fn on(lattice: &LatticeSpec, eps_cs: f64, elastic_walls: bool) -> Self {
        let l = paper::elastic_lengths(lattice.kind);
        let rc_cs = l.rc_cs * lattice.dl;
        Fluid {
            rho0: 1000.0,
            c: 1.0,
            viscosity: Viscosity::default(),
            eps_cs,
            modulus: None,
            eps_soft: paper::EPS_SOFT_PER_EPS_CS * eps_cs,
            sigma: l.sigma * lattice.dl,
            rc_cs,
            rc_soft: l.rc_soft_per_rc_cs * rc_cs,
            elastic_walls,
            density_sum_every: 0,
            background_pressure: 0.0,
            density_diffusion: 0.0,
        }
    }
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid::on(&LatticeSpec::default(), 0.0, true)
    }
}

/// The lattice, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct LatticeSpec {
    /// The lattice kind, `fcc`, `bcc` or `sc`; default `fcc`.
    #[schema(value_type = String, example = "fcc")]
    pub kind: LatticeKind,
    /// Lattice constant dL (m); default 2.5e-4.
    pub dl: f64,
    /// SPH support radius h (m), LAMMPS's `h`; default 1.95 dL.
    pub h: f64,
    /// A stabiliser: the SPH kernel, `lucy` (default, LAMMPS's) or `wendland_c2` (the 3D
    /// Wendland C2 kernel, free of the pairing instability: Dehnen & Aly 2012).
    #[serde(skip_serializing_if = "is_lucy")]
    #[schema(value_type = String, example = "lucy")]
    pub kernel: Shape,
}

/// Whether the kernel is the default one, left out of the canonical form (see [`is_zero`]).
fn is_lucy(shape: &Shape) -> bool {
    *shape == Shape::Lucy
}

impl Default for LatticeSpec {
    fn default() -> Self {
        let dl = 2.5e-4;
        LatticeSpec { kind: LatticeKind::Fcc, dl, h: paper::H_PER_DL * dl, kernel: Shape::Lucy }
    }
}

/// The engine that steps a run: rheolab's own, or LAMMPS on the exported input
/// ([`crate::lammps`]), whose frames go through the same analysis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    #[default]
    Rheolab,
    Lammps,
}

impl Engine {
    /// The name specs and reports use: `rheolab` or `lammps`.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rheolab => "rheolab",
            Engine::Lammps => "lammps",
        }
    }
}

/// The format of a run's particle snapshots ([`crate::vtk`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotFormat {
    /// VTK XML unstructured grids (`.vtu`, binary appended data) and a `.pvd` series.
    #[default]
    Vtu,
    /// Legacy VTK POLYDATA in ASCII (`.vtk`).
    VtkLegacy,
}

/// How to run, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct RunSpec {
    /// Simulated time (s); default by scene (oscillatory shear: set by `drive.periods`).
    pub t_end: f64,
    /// Time step (s); default `None`: the smallest stability limit. Either way it is shrunk
    /// to divide `t_end` into whole steps.
    pub dt: Option<f64>,
    /// Use `dt` even above a stability limit; default false.
    pub force_dt: bool,
    /// Extend the run until the scene's steady-state criterion holds, up to `t_end` (the cap);
    /// default false. Oscillatory shear runs at least `drive.periods` and takes `t_end` (≥
    /// their duration) as its cap.
    pub until_steady: bool,
    /// Rayon threads for this run; default `None`: every core. Not part of the hash: results
    /// do not depend on it.
    pub threads: Option<usize>,
    /// Write a snapshot every this many steps (with `--out`); default `None`: none.
    pub snapshot_every: Option<u64>,
    /// The snapshots' format, `vtu` (VTK XML with a `.pvd` series; the default, `None`) or
    /// `vtk_legacy` (ASCII). Not part of the hash: output only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapshot_format: Option<SnapshotFormat>,
    /// The wall model, `no_slip` (Adami, Hu & Adams 2012: the no-slip plane is the nominal
    /// wall) or `lammps` (LAMMPS's `sph/stationary` walls, no slip about 0.4 dL outside it);
    /// default by scene: `no_slip`, except `lammps` for the collapse (the paper's box).
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// The engine asked for, `rheolab` (default) or `lammps` (only a worker started with
    /// `--engine lammps` claims it; LAMMPS has no no-slip walls, so it runs `walls = lammps`).
    /// Part of the hash when it is LAMMPS ([`Spec::canonical_hash`]).
    #[schema(value_type = String, example = "rheolab")]
    pub engine: Engine,
}

impl RunSpec {
    /// The defaults for a run of `t_end` (s).
    pub fn lasting(t_end: f64) -> Self {
        RunSpec {
            t_end,
            dt: None,
            force_dt: false,
            until_steady: false,
            threads: None,
            snapshot_every: None,
            snapshot_format: None,
            walls: WallModel::NoSlip,
            engine: Engine::Rheolab,
        }
    }
}

/// A validated spec with every default filled in.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The scene with its geometry and drive.
    pub scene: Arc<dyn Scene>,
    pub fluid: Fluid,
    pub lattice: LatticeSpec,
    pub run: RunSpec,
}

/// The spec as submitted: the scene parts stay JSON until the scene is known.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    scene: String,
    #[serde(default)]
    fluid: RawFluid,
    #[serde(default)]
    lattice: RawLattice,
    #[serde(default)]
    geometry: Value,
    #[serde(default)]
    drive: Value,
    #[serde(default)]
    run: RawRun,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawFluid {
    rho0: Option<f64>,
    c: Option<f64>,
    viscosity: Option<Viscosity>,
    eps_cs: Option<f64>,
    modulus: Option<f64>,
    eps_soft: Option<f64>,
    sigma: Option<f64>,
    rc_cs: Option<f64>,
    rc_soft: Option<f64>,
    elastic_walls: Option<bool>,
    density_sum_every: Option<u64>,
    background_pressure: Option<f64>,
    density_diffusion: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawLattice {
    kind: Option<String>,
    dl: Option<f64>,
    h: Option<f64>,
    kernel: Option<String>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRun {
    t_end: Option<f64>,
    dt: Option<f64>,
    force_dt: Option<bool>,
    until_steady: Option<bool>,
    threads: Option<usize>,
    snapshot_every: Option<u64>,
    snapshot_format: Option<SnapshotFormat>,
    walls: Option<String>,
    engine: Option<String>,
}

/// The longest elastic cutoff a spec may ask for, per lattice constant (–): Table 1's longest,
/// BCC's rc_Soft ≈ 1.05 × 2.1 dL, within the 4 dL `lattice.h` may reach.
pub const MAX_CUTOFF_PER_DL: f64 = 4.0;

/// How closely (relative) a normalised spec's ε_CS must agree with its modulus: the Born sum's
/// second difference keeps about ten digits, so two conversions of one modulus agree to 1e-10.
const MODULUS_AGREEMENT: f64 = 1e-8;

/// The elastic lengths (m) a modulus is converted at.
#[derive(Clone, Copy, Debug)]
struct Lengths {
    sigma: f64,
    rc_cs: f64,
    rc_soft: f64,
}

/// ε_CS (J) that gives the affine modulus `g` (Pa) on `lattice` with the elastic `lengths`:
/// G_el is linear in the two depths, G_el = ε_CS g_CS + ε_Soft g_Soft with g_CS, g_Soft the Born
/// moduli per joule, so ε_CS = (G_el − ε_Soft g_Soft)/g_CS for a given ε_Soft (J), and
/// G_el/(g_CS + 0.4 g_Soft) for the default ε_Soft = 0.4 ε_CS. Errors go to `ck`.
fn eps_cs_for_modulus(g: f64, eps_soft: Option<f64>, lattice: &LatticeSpec, l: Lengths, ck: &mut Checker) -> f64 {
    let lat = crate::model::Lattice { kind: lattice.kind, dl: lattice.dl, origin: [0.0; 3] };
    let per_joule = |cs: f64, soft: f64| {
        let e = Elastic { cs: CosineSquared::new(cs, l.sigma, l.rc_cs), soft: Soft::new(soft, l.rc_soft), walls: true };
        born::elastic_modulus(&lat, &e)
    };
    let (g_cs, g_soft) = (per_joule(1.0, 0.0), per_joule(0.0, 1.0));
    let eps = match eps_soft {
        Some(soft) => (g - soft * g_soft) / g_cs,
        None => g / (g_cs + paper::EPS_SOFT_PER_EPS_CS * g_soft),
    };
    if !(eps.is_finite() && eps > 0.0) {
        ck.fail(
            "fluid.modulus",
            g,
            format!("no ε_CS > 0 gives it on this lattice with these elastic lengths and ε_Soft (g_CS = {g_cs:e} Pa/J, g_Soft = {g_soft:e} Pa/J)"),
        );
    }
    eps
}

/// The least change a non-zero viscous or elastic term may make to a particle's velocity in a
/// step of the default size (0.1 h/c), relative to the velocity: 1e-14, about 45 ulps. A term
/// below half an ulp (1.1e-16) is rounded away at every step, so the run would not have the
/// viscosity or elasticity its report states; near it, only a digit or two of the term
/// survives. The bounds on μ, α, ε_CS and ε_Soft follow from it.
const MIN_STEP_WEIGHT: f64 = 1e-14;

/// Why a non-zero viscosity has a least value.
const VISCOUS_WHY: &str = "a step changes a velocity by dt ν/h² of itself through the viscous term, about 0.1 ν/(c h) at the default dt; below 1e-14 (45 ulps) the viscosity is lost to round-off: give 0 for an inviscid fluid";

/// Why a non-zero elastic energy has a least value.
const ELASTIC_WHY: &str = "a step changes a velocity by (ω_el dt)² of itself through the elastic pair, about 0.04 ε/(ρ0 c² dL³) at the default dt; below 1e-14 (45 ulps) the elasticity is lost to round-off: give 0 for no elastic part";

/// SHA-256 of `bytes` as lower-case hex: the form of every identity hash the store keeps.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The largest number of particles a spec may ask for (about 1 kB each with neighbour lists).
pub const MAX_PARTICLES: usize = 5_000_000;

impl Spec {
    /// Validates a spec given as JSON.
    pub fn from_value(value: Value) -> Result<Spec, SpecErrors> {
        let mut ck = Checker::default();
        let raw: RawSpec = ck.part("", &value).ok_or_else(|| SpecErrors(std::mem::take(&mut ck.0)))?;
        let defaults = LatticeSpec::default();
        let kind = match raw.lattice.kind.as_deref() {
            None => defaults.kind,
            Some("fcc") => LatticeKind::Fcc,
            Some("bcc") => LatticeKind::Bcc,
            Some("sc") => LatticeKind::Sc,
            Some(other) => {
                ck.fail("lattice.kind", format!("{other:?}"), "one of \"fcc\", \"bcc\", \"sc\"");
                defaults.kind
            }
        };
        let dl = ck.positive("lattice.dl", raw.lattice.dl.unwrap_or(defaults.dl));
        let h = raw.lattice.h.unwrap_or(paper::H_PER_DL * dl);
        ck.range("lattice.h", h, dl, true, 4.0 * dl);
        let kernel = match raw.lattice.kernel.as_deref() {
            None | Some("lucy") => Shape::Lucy,
            Some("wendland_c2") => Shape::WendlandC2,
            Some(other) => {
                ck.fail("lattice.kernel", format!("{other:?}"), "one of \"lucy\", \"wendland_c2\"");
                Shape::Lucy
            }
        };
        let lattice = LatticeSpec { kind, dl, h, kernel };

        let f = &raw.fluid;
        let d = Fluid::on(&lattice, 0.0, true);
        let rho0 = ck.positive("fluid.rho0", f.rho0.unwrap_or(d.rho0));
        let c = ck.positive("fluid.c", f.c.unwrap_or(d.c));
        let viscosity = f.viscosity.unwrap_or(d.viscosity);
        match viscosity {
            Viscosity::Morris { mu } => {
                ck.range("fluid.viscosity.mu", mu, 0.0, true, f64::INFINITY);
                ck.zero_or_at_least("fluid.viscosity.mu", mu, MIN_STEP_WEIGHT / 0.1 * rho0 * c * h, VISCOUS_WHY);
            }
            Viscosity::Artificial { alpha } => {
                ck.range("fluid.viscosity.alpha", alpha, 0.0, true, f64::INFINITY);
                // ν = α c h / 10 (eq. 17 in 3D): the same bound on ν/(c h).
                ck.zero_or_at_least("fluid.viscosity.alpha", alpha, 10.0 * MIN_STEP_WEIGHT / 0.1, VISCOUS_WHY);
            }
        };
        let sigma = ck.positive("fluid.sigma", f.sigma.unwrap_or(d.sigma));
        let rc_cs = f.rc_cs.unwrap_or(d.rc_cs);
        if rc_cs.partial_cmp(&sigma) != Some(std::cmp::Ordering::Greater) || !rc_cs.is_finite() {
            ck.fail("fluid.rc_cs", rc_cs, format!("must be > fluid.sigma = {sigma:e}"));
        }
        let l = paper::elastic_lengths(kind);
        let rc_soft = ck.positive("fluid.rc_soft", f.rc_soft.unwrap_or(l.rc_soft_per_rc_cs * rc_cs));
        // Table 1 takes BCC's rc_CS to 2.1 dL, past h: the neighbour lists reach the longest
        // cutoff, and the periodic lengths are checked against it below.
        for (field, rc) in [("fluid.rc_cs", rc_cs), ("fluid.rc_soft", rc_soft)] {
            if rc > MAX_CUTOFF_PER_DL * dl {
                ck.fail(field, rc, format!("must be ≤ {MAX_CUTOFF_PER_DL} lattice.dl = {:e}", MAX_CUTOFF_PER_DL * dl));
            }
        }
        let eps_cs = match (f.eps_cs, f.modulus) {
            (eps, None) => ck.range("fluid.eps_cs", eps.unwrap_or(0.0), 0.0, true, f64::INFINITY),
            (eps, Some(g)) => {
                let g = ck.positive("fluid.modulus", g);
                let lengths = Lengths { sigma, rc_cs, rc_soft };
                // The conversion sums the lattice out to the cutoffs: only on a modulus, lengths
                // and a lattice that passed their checks (an error above names a bad one).
                let from = if ck.0.is_empty() {
                    eps_cs_for_modulus(g, f.eps_soft, &lattice, lengths, &mut ck)
                } else {
                    f64::NAN
                };
                match eps {
                    None => from,
                    // A normalised spec carries the ε_CS its modulus gave (with its ε_Soft, which
                    // rounds the conversion differently): keep that one.
                    Some(e) => {
                        if (e / from - 1.0).abs() > MODULUS_AGREEMENT {
                            ck.fail(
                                "fluid.eps_cs",
                                e,
                                format!("give fluid.eps_cs or fluid.modulus, not both (fluid.modulus = {g:e} Pa gives {from:e} J)"),
                            );
                        }
                        e
                    }
                }
            }
        };
        let eps_soft = ck.range(
            "fluid.eps_soft",
            f.eps_soft.unwrap_or(paper::EPS_SOFT_PER_EPS_CS * eps_cs),
            0.0,
            true,
            f64::INFINITY,
        );
        let least_eps = MIN_STEP_WEIGHT / 0.04 * rho0 * c * c * dl.powi(3);
        let eps_field = if f.modulus.is_some() && f.eps_cs.is_none() { "fluid.modulus" } else { "fluid.eps_cs" };
        if eps_cs.is_finite() {
            ck.zero_or_at_least(eps_field, eps_cs, least_eps, ELASTIC_WHY);
        }
        ck.zero_or_at_least("fluid.eps_soft", eps_soft, least_eps, ELASTIC_WHY);

        let scene = match scene::SCENES.iter().find(|s| s.name == raw.scene) {
            Some(entry) => (entry.parse)(&raw.geometry, &raw.drive, &lattice, &mut ck),
            None => {
                let names: Vec<String> = scene::SCENES.iter().map(|s| format!("{:?}", s.name)).collect();
                ck.fail("scene", format!("{:?}", raw.scene), format!("one of {}", names.join(", ")));
                None
            }
        };
        let elastic_walls = f.elastic_walls.or(scene.as_ref().map(|s| s.elastic_walls())).unwrap_or(true);
        let fluid = Fluid {
            rho0,
            c,
            viscosity,
            eps_cs,
            modulus: f.modulus,
            eps_soft,
            sigma,
            rc_cs,
            rc_soft,
            elastic_walls,
            density_sum_every: f.density_sum_every.unwrap_or(0),
            background_pressure: ck.range(
                "fluid.background_pressure",
                f.background_pressure.unwrap_or(0.0),
                0.0,
                true,
                rho0 * c * c,
            ),
            density_diffusion: ck.range("fluid.density_diffusion", f.density_diffusion.unwrap_or(0.0), 0.0, true, 1.0),
        };

        let r = &raw.run;
        let mut run = RunSpec::lasting(f64::NAN);
        run.until_steady = r.until_steady.unwrap_or(run.until_steady);
        if let Some(scene) = &scene {
            // ν of eq. 17 without ρ: α c h / 10, which μ/ρ0 rounds differently.
            let nu = match viscosity {
                Viscosity::Morris { mu } => mu / rho0,
                Viscosity::Artificial { alpha } => {
                    paper::artificial_mu(alpha, c, h, 1.0) * artificial_ratio(&lattice, alpha).unwrap_or(1.0)
                }
            };
            let t_default = scene.default_t_end(nu);
            run.t_end = match r.t_end {
                Some(t) => {
                    scene.check_t_end(t, t_default, run.until_steady, &mut ck);
                    t
                }
                None => t_default,
            };
            // A periodic length must hold the longest cutoff and the skin of the lists.
            if eps_cs > 0.0 && rc_cs.max(rc_soft) > h {
                let needed = rc_cs.max(rc_soft) + paper::SKIN_PER_H * h;
                for (field, length) in scene.periodic_lengths(&lattice) {
                    if length < needed {
                        ck.fail(
                            field,
                            length,
                            format!("as built, below the {needed:e} m the elastic cutoff and the skin need: must be at least that"),
                        );
                    }
                }
            }
            let n = scene.estimated_particles(&lattice);
            if n > MAX_PARTICLES as f64 {
                ck.fail(
                    "geometry",
                    format!("about {n:.3e} particles"),
                    format!("at most {MAX_PARTICLES} particles (about 1 kB each): use a larger lattice.dl or a smaller geometry"),
                );
            }
        }
        if let Some(dt) = r.dt {
            ck.range("run.dt", dt, 0.0, false, if run.t_end.is_finite() { run.t_end.max(0.0) } else { f64::INFINITY });
        }
        if let Some(n) = r.threads {
            ck.range("run.threads", n as f64, 1.0, true, 1024.0);
        }
        if let Some(n) = r.snapshot_every {
            ck.range("run.snapshot_every", n as f64, 1.0, true, f64::INFINITY);
        }
        run.dt = r.dt;
        run.force_dt = r.force_dt.unwrap_or(run.force_dt);
        run.threads = r.threads;
        run.snapshot_every = r.snapshot_every;
        run.snapshot_format = r.snapshot_format;
        run.walls = match r.walls.as_deref() {
            None => scene.as_ref().map_or(run.walls, |s| s.walls()),
            Some("no_slip") => WallModel::NoSlip,
            Some("lammps") => WallModel::Lammps,
            Some(other) => {
                ck.fail("run.walls", format!("{other:?}"), "one of \"no_slip\", \"lammps\"");
                run.walls
            }
        };
        run.engine = match r.engine.as_deref() {
            None | Some("rheolab") => Engine::Rheolab,
            Some("lammps") => Engine::Lammps,
            Some(other) => {
                ck.fail("run.engine", format!("{other:?}"), "one of \"rheolab\", \"lammps\"");
                run.engine
            }
        };
        match scene {
            Some(scene) if ck.0.is_empty() => Ok(Spec { scene: Arc::from(scene), fluid, lattice, run }),
            _ => Err(SpecErrors(ck.0)),
        }
    }

    /// The normalised spec as JSON: every default filled in, in the contract's layout.
    pub fn to_value(&self) -> Value {
        json!({
            "scene": self.scene.name(),
            "fluid": self.fluid,
            "lattice": self.lattice,
            "geometry": self.scene.geometry(),
            "drive": self.scene.drive(),
            "run": self.run,
        })
    }

    /// SHA-256 (hex) of the normalised spec without `run.threads` (results do not depend on
    /// the thread count), `run.snapshot_every` and `run.snapshot_format` (output only). `run.engine` is part of it
    /// when it is not rheolab's own (left out then, so that the hashes of every spec stored
    /// before it counted stay as they were): a LAMMPS run is other work, routed to other
    /// workers, and never stands in for a native one nor takes a native one's result. Keys are
    /// sorted, numbers printed shortest-round-trip, so equal specs hash equally however they
    /// were written.
    pub fn canonical_hash(&self) -> String {
        let mut v = self.to_value();
        if let Some(run) = v.get_mut("run").and_then(Value::as_object_mut) {
            run.remove("threads");
            run.remove("snapshot_every");
            run.remove("snapshot_format");
            if self.run.engine == Engine::Rheolab {
                run.remove("engine");
            }
        }
        sha256_hex(v.to_string().as_bytes())
    }

    /// Particles the scene will hold, fluid and walls, estimated from its volumes without
    /// building it.
    pub fn estimated_particles(&self) -> f64 {
        self.scene.estimated_particles(&self.lattice)
    }

    /// Kinematic viscosity ν (m²/s): μ/ρ0, with the effective μ ([`Spec::dynamic_viscosity`]).
    pub fn kinematic_viscosity(&self) -> f64 {
        self.dynamic_viscosity() / self.fluid.rho0
    }

    /// Dynamic viscosity μ (Pa s) the fluid shows: the Morris μ, or for the artificial
    /// viscosity eq. 17's μ times the calibrated μ_eff/μ_eq17 of the lattice and h/dL
    /// ([`crate::analysis::effective_viscosity`]; eq. 17 unchanged where none is calibrated).
    pub fn dynamic_viscosity(&self) -> f64 {
        match self.fluid.viscosity {
            Viscosity::Morris { mu } => mu,
            Viscosity::Artificial { alpha } => {
                self.eq17_viscosity().unwrap_or(f64::NAN) * artificial_ratio(&self.lattice, alpha).unwrap_or(1.0)
            }
        }
    }

    /// Eq. 17's μ = α c h ρ0 / 10 (Pa s) of an artificial viscosity; `None` for Morris.
    pub fn eq17_viscosity(&self) -> Option<f64> {
        match self.fluid.viscosity {
            Viscosity::Morris { .. } => None,
            Viscosity::Artificial { alpha } => {
                Some(paper::artificial_mu(alpha, self.fluid.c, self.lattice.h, self.fluid.rho0))
            }
        }
    }

    /// Whether the viscosity is an artificial one without a calibration on this lattice
    /// (simple cubic): its μ is then eq. 17's, unchanged.
    pub fn uncalibrated_viscosity(&self) -> bool {
        matches!(self.fluid.viscosity, Viscosity::Artificial { alpha } if artificial_ratio(&self.lattice, alpha).is_none())
    }
}

/// μ_eff/μ_eq17 (–) of the artificial viscosity `alpha` (–) on `lattice`.
fn artificial_ratio(lattice: &LatticeSpec, alpha: f64) -> Option<f64> {
    effective_viscosity::ratio(lattice.kind, lattice.h / lattice.dl, alpha)
}

/// The material of a normalised spec (JSON): its `fluid` and `lattice`, without the choices
/// that belong to the test rather than the sample (`fluid.elastic_walls`, whether the network
/// holds on to the plates; `fluid.density_sum_every`, a numerical option). Runs of different
/// scenes share it when they test the same sample, as a lab's steady-shear, oscillatory and pipe
/// tests of one gel do.
pub fn material(spec: &Value) -> Value {
    let mut fluid = spec.get("fluid").cloned().unwrap_or(Value::Null);
    if let Some(f) = fluid.as_object_mut() {
        f.remove("elastic_walls");
        f.remove("density_sum_every");
    }
    json!({"fluid": fluid, "lattice": spec.get("lattice").cloned().unwrap_or(Value::Null)})
}

#[cfg(test)]
mod tests {
    use super::*;
    use utoipa::PartialSchema;

    #[test]
    fn the_fluid_schema_describes_each_field_with_its_unit_and_default() {
        let schema = serde_json::to_value(Fluid::schema()).unwrap();
        let properties = &schema["properties"];
        for (field, words) in
            [("rho0", "(kg/m³); default 1000"), ("c", "(m/s)"), ("eps_cs", "(J)"), ("sigma", "Table 1")]
        {
            let description = properties[field]["description"].as_str().unwrap_or_default();
            assert!(description.contains(words), "{field}: {description:?} in {schema}");
        }
        assert!(properties.get("viscosity").is_some(), "{schema}");
        let lattice = serde_json::to_value(LatticeSpec::schema()).unwrap();
        assert_eq!(lattice["properties"]["kind"]["type"], "string", "{lattice}");
    }

    /// Found by schemathesis: a modulus beside a negative cutoff reached the Born sum, which
    /// asserts rc > σ, and the server answered 500.
    #[test]
    fn a_modulus_beside_bad_elastic_lengths_is_refused_by_field_not_converted() {
        let e = Spec::from_value(serde_json::json!({
            "scene": "channel",
            "fluid": {"modulus": 1.0, "rc_cs": -1.0},
            "geometry": {"gap": 5e-3, "length_x": 1e-3, "length_z": 1e-3},
            "drive": {"body_force": 1e-3}
        }))
        .expect_err("a negative cutoff")
        .to_string();
        assert!(e.contains("fluid.rc_cs"), "{e}");
    }

    #[test]
    fn runs_of_one_sample_in_different_tests_share_a_material_and_a_new_viscosity_is_another() {
        let of = |scene: &str, mu: f64, elastic_walls: bool| {
            material(&serde_json::json!({
                "scene": scene,
                "fluid": {"rho0": 1000.0, "eps_cs": 1e-14, "elastic_walls": elastic_walls, "density_sum_every": 0,
                          "viscosity": {"model": "morris", "mu": mu}},
                "lattice": {"kind": "fcc", "dl": 2.5e-4},
                "geometry": {"gap": 1e-3}
            }))
        };
        assert_eq!(of("steady_shear", 3e-3, true), of("pipe", 3e-3, false));
        assert_ne!(of("steady_shear", 3e-3, true), of("steady_shear", 1e-3, true));
    }
}
