//! Engine properties: force laws against their energies, conservation, determinism across
//! thread counts, energy drift against dt.

use rand::{Rng, SeedableRng};
use rheolab::model::{
    Domain, Elastic, Kind, Lattice, LatticeKind, Model, Motion, Particles, Region, System, Tait, ViscosityModel,
    WallModel,
};

const DL: f64 = 2.5e-4;

/// The paper's FCC elastic defaults (Table 1) at depth `eps` (J).
fn elastic(eps: f64) -> Elastic {
    Elastic::paper_fcc(eps, DL, false)
}

/// A fully periodic FCC box of `cells`³ cells with random velocities (m/s, ±`v`).
fn periodic_box(cells: usize, v: f64, model: Model, dt: f64) -> System {
    let l = cells as f64 * DL;
    let lattice = Lattice { kind: LatticeKind::Fcc, dl: DL, origin: [0.0; 3] };
    let mass = lattice.particle_mass(model.eos.rho0);
    let mut p = Particles::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for x in lattice.fill(&Region::Box { lo: [0.0; 3], hi: [l; 3] }) {
        // Jitter the lattice so that the elastic and pressure forces are not all zero.
        let x = x.map(|c| c + rng.random_range(-0.05..0.05) * DL);
        p.push(Kind::Fluid, x, mass, model.eos.rho0 * (1.0 + rng.random_range(-1e-3..1e-3)));
        *p.v.last_mut().unwrap() = std::array::from_fn(|_| rng.random_range(-v..v));
    }
    let domain = Domain { lo: [0.0; 3], hi: [l; 3], periodic: [true; 3], sliding: false };
    System::new(p, domain, model, Motion::Still, dt, 0.1 * model.h).unwrap()
}

fn model(eps: f64, mu: f64) -> Model {
    Model {
        eos: Tait::new(1000.0, 0.1),
        h: 1.95 * DL,
        kernel: rheolab::model::kernel::Shape::Lucy,
        viscosity: ViscosityModel::Morris { mu },
        elastic: (eps > 0.0).then(|| elastic(eps)),
        body_force: [0.0; 3],
        density_sum_every: 0,
        density_diffusion: 0.0,
        walls: WallModel::Lammps,
    }
}

#[test]
fn elastic_pair_forces_are_minus_the_energy_gradient() {
    let e = elastic(1e-14);
    for k in 1..200 {
        let r = k as f64 / 200.0 * DL;
        let d = 1e-6 * DL;
        let grad = |u: &dyn Fn(f64) -> f64| (u(r + d) - u(r - d)) / (2.0 * d);
        let scale = e.cs.eps / DL;
        // Central differences: error d²U'''/6 ~ 1e-12 of ε/dL, round-off ε·1e-16/d ~ 1e-10 of it.
        if r < e.cs.rc && (r - e.cs.sigma).abs() > 2.0 * d {
            let f = e.cs.force(r);
            assert!((f + grad(&|r| e.cs.energy(r))).abs() < 1e-8 * scale, "cosine/squared at r = {r}");
        }
        if r < e.soft.rc {
            let f = e.soft.force(r);
            assert!((f + grad(&|r| e.soft.energy(r))).abs() < 1e-8 * scale, "soft at r = {r}");
        }
    }
}

