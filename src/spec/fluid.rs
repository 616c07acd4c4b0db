//! The `fluid` part of a spec: density, sound speed, viscosity, the elastic pair (its depths
//! given directly or as a modulus, converted on the lattice) and the stabilisers.

use serde::{Deserialize, Serialize};

use super::{Checker, LatticeSpec};
use crate::analysis::born;
use crate::model::{paper, CosineSquared, Elastic, Lattice, LatticeKind, Soft, ViscosityModel};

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
    pub viscosity: ViscosityModel,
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
    /// The default fluid on `lattice`: water's ρ0 = 1000 kg/m³, a speed of sound c = 1 m/s and
    /// the default viscosity ([`ViscosityModel::default`]), no elastic part (ε_CS = 0 J), Table
    /// 1's elastic lengths on that lattice (m), elastic pairs with the walls, no density
    /// summation and no stabilisers.
    pub fn on(lattice: &LatticeSpec) -> Self {
        let l = paper::elastic_lengths(lattice.kind);
        let rc_cs = l.rc_cs * lattice.dl;
        let eps_cs = 0.0;
        Fluid {
            rho0: 1000.0,
            c: 1.0,
            viscosity: ViscosityModel::default(),
            eps_cs,
            modulus: None,
            eps_soft: Fluid::eps_soft_for(eps_cs),
            sigma: l.sigma * lattice.dl,
            rc_cs,
            rc_soft: Fluid::rc_soft_for(lattice.kind, rc_cs),
            elastic_walls: true,
            density_sum_every: 0,
            background_pressure: 0.0,
            density_diffusion: 0.0,
        }
    }

    /// The default ε_Soft (J) beside the well depth `eps_cs` (J): 0.4 ε_CS.
    pub fn eps_soft_for(eps_cs: f64) -> f64 {
        paper::EPS_SOFT_PER_EPS_CS * eps_cs
    }

    /// The default soft cutoff rc_Soft (m) beside the cosine-squared cutoff `rc_cs` (m) on a
    /// lattice of `kind`: 0.955 rc_CS (FCC, SC), 1.05 rc_CS (BCC).
    pub fn rc_soft_for(kind: LatticeKind, rc_cs: f64) -> f64 {
        paper::elastic_lengths(kind).rc_soft_per_rc_cs * rc_cs
    }
}

/// The default fluid on the default lattice ([`Fluid::on`], [`LatticeSpec::default`]).
impl Default for Fluid {
    fn default() -> Self {
        Fluid::on(&LatticeSpec::default())
    }
}

/// The fluid as submitted: absent or null is the default.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFluid {
    rho0: Option<f64>,
    c: Option<f64>,
    viscosity: Option<ViscosityModel>,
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

impl RawFluid {
    /// The fluid asked for on `lattice`, its defaults from [`Fluid::on`]; errors go to `ck`.
    /// What depends on the scene, or is checked after it, is left at its default for
    /// [`RawFluid::finish`].
    pub(super) fn parse(&self, lattice: &LatticeSpec, ck: &mut Checker) -> Fluid {
        let d = Fluid::on(lattice);
        let rho0 = ck.positive("fluid.rho0", self.rho0.unwrap_or(d.rho0));
        let c = ck.positive("fluid.c", self.c.unwrap_or(d.c));
        let viscosity = self.viscosity.unwrap_or(d.viscosity);
        check_viscosity(viscosity, rho0, c, lattice.h, ck);
        let l = self.lengths(&d, lattice, ck);
        let eps_cs = self.eps_cs(d.eps_cs, lattice, l, ck);
        let eps_soft =
            ck.range("fluid.eps_soft", self.eps_soft.unwrap_or(Fluid::eps_soft_for(eps_cs)), 0.0, true, f64::INFINITY);
        let least_eps = MIN_STEP_WEIGHT / 0.04 * rho0 * c * c * lattice.dl.powi(3);
        let eps_field = if self.modulus.is_some() && self.eps_cs.is_none() { "fluid.modulus" } else { "fluid.eps_cs" };
        if eps_cs.is_finite() {
            ck.zero_or_at_least(eps_field, eps_cs, least_eps, ELASTIC_WHY);
        }
        ck.zero_or_at_least("fluid.eps_soft", eps_soft, least_eps, ELASTIC_WHY);
        let (sigma, rc_cs, rc_soft) = (l.sigma, l.rc_cs, l.rc_soft);
        Fluid { rho0, c, viscosity, eps_cs, modulus: self.modulus, eps_soft, sigma, rc_cs, rc_soft, ..d }
    }

