//! SIMD lanes of f64 with arithmetic operators, over the `pulp` crate's run-time dispatch: the
//! pair pass writes its formulas once, on [`Lanes`], and `pulp::Arch` runs them on the widest
//! vectors the CPU has (AVX-512: 8 lanes, AVX2 + FMA: 4, NEON: 2, otherwise 1).
//!
//! Every operation is the IEEE one of each lane (no fused multiply–add, no reassociation), so a
//! lane computes bitwise what the same formula computes on one f64 ([`on_one`]).
//!
//! [`Lanes32`] are the f32 lanes of the same vectors, twice as many: the pair search tests
//! distances on them, with a margin for their round-off.

use std::ops::{Add, Div, Mul, Neg, Sub};

use pulp::{Scalar, Simd};

/// The most lanes of any instruction set pulp dispatches to (AVX-512's 8 × f64).
pub const MAX_LANES: usize = 8;

/// The f64 lanes of the vectors `pulp::Arch` dispatches to on this CPU.
pub fn width() -> usize {
    struct Width;
    impl pulp::WithSimd for Width {
        type Output = usize;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> usize {
            S::F64_LANES
        }
    }
    pulp::Arch::new().dispatch(Width)
}

/// `formula` evaluated on one f64, `x`.
pub fn on_one(x: f64, formula: impl FnOnce(Lanes<Scalar>) -> Lanes<Scalar>) -> f64 {
    let mut out = [0.0; MAX_LANES];
    formula(Lanes::splat(Scalar::new(), x)).store(&mut out);
    out[0]
}

/// The odd Taylor coefficients of sin, (−1)^k / (2k + 1)! for k = 1..=10: the first term left
/// out, x²³/23!, is below 1.3e-18 on [0, π/2].
const SIN_TAYLOR: [f64; 10] = {
    let mut c = [0.0; 10];
    let (mut term, mut k) = (1.0, 0);
    while k < 10 {
        let n = 2 * k + 3;
        term = -term / ((n - 1) * n) as f64;
        c[k] = term;
        k += 1;
    }
    c
};

/// One vector of `S::F64_LANES` f64 values.
#[derive(Clone, Copy, Debug)]
pub struct Lanes<S: Simd> {
    simd: S,
    v: S::f64s,
}

