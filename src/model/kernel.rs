//! SPH kernels exactly as LAMMPS evaluates them (`docs/lammps.md` §1), and the 3D Wendland C2
//! kernel as a stabiliser.
//!
//! In LAMMPS, `h` is the kernel *support radius* (the pair cutoff), not a textbook smoothing
//! length. All gradients use the Lucy kernel; only the density summation of `sph/rhosum` uses
//! the quartic-in-r² kernel. With [`Shape::WendlandC2`] the gradients and the density
//! summation use Wendland's C2 kernel of the same support: positive definite in 3D, so free of
//! the pairing instability (Dehnen & Aly 2012, MNRAS 425, 1068), which Lucy's kernel (the 1D
//! Wendland C2) is not.

use std::f64::consts::PI;
use std::ops::{Mul, Sub};

/// 315/(4π): the 3D Lucy gradient constant as LAMMPS writes it.
const LUCY_GRAD_3D: f64 = 25.066_903_536_973_515;
/// 105/(16π): the 3D Lucy normalisation constant.
const LUCY_NORM_3D: f64 = 105.0 / (16.0 * PI);
/// 3465/(512π): the 3D quartic normalisation constant as LAMMPS writes it.
const QUARTIC_NORM_3D: f64 = 2.154_187_022_708_661_5;

/// 21/(2π): the 3D Wendland C2 normalisation constant.
const WENDLAND_NORM_3D: f64 = 21.0 / (2.0 * PI);
/// 210/π: its gradient constant, (1/r) dW/dr = −210/(π h⁸) (h − r)³.
const WENDLAND_GRAD_3D: f64 = 210.0 / PI;

/// Which kernel the SPH terms use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Lucy's kernel, as LAMMPS (gradients; the quartic kernel for the density summation).
    #[default]
    Lucy,
    /// The 3D Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012), for gradients and the
    /// density summation alike.
    WendlandC2,
}

/// The 3D kernels for one support radius, with the reciprocals precomputed.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// Support radius (m).
    pub h: f64,
    /// Which kernel the gradients and the density summation use.
    pub shape: Shape,
    ih: f64,
    ihsq: f64,
    /// −K3/h⁷ (1/m⁷): `lucy_wfd` is this times (h − r)².
    wfd_scale: f64,
    /// −210/(π h⁸) (1/m⁸): `wendland_wfd` is this times (h − r)³.
    wendland_scale: f64,
}

impl Kernel {
    /// Lucy's kernel of support radius `h` (m).
    pub fn new(h: f64) -> Self {
        Self::of(h, Shape::Lucy)
    }

    /// The kernel `shape` of support radius `h` (m).
    pub fn of(h: f64, shape: Shape) -> Self {
        let ih = 1.0 / h;
        let ihsq = ih * ih;
        let ih7 = ihsq * ihsq * ihsq * ih;
        Self { h, shape, ih, ihsq, wfd_scale: -LUCY_GRAD_3D * ih7, wendland_scale: -WENDLAND_GRAD_3D * ih7 * ih }
    }

    /// W(r) (1/m³) of this shape, 0 beyond h.
    pub fn w(&self, r: f64) -> f64 {
        match self.shape {
            Shape::Lucy => self.lucy(r),
            Shape::WendlandC2 => self.wendland(r),
        }
    }

    /// (1/r) dW/dr (1/m⁵) of this shape for 0 ≤ r < h.
    pub fn wfd(&self, r: f64) -> f64 {
        match self.shape {
            Shape::Lucy => self.lucy_wfd(r),
            Shape::WendlandC2 => self.wendland_wfd(r),
        }
    }

    /// d/dr of [`Kernel::wfd`] (1/m⁶) for 0 ≤ r < h.
    pub fn wfd_slope(&self, r: f64) -> f64 {
        match self.shape {
            Shape::Lucy => -2.0 * self.wfd_scale * (self.h - r),
            Shape::WendlandC2 => -3.0 * self.wendland_scale * (self.h - r) * (self.h - r),
        }
    }

    /// The kernel of the density summation at r² = `rsq` (m²) (1/m³): the quartic kernel of
    /// `sph/rhosum` with Lucy's, Wendland's own with Wendland's.
    pub fn summation(&self, rsq: f64) -> f64 {
        match self.shape {
            Shape::Lucy => self.quartic(rsq),
            Shape::WendlandC2 => self.wendland(rsq.sqrt()),
        }
    }

    /// The density summation's kernel at r = 0 (1/m³), the self term.
    pub fn summation_self(&self) -> f64 {
        match self.shape {
            Shape::Lucy => self.quartic_self(),
            Shape::WendlandC2 => WENDLAND_NORM_3D * self.ihsq * self.ih,
        }
    }

    /// Wendland C2 kernel W(r) (1/m³): 21/(2π h³) (1 − q)⁴ (1 + 4q), q = r/h < 1.
    pub fn wendland(&self, r: f64) -> f64 {
        if r >= self.h {
            return 0.0;
        }
        let q = r * self.ih;
        WENDLAND_NORM_3D * self.ihsq * self.ih * (1.0 - q).powi(4) * (1.0 + 4.0 * q)
    }

