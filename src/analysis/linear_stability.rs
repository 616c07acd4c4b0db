//! The linear stability of the model's lattice at rest and of `fix sph`'s time step
//! (`docs/stability.md`, where the equations are derived).
//!
//! A perfect lattice at rest at ρ0 is an equilibrium of the model. A small perturbation of it,
//! displacements u, velocities v and densities δρ of the Bloch form u e^{ik·x}, obeys
//! u̇ = v, v̇ = Aₓ(k) u + A_v(k) v + A_ρ(k) δρ, δρ̇ = R_v(k) v + R_ρ(k) δρ, with the matrices
//! summed over the lattice's neighbours from the same force laws the engine evaluates: the
//! kernel gradient and its slope, the Tait EOS at c and ρ0 (with any background pressure),
//! Morris or artificial viscosity, continuity (with any density diffusion) and the
//! cosine-squared and soft pairs. The eigenvalues of that 7 × 7 system are the modes of the
//! model in continuous time; the eigenvalues of one step of `fix sph`'s scheme applied to it
//! (velocity Verlet with the extrapolated velocity, the density advanced by half steps around
//! the force call) are the modes of the run. A mode that grows in the step but not in
//! continuous time is the integrator's.
//!
//! Not covered: the walls, the driven plate and any flow. A break-up that starts there is not
//! predicted by this analysis; the pre-flight says so.

use std::f64::consts::PI;

use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::model::{Kernel, Lattice, Model, ViscosityModel};

/// What grows fastest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Nothing grows.
    Stable,
    /// The SPH lattice under positive pressure collapses pairwise (the kernel's instability).
    Pairing,
    /// The SPH lattice under negative pressure (tension) clumps: Swegle's tensile instability.
    Tensile,
    /// The elastic pairs' lattice is unstable on its own: it has a negative stiffness.
    Elastic,
    /// The acoustic branch grows in continuous time (density coupled to a negative stiffness).
    Acoustic,
    /// Stable in continuous time, unstable in `fix sph`'s step at the run's dt.
    Integrator,
}

/// The fastest growing mode of a lattice at rest and the largest time step its integrator
/// keeps stable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Stability {
    /// Growth rate λ of the fastest growing mode in the run's step (1/s); 0 when stable.
    pub growth_rate: f64,
    /// What that mode is.
    pub mode: Mode,
    /// Its wave vector k (1/m), in the lattice's axes.
    pub wave_vector: [f64; 3],
    /// Its angular frequency (rad/s): how fast it swings as it grows.
    pub frequency: f64,
    /// The growth rate of the fastest mode in continuous time (1/s): what no time step removes.
    pub continuous_growth_rate: f64,
    /// When the mode reaches a displacement that brings nearest neighbours within half a lattice
    /// constant, from its seed (s): e-folds over λ; null when stable.
    pub time_to_break: Option<f64>,
    /// The e-folds from the seed to the break (–).
    pub efolds: f64,
    /// The largest time step (s) up to the run's time-step limits at which the step adds no
    /// growth of its own; null when the continuous system itself grows.
    pub largest_stable_dt: Option<f64>,
    /// The smallest δ of `fluid.density_diffusion` (–) that makes the step stable at the run's
    /// dt, to 1 %; null when it is stable already or no δ ≤ 1 does it (a negative stiffness of
    /// the model itself grows whatever the diffusion).
    pub smallest_density_diffusion: Option<f64>,
}

/// Wave vectors per axis of the sampled wedge 0 ≤ k_z ≤ k_y ≤ k_x ≤ 2π/dL: the cube holds the
/// Brillouin zone of FCC, BCC and SC, and the cubic symmetry makes the wedge enough. 12 steps
/// resolve the growth's maximum over k to a few per cent: a grid of 24 changes λ of the
/// integrator's and of the elastic lattice's modes by less than 5 % (a test).
const K_STEPS: usize = 12;

/// A growth below this many e-folds per application of a matrix whose entries are O(1) is
/// round-off, not growth: the neutral modes' Jordan blocks (a free drift, u̇ = v, v̇ = 0) read
/// as ln(2⁴⁰)/2⁴⁰ ≈ 3e-11 after the squarings of [`log_radius`].
const ROUND_OFF_GROWTH: f64 = 1e-9;

/// The growth rate (1/s) of a matrix applied over `time` (s) with ln ρ = `log_radius`; 0 where
/// that is round-off ([`ROUND_OFF_GROWTH`]).
fn beyond_round_off(log_radius: f64, time: f64) -> f64 {
    if log_radius > ROUND_OFF_GROWTH {
        log_radius / time
    } else {
        0.0
    }
}

