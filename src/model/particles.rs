//! Particles as a structure of arrays (LAMMPS `atom_style sph`: x, v, vest, f, ρ, ρ̇, E, Ė).

/// What a particle is, which decides how the integrator treats it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Integrated by `fix sph`.
    Fluid,
    /// A fixed wall particle (`fix sph/stationary`): only ρ and E evolve.
    Wall,
    /// A wall particle on the prescribed path of [`crate::model::Motion`].
    Driven,
}

impl Kind {
    /// Whether the particle is a wall (fixed or driven).
    pub fn is_wall(self) -> bool {
        self != Kind::Fluid
    }
}

/// All particles of a system. Index order changes when the neighbour list sorts particles by
/// cell; `id` is the stable identity (creation order).
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Stable identity: the index at creation.
    pub id: Vec<u32>,
    pub kind: Vec<Kind>,
    /// Mass (kg).
    pub mass: Vec<f64>,
    /// Position (m), wrapped into the periodic box at neighbour-list builds.
    pub x: Vec<[f64; 3]>,
    /// Periodic image counts: the unwrapped position is x + image · box length.
    pub image: Vec<[i32; 3]>,
    /// Velocity (m/s).
    pub v: Vec<[f64; 3]>,
    /// Extrapolated velocity `vest` (m/s): what every velocity-dependent SPH term uses.
    pub vest: Vec<[f64; 3]>,
    /// Force (N).
    pub f: Vec<[f64; 3]>,
    /// Density (kg/m³).
    pub rho: Vec<f64>,
    /// Density rate (kg/(m³ s)).
    pub drho: Vec<f64>,
    /// Internal energy of the particle (J): extensive, as LAMMPS's `esph`.
    pub e: Vec<f64>,
    /// Internal-energy rate (W).
    pub de: Vec<f64>,
    /// Position of a driven-wall particle at t = 0 (m); the path is added to it.
    pub x_ref: Vec<[f64; 3]>,
}

/// Heap bytes a vector holds (its capacity).
pub(super) fn heap_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl Particles {
    /// Heap bytes of the per-particle arrays.
    pub fn heap_bytes(&self) -> usize {
        let Particles { id, kind, mass, x, image, v, vest, f, rho, drho, e, de, x_ref } = self;
        heap_bytes(id)
            + heap_bytes(kind)
            + [mass, rho, drho, e, de].map(heap_bytes).iter().sum::<usize>()
            + [x, v, vest, f, x_ref].map(heap_bytes).iter().sum::<usize>()
            + heap_bytes(image)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a particle at rest at `x` (m) with mass (kg) and density (kg/m³).
    pub fn push(&mut self, kind: Kind, x: [f64; 3], mass: f64, rho: f64) {
        self.id.push(self.x.len() as u32);
        self.kind.push(kind);
        self.mass.push(mass);
        self.x.push(x);
        self.image.push([0; 3]);
        self.v.push([0.0; 3]);
        self.vest.push([0.0; 3]);
        self.f.push([0.0; 3]);
        self.rho.push(rho);
        self.drho.push(0.0);
        self.e.push(0.0);
        self.de.push(0.0);
        self.x_ref.push(x);
    }

    /// Reorders every array so that new index k holds the particle that was at `order[k]` (a
    /// permutation of the indices). In place, cycle by cycle, the arrays side by side on the
    /// pool's threads: no array is copied (only a flag per particle and the cycles' starts
    /// are allocated), and a particle that keeps its index (every one, when the lists are
    /// rebuilt before any particle has left its place in its cell) moves no value.
    pub fn permute(&mut self, order: &[u32]) {
        // The first index of each cycle of two or more.
        let mut placed = vec![false; order.len()];
        let mut cycles = Vec::new();
        for first in 0..order.len() {
            if !placed[first] && order[first] as usize != first {
                cycles.push(first);
                let mut k = first;
                while !placed[k] {
                    placed[k] = true;
                    k = order[k] as usize;
                }
            }
        }
        let cycles = cycles.as_slice();
        fn apply<T: Copy + Send>(v: &mut [T], order: &[u32], cycles: &[usize]) {
            for &first in cycles {
                let (held, mut k) = (v[first], first);
                loop {
                    let next = order[k] as usize;
                    if next == first {
                        v[k] = held;
                        break;
                    }
                    v[k] = v[next];
                    k = next;
                }
            }
        }
        let Particles { id, kind, mass, x, image, v, vest, f, rho, drho, e, de, x_ref } = self;
        rayon::scope(|s| {
            s.spawn(|_| apply(id, order, cycles));
            s.spawn(|_| apply(kind, order, cycles));
            s.spawn(|_| apply(image, order, cycles));
            for values in [mass, rho, drho, e, de] {
                s.spawn(move |_| apply(values, order, cycles));
            }
            for vectors in [x, v, vest, f, x_ref] {
                s.spawn(move |_| apply(vectors, order, cycles));
            }
        });
    }

    /// Indices of the particles of one kind.
    pub fn of_kind(&self, kind: Kind) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(move |&i| self.kind[i] == kind)
    }

    /// The current index of every id: `index[id] = i`.
    pub fn index_by_id(&self) -> Vec<usize> {
        let mut index = vec![0; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            index[id as usize] = i;
        }
        index
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::seq::SliceRandom;
    use rand::SeedableRng;

    #[test]
    fn permute_moves_every_array_as_the_order_says() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut p = Particles::default();
        for i in 0..500 {
            p.push(if i % 3 == 0 { Kind::Wall } else { Kind::Fluid }, [i as f64, 0.5, -1.0], 1.0 + i as f64, 2.0);
        }
        // Mostly fixed points, as after a rebuild, then a full shuffle.
        let mut near: Vec<u32> = (0..500).collect();
        near.swap(3, 7);
        near[10..14].rotate_left(1);
        let mut shuffled = near.clone();
        shuffled.shuffle(&mut rng);
        for order in [near, shuffled] {
            let before = p.clone();
            p.permute(&order);
            for (k, &i) in order.iter().enumerate() {
                let i = i as usize;
                assert_eq!(
                    (p.id[k], p.kind[k], p.x[k], p.mass[k]),
                    (before.id[i], before.kind[i], before.x[i], before.mass[i])
                );
            }
        }
    }
}
