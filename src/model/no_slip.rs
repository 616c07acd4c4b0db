//! The wall models: LAMMPS's `sph/stationary` walls, and the no-slip walls of Adami, Hu &
//! Adams (2012, J. Comput. Phys. 231, 7057), whose no-slip plane is the nominal wall
//! (`docs/lammps.md` §7.4).
//!
//! No-slip walls: before every force call each wall particle w within h of the fluid gets the
//! extrapolated velocity v_w = 2 u_w − Σ_f ṽ_f W_wf / Σ_f W_wf, u_w its prescribed velocity
//! (0 for a fixed wall, the path's velocity for a driven one), ṽ_f the fluid's extrapolated
//! velocity and W the Lucy kernel: the wall carries the fluid's velocity mirrored about its
//! own, so the velocity interpolated across the wall plane is the wall's. It is written into
//! the wall's `vest`, which the pair loop reads unchanged; after the pair pass the continuity
//! rates of the fluid–wall pairs are put back on the wall's own velocity, so that only the
//! viscous terms (Morris and artificial) see the extrapolation.

use serde::{Deserialize, Serialize};

use super::kernel::Kernel;
use super::neighbours::NeighbourList;
use super::particles::{heap_bytes, Particles};

/// How wall particles take part in the velocity-dependent pair terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallModel {
    /// LAMMPS `fix sph/stationary` (and the driven paths of `docs/lammps.md` §7.5): a wall's
    /// vest is its own velocity. The no-slip plane then lies about 0.4 dL outside the plane
    /// between the last fluid and the first wall layer.
    Lammps,
    /// Adami, Hu & Adams (2012): a wall's vest is extrapolated from the fluid for no slip at
    /// the plane between the last fluid and the first wall layer.
    NoSlip,
}

impl WallModel {
    /// The name specs and reports use: `lammps` or `no_slip`.
    pub fn name(self) -> &'static str {
        match self {
            WallModel::Lammps => "lammps",
            WallModel::NoSlip => "no_slip",
        }
    }
}

/// The fluid–wall pairs of a neighbour list, which the extrapolation visits: collected again
/// whenever the list is rebuilt (which also reorders the particles), so that the pass before
/// each force call touches only them.
#[derive(Clone, Debug, Default)]
pub struct WallPairs {
    /// (i, entry): particle i and an entry of its list, exactly one of the two a wall.
    pairs: Vec<(u32, u32)>,
    /// Scratch, one per particle: Σ W ṽ (m⁻² s⁻¹) and Σ W (m⁻³).
    sums: Vec<[f64; 4]>,
}

impl WallPairs {
    /// Heap bytes of the pairs and the scratch sums.
    pub fn heap_bytes(&self) -> usize {
        heap_bytes(&self.pairs) + heap_bytes(&self.sums)
    }

    /// Collects the fluid–wall pairs of `list` over the particles `p`.
    pub fn collect(&mut self, list: &NeighbourList, p: &Particles) {
        let kind = &p.kind;
        self.pairs.clear();
        for i in 0..list.particles() {
            let wall_i = kind[i].is_wall();
            for &entry in list.neighbours(i) {
                if kind[list.decode(entry).0].is_wall() != wall_i {
                    self.pairs.push((i as u32, entry));
                }
            }
        }
        self.sums.resize(list.particles(), [0.0; 4]);
    }

    /// Sets the vest (m/s) of every wall particle to its no-slip extrapolation from the fluid
    /// within `kernel`'s support; a wall particle with no fluid there keeps its own velocity.
    /// `list` is the list the pairs were collected from.
    pub fn extrapolate(&mut self, kernel: &Kernel, list: &NeighbourList, p: &mut Particles) {
        let (x, kind, v) = (&p.x, &p.kind, &p.v);
        assert!(self.sums.len() == x.len() && p.vest.len() == x.len());
        self.sums.fill([0.0; 4]);
        for (i, j, _, r) in close(&self.pairs, kernel, list, x) {
            let w = kernel.w(r);
            let (wall, fluid) = if kind[i].is_wall() { (i, j) } else { (j, i) };
            let (s, u) = (&mut self.sums[wall], p.vest[fluid]);
            s[0] += w * u[0];
            s[1] += w * u[1];
            s[2] += w * u[2];
            s[3] += w;
        }
        for (i, s) in self.sums.iter().enumerate() {
            if s[3] > 0.0 {
                p.vest[i] = std::array::from_fn(|a| 2.0 * v[i][a] - s[a] / s[3]);
            }
        }
    }