#[test]
fn elastic_forces_act_on_the_pairs_and_within_the_cutoff_the_model_says() {
    // Two particles at rest at ρ0: no pressure and no viscous force, so the force on the fluid
    // particle is the elastic pair force alone, as the pair loop composes it.
    let r = 0.8 * DL;
    let force_on_fluid = |other: Kind, walls: bool, h: f64| {
        let mut p = Particles::default();
        p.push(Kind::Fluid, [0.0; 3], 1e-8, 1000.0);
        p.push(other, [r, 0.0, 0.0], 1e-8, 1000.0);
        let domain = Domain { lo: [-DL; 3], hi: [2.0 * DL; 3], periodic: [false; 3], sliding: false };
        let model = Model { h, elastic: Some(Elastic::paper_fcc(1e-14, DL, walls)), ..model(0.0, 1e-3) };
        let s = System::new(p, domain, model, Motion::Still, 1e-6, 0.1 * DL).unwrap();
        s.particles.f[s.particles.index_by_id()[0]][0]
    };
    let e = elastic(1e-14);
    // The force on i is −dU/dr along x_i − x_j, which points along −x.
    let expected = -(e.cs.force(r) + e.soft.force(r));
    // The loop takes r from √(r²): a few ulps from `expected`, nothing more.
    let close = |f: f64| (f - expected).abs() <= 1e-14 * expected.abs();
    let h = 1.95 * DL;
    assert!(expected != 0.0);
    assert!(close(force_on_fluid(Kind::Fluid, false, h)), "fluid–fluid");
    assert!(close(force_on_fluid(Kind::Wall, true, h)), "fluid–wall, anchored");
    assert_eq!(force_on_fluid(Kind::Wall, false, h), 0.0, "fluid–wall, not anchored");
    // An SPH support shorter than the elastic cutoff still leaves the elastic pair listed.
    assert!(close(force_on_fluid(Kind::Fluid, false, 0.5 * DL)), "h < r < rc");
}

#[test]
fn momentum_is_conserved_to_round_off_in_a_periodic_box() {
    let mut s = periodic_box(4, 1e-3, model(1e-14, 1e-3), 1e-4);
    let momentum = |s: &System| {
        let p = &s.particles;
        let mut sum = [0.0; 3];
        let mut scale = 0.0;
        for i in 0..p.len() {
            for a in 0..3 {
                sum[a] += p.mass[i] * p.v[i][a];
                scale += p.mass[i] * p.v[i][a].abs();
            }
        }
        (sum, scale)
    };
    let (start, scale) = momentum(&s);
    for _ in 0..200 {
        s.step();
    }
    let (end, _) = momentum(&s);
    for a in 0..3 {
        // Pair forces are exactly antisymmetric; what remains is the rounding of ~N sums of
        // ~100 terms each per step: 200 steps · 1e-16 ≈ 1e-13 of Σ m|v|.
        assert!((end[a] - start[a]).abs() < 1e-12 * scale, "axis {a}: {} → {}", start[a], end[a]);
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            // 13 cells: 6 grid cells per axis, so every colour holds 8 blocks run in parallel.
            let mut s = periodic_box(13, 1e-3, model(1e-14, 1e-3), 1e-4);
            for _ in 0..30 {
                s.step();
            }
            let p = &s.particles;
            let by_id = p.index_by_id();
            by_id.iter().map(|&i| (p.x[i], p.v[i], p.rho[i], p.e[i])).collect::<Vec<_>>()
        })
    };
    // Bitwise: every sum has an order fixed by the blocks, not by the threads.
    assert!(run(1) == run(2));
    assert!(run(1) == run(3));
}

/// |E_total(T) − E_total(0)| over a fixed time T at time step `dt`.
fn drift(dt: f64) -> f64 {
    let t = 0.02;
    let mut s = periodic_box(4, 2e-3, model(1e-13, 1e-4), dt);
    let e0 = s.energies().total;
    for _ in 0..(t / dt).round() as u64 {
        s.step();
    }
    (s.energies().total - e0).abs()
}

#[test]
fn total_energy_drift_shrinks_as_dt_squared() {
    let dts = [4e-4, 2e-4, 1e-4];
    let d: Vec<f64> = dts.iter().map(|&dt| drift(dt)).collect();
    let ke = periodic_box(4, 2e-3, model(1e-13, 1e-4), 1e-4).energies().kinetic;
    eprintln!("energy drift over 20 ms: {d:?} J (kinetic energy {ke:.3e} J)");
    for w in d.windows(2) {
        // Second order: halving dt divides the drift by 4; 3 allows for the higher-order
        // terms still present at the largest dt.
        assert!(w[0] / w[1] > 3.0, "drift ratio {} for halving dt", w[0] / w[1]);
    }
    // At the smallest step the drift is a small part of the kinetic energy.
    assert!(d[2] < 1e-3 * ke);
}