/// The δ of the density diffusion tried for the smallest that stabilises a step, up to the
/// largest the spec allows (–), and the bisection's relative accuracy.
const DELTA_LADDER: [f64; 7] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0];
const DELTA_TOLERANCE: f64 = 0.01;

/// Relative accuracy of the bisection for the largest stable dt (–).
const DT_TOLERANCE: f64 = 1e-3;

/// The double's relative precision: the velocity seed of a perturbation from round-off is this
/// times the flow's velocity scale (–). A lattice at rest has exactly zero forces (p(ρ0) = 0,
/// v = 0): only a flow's round-off seeds its modes, and at 1e-7 m/s of a wall that is the
/// 1e-23 m/s measured in a Couette cell's interior (`docs/stability.md`).
const EPSILON: f64 = f64::EPSILON;

/// One neighbour of a site: what its bond contributes to the Bloch matrices.
#[derive(Clone)]
struct Bond {
    /// x_j − x_i (m).
    r: Vector3<f64>,
    /// Positional stiffness: the bond's force on i is φ x_ij, its derivative φ I + (φ'/r) x xᵀ
    /// (N/m, N/m² per r).
    phi: f64,
    phi_slope_over_r: f64,
    /// Kernel gradient factor (1/r) dW/dr (1/m⁵); 0 beyond h.
    wfd: f64,
    /// Scalar damping (Morris, N s/m) and tensor damping along the bond (artificial, N s/m³).
    damping: f64,
    damping_along: f64,
}

/// The linear response of one Bloch wave vector, in the real variables (u, v, ρ̃) with
/// δρ = i ρ̃ (which makes every matrix of a lattice with inversion symmetry real).
struct Bloch {
    ax: Matrix3<f64>,
    av: Matrix3<f64>,
    /// a from ρ̃ (m/s² per kg/m³).
    a_rho: Vector3<f64>,
    /// ρ̃̇ from v (kg/m⁴).
    rho_v: Vector3<f64>,
    /// ρ̃̇ from ρ̃ (1/s): density diffusion.
    rho_rho: f64,
}

/// A lattice of the model at rest, ready to be analysed.
#[derive(Clone)]
pub struct Analysis {
    bonds: Vec<Bond>,
    mass: f64,
    dl: f64,
    /// d(p/ρ²)/dρ at ρ0 (m⁶/(kg s²)·m³/kg... i.e. Pa m⁹/kg³).
    q_slope: f64,
    /// The density diffusion's coefficient per δ: 2 h c (m²/s) times m/ρ0 (m³).
    diffusion_per_delta: f64,
    /// δ of the density diffusion (–).
    delta: f64,
    /// The pressure at rest (Pa): negative is the tensile regime.
    p0: f64,
    /// The same lattice without its elastic pairs, to tell what grows; `None` when it has none.
    without_elastic: Option<Box<Analysis>>,
}

impl Analysis {
    /// The analysis of `model` on `lattice` with particle mass `mass` (kg), at ρ0.
    pub fn new(model: &Model, lattice: &Lattice, mass: f64) -> Self {
        Self::build(model, lattice, mass, true)
    }

