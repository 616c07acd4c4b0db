//! Regular lattices of constant dL (FCC, BCC, simple cubic) filling a region, and the particle
//! mass that makes the lattice carry the reference density.

/// The unit cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LatticeKind {
    /// Face-centred cubic: 4 sites per cell, nearest neighbours at √2 dL/2 (12 of them).
    Fcc,
    /// Body-centred cubic: 2 sites per cell, nearest neighbours at √3 dL/2 (8 of them).
    Bcc,
    /// Simple cubic: 1 site per cell, nearest neighbours at dL (6 of them).
    Sc,
}

impl LatticeKind {
    /// Basis sites in units of dL.
    pub fn basis(self) -> &'static [[f64; 3]] {
        match self {
            LatticeKind::Fcc => &[[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]],
            LatticeKind::Bcc => &[[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]],
            LatticeKind::Sc => &[[0.0, 0.0, 0.0]],
        }
    }

    /// Nearest-neighbour distance in units of dL.
    pub fn nearest(self) -> f64 {
        match self {
            LatticeKind::Fcc => std::f64::consts::SQRT_2 / 2.0,
            LatticeKind::Bcc => 3f64.sqrt() / 2.0,
            LatticeKind::Sc => 1.0,
        }
    }
}

/// A lattice of constant `dl` (m) whose site (0,0,0) is at `origin` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    pub kind: LatticeKind,
    /// Lattice constant dL (m).
    pub dl: f64,
    /// Position of the site with cell index (0,0,0) and basis 0 (m).
    pub origin: [f64; 3],
}

/// A region to fill with lattice sites. Intervals are half-open [lo, hi) so adjacent regions
/// and periodic boxes tile without doubled sites.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// An axis-aligned box (m).
    Box { lo: [f64; 3], hi: [f64; 3] },
    /// A shell r_in ≤ r < r_out (m) around the line along `axis` through `centre` (the
    /// other two coordinates, in increasing axis order), for that axis coordinate in
    /// [lo, hi); r_in = 0 is a full cylinder.
    Shell { axis: usize, centre: [f64; 2], r_in: f64, r_out: f64, lo: f64, hi: f64 },
}

impl Region {
    /// The two axes other than `axis`, in increasing order.
    fn others(axis: usize) -> (usize, usize) {
        match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        }
    }

    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match *self {
            Region::Box { lo, hi } => (lo, hi),
            Region::Shell { axis, centre, r_out, lo, hi, .. } => {
                let (a, b) = Region::others(axis);
                let (mut l, mut h) = ([0.0; 3], [0.0; 3]);
                (l[axis], h[axis]) = (lo, hi);
                (l[a], h[a]) = (centre[0] - r_out, centre[0] + r_out);
                (l[b], h[b]) = (centre[1] - r_out, centre[1] + r_out);
                (l, h)
            }
        }
    }

    /// Whether `p` lies inside, with a tolerance `tol` (m) that puts sites on a lower face
    /// inside and sites on an upper face outside despite round-off.
    fn contains(&self, p: [f64; 3], tol: f64) -> bool {
        let inside = |x: f64, lo: f64, hi: f64| x >= lo - tol && x < hi - tol;
        match *self {
            Region::Box { lo, hi } => (0..3).all(|a| inside(p[a], lo[a], hi[a])),
            Region::Shell { axis, centre, r_in, r_out, lo, hi } => {
                let (a, b) = Region::others(axis);
                let r = ((p[a] - centre[0]).powi(2) + (p[b] - centre[1]).powi(2)).sqrt();
                inside(p[axis], lo, hi) && inside(r, r_in, r_out)
            }
        }
    }
}

impl Lattice {
    /// Mass (kg) that gives density `rho0` (kg/m³) to the lattice: ρ0 dL³ / (sites per cell).
    pub fn particle_mass(&self, rho0: f64) -> f64 {
        rho0 * self.dl * self.dl * self.dl / self.kind.basis().len() as f64
    }

    /// Volume per particle (m³).
    pub fn site_volume(&self) -> f64 {
        self.dl.powi(3) / self.kind.basis().len() as f64
    }

    /// The lattice vectors (m) from a site to every other site closer than `reach` (m),
    /// ordered by cell z, y, x, then basis; the origin does not enter.
    pub fn vectors_within(&self, reach: f64) -> Vec<[f64; 3]> {
        let (dl, n) = (self.dl, (reach / self.dl).ceil() as i64 + 1);
        let mut out = Vec::new();
        for k in -n..=n {
            for j in -n..=n {
                for i in -n..=n {
                    for b in self.kind.basis() {
                        let r = [(i as f64 + b[0]) * dl, (j as f64 + b[1]) * dl, (k as f64 + b[2]) * dl];
                        let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                        if d > 0.0 && d < reach {
                            out.push(r);
                        }
                    }
                }
            }
        }
        out
    }

    /// The sites inside `region`, ordered by cell z, y, x, then basis.
    pub fn fill(&self, region: &Region) -> Vec<[f64; 3]> {
        let (lo, hi) = region.bounds();
        let range = |a: usize| {
            let first = ((lo[a] - self.origin[a]) / self.dl).floor() as i64 - 1;
            let last = ((hi[a] - self.origin[a]) / self.dl).ceil() as i64 + 1;
            first..=last
        };
        let tol = 1e-9 * self.dl;
        let mut sites = Vec::new();
        for k in range(2) {
            for j in range(1) {
                for i in range(0) {
                    for b in self.kind.basis() {
                        let cell = [i as f64, j as f64, k as f64];
                        let p: [f64; 3] = std::array::from_fn(|a| self.origin[a] + (cell[a] + b[a]) * self.dl);
                        if region.contains(p, tol) {
                            sites.push(p);
                        }
                    }
                }
            }
        }
        sites
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_periodic_box_holds_whole_cells() {
        for (kind, n) in [(LatticeKind::Fcc, 4), (LatticeKind::Bcc, 2), (LatticeKind::Sc, 1)] {
            let lat = Lattice { kind, dl: 2.5e-4, origin: [0.0; 3] };
            let sites = lat.fill(&Region::Box { lo: [0.0; 3], hi: [1e-3, 7.5e-4, 5e-4] });
            assert_eq!(sites.len(), 4 * 3 * 2 * n, "{kind:?}");
            let mass = lat.particle_mass(1000.0) * sites.len() as f64;
            assert!((mass - 1000.0 * 1e-3 * 7.5e-4 * 5e-4).abs() < 1e-15);
        }
    }

    #[test]
    fn a_shell_and_its_core_partition_a_cylinder() {
        let lat = Lattice { kind: LatticeKind::Fcc, dl: 1.0, origin: [0.25; 3] };
        let shell = |r_in, r_out| Region::Shell { axis: 0, centre: [0.0, 0.0], r_in, r_out, lo: 0.0, hi: 4.0 };
        let all = lat.fill(&shell(0.0, 5.0)).len();
        let split = lat.fill(&shell(0.0, 3.0)).len() + lat.fill(&shell(3.0, 5.0)).len();
        assert_eq!(all, split);
        // Volume check: π 5² · 4 · 4 sites per unit volume, within the surface roughness.
        let expected = std::f64::consts::PI * 25.0 * 4.0 * 4.0;
        assert!((all as f64 / expected - 1.0).abs() < 0.05, "{all} vs {expected}");
    }
}
