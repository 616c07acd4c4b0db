//! The stress- and strain-step tests of the rheometer: creep and recovery of a Newtonian fluid
//! against γ̇ = σ/μ, stress relaxation (the Newtonian ramp against σ = μγ̇, the elastic
//! plateau beside the Born G_el), the force-driven plate of the engine (its momentum balance)
//! and the thread-count independence of a creep run.

use crate::experiments::execute;
use rheolab::model::{Kind, Motion, Plate};
use rheolab::report::{Report, Status};
use rheolab::scene::slab::Slabs;
use rheolab::scene::{self, creep, stress_relaxation};
use rheolab::spec::Spec;
use rheolab::validate::run_quietly;
use serde_json::{json, Value};

/// Water-like fluid ten times as viscous (ν = 1e-5 m²/s) between plates 1 mm apart on
/// dL = 0.25 mm: H²/ν = 0.1 s, about 300 particles; c = 0.02 m/s keeps c h/ν ≈ 1, far from
/// pairing, and Mach below 0.01.
fn newtonian_creep() -> Value {
    json!({
        "scene": "creep",
        "fluid": {"rho0": 1000.0, "c": 0.02, "viscosity": {"model": "morris", "mu": 1e-2}, "eps_cs": 0.0},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"stress": 1e-3, "duration": 0.5, "recovery": 0.1}
    })
}

fn creep_result(report: &Report) -> &creep::Result {
    match &report.result {
        scene::Result::Creep(r) => r,
        other => panic!("a creep result, not {}", other.scene()),
    }
}

fn relaxation_result(report: &Report) -> &stress_relaxation::Result {
    match &report.result {
        scene::Result::StressRelaxation(r) => r,
        other => panic!("a stress relaxation result, not {}", other.scene()),
    }
}

#[test]
fn newtonian_creep_viscosity_is_mu_within_five_percent() {
    let report = execute(newtonian_creep());
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    let r = creep_result(&report);
    let eta = r.creep_viscosity.expect("a creep rate");
    // 5 %: the done-when of issue 18 (the finite gap and the no-slip plane's position).
    assert!((eta / 1e-2 - 1.0).abs() < 0.05, "creep viscosity {eta} Pa s against μ = 1e-2");
    assert!(r.steady_state.reached, "{:?}", r.steady_state);
    assert_eq!(r.yielded, Some(true), "a fluid flows: {r:?}");
    let reference = report.reference.clone().expect("the Newtonian exact answer");
    assert!(reference.error < 0.05, "{reference:?}");
    // The plate is the wall's own particles unless told: ρ0 times the wall slab, 2 dL thick.
    assert!((r.plate_mass / (1000.0 * 5e-4) - 1.0).abs() < 1e-12, "{} kg/m²", r.plate_mass);
}

#[test]
fn bad_creep_and_relaxation_drives_name_the_field() {
    let mut v = newtonian_creep();
    v["drive"]["stress"] = json!(0.0);
    v["drive"]["plate_mass"] = json!(-1.0);
    let e = Spec::from_value(v).expect_err("invalid").to_string();
    assert!(e.contains("drive.stress = 0") && e.contains("non-zero"), "{e}");
    assert!(e.contains("drive.plate_mass = -1"), "{e}");
    let mut v = newtonian_relaxation();
    v["drive"]["strain"] = json!(11.0);
    let e = Spec::from_value(v).expect_err("invalid").to_string();
    assert!(e.contains("drive.strain = 11"), "{e}");
}

/// The same fluid strained to γ0 = 0.1 by a 1 s cosine ramp (10 H²/ν: quasi-steady), held
/// 0.3 s.
fn newtonian_relaxation() -> Value {
    json!({
        "scene": "stress_relaxation",
        "fluid": {"rho0": 1000.0, "c": 0.02, "viscosity": {"model": "morris", "mu": 1e-2}, "eps_cs": 0.0},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain": 0.1, "rise_time": 1.0, "hold": 0.3}
    })
}

#[test]
fn newtonian_relaxation_ramp_stress_is_mu_times_the_rate_and_relaxes_to_zero() {
    let report = execute(newtonian_relaxation());
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    let r = relaxation_result(&report);
    let eta = r.ramp_viscosity.expect("a ramp");
    // 3 %: the quasi-steady ramp lags the wall stress by the viscous time, (H²/ν)/t_r = 0.1 of
    // the ramp, a phase error of its square's order, and the fluid's inertia; 3 % holds both.
    assert!((eta / 1e-2 - 1.0).abs() < 0.03, "ramp viscosity {eta} Pa s against μ = 1e-2");
    let peak = 1e-2 * 0.1 * std::f64::consts::PI / 2.0 / 0.1;
    let g_eq = r.equilibrium_modulus.expect("a plateau");
    // Relaxed to zero: under 1 % of the peak G = μ γ̇_max/γ0 of the ramp.
    assert!(g_eq.abs() < 0.01 * peak, "G_eq = {g_eq} Pa against a peak of {peak} Pa");
    assert!(report.reference.expect("exact").error < 0.03);
}