impl<S: Simd> Lanes<S> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(simd: S, x: f64) -> Self {
        Self { simd, v: simd.splat_f64s(x) }
    }

    /// The first `S::F64_LANES` values of `values`.
    #[inline(always)]
    pub fn load(simd: S, values: &[f64; MAX_LANES]) -> Self {
        Self { simd, v: S::as_simd_f64s(&values[..S::F64_LANES]).0[0] }
    }

    /// The `S::F64_LANES` values of `values` from `offset` on.
    #[inline(always)]
    pub fn load_at(simd: S, values: &[f64], offset: usize) -> Self {
        Self { simd, v: S::as_simd_f64s(&values[offset..offset + S::F64_LANES]).0[0] }
    }

    /// Four values repeated over the lanes, from value `offset` on: lane l holds
    /// `values[(offset + l) % 4]` (for fewer than four lanes, `offset` a multiple of them).
    #[inline(always)]
    pub fn load_tiled(simd: S, values: &[f64; 4], offset: usize) -> Self {
        if S::F64_LANES <= 4 {
            Self::load_at(simd, values, offset)
        } else {
            let tiled: [f64; MAX_LANES] = std::array::from_fn(|l| values[(offset + l) % 4]);
            Self::load(simd, &tiled)
        }
    }

    /// Four values, each repeated over four lanes, from lane `offset` of that layout on: lane l
    /// holds `values[(offset + l) / 4]` (`offset` a multiple of the lanes). On up to four lanes
    /// that is one value broadcast.
    #[inline(always)]
    pub fn load_repeated(simd: S, values: &[f64; 4], offset: usize) -> Self {
        if S::F64_LANES <= 4 {
            Self::splat(simd, values[offset / 4])
        } else {
            let repeated: [f64; MAX_LANES] = std::array::from_fn(|l| values[(offset + l) / 4 % 4]);
            Self::load(simd, &repeated)
        }
    }

    /// Adds the lanes to the `S::F64_LANES` values of `out` from `offset` on.
    #[inline(always)]
    pub fn add_to(self, out: &mut [f64], offset: usize) {
        let out = &mut S::as_mut_simd_f64s(&mut out[offset..offset + S::F64_LANES]).0[0];
        *out = self.simd.add_f64s(*out, self.v);
    }

    /// Adds the lanes to four values tiled over them: lane l to `out[(offset + l) % 4]` (for
    /// fewer than four lanes, `offset` a multiple of them).
    #[inline(always)]
    pub fn add_folded_to(self, out: &mut [f64; 4], offset: usize) {
        self.fold_into(out, offset, 1.0);
    }

    /// Subtracts the lanes from four values tiled over them, as [`Lanes::add_folded_to`] adds.
    #[inline(always)]
    pub fn sub_folded_from(self, out: &mut [f64; 4], offset: usize) {
        self.fold_into(out, offset, -1.0);
    }

    /// Adds `sign` (±1) times the lanes to four values tiled over them.
    #[inline(always)]
    fn fold_into(self, out: &mut [f64; 4], offset: usize, sign: f64) {
        if S::F64_LANES <= 4 {
            let out = &mut S::as_mut_simd_f64s(&mut out[offset..offset + S::F64_LANES]).0[0];
            *out = if sign > 0.0 { self.simd.add_f64s(*out, self.v) } else { self.simd.sub_f64s(*out, self.v) };
        } else {
            let mut lanes = [0.0; MAX_LANES];
            self.store(&mut lanes);
            for (l, &value) in lanes[..S::F64_LANES].iter().enumerate() {
                let out = &mut out[(offset + l) % 4];
                *out = if sign > 0.0 { *out + value } else { *out - value };
            }
        }
    }

    /// Writes the lanes to the first `S::F64_LANES` values of `out`.
    #[inline(always)]
    pub fn store(self, out: &mut [f64; MAX_LANES]) {
        S::as_mut_simd_f64s(&mut out[..S::F64_LANES]).0[0] = self.v;
    }

    #[inline(always)]
    pub fn sqrt(self) -> Self {
        Self { simd: self.simd, v: self.simd.sqrt_f64s(self.v) }
    }

    /// sin x lane by lane, for 0 ≤ x ≤ π (elsewhere not sin): x or π − x, whichever is at most
    /// π/2, in the Taylor series to x²¹. Within a few ulp of the correctly rounded sine.
    #[inline(always)]
    pub fn sin_to_pi(self) -> Self {
        // π − x in two parts: the f64 nearest π and the rest, so that near π the difference
        // keeps its digits.
        const PI_REST: f64 = 1.224_646_799_147_353_2e-16;
        let reflected = (std::f64::consts::PI - self) + PI_REST;
        let y = Self { simd: self.simd, v: self.simd.min_f64s(self.v, reflected.v) };
        let ysq = y * y;
        let mut sum = Self::splat(self.simd, SIN_TAYLOR[9]);
        for &c in SIN_TAYLOR[..9].iter().rev() {
            sum = sum * ysq + c;
        }
        y + y * (ysq * sum)
    }

    /// Whether any lane is below `bound`.
    #[inline(always)]
    pub fn any_below(self, bound: f64) -> bool {
        self.simd.first_true_m64s(self.simd.less_than_f64s(self.v, self.simd.splat_f64s(bound))) < S::F64_LANES
    }

    /// The lanes below `bound`, as bits: bit l for lane l.
    #[inline(always)]
    pub fn bits_below(self, bound: f64) -> u32 {
        let mask = self.simd.less_than_f64s(self.v, self.simd.splat_f64s(bound));
        // AVX2 has an instruction for it; LLVM does not see it in the sign bits read by
        // mask_bits.
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = (&self.simd as &dyn std::any::Any).downcast_ref::<pulp::x86::V3>() {
            return v3.avx._mm256_movemask_pd(bytemuck::cast(mask)) as u32;
        }
        mask_bits::<S::m64s, S::u64s, u64>(mask)
    }

    /// The larger of each lane of `self` and `other`.
    #[inline(always)]
    pub fn max(self, other: Self) -> Self {
        Self { simd: self.simd, v: self.simd.max_f64s(self.v, other.v) }
    }

    /// Lane by lane: `self` where `value > bound`, else 0.
    #[inline(always)]
    pub fn where_above(self, value: Self, bound: f64) -> Self {
        let (zero, bound) = (self.simd.splat_f64s(0.0), self.simd.splat_f64s(bound));
        Self { simd: self.simd, v: self.simd.select_f64s(self.simd.greater_than_f64s(value.v, bound), self.v, zero) }
    }

    /// Lane by lane: `self` where `self < bound`, else 0.
    #[inline(always)]
    pub fn where_below(self, value: Self, bound: f64) -> Self {
        let (zero, bound) = (self.simd.splat_f64s(0.0), self.simd.splat_f64s(bound));
        Self { simd: self.simd, v: self.simd.select_f64s(self.simd.less_than_f64s(value.v, bound), self.v, zero) }
    }
}

