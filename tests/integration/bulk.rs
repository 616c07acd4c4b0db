//! Bulk shear in a Lees–Edwards box: a Newtonian fluid at its viscosity in steady and
//! oscillatory shear where plates of the same size would be inertia-dominated, the elastic
//! lattice at its affine modulus and its own first normal stress difference, momentum
//! conserved across the sliding boundary, the same results on any thread count, the same gel
//! in plates and in the bulk, and the specs a bulk box refuses.

use rheolab::analysis::{born, lattice_viscosity};
use rheolab::model::Kernel;
use rheolab::report::{Report, Status};
use rheolab::scene::{self, bulk, oscillatory_shear, run, setup};
use rheolab::spec::Spec;
use serde_json::{json, Value};

use crate::experiments::execute;

/// A Newtonian box of water-like fluid, 0.3 × 0.6 × 0.2 mm on FCC at dL = 50 µm (1,152
/// particles), c = 0.1 m/s, with `viscosity`.
fn newtonian(scene: &str, viscosity: Value, drive: Value) -> Value {
    json!({
        "scene": scene,
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": viscosity, "eps_cs": 0.0},
        "lattice": {"kind": "fcc", "dl": 5e-5},
        "geometry": {"kind": "lees_edwards", "length_x": 3e-4, "length_y": 6e-4, "length_z": 2e-4},
        "drive": drive
    })
}

/// The gel of the plate/bulk comparison: ε_CS = 1e-14 J on FCC at dL = 0.25 mm (G_el = 17.7
/// mPa), μ = `mu`, in a bulk box 1.5 × 1 × 0.75 mm (288 particles), γ0 sin ωt for 4
/// periods. The lattice's own instability grows from round-off at about 25 /s here (it does in
/// a periodic box at rest, too): four periods at ω = 40 rad/s end before it shows.
fn gel(gamma0: f64, omega: f64, mu: f64) -> Value {
    json!({
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": mu}, "eps_cs": 1e-14},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"kind": "lees_edwards", "length_x": 1.5e-3, "length_y": 1e-3, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": gamma0, "angular_frequency": omega, "periods": 4, "discard_periods": 1}
    })
}

fn oscillation(report: &Report) -> &oscillatory_shear::Result {
    match &report.result {
        scene::Result::OscillatoryShear(r) => r,
        other => panic!("an oscillatory result, not {}", other.scene()),
    }
}

/// The paper's kernel on the spec's lattice.
fn lattice_and_kernel(v: &Value) -> (rheolab::model::Lattice, Kernel) {
    let spec = Spec::from_value(v.clone()).unwrap();
    (setup::lattice(&spec.lattice), Kernel::new(spec.lattice.h))
}