#[test]
fn elastic_relaxation_reports_its_plateau_beside_the_born_modulus() {
    let report = execute(elastic_relaxation());
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    let r = relaxation_result(&report);
    let g_eq = r.equilibrium_modulus.expect("a plateau");
    let g_el = r.predicted_modulus;
    assert!(g_el > 0.0);
    let d = r.modulus_difference.expect("the difference beside it");
    assert!((d - (g_eq - g_el) / g_el).abs() < 1e-12);
    // The Born G_el is affine (no relaxation of the lattice's sites), an estimate: the plateau
    // within 30 % of it, and an elastic solid's plateau well above zero.
    assert!(d.abs() < 0.3, "G_eq = {g_eq} Pa against Born {g_el} Pa");
    // No exact answer: the Born modulus is not called one.
    assert!(report.reference.is_none());
}

/// An elastic sample (ε_CS = 1e-14 J on dL = 0.25 mm, G_el ≈ 18 mPa) damped by μ = 3e-3 Pa s,
/// strained 2 % over 1 s and held 1.5 s. Over the hold the plates are at rest and the stress is
/// elastic only. The damping is needed: μ = 0 pairs the SPH fluid (it came apart at 0.906 s),
/// and μ = 1e-4 leaves the gap's shear wave (k = π/H, ω = √(G/ρ) k ≈ 13 rad/s) ringing at
/// ±0.05 Pa through the hold; μ = 3e-3 is near its critical damping ν k² = 2ω.
pub fn elastic_relaxation() -> Value {
    json!({
        "scene": "stress_relaxation",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 3e-3}, "eps_cs": 1e-14},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain": 0.02, "rise_time": 1.0, "hold": 1.5}
    })
}

#[test]
fn a_force_driven_plate_gains_the_momentum_of_the_applied_minus_the_fluid_force_impulse() {
    let slabs = Slabs::new(2.5e-4, 3, 1000.0);
    let (gap, rho0) = (1e-3, 1000.0);
    let mut p = rheolab::model::Particles::default();
    slabs.fill(&mut p, Kind::Wall, -slabs.wall, 0.0, |_| rho0);
    slabs.fill(&mut p, Kind::Fluid, 0.0, gap, |_| rho0);
    slabs.fill(&mut p, Kind::Driven, gap, gap + slabs.wall, |_| rho0);
    let area = slabs.lx * slabs.lz;
    let (mass, force, release) = (0.5 * area, 1e-3 * area, 0.02);
    let model = slabs.newtonian(rho0, 0.02, 1e-2, [0.0; 3], rheolab::model::WallModel::NoSlip);
    let mut s = slabs.system(p, gap, model, Motion::ForceDriven(Plate::at_rest(mass, force, release)));
    let plate = |s: &rheolab::model::System| match s.motion {
        Motion::ForceDriven(p) => p,
        _ => unreachable!(),
    };
    let dt = s.dt;
    let net = |s: &rheolab::model::System| plate(s).applied_at(s.time(), dt) + s.force_on(Kind::Driven)[0];
    let (mut impulse, mut before) = (0.0, net(&s));
    for _ in 0..((0.04 / dt) as usize) {
        s.step();
        let now = net(&s);
        impulse += 0.5 * dt * (before + now);
        before = now;
    }
    let momentum = mass * plate(&s).v;
    // Round-off of a few hundred sums of forces of order 1e-9 N.
    assert!((momentum - impulse).abs() < 1e-9 * impulse.abs(), "M v = {momentum}, impulse {impulse}");
    // The fluid holds the plate back: the impulse is below the applied one, and positive.
    assert!(impulse > 0.0 && impulse < force * release, "{impulse} against {}", force * release);
    // Every particle of the plate moves with it.
    let v = plate(&s).v;
    assert!(s.particles.of_kind(Kind::Driven).all(|i| s.particles.v[i] == [v, 0.0, 0.0]));
}

#[test]
fn a_creep_run_does_not_depend_on_the_thread_count() {
    let mut v = newtonian_creep();
    v["drive"] = json!({"stress": 1e-3, "duration": 0.05, "recovery": 0.02});
    // 12 × 12 cells across: some 3,000 particles, above `parallel::SERIAL_BELOW`, so two
    // threads share the passes.
    v["geometry"]["length_x"] = json!(3e-3);
    v["geometry"]["length_z"] = json!(3e-3);
    let spec = Spec::from_value(v).unwrap();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| creep_result(&run_quietly(&spec)).series.clone())
    };
    // Bitwise: the plate's force is summed in particle order, the pair sums in block order.
    assert!(run(1) == run(2));
}