/// The bits of a lane mask (bit l for lane l) of a vector of words `W` (`V`, as pulp's own
/// first_true_m64s reads it): a vector of all-ones or zero words (AVX2, NEON), or else a bit
/// per lane in a byte or two (AVX-512) or a bool (scalar).
#[inline(always)]
fn mask_bits<M: bytemuck::NoUninit, V: bytemuck::Pod, W: bytemuck::Pod + Into<u64>>(mask: M) -> u32 {
    if const { std::mem::size_of::<M>() == std::mem::size_of::<V>() } {
        let words: V = bytemuck::cast(mask);
        let sign = 8 * std::mem::size_of::<W>() - 1;
        let mut bits = 0;
        for (l, &word) in bytemuck::cast_slice::<V, W>(std::slice::from_ref(&words)).iter().enumerate() {
            bits |= ((word.into() >> sign) as u32) << l;
        }
        bits
    } else if const { std::mem::size_of::<M>() == 2 } {
        u32::from(bytemuck::cast::<M, u16>(mask))
    } else {
        u32::from(bytemuck::cast::<M, u8>(mask))
    }
}

/// One vector of `S::F32_LANES` f32 values.
#[derive(Clone, Copy, Debug)]
pub struct Lanes32<S: Simd> {
    simd: S,
    v: S::f32s,
}

impl<S: Simd> Lanes32<S> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(simd: S, x: f32) -> Self {
        Self { simd, v: simd.splat_f32s(x) }
    }

    /// The `S::F32_LANES` values of `values` from `offset` on.
    #[inline(always)]
    pub fn load_at(simd: S, values: &[f32], offset: usize) -> Self {
        Self { simd, v: S::as_simd_f32s(&values[offset..offset + S::F32_LANES]).0[0] }
    }

    /// Four values repeated over the lanes, from value `offset` on, as [`Lanes::load_tiled`].
    #[inline(always)]
    pub fn load_tiled(simd: S, values: &[f32; 4], offset: usize) -> Self {
        if S::F32_LANES <= 4 {
            Self::load_at(simd, values, offset)
        } else {
            let tiled: [f32; 2 * MAX_LANES] = std::array::from_fn(|l| values[(offset + l) % 4]);
            Self::load_at(simd, &tiled, 0)
        }
    }

    /// The lanes below `bound`, as bits: bit l for lane l.
    #[inline(always)]
    pub fn bits_below(self, bound: f32) -> u32 {
        let mask = self.simd.less_than_f32s(self.v, self.simd.splat_f32s(bound));
        // As Lanes::bits_below.
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = (&self.simd as &dyn std::any::Any).downcast_ref::<pulp::x86::V3>() {
            return v3.avx._mm256_movemask_ps(bytemuck::cast(mask)) as u32;
        }
        mask_bits::<S::m32s, S::u32s, u32>(mask)
    }

    /// The larger of each lane of `self` and `other`.
    #[inline(always)]
    pub fn max(self, other: Self) -> Self {
        Self { simd: self.simd, v: self.simd.max_f32s(self.v, other.v) }
    }
}

macro_rules! binary {
    ($lanes:ident, $float:ty, $splat:ident, $trait:ident, $method:ident, $op:ident) => {
        impl<S: Simd> $trait for $lanes<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, b: Self) -> Self {
                Self { simd: self.simd, v: self.simd.$op(self.v, b.v) }
            }
        }

        impl<S: Simd> $trait<$float> for $lanes<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, b: $float) -> Self {
                Self { simd: self.simd, v: self.simd.$op(self.v, self.simd.$splat(b)) }
            }
        }

        impl<S: Simd> $trait<$lanes<S>> for $float {
            type Output = $lanes<S>;
            #[inline(always)]
            fn $method(self, b: $lanes<S>) -> $lanes<S> {
                $lanes { simd: b.simd, v: b.simd.$op(b.simd.$splat(self), b.v) }
            }
        }
    };
}

binary!(Lanes, f64, splat_f64s, Add, add, add_f64s);
binary!(Lanes, f64, splat_f64s, Sub, sub, sub_f64s);
binary!(Lanes, f64, splat_f64s, Mul, mul, mul_f64s);
binary!(Lanes, f64, splat_f64s, Div, div, div_f64s);
binary!(Lanes32, f32, splat_f32s, Add, add, add_f32s);
binary!(Lanes32, f32, splat_f32s, Sub, sub, sub_f32s);
binary!(Lanes32, f32, splat_f32s, Mul, mul, mul_f32s);

impl<S: Simd> Neg for Lanes<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { simd: self.simd, v: self.simd.neg_f64s(self.v) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::{Arch, WithSimd};

    /// A formula with every operator, on lanes and on one f64 at a time.
    fn formula<T>(a: T, b: T) -> T
    where
        T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T> + Div<Output = T> + Neg<Output = T>,
        T: Mul<f64, Output = T>,
        f64: Sub<T, Output = T>,
    {
        -(a * b - a / b + b) * 0.3 + (1.5 - a)
    }

    struct Check([f64; MAX_LANES], [f64; MAX_LANES]);

