//! The physics-free parts of an inverse calibration: the misfit of simulated moduli against
//! measured ones (squared log residuals of G′ and G″, as [`super::fit`] weighs them), a
//! Nelder–Mead search that is asked for one point at a time and told its misfit (each point is
//! a batch of simulations, run wherever the caller runs them), and the standard errors of the
//! optimum from the Jacobian of the residuals.

use nalgebra::{DMatrix, DVector};

/// The log residuals ln G_sim − ln G_meas (–), the G′ of every point then the G″ of every point,
/// of `simulated` against `measured` (both (G′, G″) in Pa, point by point); `None` where a
/// simulated point is missing or not positive (a failed run, or a modulus a log cannot take).
pub fn log_residuals(simulated: &[Option<(f64, f64)>], measured: &[(f64, f64)]) -> Option<Vec<f64>> {
    let n = measured.len();
    if simulated.len() != n {
        return None;
    }
    let mut r = vec![0.0; 2 * n];
    for (k, (s, m)) in simulated.iter().zip(measured).enumerate() {
        let (g1, g2) = (*s)?;
        if !(g1 > 0.0 && g2 > 0.0 && g1.is_finite() && g2.is_finite()) {
            return None;
        }
        r[k] = g1.ln() - m.0.ln();
        r[n + k] = g2.ln() - m.1.ln();
    }
    Some(r)
}

/// The misfit (–): the sum of the squared residuals; +∞ without residuals.
pub fn misfit(residuals: Option<&[f64]>) -> f64 {
    residuals.map_or(f64::INFINITY, |r| r.iter().map(|x| x * x).sum())
}

/// Standard errors (in θ, the coordinates the Jacobian is taken in) of a least-squares optimum
/// with residuals `r` (m values) and Jacobian `j` (m × k, ∂r/∂θ): the square roots of the
/// diagonal of s² (JᵀJ)⁻¹, s² = |r|²/(m − k). `None` for each when m ≤ k or JᵀJ is singular.
pub fn standard_errors(j: &DMatrix<f64>, r: &[f64]) -> Vec<Option<f64>> {
    let (m, k) = j.shape();
    let none = vec![None; k];
    if m <= k || r.len() != m {
        return none;
    }
    let s2 = DVector::from_column_slice(r).norm_squared() / (m - k) as f64;
    let Some(inverse) = (j.transpose() * j).try_inverse() else { return none };
    (0..k).map(|i| Some((s2 * inverse[(i, i)]).sqrt()).filter(|s| s.is_finite())).collect()
}

/// What the search waits for: the misfit of the point [`NelderMead::ask`] gave.
#[derive(Clone, Debug)]
enum Stage {
    /// The vertices of the first simplex, evaluated one by one.
    Initial { pending: Vec<Vec<f64>> },
    /// The reflection of the worst vertex.
    Reflect { x: Vec<f64> },
    /// The expansion past a reflection better than the best vertex.
    Expand { reflected: (Vec<f64>, f64), x: Vec<f64> },
    /// The contraction towards a reflection that beat only the worst vertex.
    ContractOutside { reflected: (Vec<f64>, f64), x: Vec<f64> },
    /// The contraction of the worst vertex towards the centroid.
    ContractInside { x: Vec<f64> },
    /// The other vertices halfway to the best, evaluated one by one.
    Shrink { pending: Vec<Vec<f64>> },
    /// Converged: the simplex is within the tolerance.
    Done,
}

/// A Nelder–Mead simplex search (reflection 1, expansion 2, contraction ½, shrink ½) over
/// unconstrained coordinates θ, driven from outside: [`ask`](Self::ask) gives the next point
/// to evaluate, [`tell`](Self::tell) takes its value (a non-finite value counts as +∞, the
/// worst). It converges when every vertex lies within `tolerance` of the best in every
/// coordinate.
#[derive(Clone, Debug)]
pub struct NelderMead {
    /// Evaluated vertices (θ, value), the best first once sorted.
    simplex: Vec<(Vec<f64>, f64)>,
    stage: Stage,
    tolerance: f64,
}