    fn build(model: &Model, lattice: &Lattice, mass: f64, elastic: bool) -> Self {
        let kernel = Kernel::of(model.h, model.kernel);
        let (rho0, c) = (model.eos.rho0, model.eos.c0);
        let p0 = model.eos.pressure(rho0);
        let q0 = p0 / (rho0 * rho0);
        let q_slope = c * c / (rho0 * rho0) - 2.0 * p0 / (rho0 * rho0 * rho0);
        let elastic = model.elastic.filter(|_| elastic);
        let without_elastic = elastic.map(|_| Box::new(Self::build(model, lattice, mass, false)));
        let reach = elastic.map_or(model.h, |e| model.h.max(e.cutoff()));
        let mut bonds = Vec::new();
        for r in lattice.vectors_within(reach) {
            let r = Vector3::from(r);
            let d = r.norm();
            let (wfd, wfd_slope) = if d < model.h { (kernel.wfd(d), kernel.wfd_slope(d)) } else { (0.0, 0.0) };
            let mm = mass * mass;
            let mut phi = -2.0 * mm * q0 * wfd;
            let mut phi_slope = -2.0 * mm * q0 * wfd_slope;
            if let Some(e) = elastic {
                // F = −U' (N) and F' = −U'' (N/m) of the two terms within their cutoffs.
                let (mut f, mut f_slope) = (0.0, 0.0);
                if d < e.cs.rc {
                    (f, f_slope) = (f + e.cs.force(d), f_slope - e.cs.curvature(d));
                }
                if d < e.soft.rc {
                    (f, f_slope) = (f + e.soft.force(d), f_slope - e.soft.curvature(d));
                }
                phi += f / d;
                phi_slope += f_slope / d - f / (d * d);
            }
            let (damping, damping_along) = match model.viscosity {
                ViscosityModel::Morris { mu } => (2.0 * mu * mm * wfd / (rho0 * rho0), 0.0),
                // Monaghan's term acts on approaching pairs only: on a small
                // oscillation, half of each cycle, hence ½.
                ViscosityModel::Artificial { alpha } => {
                    (0.0, 0.5 * alpha * c * model.h * mm * wfd / (rho0 * (d * d + 0.01 * model.h * model.h)))
                }
            };
            bonds.push(Bond { r, phi, phi_slope_over_r: phi_slope / d, wfd, damping, damping_along });
        }
        let diffusion_per_delta = 2.0 * model.h * c * mass / rho0;
        let delta = model.density_diffusion;
        Self { bonds, mass, dl: lattice.dl, q_slope, diffusion_per_delta, delta, p0, without_elastic }
    }

    /// The Bloch matrices at wave vector `k` (1/m).
    fn bloch(&self, k: &Vector3<f64>) -> Bloch {
        let m = self.mass;
        let (mut ax, mut av, mut s) = (Matrix3::zeros(), Matrix3::zeros(), Vector3::zeros());
        let mut rho_rho = 0.0;
        for b in &self.bonds {
            let phase = k.dot(&b.r);
            let one_minus_cos = 1.0 - phase.cos();
            let rr = b.r * b.r.transpose();
            ax += (Matrix3::identity() * b.phi + rr * b.phi_slope_over_r) * one_minus_cos;
            av += (Matrix3::identity() * b.damping + rr * b.damping_along) * one_minus_cos;
            s += b.r * (b.wfd * phase.sin());
            rho_rho += self.diffusion_per_delta * self.delta * b.wfd * one_minus_cos;
        }
        Bloch { ax: ax / m, av: av / m, a_rho: -s * (m * self.q_slope), rho_v: s * m, rho_rho }
    }

    /// The 7 × 7 generator of (u, v, ρ̃) in continuous time.
    fn generator(b: &Bloch) -> SMatrix<f64, 7, 7> {
        let mut g = SMatrix::<f64, 7, 7>::zeros();
        for a in 0..3 {
            g[(a, 3 + a)] = 1.0;
            for c in 0..3 {
                g[(3 + a, c)] = b.ax[(a, c)];
                g[(3 + a, 3 + c)] = b.av[(a, c)];
            }
            g[(3 + a, 6)] = b.a_rho[a];
            g[(6, 3 + a)] = b.rho_v[a];
        }
        g[(6, 6)] = b.rho_rho;
        g
    }