#[test]
fn a_newtonian_box_shears_at_its_viscosity_in_steady_and_oscillatory_shear() {
    let morris = json!({"model": "morris", "mu": 1e-3});
    // Steady: γ̇ = 0.4 /s for 0.2 s (a strain of 0.08).
    let report = execute(newtonian("steady_shear", morris.clone(), json!({"shear_rate": 0.4})).tap_run(0.2));
    assert_eq!(report.status, Status::Completed);
    let scene::Result::SteadyShear(r) = &report.result else { panic!() };
    let eta = r.viscosity.expect("a steady part");
    // 1 %: the bar. Measured 0.44 % low: the Morris lattice sum (0.9911 at γ = 0,
    // 0.9938 at the run's final strain) plus the pressure pairs of the sheared lattice.
    assert!((eta / 1e-3 - 1.0).abs() < 0.01, "η = {eta}");
    let reference = report.reference.as_ref().unwrap();
    assert!(reference.name.contains("homogeneous") && reference.error < 0.01, "{reference:?}");
    let b = r.bulk.as_ref().expect("a bulk block");
    assert!(b.psi1.is_some() && b.n1.is_some() && b.start == bulk::Start::Affine);

    // Oscillatory at ω = 40 rad/s: plates of gap L_y = 0.6 mm would have |q| = 3.8.
    let v = newtonian("oscillatory_shear", morris, json!({"strain_amplitude": 0.01, "angular_frequency": 40.0}));
    let (lattice, kernel) = lattice_and_kernel(&v);
    let report = execute(v);
    let r = oscillation(&report);
    let g = r.apparent.expect("fitted moduli");
    let q = r.bulk.as_ref().and_then(|b| b.plate_gap_loading).expect("the plates' gap loading");
    assert!(q > 3.0, "|q| = {q}");
    assert!(r.corrected.is_none() && r.gap_loading.is_none(), "no inertia to correct in the bulk");
    let omega = 40.0;
    // 1 % (the bar) of μ; measured 0.89 % low, which is the lattice sum S = 0.99107
    // itself: against μ S the run agrees to 1e-4 (the strain's effect on S at γ0 = 0.01 and
    // the fit's residual are below it).
    assert!((g.g_loss / omega / 1e-3 - 1.0).abs() < 0.01, "G″/ω = {}", g.g_loss / omega);
    let s = lattice_viscosity::morris_factor(&lattice, &kernel);
    assert!(
        (g.g_loss / (omega * 1e-3 * s) - 1.0).abs() < 1e-4,
        "G″/ω = {} against μ S = {}",
        g.g_loss / omega,
        1e-3 * s
    );
    assert!(g.g_storage.abs() < 0.01 * g.g_complex_abs, "G′ = {} of |G*| = {}", g.g_storage, g.g_complex_abs);
    assert!(report.reference.as_ref().unwrap().error < 0.01);

    // The artificial viscosity: against the lattice's own effective viscosity μ_eq17 A, to
    // 1e-3 (measured 1.8e-5). The spec's calibrated μ_eff (0.485 μ_eq17, from plane Poiseuille
    // fits between walls) is 1.4 % above the bulk lattice's A = 0.478, which the report's
    // reference error shows.
    let (alpha, c, h, rho) = (0.5, 0.1, kernel.h, 1000.0);
    let v = newtonian(
        "oscillatory_shear",
        json!({"model": "artificial", "alpha": alpha}),
        json!({"strain_amplitude": 0.01, "angular_frequency": 40.0}),
    );
    let report = execute(v);
    let g = oscillation(&report).apparent.expect("fitted moduli");
    let mu_lattice = alpha * c * h * rho / 10.0 * lattice_viscosity::artificial_factor(&lattice, &kernel);
    eprintln!(
        "artificial: G″/ω = {:e} Pa s, lattice μ_eq17 A = {mu_lattice:e}, reference {:?}",
        g.g_loss / omega,
        report.reference
    );
    assert!((g.g_loss / omega / mu_lattice - 1.0).abs() < 1e-3, "G″/ω = {} against {mu_lattice}", g.g_loss / omega);
    let reference = report.reference.as_ref().unwrap();
    assert!(reference.error < 0.02, "{reference:?}");
}

/// A spec with `run.t_end` set.
trait TapRun {
    fn tap_run(self, t_end: f64) -> Value;
}

impl TapRun for Value {
    fn tap_run(mut self, t_end: f64) -> Value {
        self["run"] = json!({"t_end": t_end});
        self
    }
}

