//! Experiment specs: the JSON a user submits (`docs/architecture.md` "Contracts"), validated, with the
//! paper's defaults filled in, and a canonical hash of the normalised form.
//!
//! Unknown fields are an error; null or absent means the default. Every numeric field is
//! checked, and an error names the field, the value and the allowed range.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

use crate::model::LatticeKind;

/// A spec error: which field, what it was, what is allowed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecError {
    /// Dotted path of the field, e.g. `fluid.viscosity.mu`.
    pub field: String,
    /// The value given, as JSON text.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.allowed)
    }
}

/// All the errors found in a spec.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecErrors(pub Vec<SpecError>);

impl std::fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecErrors {}

/// The SPH viscosity of the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum Viscosity {
    /// Morris laminar viscosity, dynamic viscosity μ (Pa s).
    Morris { mu: f64 },
    /// Monaghan artificial viscosity, dissipation factor α (–); μ = α c h ρ / 10 (eq. 17).
    Artificial { alpha: f64 },
}

/// The fluid, with every default resolved (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fluid {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// Numerical speed of sound c (m/s).
    pub c: f64,
    pub viscosity: Viscosity,
    /// Depth of the cosine-squared well ε_CS (J); 0: a purely viscous fluid.
    pub eps_cs: f64,
    /// Soft prefactor ε_Soft (J); default 0.4 ε_CS.
    pub eps_soft: f64,
    /// Activation distance σ (m); default √2 dL/2 (FCC), √3 dL/2 (BCC).
    pub sigma: f64,
    /// Cosine-squared cutoff rc_CS (m); default dL.
    pub rc_cs: f64,
    /// Soft cutoff rc_Soft (m); default 0.955 rc_CS (FCC), 1.05 rc_CS (BCC).
    pub rc_soft: f64,
    /// Whether the elastic pairs act between fluid and wall particles.
    pub elastic_walls: bool,
}

/// The lattice, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LatticeSpec {
    pub kind: LatticeKind,
    /// Lattice constant dL (m).
    pub dl: f64,
    /// SPH support radius h (m), LAMMPS's `h`; default 1.95 dL.
    pub h: f64,
}

/// How to run, with every default resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunSpec {
    /// Simulated time (s).
    pub t_end: f64,
    /// Time step (s); `None`: the smallest stability limit.
    pub dt: Option<f64>,
    /// Use `dt` even above a stability limit.
    pub force_dt: bool,
    /// Seed of the initial velocity noise (none is added when `noise` is 0).
    pub seed: u64,
    /// Rayon threads for this run; `None`: every core. Not part of the hash: results do not
    /// depend on it.
    pub threads: Option<usize>,
    /// Write a snapshot every this many steps (with `--out`); `None`: none.
    pub snapshot_every: Option<u64>,
}

/// Oscillatory shear between a fixed bottom and a driven top plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearGeometry {
    /// Plate gap H (m).
    pub gap: f64,
    /// Periodic lengths (m).
    pub length_x: f64,
    pub length_z: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearDrive {
    /// γ0 (–): the top plate moves γ0 H sin(ωt).
    pub strain_amplitude: f64,
    /// ω (rad/s).
    pub angular_frequency: f64,
    /// Periods simulated (default 4).
    #[serde(default)]
    pub periods: Option<u32>,
    /// Periods discarded before the fit (default 1).
    #[serde(default)]
    pub discard_periods: Option<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeGeometry {
    /// Pipe radius R (m).
    pub radius: f64,
    /// Periodic length along the axis x (m).
    pub length: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeDrive {
    /// Body force per unit mass along the axis (m/s²).
    pub body_force: f64,
}

/// Shape of the collapsing column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Prism,
    Cylinder,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollapseGeometry {
    pub shape: Shape,
    /// Column width along x (m); the diameter of a cylinder.
    pub width: f64,
    /// Column depth along y (m); ignored for a cylinder.
    pub depth: f64,
    /// Column height along z (m).
    pub height: f64,
    /// Inner size of the closed box [x, y, z] (m); the prism stands in its x = 0 corner, the
    /// cylinder at its centre.
    #[serde(rename = "box")]
    pub container: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollapseDrive {
    /// Gravity (m/s²), along −z.
    pub gravity: f64,
}

/// What drives a channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelDrive {
    /// Body force per unit mass along x (m/s²): plane Poiseuille.
    #[serde(default)]
    pub body_force: Option<f64>,
    /// Top wall speed along x (m/s): plane Couette.
    #[serde(default)]
    pub wall_velocity: Option<f64>,
}

/// The experiment and its scene-specific parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scene {
    OscillatoryShear { geometry: ShearGeometry, drive: ShearDrive },
    Pipe { geometry: PipeGeometry, drive: PipeDrive },
    Collapse { geometry: CollapseGeometry, drive: CollapseDrive },
    Channel { geometry: ShearGeometry, drive: ChannelDrive },
}

impl Scene {
    /// The scene's name in specs.
    pub fn name(&self) -> &'static str {
        match self {
            Scene::OscillatoryShear { .. } => "oscillatory_shear",
            Scene::Pipe { .. } => "pipe",
            Scene::Collapse { .. } => "collapse",
            Scene::Channel { .. } => "channel",
        }
    }
}