    /// After the pair pass: puts the walls' own velocity back into the continuity rates
    /// ρ̇ (kg/(m³ s)) of the fluid–wall pairs, which the pair pass computed with the
    /// extrapolated one, so that only the viscous terms see the extrapolation (as in Adami et
    /// al.); a wall's mirrored normal velocity in continuity would double its acoustic
    /// response and set a column at rest, or an elastic slab, moving.
    pub fn restore_continuity(&self, kernel: &Kernel, list: &NeighbourList, p: &mut Particles) {
        let (x, kind, v, vest, mass) = (&p.x, &p.kind, &p.v, &p.vest, &p.mass);
        for (i, j, dx, r) in close(&self.pairs, kernel, list, x) {
            // The pair pass used s = (ṽ_i − ṽ_j)·dx; with the wall's own velocity u_w in place
            // of its extrapolated ṽ_w, s changes by ±(ṽ_w − u_w)·dx (+ when j is the wall).
            let (w, sign) = if kind[i].is_wall() { (i, -1.0) } else { (j, 1.0) };
            let dv: [f64; 3] = std::array::from_fn(|a| vest[w][a] - v[w][a]);
            let ds = sign * (dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2]);
            let wfd = kernel.wfd(r);
            p.drho[i] += mass[j] * ds * wfd;
            p.drho[j] += mass[i] * ds * wfd;
        }
    }
}

/// The collected fluid–wall `pairs` of `list` closer than `kernel`'s support, as
/// (i, j, x_i − x_j (m), |x_i − x_j| (m)) at the positions `x` (m).
fn close<'a>(
    pairs: &'a [(u32, u32)],
    kernel: &Kernel,
    list: &'a NeighbourList,
    x: &'a [[f64; 3]],
) -> impl Iterator<Item = (usize, usize, [f64; 3], f64)> + 'a {
    let hsq = kernel.h * kernel.h;
    pairs.iter().filter_map(move |&(i, entry)| {
        let i = i as usize;
        let (j, shift) = list.decode(entry);
        let dx: [f64; 3] = std::array::from_fn(|a| x[i][a] - x[j][a] - shift[a]);
        let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
        (rsq < hsq).then(|| (i, j, dx, rsq.sqrt()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Domain, Kind, Lattice, LatticeKind, Region};

    /// A fluid slab y in [0, 2 dL) on a wall slab y in [−2 dL, 0), FCC, periodic in x and z,
    /// the fluid's vest set by `fluid_vest(y)` and the walls moving at `wall_v`.
    fn slab(fluid_vest: impl Fn(f64) -> [f64; 3], wall_v: [f64; 3]) -> (Particles, NeighbourList, Kernel) {
        let dl = 1.0;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.25 * dl; 3] };
        let (l, h) = (4.0 * dl, 1.95 * dl);
        let mut p = Particles::default();
        for (kind, lo, hi) in [(Kind::Driven, -2.0 * dl, 0.0), (Kind::Fluid, 0.0, 2.0 * dl)] {
            for x in lattice.fill(&Region::Box { lo: [0.0, lo, 0.0], hi: [l, hi, l] }) {
                p.push(kind, x, 1.0, 1.0);
                let i = p.len() - 1;
                if kind == Kind::Fluid {
                    p.vest[i] = fluid_vest(x[1]);
                } else {
                    p.v[i] = wall_v;
                }
            }
        }
        let domain =
            Domain { lo: [0.0, -2.0 * dl, 0.0], hi: [l, 2.0 * dl, l], periodic: [true, false, true], sliding: false };
        let spec = super::super::neighbours::ListSpec { cutoff: h, skin: 0.1 * h };
        let list = NeighbourList::new(spec, &domain, &mut p).expect("4 dL holds the cutoff and skin");
        (p, list, Kernel::new(h))
    }

    #[test]
    fn a_wall_mirrors_the_fluid_velocity_about_its_own() {
        // Fluid in uniform motion along x beside a wall moving at 0.3 along x and 0.1 along z:
        // every wall particle within h of the fluid carries 2 u_w − v_f exactly (a weighted
        // mean of equal velocities), the others keep their vest.
        let (v_f, u_w) = ([1.0, 0.0, -0.5], [0.3, 0.0, 0.1]);
        let (mut p, list, kernel) = slab(|_| v_f, u_w);
        let mut pairs = WallPairs::default();
        pairs.collect(&list, &p);
        pairs.extrapolate(&kernel, &list, &mut p);
        let mirrored: [f64; 3] = std::array::from_fn(|a| 2.0 * u_w[a] - v_f[a]);
        let walls: Vec<usize> = p.of_kind(Kind::Driven).collect();
        assert!(!walls.is_empty());
        for &i in &walls {
            // Wall layers lie at y = −0.25, −0.75, … dL, the first fluid layer at 0.25 dL: the
            // layer at −1.75 dL, 2 dL > h from it, is the one with no fluid to mirror.
            let reached = p.x[i][1] > -1.5;
            let expected = if reached { mirrored } else { [0.0; 3] };
            for a in 0..3 {
                // The mean of equal numbers is exact to a few ulp.
                assert!((p.vest[i][a] - expected[a]).abs() < 1e-12, "wall at y = {}: {:?}", p.x[i][1], p.vest[i]);
            }
        }
    }
}
