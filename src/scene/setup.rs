//! What every scene builds from a spec: its lattice, its model, periodic lengths in whole
//! lattice cells (checked before anything is built), and a system at the run plan's step.

use crate::model::{paper, CosineSquared, Domain, Elastic, Lattice, Model, Motion, Particles, Soft, System, Tait};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::Plan;

/// The model of a spec with body acceleration `g` (m/s²).
pub fn model(spec: &Spec, g: [f64; 3]) -> Model {
    let f = &spec.fluid;
    Model {
        eos: Tait::new(f.rho0, f.c).with_background(f.background_pressure),
        h: spec.lattice.h,
        kernel: spec.lattice.kernel,
        viscosity: f.viscosity,
        elastic: (f.eps_cs > 0.0).then(|| Elastic {
            cs: CosineSquared::new(f.eps_cs, f.sigma, f.rc_cs),
            soft: Soft::new(f.eps_soft, f.rc_soft),
            walls: f.elastic_walls,
        }),
        body_force: g,
        density_sum_every: f.density_sum_every,
        density_diffusion: f.density_diffusion,
        walls: spec.run.walls,
    }
}

/// The spec's lattice, its sites a quarter cell off the origin planes.
pub fn lattice(spec: &LatticeSpec) -> Lattice {
    let dl = spec.dl;
    Lattice { kind: spec.kind, dl, origin: [0.25 * dl; 3] }
}

/// The volume (m³) of one lattice site of `lattice`: particles per volume is its inverse.
pub fn site_volume(lattice: &LatticeSpec) -> f64 {
    lattice.dl.powi(3) / lattice.kind.basis().len() as f64
}

/// A length (m) rounded to whole lattice cells of `dl` (m), at least one, so that periodic
/// images tile.
pub fn whole_cells(length: f64, dl: f64) -> f64 {
    (length / dl).round().max(1.0) * dl
}

/// The shortest periodic length (m) the neighbour lists take at support radius `h` (m): the
/// cutoff plus the skin, computed as the lists compute it.
fn shortest_periodic(h: f64) -> f64 {
    h + paper::SKIN_PER_H * h
}

/// Checks a periodic length `v` (m) of the spec at `field` as the scene will build it:
/// rounded to whole cells, it must hold the cutoff and the skin.
pub fn check_periodic(ck: &mut Checker, field: &str, v: f64, lattice: &LatticeSpec) {
    let before = ck.0.len();
    ck.thick(field, v, 1.1, lattice.dl, lattice.h);
    let (rounded, needed) = (whole_cells(v, lattice.dl), shortest_periodic(lattice.h));
    if ck.0.len() == before && rounded < needed {
        ck.fail(
            field,
            v,
            format!(
                "rounds to {rounded:e} m (whole cells of lattice.dl = {:e}), below the {needed:e} m \
                 (1.1 lattice.h) a periodic length needs: must round to at least that",
                lattice.dl
            ),
        );
    }
}

/// The least strain a drive may impose (–). Neighbours a lattice constant dL apart move
/// γ dL relative to each other, while their positions carry round-off of 1.1e-16 of the
/// coordinates', which reach 1000 dL in the largest box the particle limit allows: at
/// 1e-10 the relative displacement is still about 450 ulps of a position, at 1e-13 it is
/// lost in them. (Researchers probe the linear regime at 1e-9.)
pub const MIN_STRAIN: f64 = 1e-10;

/// Checks that a strain `v` (–) at `field`, already range-checked, is at least
/// [`MIN_STRAIN`].
pub fn resolvable_strain(field: &str, v: f64, ck: &mut Checker) {
    if v > 0.0 && v < MIN_STRAIN {
        ck.fail(
            field,
            v,
            format!("must be ≥ {MIN_STRAIN:e}: a smaller strain moves neighbours by less than the round-off of their positions in a large box"),
        );
    }
}

/// The system of `particles` in `domain` with `model` and wall `motion`, stepping at the
/// plan's dt, with the paper's neighbour skin.
pub fn system(particles: Particles, domain: Domain, model: Model, motion: Motion, plan: &Plan) -> System {
    let skin = paper::SKIN_PER_H * model.h;
    System::new(particles, domain, model, motion, plan.dt, skin)
        .expect("the spec check keeps every periodic length at least the cutoff plus the skin")
}

/// Checks a `run.t_end` (s) of a scene whose drive sets the duration, `default` (s): it must be
/// null (the spec takes `default`) or `default` itself, as a normalised spec carries it;
/// `sets` names the drive fields that set it.
pub fn check_drive_t_end(t_end: f64, default: f64, scene: &str, sets: &str, ck: &mut Checker) {
    if (t_end / default - 1.0).abs() > 1e-12 {
        ck.fail("run.t_end", t_end, format!("must be null (or {default:e}) for {scene}: {sets} set the duration"));
    }
}

/// About `points` indices spread evenly over `0..n`, for the downsampled series of a result.
pub fn sample_indices(n: usize, points: usize) -> impl Iterator<Item = usize> {
    (0..n).step_by((n / points.max(1)).max(1))
}