/// A validated spec with every default filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    pub scene: Scene,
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
    eps_soft: Option<f64>,
    sigma: Option<f64>,
    rc_cs: Option<f64>,
    rc_soft: Option<f64>,
    elastic_walls: Option<bool>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawLattice {
    kind: Option<String>,
    dl: Option<f64>,
    h: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRun {
    t_end: Option<f64>,
    dt: Option<f64>,
    force_dt: Option<bool>,
    seed: Option<u64>,
    threads: Option<usize>,
    snapshot_every: Option<u64>,
}

/// Collects errors while checking ranges.
struct Checker(Vec<SpecError>);

impl Checker {
    fn fail(&mut self, field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) {
        self.0.push(SpecError { field: field.into(), value: value.to_string(), allowed: allowed.into() });
    }

    /// Requires `lo < v` (or `lo ≤ v` with `inclusive`) and v ≤ `hi`, finite.
    fn range(&mut self, field: &str, v: f64, lo: f64, inclusive: bool, hi: f64) -> f64 {
        let above = if inclusive { v >= lo } else { v > lo };
        if !v.is_finite() || !above || v > hi {
            let lower = if inclusive { "≥" } else { ">" };
            let upper = if hi.is_finite() { format!(" and ≤ {hi:e}") } else { String::new() };
            self.fail(field, v, format!("must be a finite number {lower} {lo:e}{upper}"));
        }
        v
    }

    fn positive(&mut self, field: &str, v: f64) -> f64 {
        self.range(field, v, 0.0, false, f64::INFINITY)
    }
}

/// The largest number of particles a spec may ask for (about 1 kB each with neighbour lists).
pub const MAX_PARTICLES: usize = 5_000_000;

impl Spec {
    /// Parses and validates a spec from JSON text.
    pub fn from_json(text: &str) -> Result<Spec, SpecErrors> {
        let value: Value = serde_json::from_str(text).map_err(|e| {
            SpecErrors(vec![SpecError {
                field: "(spec)".into(),
                value: "(text)".into(),
                allowed: format!("valid JSON: {e}"),
            }])
        })?;
        Self::from_value(value)
    }

    /// Validates a spec given as JSON.
    pub fn from_value(value: Value) -> Result<Spec, SpecErrors> {
        let raw: RawSpec = serde_json::from_value(value).map_err(|e| {
            SpecErrors(vec![SpecError { field: "(spec)".into(), value: "(object)".into(), allowed: e.to_string() }])
        })?;
        let mut ck = Checker(Vec::new());
        let kind = match raw.lattice.kind.as_deref().unwrap_or("fcc") {
            "fcc" => LatticeKind::Fcc,
            "bcc" => LatticeKind::Bcc,
            "sc" => LatticeKind::Sc,
            other => {
                ck.fail("lattice.kind", format!("{other:?}"), "one of \"fcc\", \"bcc\", \"sc\"");
                LatticeKind::Fcc
            }
        };
        let dl = ck.positive("lattice.dl", raw.lattice.dl.unwrap_or(2.5e-4));
        let h = raw.lattice.h.unwrap_or(1.95 * dl);
        ck.range("lattice.h", h, dl, true, 4.0 * dl);

        let f = &raw.fluid;
        let rho0 = ck.positive("fluid.rho0", f.rho0.unwrap_or(1000.0));
        let c = ck.positive("fluid.c", f.c.unwrap_or(1.0));
        let viscosity = f.viscosity.unwrap_or(Viscosity::Morris { mu: 1e-3 });
        match viscosity {
            Viscosity::Morris { mu } => {
                ck.range("fluid.viscosity.mu", mu, 0.0, true, f64::INFINITY);
            }
            Viscosity::Artificial { alpha } => {
                ck.range("fluid.viscosity.alpha", alpha, 0.0, true, f64::INFINITY);
            }
        }
        let eps_cs = ck.range("fluid.eps_cs", f.eps_cs.unwrap_or(0.0), 0.0, true, f64::INFINITY);
        let eps_soft = ck.range("fluid.eps_soft", f.eps_soft.unwrap_or(0.4 * eps_cs), 0.0, true, f64::INFINITY);
        let (sigma_default, rc_soft_ratio) = match kind {
            LatticeKind::Fcc => (std::f64::consts::SQRT_2 * dl / 2.0, 0.955),
            LatticeKind::Bcc => (3f64.sqrt() * dl / 2.0, 1.05),
            LatticeKind::Sc => (dl, 0.955),
        };
        let sigma = ck.positive("fluid.sigma", f.sigma.unwrap_or(sigma_default));
        let rc_cs = f.rc_cs.unwrap_or(if kind == LatticeKind::Sc { 1.2 * dl } else { dl });
        if rc_cs.partial_cmp(&sigma) != Some(std::cmp::Ordering::Greater) || !rc_cs.is_finite() {
            ck.fail("fluid.rc_cs", rc_cs, format!("must be > fluid.sigma = {sigma:e}"));
        }
        let rc_soft = ck.positive("fluid.rc_soft", f.rc_soft.unwrap_or(rc_soft_ratio * rc_cs));
        if eps_cs > 0.0 && rc_cs.max(rc_soft) > h {
            ck.fail("fluid.rc_cs", rc_cs, format!("the elastic cutoffs must not exceed lattice.h = {h:e}"));
        }

        let (scene, t_default) = parse_scene(&raw.scene, raw.geometry, raw.drive, &mut ck, dl, h, rho0, viscosity, c);
        let elastic_walls = f.elastic_walls.unwrap_or(!matches!(scene, Some(Scene::Collapse { .. })));

        let r = &raw.run;
        let t_end = match (scene, r.t_end) {
            // A normalised spec carries the t_end that drive.periods gave it: accept that one.
            (Some(Scene::OscillatoryShear { .. }), Some(t)) if (t / t_default - 1.0).abs() > 1e-12 => {
                ck.fail(
                    "run.t_end",
                    t,
                    format!("must be null (or {t_default:e}) for oscillatory_shear: drive.periods sets the duration"),
                );
                t
            }
            (_, Some(t)) => ck.positive("run.t_end", t),
            (_, None) => t_default,
        };
        if let Some(dt) = r.dt {
            ck.range("run.dt", dt, 0.0, false, t_end.max(0.0));
        }
        if let Some(n) = r.threads {
            ck.range("run.threads", n as f64, 1.0, true, 1024.0);
        }
        if let Some(n) = r.snapshot_every {
            ck.range("run.snapshot_every", n as f64, 1.0, true, f64::INFINITY);
        }
        if let Some(scene) = &scene {
            let n = estimated_particles(scene, kind, dl, h);
            if n > MAX_PARTICLES as f64 {
                ck.fail("geometry", format!("about {n:.3e} particles"), format!("at most {MAX_PARTICLES} particles (about 1 kB each): use a larger lattice.dl or a smaller geometry"));
            }
        }
        match scene {
            Some(scene) if ck.0.is_empty() => Ok(Spec {
                scene,
                fluid: Fluid { rho0, c, viscosity, eps_cs, eps_soft, sigma, rc_cs, rc_soft, elastic_walls },
                lattice: LatticeSpec { kind, dl, h },
                run: RunSpec {
                    t_end,
                    dt: r.dt,
                    force_dt: r.force_dt.unwrap_or(false),
                    seed: r.seed.unwrap_or(1),
                    threads: r.threads,
                    snapshot_every: r.snapshot_every,
                },
            }),
            _ => Err(SpecErrors(ck.0)),
        }
    }

    /// The normalised spec as JSON: every default filled in, in the contract's layout.
    pub fn to_value(&self) -> Value {
        let (geometry, drive) = match &self.scene {
            Scene::OscillatoryShear { geometry, drive } => (json!(geometry), json!(drive)),
            Scene::Pipe { geometry, drive } => (json!(geometry), json!(drive)),
            Scene::Collapse { geometry, drive } => (json!(geometry), json!(drive)),
            Scene::Channel { geometry, drive } => (json!(geometry), json!(drive)),
        };
        let kind = match self.lattice.kind {
            LatticeKind::Fcc => "fcc",
            LatticeKind::Bcc => "bcc",
            LatticeKind::Sc => "sc",
        };
        json!({
            "scene": self.scene.name(),
            "fluid": self.fluid,
            "lattice": {"kind": kind, "dl": self.lattice.dl, "h": self.lattice.h},
            "geometry": geometry,
            "drive": drive,
            "run": self.run,
        })
    }

    /// SHA-256 (hex) of the normalised spec without `run.threads` (results do not depend on
    /// the thread count) and `run.snapshot_every` (output only). Keys are sorted, numbers
    /// printed shortest-round-trip, so equal specs hash equally however they were written.
    pub fn canonical_hash(&self) -> String {
        let mut v = self.to_value();
        if let Some(run) = v.get_mut("run").and_then(Value::as_object_mut) {
            run.remove("threads");
            run.remove("snapshot_every");
        }
        let digest = Sha256::digest(v.to_string().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Particles the scene will hold, fluid and walls, estimated from its volumes without
    /// building it.
    pub fn estimated_particles(&self) -> f64 {
        estimated_particles(&self.scene, self.lattice.kind, self.lattice.dl, self.lattice.h)
    }

    /// Kinematic viscosity ν (m²/s): μ/ρ0, with μ from paper eq. 17 for the artificial
    /// viscosity.
    pub fn kinematic_viscosity(&self) -> f64 {
        self.dynamic_viscosity() / self.fluid.rho0
    }

    /// Dynamic viscosity μ (Pa s); for the artificial viscosity μ = α c h ρ / (2(3 + 2)).
    pub fn dynamic_viscosity(&self) -> f64 {
        match self.fluid.viscosity {
            Viscosity::Morris { mu } => mu,
            Viscosity::Artificial { alpha } => alpha * self.fluid.c * self.lattice.h * self.fluid.rho0 / 10.0,
        }
    }
}

/// Particles a scene will hold, fluid and walls, estimated from its volumes (before building
/// anything, so that an oversized spec is refused before it allocates).
fn estimated_particles(scene: &Scene, kind: LatticeKind, dl: f64, h: f64) -> f64 {
    let site = dl.powi(3) / kind.basis().len() as f64;
    let wall = (h / dl).ceil() * dl;
    let volume = match *scene {
        Scene::OscillatoryShear { geometry: g, .. } | Scene::Channel { geometry: g, .. } => {
            g.length_x * g.length_z * (g.gap + 2.0 * wall)
        }
        Scene::Pipe { geometry: g, .. } => std::f64::consts::PI * (g.radius + wall).powi(2) * g.length,
        Scene::Collapse { geometry: g, .. } => g.container.iter().map(|l| l + 2.0 * wall).product(),
    };
    volume / site
}

/// Parses the scene parts; returns the scene (None on error) and its default t_end (s).
#[allow(clippy::too_many_arguments)]
fn parse_scene(
    name: &str,
    geometry: Value,
    drive: Value,
    ck: &mut Checker,
    dl: f64,
    h: f64,
    rho0: f64,
    viscosity: Viscosity,
    c: f64,
) -> (Option<Scene>, f64) {
    fn part<T: for<'de> Deserialize<'de>>(ck: &mut Checker, field: &str, v: Value) -> Option<T> {
        let shown = v.to_string();
        serde_json::from_value(v).map_err(|e| ck.fail(field, shown, e.to_string())).ok()
    }
    let nu = match viscosity {
        Viscosity::Morris { mu } => mu / rho0,
        Viscosity::Artificial { alpha } => alpha * c * h / 10.0,
    };
    // A length the kernel must fit into: `min` supports, and the lattice constant must fit.
    let thick = |ck: &mut Checker, field: &str, v: f64, supports: f64| {
        ck.positive(field, v);
        if v < dl {
            ck.fail(field, v, format!("is smaller than lattice.dl = {dl:e}; must be ≥ {:e}", supports * h));
        } else if v < supports * h {
            ck.fail(
                field,
                v,
                format!("must be ≥ {supports} kernel supports ({:e} m, lattice.h = {h:e})", supports * h),
            );
        }
    };
    match name {
        "oscillatory_shear" | "channel" => {
            let Some(g) = part::<ShearGeometry>(ck, "geometry", geometry) else { return (None, 0.0) };
            thick(ck, "geometry.gap", g.gap, 2.0);
            thick(ck, "geometry.length_x", g.length_x, 1.1);
            thick(ck, "geometry.length_z", g.length_z, 1.1);
            if name == "channel" {
                let Some(d) = part::<ChannelDrive>(ck, "drive", drive) else { return (None, 0.0) };
                match (d.body_force, d.wall_velocity) {
                    (Some(f), None) if f.is_finite() && f != 0.0 => {}
                    (None, Some(u)) if u.is_finite() && u != 0.0 => {}
                    _ => ck.fail(
                        "drive",
                        serde_json::to_string(&d).unwrap_or_default(),
                        "exactly one of body_force, wall_velocity, finite and non-zero",
                    ),
                }
                return (
                    Some(Scene::Channel { geometry: g, drive: d }),
                    0.2 * g.gap * g.gap / nu.max(f64::MIN_POSITIVE),
                );
            }
            let Some(mut d) = part::<ShearDrive>(ck, "drive", drive) else { return (None, 0.0) };
            ck.range("drive.strain_amplitude", d.strain_amplitude, 0.0, false, 10.0);
            ck.positive("drive.angular_frequency", d.angular_frequency);
            let periods = *d.periods.get_or_insert(4);
            let discard = *d.discard_periods.get_or_insert(1);
            ck.range("drive.periods", periods as f64, 1.0, true, 1000.0);
            if discard >= periods {
                ck.fail("drive.discard_periods", discard, format!("must be < drive.periods = {periods}"));
            }
            let t = periods as f64 * 2.0 * std::f64::consts::PI / d.angular_frequency;
            (Some(Scene::OscillatoryShear { geometry: g, drive: d }), t)
        }
        "pipe" => {
            let Some(g) = part::<PipeGeometry>(ck, "geometry", geometry) else { return (None, 0.0) };
            thick(ck, "geometry.radius", g.radius, 2.0);
            thick(ck, "geometry.length", g.length, 1.1);
            let Some(d) = part::<PipeDrive>(ck, "drive", drive) else { return (None, 0.0) };
            if !d.body_force.is_finite() || d.body_force == 0.0 {
                ck.fail("drive.body_force", d.body_force, "must be finite and non-zero");
            }
            // R²/ν is 5.8 decay times of the slowest Newtonian mode R²/(λ1² ν): within 0.3 % of
            // steady flow; slower (viscoelastic) fluids set run.t_end.
            (Some(Scene::Pipe { geometry: g, drive: d }), g.radius * g.radius / nu.max(f64::MIN_POSITIVE))
        }
        "collapse" => {
            let Some(g) = part::<CollapseGeometry>(ck, "geometry", geometry) else { return (None, 0.0) };
            thick(ck, "geometry.width", g.width, 1.0);
            if g.shape == Shape::Prism {
                thick(ck, "geometry.depth", g.depth, 1.1);
            }
            thick(ck, "geometry.height", g.height, 1.0);
            let need = [g.width, if g.shape == Shape::Prism { g.depth } else { g.width }, g.height];
            for (a, name) in ["geometry.box[0]", "geometry.box[1]", "geometry.box[2]"].iter().enumerate() {
                if g.container[a].partial_cmp(&need[a]).is_none_or(|o| o == std::cmp::Ordering::Less) {
                    ck.fail(name, g.container[a], format!("the box must hold the column: ≥ {:e}", need[a]));
                }
            }
            let Some(d) = part::<CollapseDrive>(ck, "drive", drive) else { return (None, 0.0) };
            ck.positive("drive.gravity", d.gravity);
            // About ten free-fall times of the column.
            let t = 10.0 * (2.0 * g.height / d.gravity.max(f64::MIN_POSITIVE)).sqrt();
            (Some(Scene::Collapse { geometry: g, drive: d }), t)
        }
        other => {
            ck.fail("scene", format!("{other:?}"), "one of \"oscillatory_shear\", \"pipe\", \"collapse\", \"channel\"");
            (None, 0.0)
        }
    }
}