fn along(from: &[f64], to: &[f64], t: f64) -> Vec<f64> {
    from.iter().zip(to).map(|(a, b)| a + t * (b - a)).collect()
}

impl NelderMead {
    /// A search from `start` whose first simplex steps `step` along each coordinate.
    pub fn new(start: Vec<f64>, step: f64, tolerance: f64) -> Self {
        let mut pending = vec![start.clone()];
        for k in 0..start.len() {
            let mut x = start.clone();
            x[k] += step;
            pending.push(x);
        }
        pending.reverse();
        NelderMead { simplex: Vec::new(), stage: Stage::Initial { pending }, tolerance }
    }

    /// The next point to evaluate; `None` once converged.
    pub fn ask(&self) -> Option<&[f64]> {
        match &self.stage {
            Stage::Initial { pending } | Stage::Shrink { pending } => pending.last().map(Vec::as_slice),
            Stage::Reflect { x }
            | Stage::Expand { x, .. }
            | Stage::ContractOutside { x, .. }
            | Stage::ContractInside { x } => Some(x),
            Stage::Done => None,
        }
    }

    /// Whether the search has converged.
    pub fn converged(&self) -> bool {
        matches!(self.stage, Stage::Done)
    }

    /// The best vertex so far and its value; `None` before one is evaluated.
    pub fn best(&self) -> Option<(&[f64], f64)> {
        self.simplex.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|(x, f)| (x.as_slice(), *f))
    }

    /// Takes the value of the point [`ask`](Self::ask) gave.
    pub fn tell(&mut self, value: f64) {
        let f = if value.is_finite() { value } else { f64::INFINITY };
        let stage = std::mem::replace(&mut self.stage, Stage::Done);
        match stage {
            Stage::Initial { mut pending } | Stage::Shrink { mut pending } => {
                let x = pending.pop().expect("a pending vertex was asked");
                self.simplex.push((x, f));
                if pending.is_empty() {
                    self.iterate();
                } else {
                    self.stage = Stage::Initial { pending };
                }
            }
            Stage::Reflect { x } => {
                let n = self.simplex.len();
                let (best, second_worst, worst) = (self.simplex[0].1, self.simplex[n - 2].1, self.simplex[n - 1].1);
                let centroid = self.centroid();
                if f < best {
                    let expanded = along(&centroid, &x, 2.0);
                    self.stage = Stage::Expand { reflected: (x, f), x: expanded };
                } else if f < second_worst {
                    self.replace_worst(x, f);
                } else if f < worst {
                    let contracted = along(&centroid, &x, 0.5);
                    self.stage = Stage::ContractOutside { reflected: (x, f), x: contracted };
                } else {
                    let contracted = along(&centroid, &self.simplex[n - 1].0, 0.5);
                    self.stage = Stage::ContractInside { x: contracted };
                }
            }
            Stage::Expand { reflected, x } => {
                if f < reflected.1 {
                    self.replace_worst(x, f)
                } else {
                    self.replace_worst(reflected.0, reflected.1)
                }
            }
            Stage::ContractOutside { reflected, x } => {
                if f <= reflected.1 {
                    self.replace_worst(x, f)
                } else {
                    self.shrink()
                }
            }
            Stage::ContractInside { x } => {
                if f < self.simplex[self.simplex.len() - 1].1 {
                    self.replace_worst(x, f)
                } else {
                    self.shrink()
                }
            }
            Stage::Done => {}
        }
    }

    /// The centroid of every vertex but the worst (the simplex sorted).
    fn centroid(&self) -> Vec<f64> {
        let n = self.simplex.len() - 1;
        let mut c = vec![0.0; self.simplex[0].0.len()];
        for (x, _) in &self.simplex[..n] {
            for (ci, xi) in c.iter_mut().zip(x) {
                *ci += xi / n as f64;
            }
        }
        c
    }

    fn replace_worst(&mut self, x: Vec<f64>, f: f64) {
        let n = self.simplex.len();
        self.simplex[n - 1] = (x, f);
        self.iterate();
    }

    fn shrink(&mut self) {
        let best = self.simplex[0].clone();
        let pending: Vec<Vec<f64>> = self.simplex[1..].iter().map(|(x, _)| along(&best.0, x, 0.5)).rev().collect();
        self.simplex = vec![best];
        self.stage = Stage::Shrink { pending };
    }

    /// Sorts the simplex and asks for the reflection of its worst vertex, or ends the search.
    fn iterate(&mut self) {
        self.simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = &self.simplex[0].0;
        let spread = self.simplex[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(best).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if spread <= self.tolerance {
            self.stage = Stage::Done;
            return;
        }
        let centroid = self.centroid();
        let worst = &self.simplex[self.simplex.len() - 1].0;
        self.stage = Stage::Reflect { x: along(&centroid, worst, -1.0) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(search: &mut NelderMead, f: impl Fn(&[f64]) -> f64, budget: usize) -> usize {
        let mut used = 0;
        while let Some(x) = search.ask() {
            if used == budget {
                break;
            }
            let v = f(x);
            search.tell(v);
            used += 1;
        }
        used
    }

    #[test]
    fn nelder_mead_finds_the_minimum_of_a_tilted_valley() {
        // Rosenbrock's valley, minimum at (1, 1): a classic test of the simplex's moves.
        let rosenbrock = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let mut search = NelderMead::new(vec![-1.2, 1.0], 0.5, 1e-6);
        let used = run(&mut search, rosenbrock, 2000);
        assert!(search.converged(), "not converged in {used} evaluations");
        let (x, f) = search.best().unwrap();
        // Vertices within 1e-6 of each other: the minimum to about that, squared in f.
        assert!((x[0] - 1.0).abs() < 1e-4 && (x[1] - 1.0).abs() < 1e-4 && f < 1e-8, "{x:?} {f}");
    }

    #[test]
    fn a_failed_point_is_the_worst_and_the_search_goes_around_it() {
        // Infinite (a failed run) beyond x = 2: the minimum at 1.5 is still found.
        let f = |x: &[f64]| if x[0] > 2.0 { f64::NAN } else { (x[0] - 1.5).powi(2) + x[1] * x[1] };
        let mut search = NelderMead::new(vec![0.0, 0.5], 1.0, 1e-5);
        run(&mut search, f, 500);
        let (x, _) = search.best().unwrap();
        // The tolerance of the simplex, 1e-5, and a margin for where in it the best lies.
        assert!((x[0] - 1.5).abs() < 1e-4 && x[1].abs() < 1e-4, "{x:?}");
    }

    #[test]
    fn residuals_and_standard_errors_of_a_line() {
        assert_eq!(log_residuals(&[Some((1.0, 2.0))], &[(1.0, 1.0)]), Some(vec![0.0, 2f64.ln()]));
        assert_eq!(log_residuals(&[None], &[(1.0, 1.0)]), None);
        assert_eq!(log_residuals(&[Some((1.0, -2.0))], &[(1.0, 1.0)]), None);
        assert_eq!(misfit(None), f64::INFINITY);
        // y = a + b x on x = 0, 1, 2, 3 with residuals ±0.1: the textbook standard errors.
        let j = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        let r = [0.1, -0.1, -0.1, 0.1];
        let se = standard_errors(&j, &r);
        // s² = 0.04/2; (JᵀJ)⁻¹ = [[0.7, −0.3], [−0.3, 0.2]].
        let (a, b) = ((0.02f64 * 0.7).sqrt(), (0.02f64 * 0.2).sqrt());
        assert!((se[0].unwrap() - a).abs() < 1e-12 && (se[1].unwrap() - b).abs() < 1e-12, "{se:?}");
        assert_eq!(standard_errors(&DMatrix::zeros(2, 2), &[0.1, 0.1]), vec![None, None]);
    }
}