    /// One step of `fix sph` on the state (u, v, ρ̃, a, ρ̃̇) of the last force call
    /// (`src/model/integrator.rs`): ρ̃ half step, vest = v + dt a, half kick, drift, force
    /// call at the new positions, vest and half-stepped density, half kick, density half step.
    fn step(b: &Bloch, dt: f64, s: &SVector<f64, 11>) -> SVector<f64, 11> {
        let dtf = 0.5 * dt;
        let (u, v, a) = (s.fixed_rows::<3>(0), s.fixed_rows::<3>(3), s.fixed_rows::<3>(7));
        let (rho, rate) = (s[6], s[10]);
        let rho1 = rho + dtf * rate;
        let vest = v + a * dt;
        let v1 = v + a * dtf;
        let u1 = u + v1 * dt;
        let a1 = b.ax * u1 + b.av * vest + b.a_rho * rho1;
        let rate1 = b.rho_v.dot(&vest) + b.rho_rho * rho1;
        let v2 = v1 + a1 * dtf;
        let rho2 = rho1 + dtf * rate1;
        let mut out = SVector::<f64, 11>::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&u1);
        out.fixed_rows_mut::<3>(3).copy_from(&v2);
        out[6] = rho2;
        out.fixed_rows_mut::<3>(7).copy_from(&a1);
        out[10] = rate1;
        out
    }

    /// e^{Aτ} of the continuous generator A at `k` and its τ (s), with |A|τ ≤ ½ and the
    /// exponential summed by Taylor to round-off; `None` where A = 0.
    fn propagator(&self, k: &Vector3<f64>) -> Option<(SMatrix<f64, 7, 7>, f64)> {
        let a = Self::generator(&self.bloch(k));
        let norm = a.abs().row_sum().max();
        if norm == 0.0 {
            return None;
        }
        let tau = 0.5 / norm;
        let (mut term, mut exp) = (SMatrix::<f64, 7, 7>::identity(), SMatrix::<f64, 7, 7>::identity());
        // ½^n/n! < 1e-17 by n = 14.
        for n in 1..=14 {
            term = term * a * (tau / n as f64);
            exp += term;
        }
        Some((exp, tau))
    }

    /// The largest growth rate in continuous time at `k` (1/s), 0 where it is round-off.
    fn continuous(&self, k: &Vector3<f64>) -> f64 {
        self.propagator(k).map_or(0.0, |(exp, tau)| beyond_round_off(log_radius(&exp), tau))
    }

    /// The matrix of one step of `dt` (s) at `k`.
    fn step_matrix(&self, k: &Vector3<f64>, dt: f64) -> SMatrix<f64, 11, 11> {
        let b = self.bloch(k);
        let mut g = SMatrix::<f64, 11, 11>::zeros();
        for c in 0..11 {
            g.set_column(c, &Self::step(&b, dt, &SVector::<f64, 11>::from_fn(|r, _| f64::from(u8::from(r == c)))));
        }
        g
    }

    /// The largest growth rate of one step of `dt` (s) at `k` (1/s).
    fn stepped(&self, k: &Vector3<f64>, dt: f64) -> f64 {
        beyond_round_off(log_radius(&self.step_matrix(k, dt)), dt)
    }

    /// The sampled wave vectors (1/m), k = 0 left out.
    fn wave_vectors(&self) -> Vec<Vector3<f64>> {
        self.wave_vectors_of(K_STEPS)
    }

    /// The wave vectors (1/m) of the wedge at `steps` to an axis, k = 0 left out.
    fn wave_vectors_of(&self, steps: usize) -> Vec<Vector3<f64>> {
        let step = 2.0 * PI / (self.dl * steps as f64);
        let mut out = Vec::new();
        for i in 1..=steps {
            for j in 0..=i {
                for l in 0..=j {
                    out.push(Vector3::new(i as f64, j as f64, l as f64) * step);
                }
            }
        }
        out
    }

    /// The fastest growing mode over the Brillouin zone in continuous time: (λ (1/s), k).
    fn fastest_continuous(&self) -> (f64, Vector3<f64>) {
        self.fastest(|k| self.continuous(k))
    }

    /// The fastest growing mode over the Brillouin zone in steps of `dt` (s): (λ (1/s), k).
    fn fastest_stepped(&self, dt: f64) -> (f64, Vector3<f64>) {
        self.fastest(|k| self.stepped(k, dt))
    }

    fn fastest(&self, rate: impl Fn(&Vector3<f64>) -> f64) -> (f64, Vector3<f64>) {
        self.wave_vectors().into_iter().map(|k| (rate(&k), k)).fold((f64::NEG_INFINITY, Vector3::zeros()), |a, b| {
            if b.0 > a.0 {
                b
            } else {
                a
            }
        })
    }

    /// The stability of the lattice stepped at `dt` (s), the largest stable dt capped at the
    /// run's time-step limit `dt_cap` (s), the perturbation started by `seed`.
    pub fn stability(&self, dt: f64, dt_cap: f64, seed: Seed) -> Stability {
        let (continuous, _) = self.fastest_continuous();
        let (rate, k) = self.fastest_stepped(dt);
        let stepped_grows = rate > 0.0;
        let continuous_grows = continuous > 0.0;
        // A step that more than doubles the continuous growth is the integrator's doing.
        let mode = if !stepped_grows {
            Mode::Stable
        } else if !continuous_grows || rate > 2.0 * continuous {
            Mode::Integrator
        } else {
            self.nature()
        };
        let largest_stable_dt = (!continuous_grows).then(|| self.largest_stable_dt(dt_cap));
        if !stepped_grows {
            return Stability {
                growth_rate: 0.0,
                mode,
                wave_vector: [0.0; 3],
                frequency: 0.0,
                continuous_growth_rate: 0.0,
                time_to_break: None,
                efolds: 0.0,
                largest_stable_dt,
                smallest_density_diffusion: None,
            };
        }
        let frequency = dominant_angle(&self.step_matrix(&k, dt)) / dt;
        // The displacement of a mode whose neighbours at dL·nearest have come within dL/2: a
        // relative displacement of (nearest − ½) dL, half of it on each side.
        let break_at = 0.5 * (seed.nearest - 0.5) * self.dl;
        // Round-off of the drive's velocities seeds every mode at ε V, a displacement of ε V
        // over the mode's |λ + iω|.
        let start = EPSILON * seed.velocity / (rate * rate + frequency * frequency).sqrt();
        let efolds = (break_at / start).ln().max(0.0);
        Stability {
            growth_rate: rate,
            mode,
            wave_vector: [k[0], k[1], k[2]],
            frequency,
            continuous_growth_rate: if continuous_grows { continuous } else { 0.0 },
            time_to_break: Some(efolds / rate),
            efolds,
            largest_stable_dt,
            smallest_density_diffusion: self.smallest_density_diffusion(dt),
        }
    }

    /// The smallest δ ≤ 1 (–) at which nothing grows in steps of `dt` (s), to 1 %: the first of
    /// a ladder of δ that is stable, then bisection down to the rung below (too much diffusion
    /// is an explicit diffusion's own instability of the step, so the stable δ are an interval);
    /// `None` where no rung is stable.
    fn smallest_density_diffusion(&self, dt: f64) -> Option<f64> {
        let stable = |delta: f64| Self { delta, ..self.clone() }.fastest_stepped(dt).0 <= 0.0;
        let mut lo = self.delta;
        let stable_rung = DELTA_LADDER.iter().copied().filter(|&d| d > self.delta).find(|&d| {
            let ok = stable(d);
            if !ok {
                lo = d;
            }
            ok
        })?;
        Some(bisect(stable_rung, lo, DELTA_TOLERANCE, stable))
    }

    /// What makes the continuous system grow: the elastic pairs if it is stable without them,
    /// else the pressure at rest (pairing under compression, tensile under tension), else the
    /// acoustic branch.
    fn nature(&self) -> Mode {
        if let Some(sph) = &self.without_elastic {
            if sph.fastest_continuous().0 <= 0.0 {
                return Mode::Elastic;
            }
        }
        if self.p0 < 0.0 {
            Mode::Tensile
        } else if self.p0 > 0.0 {
            Mode::Pairing
        } else {
            Mode::Acoustic
        }
    }

    /// The largest dt (s) ≤ `cap` (s) whose step adds no growth: bisection between 0 and `cap`.
    fn largest_stable_dt(&self, cap: f64) -> f64 {
        let stable = |dt: f64| self.fastest_stepped(dt).0 <= 0.0;
        if stable(cap) {
            return cap;
        }
        bisect(0.0, cap, DT_TOLERANCE, stable)
    }
}