    /// (1/r) dW/dr of the Wendland C2 kernel (1/m⁵) for 0 ≤ r < h: −210/(π h⁸) (h − r)³;
    /// generic over the number type as [`Kernel::lucy_wfd`].
    #[inline(always)]
    pub fn wendland_wfd<T>(&self, r: T) -> T
    where
        T: Copy + Mul<Output = T>,
        f64: Sub<T, Output = T> + Mul<T, Output = T>,
    {
        let w = self.h - r;
        self.wendland_scale * w * w * w
    }

    /// Lucy kernel W(r) (1/m³): 105/(16π h³) (1 + 3q)(1 − q)³, q = r/h < 1.
    pub fn lucy(&self, r: f64) -> f64 {
        if r >= self.h {
            return 0.0;
        }
        let q = r * self.ih;
        LUCY_NORM_3D * self.ihsq * self.ih * (1.0 + 3.0 * q) * (1.0 - q).powi(3)
    }

    /// (1/r) dW/dr of the Lucy kernel (1/m⁵), LAMMPS's `wfd`, for 0 ≤ r < h.
    ///
    /// LAMMPS (`pair_sph_taitwater*.cpp`) multiplies −K3·w·w by the powers of 1/h pair by
    /// pair; here they are one precomputed factor, two multiplications instead of six on the
    /// pair loop's critical path, at a cost of a few ulp against LAMMPS.
    ///
    /// Generic over the number type, so that the pair pass evaluates it on SIMD lanes.
    #[inline(always)]
    pub fn lucy_wfd<T>(&self, r: T) -> T
    where
        T: Copy + Mul<Output = T>,
        f64: Sub<T, Output = T> + Mul<T, Output = T>,
    {
        let w = self.h - r;
        self.wfd_scale * w * w
    }

    /// Quartic kernel of `sph/rhosum` (1/m³): 3465/(512π h³) (1 − r²/h²)⁴ for r² < h².
    #[inline(always)]
    pub fn quartic(&self, rsq: f64) -> f64 {
        let mut u = 1.0 - rsq * self.ihsq;
        u *= u;
        u *= u;
        QUARTIC_NORM_3D * u * self.ihsq * self.ih
    }

    /// The quartic kernel at r = 0 as LAMMPS computes the self term: C/(h·h·h) (1/m³).
    pub fn quartic_self(&self) -> f64 {
        QUARTIC_NORM_3D / (self.h * self.h * self.h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ f(r) 4π r² dr over [0, h] by composite Simpson with n (even) intervals.
    fn radial_integral(h: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
        let dr = h / n as f64;
        let g = |r: f64| 4.0 * PI * r * r * f(r);
        let mut s = g(0.0) + g(h);
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * g(k as f64 * dr);
        }
        s * dr / 3.0
    }

    #[test]
    fn kernels_are_normalised() {
        let k = Kernel::new(4.875e-4);
        // Both integrands are polynomials of degree ≤ 10 in r: Simpson with 2000 intervals
        // is exact to ~1e-13, so 1e-12 is round-off, not discretisation.
        let lucy = radial_integral(k.h, 2000, |r| k.lucy(r));
        let quartic = radial_integral(k.h, 2000, |r| k.quartic(r * r));
        let wendland = radial_integral(k.h, 2000, |r| k.wendland(r));
        assert!((lucy - 1.0).abs() < 1e-12, "Lucy integrates to {lucy}");
        assert!((quartic - 1.0).abs() < 1e-12, "quartic integrates to {quartic}");
        assert!((wendland - 1.0).abs() < 1e-12, "Wendland C2 integrates to {wendland}");
        assert_eq!(k.quartic(0.0), k.quartic_self());
        let w = Kernel::of(k.h, Shape::WendlandC2);
        assert_eq!(w.summation(0.0), w.summation_self());
    }

    #[test]
    fn wfd_is_the_radial_derivative_over_r_and_its_slope_the_derivative_of_that() {
        for shape in [Shape::Lucy, Shape::WendlandC2] {
            let k = Kernel::of(1.3, shape);
            for &r in &[0.1, 0.4, 0.77, 1.2] {
                let d = 1e-6;
                let fd = (k.w(r + d) - k.w(r - d)) / (2.0 * d);
                // Central difference error ~ d² W''' ~ 1e-12 relative to |W'| ~ 0.1–1.
                assert!((fd / r - k.wfd(r)).abs() < 1e-8 * k.wfd(r).abs().max(1.0), "{shape:?}");
                let slope = (k.wfd(r + d) - k.wfd(r - d)) / (2.0 * d);
                assert!((slope - k.wfd_slope(r)).abs() < 1e-8 * k.wfd_slope(r).abs().max(1.0), "{shape:?}");
            }
        }
    }
}
