//! LAMMPS parity: the fixtures in `tests/fixtures/lammps/` hold a 700-particle 3D system (FCC
//! fluid between a fixed and a driven wall slab, periodic in x and y) before and after N steps
//! of LAMMPS 22 Jul 2025 (`make_parity.py` regenerates them). rheolab must reproduce the final
//! state to 1e-12 relative: above round-off growth over 10–100 steps (measured ≤ 8e-14), and
//! below what a single formula element changed by a relative 1e-6 gives. 1e-10 (the issue's
//! aim) would not be enough here: the fixtures' lid moves at Mach 4 (c0 = 0.01 m/s), so the
//! pressure is weakly felt and a 1e-6 change in B moves x − x0 by only ~7e-12.

use rheolab::model::{
    CosineSquared, Domain, Elastic, Kind, Model, Motion, Particles, Soft, System, Tait, ViscosityModel, WallModel,
};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    params: Params,
    initial: State,
    #[serde(rename = "final")]
    last: State,
    totals: Totals,
}

#[derive(Deserialize)]
struct Params {
    dt: f64,
    steps: u64,
    rho0: f64,
    c0: f64,
    h: f64,
    skin: f64,
    viscosity: Viscosity,
    elastic: Option<ElasticParams>,
    body_force: [f64; 3],
    rhosum_every: u64,
    box_lo: [f64; 3],
    box_hi: [f64; 3],
    periodic: [bool; 3],
    mass: f64,
    driven_velocity: [f64; 3],
    dl: f64,
}

#[derive(Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
enum Viscosity {
    Morris { mu: f64 },
    Artificial { alpha: f64 },
}

#[derive(Deserialize)]
struct ElasticParams {
    eps_cs: f64,
    sigma: f64,
    rc_cs: f64,
    eps_soft: f64,
    rc_soft: f64,
    walls: bool,
}

#[derive(Deserialize)]
struct State {
    #[serde(default)]
    kind: Vec<u8>,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    rho: Vec<f64>,
    e: Vec<f64>,
}

#[derive(Deserialize)]
struct Totals {
    kinetic_fluid: f64,
    elastic: f64,
    internal: f64,
    force_bottom_wall: [f64; 3],
    force_top_wall: [f64; 3],
}

fn load(variant: &str) -> Fixture {
    let path = format!("{}/tests/fixtures/lammps/parity_{variant}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("fixture present")).expect("fixture parses")
}

fn build(fx: &Fixture) -> System {
    let p = &fx.params;
    let mut particles = Particles::default();
    for i in 0..fx.initial.x.len() {
        let kind = [Kind::Fluid, Kind::Wall, Kind::Driven][fx.initial.kind[i] as usize];
        particles.push(kind, fx.initial.x[i], p.mass, fx.initial.rho[i]);
        particles.v[i] = fx.initial.v[i];
        particles.e[i] = fx.initial.e[i];
    }
    let model = Model {
        eos: Tait::new(p.rho0, p.c0),
        h: p.h,
        kernel: rheolab::model::kernel::Shape::Lucy,
        viscosity: match p.viscosity {
            Viscosity::Morris { mu } => ViscosityModel::Morris { mu },
            Viscosity::Artificial { alpha } => ViscosityModel::Artificial { alpha },
        },
        elastic: p.elastic.as_ref().map(|e| Elastic {
            cs: CosineSquared::new(e.eps_cs, e.sigma, e.rc_cs),
            soft: Soft::new(e.eps_soft, e.rc_soft),
            walls: e.walls,
        }),
        body_force: p.body_force,
        density_sum_every: p.rhosum_every,
        density_diffusion: 0.0,
        // The fixtures are LAMMPS runs: its walls.
        walls: WallModel::Lammps,
    };
    let domain = Domain { lo: p.box_lo, hi: p.box_hi, periodic: p.periodic, sliding: false };
    let motion = Motion::Steady { velocity: p.driven_velocity };
    System::new(particles, domain, model, motion, p.dt, p.skin).expect("fixture box is large enough")
}

/// max |a − b| / max |scale|, over all components.
fn rel(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>, scale: f64) -> f64 {
    a.zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// Runs a fixture and returns the worst relative difference with its name.
fn compare(variant: &str) -> Vec<(&'static str, f64)> {
    let fx = load(variant);
    let mut system = build(&fx);
    for _ in 0..fx.params.steps {
        system.step();
    }
    let p = &system.particles;
    let by_id = p.index_by_id();
    let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
    let x: Vec<[f64; 3]> = by_id.iter().map(|&i| system.domain.unwrap(p.x[i], p.image[i])).collect();
    let v: Vec<[f64; 3]> = by_id.iter().map(|&i| p.v[i]).collect();
    let rho: Vec<f64> = by_id.iter().map(|&i| p.rho[i]).collect();
    let e: Vec<f64> = by_id.iter().map(|&i| p.e[i]).collect();
    let last = &fx.last;
    let d_rho = max_abs(last.rho.iter().zip(&fx.initial.rho).map(|(a, b)| a - b));
    let energies = system.energies();
    let t = &fx.totals;
    let force = |kind, reference: [f64; 3]| {
        let f = system.force_on(kind);
        rel(f.into_iter(), reference.into_iter(), max_abs(reference.into_iter()))
    };
    let rel_scalar = |a: f64, b: f64| {
        if b == 0.0 {
            a.abs()
        } else {
            ((a - b) / b).abs()
        }
    };
    vec![
        // Positions relative to the lattice constant (the sheet's "x to 1 ulp" scale).
        ("x / dL", rel(flat(&x).into_iter(), flat(&last.x).into_iter(), fx.params.dl)),
        ("v", rel(flat(&v).into_iter(), flat(&last.v).into_iter(), max_abs(flat(&last.v).into_iter()))),
        // Density relative to its change over the run: ρ itself agrees trivially to 1e-5.
        ("rho - rho(0)", rel(rho.into_iter(), last.rho.iter().copied(), d_rho)),
        ("e", rel(e.into_iter(), last.e.iter().copied(), max_abs(last.e.iter().copied()))),
        ("kinetic", rel_scalar(energies.kinetic, t.kinetic_fluid)),
        ("elastic", rel_scalar(energies.elastic, t.elastic)),
        ("internal", rel_scalar(energies.internal, t.internal)),
        ("force on fixed wall", force(Kind::Wall, t.force_bottom_wall)),
        ("force on driven wall", force(Kind::Driven, t.force_top_wall)),
    ]
}

fn assert_parity(variant: &str) {
    let diffs = compare(variant);
    for (name, d) in &diffs {
        eprintln!("{variant}: {name}: {d:.2e}");
    }
    // 1e-12: see the module doc (round-off reaches ≤ 8e-14; a 1e-6 change in one formula
    // element moves the state by more than 1e-12, and by less than 1e-10).
    for (name, d) in diffs {
        assert!(d < 1e-12, "{variant}: {name} differs from LAMMPS by {d:.3e} (relative)");
    }
}

#[test]
fn morris_elastic_gravity_matches_lammps() {
    assert_parity("morris_elastic_gravity");
}

#[test]
fn artificial_viscosity_with_gravity_matches_lammps() {
    assert_parity("artificial_gravity");
}

#[test]
fn density_summation_every_third_step_matches_lammps() {
    assert_parity("morris_elastic_rhosum");
}

#[test]
fn artificial_elastic_over_100_steps_matches_lammps() {
    assert_parity("artificial_elastic_long");
}