/// Bisection between a `stable` end and an `unstable` one (in either order) of a parameter
/// whose stability `is_stable` tells, until they are within `tolerance` of the larger: the
/// stable end.
fn bisect(mut stable: f64, mut unstable: f64, tolerance: f64, is_stable: impl Fn(f64) -> bool) -> f64 {
    while (stable - unstable).abs() > tolerance * stable.max(unstable) {
        let mid = 0.5 * (stable + unstable);
        if is_stable(mid) {
            stable = mid;
        } else {
            unstable = mid;
        }
    }
    stable
}

/// Squarings of a matrix M in [`dominant`]: ln‖M^(2^n)‖ / 2^n approaches ln ρ(M) to within
/// ln(condition)/2^n, 1e-12 of a step for n = 40.
const SQUARINGS: u32 = 40;

/// ln ρ(M), the logarithm of the spectral radius of `m`, by repeated squaring: robust where
/// the step's matrix is defective (its stored rates make it so), which stalls a QR iteration.
fn log_radius<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    let (mut p, mut log_radius) = (*m, f64::NEG_INFINITY);
    let mut log_scale = 0.0;
    for n in 0..SQUARINGS {
        let s = p.abs().row_sum().max();
        if s == 0.0 {
            break;
        }
        p /= s;
        log_scale += s.ln() / 2f64.powi(n as i32);
        log_radius = log_scale;
        p = p * p;
    }
    log_radius
}

