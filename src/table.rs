//! The result tables a run's result gives rows to: the rheometer table (oscillatory shear),
//! a pipe's velocity profile and a collapse's energy series. One serde row type per table,
//! the same for the JSON and the CSV outputs.

use serde::Serialize;

/// One row of the rheometer table. G′ and G″ are the ones a rheometer reports: corrected
/// for fluid inertia where the correction exists (`corrected`), else the apparent ones; tan δ,
/// δ, |G*| and |η*| are those of this G′ and G″.
#[derive(Clone, Debug, Default, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Modulus {
    /// The run (0 before the store numbers it).
    pub run_id: i64,
    /// Strain amplitude γ0 (–).
    pub gamma0: f64,
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Storage modulus G′ (Pa).
    pub g_storage: Option<f64>,
    /// Loss modulus G″ (Pa).
    pub g_loss: Option<f64>,
    /// Standard error of G′ (Pa): batch means over the fitted periods (through the inertia
    /// correction where corrected); null with fewer than two periods.
    pub g_storage_se: Option<f64>,
    /// Standard error of G″ (Pa), as `g_storage_se`.
    pub g_loss_se: Option<f64>,
    /// Loss tangent tan δ = G″/G′ (–).
    pub tan_delta: Option<f64>,
    /// Phase angle δ (degrees).
    pub phase_angle_deg: Option<f64>,
    /// |G*| (Pa).
    pub g_complex_abs: Option<f64>,
    /// |η*| = |G*|/ω (Pa s).
    pub eta_complex_abs: Option<f64>,
    /// Third-harmonic ratio I3/I1 (–).
    pub i3_i1: Option<f64>,
    /// Whether the run was clean (complete, stable, fitted over whole periods).
    pub clean: bool,
    /// Whether G′, G″ are corrected for fluid inertia (else apparent).
    pub corrected: bool,
    /// Mean first normal stress difference N1 = σ_xx − σ_yy (Pa) of a bulk (Lees–Edwards)
    /// run over its fitted periods; null between plates, which cannot see σ_xx.
    pub n1: Option<f64>,
    /// Amplitude of N1's 2ω harmonic (Pa) of a bulk run; null between plates.
    pub n1_second_harmonic: Option<f64>,
}

impl Modulus {
    /// The CSV header: the fields in order, each with its unit.
    pub const CSV_HEADER: [&'static str; 16] = [
        "run_id",
        "gamma0 (-)",
        "omega (rad/s)",
        "G' (Pa)",
        "G'' (Pa)",
        "G' standard error (Pa)",
        "G'' standard error (Pa)",
        "tan_delta (-)",
        "delta (deg)",
        "|G*| (Pa)",
        "|eta*| (Pa s)",
        "I3/I1 (-)",
        "clean",
        "corrected",
        "N1 (Pa)",
        "N1 2omega amplitude (Pa)",
    ];
}

/// One point of a flow curve: a steady-shear run of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct FlowPoint {
    /// The run.
    pub run_id: i64,
    /// Nominal shear rate γ̇ (1/s).
    pub shear_rate: f64,
    /// Steady shear stress σ on the fixed wall (Pa).
    pub stress: f64,
    /// Viscosity η = σ/γ̇ (Pa s).
    pub viscosity: f64,
    /// Change of the wall-normal stress σ_yy from rest (Pa), see the steady-shear result.
    pub normal_stress: Option<f64>,
    /// Whether the run reached its steady state; only steady points are fitted.
    pub steady: bool,
    /// First normal stress difference N1 = σ_xx − σ_yy (Pa) of a bulk (Lees–Edwards) run;
    /// null between plates, which cannot see σ_xx.
    pub n1: Option<f64>,
    /// First normal stress coefficient Ψ1 = N1/γ̇² (Pa s²) of a bulk run; null between plates.
    pub psi1: Option<f64>,
}

impl FlowPoint {
    /// The CSV header: the fields in order, each with its unit.
    pub const CSV_HEADER: [&'static str; 8] = [
        "run_id",
        "shear_rate (1/s)",
        "stress (Pa)",
        "viscosity (Pa s)",
        "normal_stress (Pa)",
        "steady",
        "n1 (Pa)",
        "psi1 (Pa s^2)",
    ];
}

/// The lab's other tests of a flow curve's material ([`crate::spec::material`]), to read
/// beside the curve: the newest 50 of each kind at most, so that the answer's cost does not
/// grow with the lab.
#[derive(Clone, Debug, Default, PartialEq, Serialize, utoipa::ToSchema)]
pub struct SameMaterial {
    /// |η*|(ω) of the completed oscillatory runs of the material, by ω: the Cox–Merz rule puts
    /// it on η(γ̇) at γ̇ = ω for many fluids (exactly for a Newtonian one).
    pub cox_merz: Vec<ComplexViscosityPoint>,
    /// The Bingham yield stress of the completed pipe runs of the material that have a Bingham
    /// fit, by body force: beside the flow curve's Bingham and Herschel–Bulkley τy.
    pub pipe_yield: Vec<PipeYieldPoint>,
}

/// An oscillatory run's complex viscosity.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ComplexViscosityPoint {
    /// The run.
    pub run_id: i64,
    /// Angular frequency ω (rad/s).
    pub angular_frequency: f64,
    /// Strain amplitude γ0 (–): Cox–Merz is a rule of the linear region.
    pub strain_amplitude: f64,
    /// |η*| = |G*|/ω (Pa s), of the moduli the rheometer table shows.
    pub eta_complex_abs: f64,
    /// Whether those are the inertia-corrected moduli.
    pub corrected: bool,
}

/// A pipe run's Bingham yield stress.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct PipeYieldPoint {
    /// The run.
    pub run_id: i64,
    /// Wall shear stress ρ f R / 2 (Pa) of its drive.
    pub wall_shear_stress: f64,
    /// Yield stress τy of its profile's Bingham fit (Pa).
    pub yield_stress: f64,
    /// Standard error of τy (Pa); null without residual freedom.
    pub yield_stress_se: Option<f64>,
}

/// One bin of a pipe's velocity profile.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ProfileBin {
    /// Mean radius of the bin's particles (m).
    pub r: f64,
    /// Mean axial velocity (m/s).
    pub u: Option<f64>,
    /// Its standard deviation (m/s).
    pub u_std: Option<f64>,
    /// Particles in the bin.
    pub n: i64,
}

/// One sample of a collapse's energy series, each energy relative to the start where so
/// marked in [`crate::scene::collapse`] (J).
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct EnergySample {
    /// Time (s).
    pub t: f64,
    /// Kinetic energy (J).
    pub kinetic: Option<f64>,
    /// Gravitational energy relative to the start (J).
    pub gravitational: Option<f64>,
    /// SPH internal energy relative to the start (J).
    pub internal: Option<f64>,
    /// Elastic energy (J).
    pub elastic: Option<f64>,
    /// Their sum (J).
    pub total: Option<f64>,
}

/// The rows a run gives the result tables.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tables {
    pub moduli: Vec<Modulus>,
    pub profile: Vec<ProfileBin>,
    pub energy: Vec<EnergySample>,
}