/// The first harmonic G′ (Pa) of the lattice's affine stress along γ0 sin ωt, over a period
/// by the midpoint rule at 2,000 points, and the lattice's affine N1(γ) (Pa).
fn affine_prediction(v: &Value, gamma0: f64) -> (f64, impl Fn(f64) -> f64) {
    let spec = Spec::from_value(v.clone()).unwrap();
    let lattice = setup::lattice(&spec.lattice);
    let elastic = setup::model(&spec, [0.0; 3]).elastic.unwrap();
    let n = 2000;
    let mut g = 0.0;
    for k in 0..n {
        let phase = (k as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
        let s = born::affine_stress(&lattice, &elastic, gamma0 * phase.sin());
        g += 2.0 * s[1][0] * phase.sin() / gamma0 / n as f64;
    }
    let n1 = move |gamma: f64| {
        let s = born::affine_stress(&lattice, &elastic, gamma);
        s[0][0] - s[1][1]
    };
    (g, n1)
}

#[test]
fn an_elastic_box_has_the_lattice_s_affine_modulus_and_normal_stress() {
    let mut peaks = Vec::new();
    for gamma0 in [0.01, 0.1] {
        let v = gel(gamma0, 40.0, 1e-4);
        let report = execute(v.clone());
        assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
        let r = oscillation(&report);
        let g = r.apparent.expect("fitted moduli");
        let (g_affine, n1_affine) = affine_prediction(&v, gamma0);
        if gamma0 == 0.01 {
            // 2 % of the Born modulus (the bar): measured 0.6 % above it, the first
            // harmonic of the kink U_CS has at the nearest neighbours' distance (its
            // curvature differs on the stretched and compressed sides, so G′ rises with γ0).
            let born = r.affine_modulus;
            assert!((g.g_storage / born - 1.0).abs() < 0.02, "G′ = {} against G_el = {born}", g.g_storage);
        }
        // Against the affine first harmonic: measured within 0.1 % at both amplitudes (the
        // box is the affine lattice; what is left is the fit over sampled periods).
        eprintln!(
            "γ0 = {gamma0}: G′ = {:e} Pa, affine first harmonic {g_affine:e}, Born {:e}",
            g.g_storage, r.affine_modulus
        );
        assert!((g.g_storage / g_affine - 1.0).abs() < 5e-3, "γ0 = {gamma0}: G′ = {} against {g_affine}", g.g_storage);
        // N1(t) over the first period against the affine lattice's N1 at the same strain, to
        // 2 % of its peak: the viscous and pressure pairs' share (measured 0.3–0.4 % of it). Later
        // periods carry the lattice's own instability, which the drive seeds and which grows
        // at about 25 /s: by the fourth period it reaches N1's size at γ0 = 0.01 (the mean N1
        // the report gives is then off by a third there; at γ0 = 0.1 by 0.5 %).
        let b = r.bulk.as_ref().unwrap();
        let period = std::f64::consts::TAU / 40.0;
        let s = &b.series;
        let first: Vec<usize> = (0..s.t.len()).filter(|&k| s.t[k] <= period).collect();
        let peak = first.iter().map(|&k| n1_affine(s.strain[k]).abs()).fold(0.0, f64::max);
        let worst = first.iter().map(|&k| (s.n1[k] - n1_affine(s.strain[k])).abs()).fold(0.0, f64::max);
        eprintln!("γ0 = {gamma0}: N1 over the first period within {:.2e} of its affine peak {peak:e}", worst / peak);
        for &k in &first {
            let (measured, affine) = (s.n1[k], n1_affine(s.strain[k]));
            assert!(
                (measured - affine).abs() < 0.02 * peak,
                "γ0 = {gamma0}, t = {}: N1 = {measured} against {affine}",
                s.t[k]
            );
        }
        assert!(b.n1.is_some() && b.n1_second_harmonic.is_some_and(|a| a > 0.0));
        // The rheometer table's row carries them (its CSV's N1 columns).
        let row = &report.result.readout().tables().moduli[0];
        assert_eq!((row.n1, row.n1_second_harmonic), (b.n1, b.n1_second_harmonic));
        peaks.push((first.iter().map(|&k| s.n1[k]).fold(0.0, f64::max), n1_affine(gamma0)));
    }
    // Over a decade of γ0 N1 grows as γ0²: the affine lattice's by 100.4 times, the run's the
    // same to 2 % (measured 0.2 %).
    let (measured, affine) = (peaks[1].0 / peaks[0].0, peaks[1].1 / peaks[0].1);
    eprintln!("N1 peaks {peaks:?}: ratio {measured} against the affine {affine}");
    assert!((affine / 100.0 - 1.0).abs() < 0.05, "affine N1(0.1)/N1(0.01) = {affine}");
    assert!((measured / affine - 1.0).abs() < 0.02, "N1(0.1)/N1(0.01) = {measured} against {affine}");
}

/// Σ m (v + k γ̇ L_y e_x) (kg m/s) of a system sheared at γ̇ = `rate` (1/s), k a particle's
/// count of crossings up through y: the momentum of the particles unwrapped, each where its
/// image path has taken it, which the pair forces (each pair once, with its image's velocity
/// jump) and the wrapping (the jump undone as the particle comes back into the box) conserve.
fn unwrapped_momentum(system: &rheolab::model::System, rate: f64) -> [f64; 3] {
    let (p, jump) = (&system.particles, rate * system.domain.length()[1]);
    let mut sum = [0.0; 3];
    for i in 0..p.len() {
        let v = [p.v[i][0] + p.image[i][1] as f64 * jump, p.v[i][1], p.v[i][2]];
        for a in 0..3 {
            sum[a] += p.mass[i] * v[a];
        }
    }
    sum
}

#[test]
fn momentum_is_conserved_across_the_sliding_boundary_and_the_threads_do_not_matter() {
    // A fast shear from rest, the whole box moving up at 5 cm/s besides (a Galilean boost
    // along y, which the sliding boundary must not feel): in 500 steps (0.05 s) every particle
    // crosses the 0.6 mm box four times, each time taking the velocity jump γ̇ L_y.
    let mut v = newtonian("steady_shear", json!({"model": "morris", "mu": 1e-3}), json!({"shear_rate": 50.0}));
    v["drive"]["start"] = json!("rest");
    v["run"] = json!({"t_end": 0.05});
    let spec = Spec::from_value(v.clone()).unwrap();
    let (mut system, _, _) = run::prepare(&spec).unwrap();
    for i in 0..system.particles.len() {
        system.particles.v[i][1] += 0.05;
        system.particles.vest[i][1] += 0.05;
    }
    let rate = 50.0;
    let before = unwrapped_momentum(&system, rate);
    let scale: f64 = system.particles.mass.iter().sum::<f64>() * rate * system.domain.length()[1];
    let mut crossings = 0;
    let mut images: Vec<(u32, i32)> =
        system.particles.id.iter().zip(&system.particles.image).map(|(&i, m)| (i, m[1])).collect();
    for _ in 0..500 {
        system.step();
        let now: std::collections::HashMap<u32, i32> =
            system.particles.id.iter().zip(&system.particles.image).map(|(&i, m)| (i, m[1])).collect();
        crossings += images.iter().filter(|(id, k)| now[id] != *k).count();
        images = now.into_iter().collect();
    }
    let after = unwrapped_momentum(&system, rate);
    assert!(crossings > 3 * system.particles.len(), "{crossings} crossings");
    for a in 0..3 {
        // Round-off of 1,152 momenta of order m γ̇ L_y, summed 500 times.
        assert!((after[a] - before[a]).abs() < 1e-12 * scale, "axis {a}: {} → {} (scale {scale})", before[a], after[a]);
    }

    // The same run on one thread and on two: the same report, bit for bit.
    let report_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| execute(v.clone()))
    };
    let (one, two) = (report_on(1), report_on(2));
    let (scene::Result::SteadyShear(a), scene::Result::SteadyShear(b)) = (&one.result, &two.result) else { panic!() };
    assert_eq!(a.bulk, b.bulk);
    assert_eq!(a.series, b.series);
}