/// The argument (rad) of the eigenvalue of `m` of largest modulus, from a Schur decomposition;
/// 0 where that does not converge.
fn dominant_angle<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    nalgebra::Schur::try_new(DMatrix::from_iterator(N, N, m.iter().copied()), f64::EPSILON, 1000)
        .map(|schur| {
            let e = schur.complex_eigenvalues();
            let top =
                e.iter()
                    .copied()
                    .fold(num_complex::Complex::new(0.0, 0.0), |a, b| if b.norm() > a.norm() { b } else { a });
            top.arg().abs()
        })
        .unwrap_or(0.0)
}

/// Where a perturbation starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed {
    /// Nearest-neighbour distance per lattice constant (–).
    pub nearest: f64,
    /// The velocity scale of the run's flow (m/s): its round-off, ε times it, seeds every mode.
    pub velocity: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kernel::Shape;
    use crate::model::WallModel;
    use crate::model::{
        CosineSquared, Domain, Elastic, Kind, LatticeKind, Motion, Particles, Region, Soft, System, Tait,
    };

    const DL: f64 = 5e-3;

    /// A perturbation of amplitude e of the site's (x, v, ρ).
    type Perturbation<'a> = dyn Fn(f64, [f64; 3], &mut [f64; 3], &mut [f64; 3], &mut f64) + 'a;

    fn model(c: f64, mu: f64, elastic: Option<Elastic>) -> Model {
        Model {
            eos: Tait::new(1000.0, c),
            h: 1.95 * DL,
            kernel: Shape::Lucy,
            viscosity: ViscosityModel::Morris { mu },
            elastic,
            body_force: [0.0; 3],
            density_sum_every: 0,
            density_diffusion: 0.0,
            walls: WallModel::Lammps,
        }
    }

    fn fcc() -> Lattice {
        Lattice { kind: LatticeKind::Fcc, dl: DL, origin: [0.0; 3] }
    }

    /// The real force call on a periodic FCC box of 5³ cells whose sites are perturbed by
    /// `perturb(site, x, v, ρ)`: (site, acceleration (m/s²), ρ̇ (kg/(m³ s))) of each particle,
    /// in the order of the sites.
    fn forces(
        m: &Model,
        perturb: impl Fn([f64; 3], &mut [f64; 3], &mut [f64; 3], &mut f64),
    ) -> Vec<([f64; 3], [f64; 3], f64)> {
        let lattice = fcc();
        let l = 5.0 * DL;
        let sites = lattice.fill(&Region::Box { lo: [0.0; 3], hi: [l; 3] });
        let mass = lattice.particle_mass(1000.0);
        let mut p = Particles::default();
        for &site in &sites {
            let (mut x, mut v, mut rho) = (site, [0.0; 3], 1000.0);
            perturb(site, &mut x, &mut v, &mut rho);
            p.push(Kind::Fluid, x, mass, rho);
            *p.v.last_mut().unwrap() = v;
        }
        let domain = Domain { lo: [0.0; 3], hi: [l; 3], periodic: [true; 3], sliding: false };
        let system = System::new(p, domain, *m, Motion::Still, 1e-5, 0.1 * m.h).expect("the box holds the cutoff");
        let p = &system.particles;
        let mut out: Vec<_> =
            (0..p.len()).map(|i| (p.id[i], sites[p.id[i] as usize], p.f[i].map(|f| f / mass), p.drho[i])).collect();
        // By identity: the lists sort particles by cell, differently for each perturbation.
        out.sort_by_key(|o| o.0);
        out.into_iter().map(|(_, site, a, rate)| (site, a, rate)).collect()
    }

    #[test]
    fn the_bloch_matrices_are_the_derivatives_of_the_real_force_routines() {
        for shape in [Shape::Lucy, Shape::WendlandC2] {
            bloch_against_differences(shape);
        }
    }

    /// [`the_bloch_matrices_are_the_derivatives_of_the_real_force_routines`] with kernel `shape`.
    fn bloch_against_differences(shape: Shape) {
        // Every term at once: a background pressure (the kernel's positional stiffness), the
        // elastic pairs with σ inside the nearest shell and rc_CS inside the second (no bond at
        // a kink of U_CS, where a difference sees the mean of its two sides), Morris viscosity
        // and density diffusion. k fits the 5-cell box.
        let elastic = Elastic {
            cs: CosineSquared::new(1e-5, 0.6 * DL, 0.95 * DL),
            soft: Soft::new(4e-6, 0.9 * DL),
            walls: false,
        };
        let mut m = model(10.0, 0.05, Some(elastic));
        m.kernel = shape;
        m.eos = m.eos.with_background(2e3);
        m.density_diffusion = 0.1;
        let k = Vector3::new(1.0, 2.0, 0.0) * (2.0 * PI / (5.0 * DL));
        let analysis = Analysis::new(&m, &fcc(), fcc().particle_mass(1000.0));
        let b = analysis.bloch(&k);
        let u = Vector3::new(0.3, -0.5, 0.8);
        let phase = |x: [f64; 3]| k.dot(&Vector3::from(x));
        // Central differences of amplitude ±e: the response is linear to O(e²); e = 1e-7 dL
        // (displacement), 1e-7 ρ0 (density) and 1e-7 c (velocity) puts that at 1e-14 of it,
        // and the round-off of the forces of the unperturbed lattice (1e-16 of the largest pair
        // force, about 1e-9 of the response) decides the tolerance of 1e-6 below.
        let difference = |perturb: &Perturbation<'_>, e: f64| {
            let plus = forces(&m, |s, x, v, r| perturb(e, s, x, v, r));
            let minus = forces(&m, |s, x, v, r| perturb(-e, s, x, v, r));
            plus.iter()
                .zip(&minus)
                .map(|(p, q)| (p.0, Vector3::from(p.1) - Vector3::from(q.1), p.2 - q.2))
                .map(|(site, da, dr)| (site, da / (2.0 * e), dr / (2.0 * e)))
                .collect::<Vec<_>>()
        };
        let check = |what: &str,
                     got: Vec<([f64; 3], Vector3<f64>, f64)>,
                     a: &dyn Fn(f64) -> Vector3<f64>,
                     r: &dyn Fn(f64) -> f64| {
            let scale = got.iter().map(|g| g.1.norm()).fold(0.0, f64::max);
            let rate_scale = got.iter().map(|g| g.2.abs()).fold(0.0, f64::max);
            for (site, da, dr) in &got {
                let (want_a, want_r) = (a(phase(*site)), r(phase(*site)));
                assert!((da - want_a).norm() < 1e-6 * scale.max(want_a.norm()), "{what}: a {da} against {want_a}");
                assert!(
                    (dr - want_r).abs() < 1e-6 * rate_scale.max(want_r.abs()).max(1e-30),
                    "{what}: ρ̇ {dr} against {want_r}"
                );
            }
            assert!(scale > 0.0, "{what}: the perturbation moved nothing");
        };
        // Displacements u cos(k·x): a = Aₓ u cos(k·x), no density rate at rest.
        let displaced = difference(
            &|e, s, x, _, _| {
                for a in 0..3 {
                    x[a] += e * DL * u[a] * phase(s).cos();
                }
            },
            1e-7,
        );
        let ax = b.ax * u * DL;
        check("displacement", displaced, &|ph| ax * ph.cos(), &|_| 0.0);
        // Densities −sin(k·x) (δρ = i ρ̃ e^{ik·x} with ρ̃ = 1): a = a_ρ cos, ρ̇ = −R_ρ sin.
        let dense = difference(&|e, s, _, _, r| *r += e * 1000.0 * -phase(s).sin(), 1e-7);
        let (a_rho, rho_rho) = (b.a_rho * 1000.0, b.rho_rho * 1000.0);
        check("density", dense, &|ph| a_rho * ph.cos(), &|ph| -rho_rho * ph.sin());
        // Velocities u cos(k·x): a = A_v u cos, ρ̇ = −(R_v·u) sin.
        let moving = difference(
            &|e, s, _, v, _| {
                for a in 0..3 {
                    v[a] += e * 10.0 * u[a] * phase(s).cos();
                }
            },
            1e-7,
        );
        let (av, rho_v) = (b.av * u * 10.0, b.rho_v.dot(&u) * 10.0);
        check("velocity", moving, &|ph| av * ph.cos(), &|ph| -rho_v * ph.sin());
    }

    #[test]
    fn the_sampled_wedge_resolves_the_fastest_modes() {
        let lattice = fcc();
        let mass = lattice.particle_mass(1000.0);
        for m in [model(10.0, 1.0, None), model(10.0, 0.0, Some(Elastic::paper_fcc(1e-5, DL, false)))] {
            let a = Analysis::new(&m, &lattice, mass);
            let dt = 0.1 * m.h / 10.0;
            let coarse = a.fastest_stepped(dt).0;
            let fine = a.wave_vectors_of(2 * K_STEPS).iter().map(|k| a.stepped(k, dt)).fold(0.0, f64::max);
            // The claim of K_STEPS's comment.
            assert!(
                coarse <= fine * (1.0 + 1e-9) && coarse > 0.95 * fine,
                "{coarse} /s on the grid, {fine} /s on one twice as fine"
            );
        }
    }

    #[test]
    fn long_sound_waves_travel_at_c_and_are_damped_by_the_viscosity() {
        // In the continuum limit a sound wave of kdL ≪ 1 has ω = c k and decays at ½ ν k² for
        // Morris viscosity (which acts as ν∇²v on every component).
        let m = model(10.0, 1.0, None);
        let a = Analysis::new(&m, &fcc(), fcc().particle_mass(1000.0));
        let k = Vector3::new(2.0 * PI / (40.0 * DL), 0.0, 0.0);
        let g = Analysis::generator(&a.bloch(&k));
        let e = nalgebra::Schur::new(DMatrix::from_iterator(7, 7, g.iter().copied())).complex_eigenvalues();
        let sound = e.iter().copied().max_by(|a, b| a.im.total_cmp(&b.im)).unwrap();
        let omega = sound.im;
        let nu = 1e-3;
        // The damping: ½ ν k² to the few per cent of the dispersion.
        assert!((-sound.re / (0.5 * nu * k.norm_squared()) - 1.0).abs() < 0.05, "decay {} against ½νk²", -sound.re);
        // kdL = 0.16: the lattice's dispersion lowers ω by a few per cent.
        assert!((omega / (10.0 * k.norm()) - 1.0).abs() < 0.03, "ω = {omega}, c k = {}", 10.0 * k.norm());
        assert_eq!(a.continuous(&k), 0.0, "a viscous fluid at rest is stable");
    }

    #[test]
    fn the_step_of_a_viscous_fluid_grows_where_the_viscosity_is_too_weak_and_density_diffusion_stops_it() {
        // The research box's pure SPH case: c = 10 m/s, μ = 1 Pa s, c h/ν = 97.5, which both
        // engines break at 0.48 s at dt = 0.1 h/c (`docs/stability.md`).
        let lattice = fcc();
        let mass = lattice.particle_mass(1000.0);
        let mut m = model(10.0, 1.0, None);
        let dt = 0.1 * m.h / 10.0;
        let seed = Seed { nearest: LatticeKind::Fcc.nearest(), velocity: 7.5e-5 };
        let s = Analysis::new(&m, &lattice, mass).stability(dt, dt, seed);
        assert_eq!(s.mode, Mode::Integrator);
        let t = s.time_to_break.unwrap();
        // Within a factor of 2 of the measured break-up, the issue's own criterion.
        assert!((0.24..0.96).contains(&t), "predicted {t} s against 0.48 s measured");
        let stable_dt = s.largest_stable_dt.unwrap();
        assert!(stable_dt < 0.6 * dt, "{stable_dt}");
        // The advice: the smallest δ the analysis finds; it and Molteni & Colagrossi's 0.1 hold.
        let advised = s.smallest_density_diffusion.unwrap();
        assert!(advised < 0.1, "{advised}");
        for delta in [advised, 0.1] {
            m.density_diffusion = delta;
            let s = Analysis::new(&m, &lattice, mass).stability(dt, dt, seed);
            assert_eq!((s.mode, s.time_to_break), (Mode::Stable, None), "δ = {delta}");
        }
    }

    #[test]
    fn the_paper_elastic_lattice_at_rest_grows_whatever_the_step() {
        // Table 1 on FCC: nearest neighbours at σ, held by the soft pairs alone against
        // compression; μ = 0, ε_CS = 1e-5 J, the Fig 11 point that breaks at 0.055 s with dt
        // and with dt/2.
        let lattice = fcc();
        let m = model(10.0, 0.0, Some(Elastic::paper_fcc(1e-5, DL, false)));
        let a = Analysis::new(&m, &lattice, lattice.particle_mass(1000.0));
        let dt = 0.1 * m.h / 10.0;
        // Seeded at γ0 ω gap of the Fig 11 point (ω = 3.14 rad/s, π to the seed's purpose).
        let seed = Seed { nearest: LatticeKind::Fcc.nearest(), velocity: 0.05 * PI * 0.12 };
        let (full, half) = (a.stability(dt, dt, seed), a.stability(0.5 * dt, dt, seed));
        assert_eq!((full.mode, half.mode), (Mode::Elastic, Mode::Elastic));
        assert!(full.continuous_growth_rate > 0.0 && full.largest_stable_dt.is_none());
        // The step changes the growth of a mode of the model itself by little.
        assert!((full.growth_rate / half.growth_rate - 1.0).abs() < 0.05);
    }
}