    /// The elastic lengths asked for, each checked: σ > 0, rc_CS > σ, rc_Soft > 0, both
    /// cutoffs within [`MAX_CUTOFF_PER_DL`] lattice constants.
    fn lengths(&self, d: &Fluid, lattice: &LatticeSpec, ck: &mut Checker) -> Lengths {
        let sigma = ck.positive("fluid.sigma", self.sigma.unwrap_or(d.sigma));
        let rc_cs = self.rc_cs.unwrap_or(d.rc_cs);
        if rc_cs.partial_cmp(&sigma) != Some(std::cmp::Ordering::Greater) || !rc_cs.is_finite() {
            ck.fail("fluid.rc_cs", rc_cs, format!("must be > fluid.sigma = {sigma:e}"));
        }
        let rc_soft = ck.positive("fluid.rc_soft", self.rc_soft.unwrap_or(Fluid::rc_soft_for(lattice.kind, rc_cs)));
        // Table 1 takes BCC's rc_CS to 2.1 dL, past h: the neighbour lists reach the longest
        // cutoff, and the periodic lengths are checked against it (`Spec::from_value`).
        let dl = lattice.dl;
        for (field, rc) in [("fluid.rc_cs", rc_cs), ("fluid.rc_soft", rc_soft)] {
            if rc > MAX_CUTOFF_PER_DL * dl {
                ck.fail(field, rc, format!("must be ≤ {MAX_CUTOFF_PER_DL} lattice.dl = {:e}", MAX_CUTOFF_PER_DL * dl));
            }
        }
        Lengths { sigma, rc_cs, rc_soft }
    }

    /// ε_CS (J): as given (default `default` J), or converted from the modulus asked for at the
    /// elastic lengths `l`. A normalised spec carries both, and they must agree.
    fn eps_cs(&self, default: f64, lattice: &LatticeSpec, l: Lengths, ck: &mut Checker) -> f64 {
        let Some(g) = self.modulus else {
            return ck.range("fluid.eps_cs", self.eps_cs.unwrap_or(default), 0.0, true, f64::INFINITY);
        };
        let g = ck.positive("fluid.modulus", g);
        // The conversion sums the lattice out to the cutoffs: only on a modulus, lengths
        // and a lattice that passed their checks (an error above names a bad one).
        let from = if ck.0.is_empty() { eps_cs_for_modulus(g, self.eps_soft, lattice, l, ck) } else { f64::NAN };
        match self.eps_cs {
            None => from,
            // A normalised spec carries the ε_CS its modulus gave (with its ε_Soft, which
            // rounds the conversion differently): keep that one.
            Some(e) => {
                if (e / from - 1.0).abs() > MODULUS_AGREEMENT {
                    ck.fail(
                        "fluid.eps_cs",
                        e,
                        format!(
                            "give fluid.eps_cs or fluid.modulus, not both (fluid.modulus = {g:e} Pa gives {from:e} J)"
                        ),
                    );
                }
                e
            }
        }
    }

    /// What is read once the scene is known: `elastic_walls` (default the scene's,
    /// `scene_walls`), the density summation and the two stabilisers, each checked against
    /// `fluid`.
    pub(super) fn finish(&self, fluid: &mut Fluid, scene_walls: Option<bool>, ck: &mut Checker) {
        fluid.elastic_walls = self.elastic_walls.or(scene_walls).unwrap_or(fluid.elastic_walls);
        fluid.density_sum_every = self.density_sum_every.unwrap_or(fluid.density_sum_every);
        let pressure = self.background_pressure.unwrap_or(fluid.background_pressure);
        fluid.background_pressure =
            ck.range("fluid.background_pressure", pressure, 0.0, true, fluid.rho0 * fluid.c * fluid.c);
        let diffusion = self.density_diffusion.unwrap_or(fluid.density_diffusion);
        fluid.density_diffusion = ck.range("fluid.density_diffusion", diffusion, 0.0, true, 1.0);
    }
}

/// Checks a viscosity against its least value at the density `rho0` (kg/m³), sound speed `c`
/// (m/s) and support radius `h` (m).
fn check_viscosity(viscosity: ViscosityModel, rho0: f64, c: f64, h: f64, ck: &mut Checker) {
    match viscosity {
        ViscosityModel::Morris { mu } => {
            ck.range("fluid.viscosity.mu", mu, 0.0, true, f64::INFINITY);
            ck.zero_or_at_least("fluid.viscosity.mu", mu, MIN_STEP_WEIGHT / 0.1 * rho0 * c * h, VISCOUS_WHY);
        }
        ViscosityModel::Artificial { alpha } => {
            ck.range("fluid.viscosity.alpha", alpha, 0.0, true, f64::INFINITY);
            // ν = α c h / 10 (eq. 17 in 3D): the same bound on ν/(c h).
            ck.zero_or_at_least("fluid.viscosity.alpha", alpha, 10.0 * MIN_STEP_WEIGHT / 0.1, VISCOUS_WHY);
        }
    }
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
    let lat = Lattice { kind: lattice.kind, dl: lattice.dl, origin: [0.0; 3] };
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