    impl WithSimd for Check {
        type Output = (usize, [f64; MAX_LANES], [f64; MAX_LANES], u32);
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            let (a, b) = (Lanes::load(simd, &self.0), Lanes::load(simd, &self.1));
            let (mut out, mut larger) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
            formula(a, b).sqrt().where_below(a, 0.5).store(&mut out);
            a.max(b * 0.5).store(&mut larger);
            (S::F64_LANES, out, larger, a.bits_below(0.4))
        }
    }

    /// Sixteen f32 values, and four to tile over the lanes.
    struct Check32([f32; 2 * MAX_LANES], [f32; 4]);

    impl WithSimd for Check32 {
        type Output = (usize, [f32; 2 * MAX_LANES], [f32; 2 * MAX_LANES], u32);
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            let (a, b) = (Lanes32::load_at(simd, &self.0, 0), Lanes32::load_tiled(simd, &self.1, 1));
            let (mut out, mut larger) = ([0.0; 2 * MAX_LANES], [0.0; 2 * MAX_LANES]);
            let store = |v: Lanes32<S>, out: &mut [f32]| S::as_mut_simd_f32s(&mut out[..S::F32_LANES]).0[0] = v.v;
            store((a - b) * a + 0.5, &mut out);
            store(a.max(b * 0.5), &mut larger);
            (S::F32_LANES, out, larger, a.bits_below(0.4))
        }
    }

    #[test]
    fn f32_lanes_compute_what_one_f32_does() {
        let a = [0.1, 0.7, 0.3, 0.45, 0.2, 0.9, 0.05, 0.33, 0.5, 0.35, 0.8, 0.39, 0.41, 0.0, 0.6, 0.25];
        let tile = [1.3, 0.2, 2.5, 0.71];
        for (lanes, out, larger, below) in
            [Arch::new().dispatch(Check32(a, tile)), Check32(a, tile).with_simd(Scalar::new())]
        {
            assert!((1..=2 * MAX_LANES).contains(&lanes));
            for l in 0..lanes {
                let b = tile[(1 + l) % 4];
                assert_eq!(out[l].to_bits(), ((a[l] - b) * a[l] + 0.5).to_bits(), "lane {l}");
                assert_eq!(larger[l], a[l].max(0.5 * b), "lane {l}");
            }
            // The lanes of `a` below 0.4 are 0, 2, 4, 6, 7, 9, 11, 13 and 15.
            assert_eq!(below, 0b1010_1010_1101_0101 & ((1 << lanes) - 1));
        }
    }

    #[test]
    fn sine_is_within_a_few_ulp_of_libm_on_0_to_pi() {
        let mut worst: f64 = 0.0;
        for k in 0..=100_000 {
            let x = std::f64::consts::PI * k as f64 / 100_000.0;
            let (ours, libm) = (on_one(x, |x| x.sin_to_pi()), x.sin());
            // Relative to the larger of sin x and 1e-300: near 0 and π the sine is small and
            // its ulp with it.
            worst = worst.max((ours - libm).abs() / libm.abs().max(1e-300) / f64::EPSILON);
        }
        // A Horner sum of ten terms rounds about once per term on the small correction y³…,
        // and y itself once: 4 ulp bounds it with room (measured below 2).
        assert!(worst <= 4.0, "worst {worst} ulp");
    }

    #[test]
    fn lanes_compute_bitwise_what_one_f64_does() {
        let a = [0.1, 0.7, 0.3, 0.45, 0.2, 0.9, 0.05, 0.33];
        let b = [1.3, 0.2, 2.5, 0.71, 1e-3, 3.0, 0.6, 0.125];
        // The CPU's widest vectors, then one lane (the fallback of a CPU without them).
        for (lanes, out, larger, below) in [Arch::new().dispatch(Check(a, b)), Check(a, b).with_simd(Scalar::new())] {
            check_lanes(a, b, lanes, out, larger, below);
        }
    }

    /// Checks the results of [`Check`] on `lanes` lanes against one f64 at a time.
    fn check_lanes(
        a: [f64; MAX_LANES],
        b: [f64; MAX_LANES],
        lanes: usize,
        out: [f64; MAX_LANES],
        larger: [f64; MAX_LANES],
        below: u32,
    ) {
        assert!((1..=MAX_LANES).contains(&lanes));
        for l in 0..lanes {
            let scalar = if a[l] < 0.5 { formula(a[l], b[l]).sqrt() } else { 0.0 };
            assert_eq!(out[l].to_bits(), scalar.to_bits(), "lane {l}");
            assert_eq!(larger[l], a[l].max(0.5 * b[l]), "lane {l}");
        }
        // The lanes of `a` below 0.4 are 0, 2, 4, 6 and 7; bits beyond the lanes stay 0.
        assert_eq!(below, 0b1101_0101 & ((1 << lanes) - 1));
    }
}
