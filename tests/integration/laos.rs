//! LAOS of every oscillatory run (issue 18 item 4): water's first viscous Chebyshev
//! coefficient is its viscosity and it has no third harmonic; the Lissajous figures draw the
//! fitted periods.

use rheolab::scene;
use rheolab::spec::Spec;
use rheolab::validate::{oscillatory_spec, run_quietly};
use serde_json::Value;

#[test]
fn water_has_v1_at_its_viscosity_and_no_third_harmonic() {
    // Water (µ = 1e-3 Pa s) in a 2 mm gap of 8 cells at ω = 0.5 rad/s, |q| = 1.4: the
    // validation case, whose apparent G* is within 0.9 % of the exact finite-gap answer.
    let mu = 1e-3;
    let report = run_quietly(&oscillatory_spec(8));
    let scene::Result::OscillatoryShear(r) = &report.result else { panic!("an oscillatory result") };
    let l = *r.laos.as_deref().expect("LAOS of the fitted periods");
    eprintln!("LAOS of water: {l:?}");
    assert!(l.first_harmonic_corrected, "a unique inertia correction exists at |q| = 1.4");
    // The bound: 3 % on v1 (the run's G* is 0.9 % from the exact answer, the
    // correction adds round-off only).
    assert!((l.v1 / mu - 1.0).abs() < 0.03, "v1 = {} Pa s against µ = {mu}", l.v1);
    // The bound: a linear fluid makes no third harmonic; what there is, is SPH noise.
    assert!((l.v3 / l.v1).abs() < 0.02, "v3/v1 = {}", l.v3 / l.v1);
    // The raw first harmonic would not pass: at |q| = 1.4 q/sinh q takes 7.8 % off G″.
    let apparent = r.apparent.expect("apparent moduli");
    assert!((apparent.g_loss / r.angular_frequency / mu - 1.0).abs() > 0.05, "{apparent:?}");
    let n = r.normal_stress.expect("the normal stress of the fitted periods");
    assert!(n.mean_change.is_finite() && n.second_harmonic.is_finite(), "{n:?}");
    // Both Lissajous–Bowditch curves draw the fitted periods.
    let readout = report.result.readout();
    for name in ["lissajous-elastic", "lissajous-viscous"] {
        assert!(readout.figure_names().iter().any(|n| n == name), "{name} listed");
        let svg = readout.figure(name).expect("the figure").to_svg();
        assert!(svg.matches("<path").count() >= 3, "{name}: the curve and two slopes: {svg}");
    }
}

#[test]
fn an_elastic_lattice_pushes_its_plates_apart_as_the_square_of_the_strain() {
    // The amplitude sweep of `cases/` (ε_CS = 1e-15 J, µ = 1e-3 Pa s, ω = 2 rad/s) at two
    // strains of its linear region, γ0 = 0.03 and 0.1.
    let sweep: Value =
        serde_json::from_str(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/amplitude_sweep.json"))).unwrap();
    let normal = |gamma0: f64| {
        let mut base = sweep["base"].clone();
        base["drive"]["strain_amplitude"] = gamma0.into();
        let report = run_quietly(&Spec::from_value(base).expect("a valid spec"));
        let scene::Result::OscillatoryShear(r) = report.result else { panic!("an oscillatory result") };
        r.normal_stress.expect("the normal stress of the fitted periods")
    };
    let (small, large) = (normal(0.03), normal(0.1));
    eprintln!("normal stress at γ0 = 0.03: {small:?}, at 0.1: {large:?}");
    // Pushed apart: σ_yy on the fixed wall falls below its rest value.
    assert!(large.mean_change < 0.0 && small.mean_change < 0.0, "{small:?} {large:?}");
    // Even in the strain: the 2ω part grows as γ0², (0.1/0.03)² = 11.1 (measured 11.5); a
    // part linear in γ0 (wall-force noise following the shear stress) would give 3.3. The
    // bounds 7 and 16 hold the quadratic law with the ±30 % the γ0 = 0.03 signal's noise
    // allows (its mean and 2ω part differ by that much) and exclude the linear one.
    let ratio = large.second_harmonic / small.second_harmonic;
    assert!((7.0..16.0).contains(&ratio), "2ω ratio {ratio}");
    // At γ0 = 0.1 the signal is well above the noise, and it is ∝ γ(t)² = γ0²(1 − cos 2ωt)/2:
    // its mean change is minus its 2ω amplitude (measured within 4 %; 10 % allows the
    // onset of nonlinearity the moduli show at 0.3).
    assert!((large.mean_change / large.second_harmonic + 1.0).abs() < 0.1, "{large:?}");
}