/// The gel of the affine test at ω = 40 rad/s between plates 1 mm apart (the least gap the
/// lattice allows): |q| = 1.5 at its moduli, where the fixed wall's stress is the inertia's,
/// not the material's. The plate report says so (no unique correction, the gap-loading
/// warning); the bulk box measures the material (the affine test above). At ω = 2 rad/s,
/// where the plates' correction exists, the bulk box's lattice instability ends the run
/// before its third period (`docs/model.md` §"Plates and bulk").
#[test]
fn where_plates_of_the_gel_are_inertia_dominated_the_plate_report_says_so() {
    let bulk_spec = gel(0.01, 40.0, 1e-4);
    let mut plates_spec = bulk_spec.clone();
    plates_spec["geometry"] = json!({"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4});
    let (bulk_report, plates_report) = (execute(bulk_spec), execute(plates_spec));
    let (b, p) = (oscillation(&bulk_report), oscillation(&plates_report));
    let gb = b.apparent.unwrap();
    assert!((gb.g_storage / b.affine_modulus - 1.0).abs() < 0.02, "bulk G′ = {}", gb.g_storage);
    let q = b.bulk.as_ref().and_then(|x| x.plate_gap_loading).unwrap();
    assert!(q > 1.0, "plates of L_y would have |q| = {q}");
    assert!(p.corrected.is_none(), "no unique inertia correction at |q| = {q}: {:?}", p.corrected);
    assert!(
        plates_report.stability.warnings.iter().any(|w| w.contains("gap loading")),
        "{:?}",
        plates_report.stability.warnings
    );
    let ga = p.apparent.unwrap();
    assert!((ga.g_storage / gb.g_storage - 1.0).abs() > 0.5, "the wall shows inertia, not the gel: {ga:?}");
}

/// The gel of the affine test made a hundred times as viscous (μ = 10 mPa s), at ω = 2 rad/s:
/// between plates 2 mm apart |q| = 0.78, where the inertia correction holds, and G″ = ωμ is
/// of G′'s size, so both moduli are measured. The lattice's elastic mode grows at 0.37 /s at
/// this viscosity (the pre-flight's analysis; 25 /s at μ = 0.1 mPa s), slow enough for three
/// periods.
#[test]
fn the_gel_in_plates_and_in_the_bulk_has_the_same_moduli_where_the_gap_loading_is_small() {
    let mut bulk_spec = gel(0.01, 2.0, 1e-2);
    bulk_spec["drive"]["periods"] = json!(3);
    let mut plates_spec = bulk_spec.clone();
    plates_spec["geometry"] = json!({"gap": 2e-3, "length_x": 7.5e-4, "length_z": 7.5e-4});
    let (bulk_report, plates_report) = (execute(bulk_spec), execute(plates_spec));
    let (b, p) = (oscillation(&bulk_report), oscillation(&plates_report));
    assert!(bulk_report.stability.unstable.is_none() && plates_report.stability.unstable.is_none());
    let q = p.gap_loading.unwrap();
    assert!(q < 1.0, "the plates' gap loading |q| = {q}");
    let (gb, gp) = (b.apparent.unwrap(), p.corrected.unwrap());
    eprintln!(
        "bulk G′ {:.5e} G″ {:.5e}; plates (|q| {q:.2}, corrected) G′ {:.5e} G″ {:.5e}",
        gb.g_storage, gb.g_loss, gp.g_storage, gp.g_loss
    );
    // 5 %: the bound for plates against bulk. The plates' own error is the boundary
    // layer a wall makes in a lattice eight spacings across (G′ −4 % at 2 mm, −8 % at 1 mm).
    for (name, plates, bulk) in [("G′", gp.g_storage, gb.g_storage), ("G″", gp.g_loss, gb.g_loss)] {
        assert!((plates / bulk - 1.0).abs() < 0.05, "{name}: plates {plates} against bulk {bulk}");
    }
    assert!(b.steady_state.value.is_some(), "the bulk run judges its last two periods: {:?}", b.steady_state);
}

fn relaxation(report: &Report) -> &rheolab::scene::stress_relaxation::Result {
    match &report.result {
        scene::Result::StressRelaxation(r) => r,
        other => panic!("a relaxation result, not {}", other.scene()),
    }
}

#[test]
fn a_bulk_box_relaxes_a_step_strain_newtonian_to_zero_and_elastic_to_the_affine_lattice() {
    // Water: a 0.05 s ramp to γ0 = 0.05 (a peak rate of 1.6 /s), held 0.05 s. The ramp
    // stress is μ γ̇ whatever the ramp's speed (the shear is homogeneous), and none is left
    // in the hold.
    let mut water = newtonian(
        "stress_relaxation",
        json!({"model": "morris", "mu": 1e-3}),
        json!({"strain": 0.05, "rise_time": 0.05, "hold": 0.05}),
    );
    water["run"] = json!({});
    let report = execute(water);
    let r = relaxation(&report);
    let eta = r.ramp_viscosity.unwrap();
    eprintln!(
        "bulk relaxation, water: ramp η {eta:e} Pa s, G_eq {:?} Pa, {:?}",
        r.equilibrium_modulus, report.reference
    );
    // 1 %: the bound for a Newtonian bulk viscosity (measured −0.85 %, the lattice
    // sum S = 0.991 the oscillating box shows as well).
    assert!((eta / 1e-3 - 1.0).abs() < 0.01, "ramp viscosity {eta}");
    let peak = 1e-3 * 0.05 * std::f64::consts::PI / (2.0 * 0.05);
    // The hold's stress against the ramp's peak: what is left is the sampled noise.
    assert!(r.equilibrium_modulus.unwrap().abs() * 0.05 < 0.01 * peak, "G_eq = {:?}", r.equilibrium_modulus);
    assert!(r.bulk.is_some() && r.stress_wall.contains("Lees–Edwards"));

    // The gel at μ = 10 mPa s (its elastic mode grows at 0.37 /s): a 0.2 s ramp to γ0 = 0.05,
    // held 1 s. The box is the affine lattice, so the plateau is its affine stress at γ0 over
    // γ0, and N1 in the hold its affine N1 at γ0.
    let mut gel_spec = gel(0.05, 1.0, 1e-2);
    gel_spec["scene"] = json!("stress_relaxation");
    gel_spec["drive"] = json!({"strain": 0.05, "rise_time": 0.2, "hold": 1.0});
    let report = execute(gel_spec.clone());
    assert_eq!(report.status, Status::Completed, "{:?}", report.stability);
    let r = relaxation(&report);
    let (_, n1_affine) = affine_prediction(&gel_spec, 0.05);
    let spec = Spec::from_value(gel_spec).unwrap();
    let elastic = setup::model(&spec, [0.0; 3]).elastic.unwrap();
    let affine = born::affine_stress(&setup::lattice(&spec.lattice), &elastic, 0.05)[1][0] / 0.05;
    let (g_eq, n1) = (r.equilibrium_modulus.unwrap(), r.bulk.as_ref().unwrap().n1.unwrap());
    eprintln!(
        "bulk relaxation, gel: G_eq {g_eq:e} against the affine {affine:e} (Born {:e}); N1 {n1:e} against {:e}",
        r.predicted_modulus,
        n1_affine(0.05)
    );
    // 2 %: the bound for the elastic box against the lattice's own prediction.
    assert!((g_eq / affine - 1.0).abs() < 0.02, "G_eq = {g_eq} against the affine {affine}");
    assert!((n1 / n1_affine(0.05) - 1.0).abs() < 0.02, "N1 = {n1} against {}", n1_affine(0.05));
}

#[test]
fn a_bulk_box_refuses_what_it_cannot_do_by_name() {
    let errors = |v: Value| Spec::from_value(v).expect_err("refused").to_string();
    let mut v = newtonian("steady_shear", json!({"model": "morris", "mu": 1e-3}), json!({"shear_rate": 1.0}));
    v["geometry"]["kind"] = json!("couette");
    assert!(errors(v.clone()).contains("geometry.kind"), "{}", errors(v.clone()));
    v["geometry"]["kind"] = json!("lees_edwards");
    v["geometry"]["length_x"] = json!(1e-4);
    let e = errors(v.clone());
    assert!(e.contains("geometry.length_x") && e.contains("sliding image"), "{e}");
    // Creep is stress-controlled: a box has no plate to load.
    let mut creep = v.clone();
    creep["scene"] = json!("creep");
    creep["geometry"]["length_x"] = json!(3e-4);
    creep["drive"] = json!({"stress": 1e-3, "duration": 1.0, "recovery": 1.0});
    let e = errors(creep);
    assert!(e.contains("geometry") && e.contains("lees_edwards"), "{e}");
    // drive.start belongs to a box.
    let mut plates = v;
    plates["geometry"] = json!({"gap": 6e-4, "length_x": 3e-4, "length_z": 2e-4});
    plates["drive"]["start"] = json!("rest");
    let e = errors(plates);
    assert!(e.contains("drive.start"), "{e}");
}
