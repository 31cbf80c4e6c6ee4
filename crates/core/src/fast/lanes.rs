//! `f64` lanes with arithmetic operators over [`pulp::Simd`]: the sweep kernel evaluates one
//! pose per lane (4 with AVX2, 1 on the scalar fallback), written once for any lane count.
//!
//! Only IEEE-exact lane-wise operations are used (`+ − × ÷ √`, comparisons, selects; never a
//! fused multiply-add or a reduction across lanes), so a lane's result does not depend on
//! the instruction set or on the other lanes: the vector and the scalar instances of the
//! same generic code give the same bits.
//!
//! Everything here is `#[inline(always)]`: the generic code must be inlined into the
//! `WithSimd::with_simd` body that [`pulp::Arch::dispatch`] compiles with the chosen
//! instruction set enabled.

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use pulp::Simd;

/// The most lanes of the instruction sets dispatched to: 4 with AVX2 (pulp's `x86-v3`).
/// AVX-512 (pulp's `x86-v4`, 8 lanes) is not dispatched to even when a dependency enables
/// that feature ([`Isa`] caps the choice at AVX2): measured here, it was no faster.
pub(crate) const MAX_LANES: usize = 4;

/// The instruction set the lane code runs on: AVX2 when the CPU has it, else the scalar
/// instance (one lane); on other architectures pulp's own choice. Unlike [`pulp::Arch`],
/// never an instruction set with more than [`MAX_LANES`] lanes, so that enabling pulp's
/// `x86-v4` anywhere in the dependency graph changes neither the build nor the bits.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Isa {
    /// One lane, plain `f64` arithmetic.
    Scalar,
    /// AVX2, four lanes.
    #[cfg(target_arch = "x86_64")]
    V3(pulp::x86::V3),
    /// pulp's detection (NEON: two lanes).
    #[cfg(not(target_arch = "x86_64"))]
    Native(pulp::Arch),
}

impl Isa {
    /// The best instruction set of this CPU, up to AVX2.
    pub(crate) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            pulp::x86::V3::try_new().map_or(Isa::Scalar, Isa::V3)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Isa::Native(pulp::Arch::new())
        }
    }

    /// `op` compiled for this instruction set.
    #[inline(always)]
    pub(crate) fn dispatch<Op: pulp::WithSimd>(self, op: Op) -> Op::Output {
        match self {
            Isa::Scalar => pulp::Simd::vectorize(pulp::Scalar::new(), op),
            #[cfg(target_arch = "x86_64")]
            Isa::V3(s) => pulp::Simd::vectorize(s, op),
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Native(a) => a.dispatch(op),
        }
    }
}

/// One `f64` per lane.
#[derive(Clone, Copy)]
pub(crate) struct F<S: Simd> {
    v: S::f64s,
    s: S,
}

/// One condition per lane.
#[derive(Clone, Copy)]
pub(crate) struct M<S: Simd> {
    m: S::m64s,
    s: S,
}

impl<S: Simd> F<S> {
    /// The number of lanes.
    pub(crate) const LANES: usize = S::F64_LANES;

    #[inline(always)]
    pub(crate) fn splat(s: S, x: f64) -> Self {
        F { v: s.splat_f64s(x), s }
    }

    /// The instruction set.
    #[inline(always)]
    pub(crate) fn simd(self) -> S {
        self.s
    }

    /// Lane `j` from `x[j]`.
    #[inline(always)]
    pub(crate) fn load(s: S, x: &[f64; MAX_LANES]) -> Self {
        const { assert!(S::F64_LANES <= MAX_LANES) };
        let (v, _) = S::as_simd_f64s(&x[..S::F64_LANES]);
        F { v: v[0], s }
    }

    /// `x[j]` from lane `j` (the lanes beyond [`F::LANES`] zero).
    #[inline(always)]
    pub(crate) fn store(self) -> [f64; MAX_LANES] {
        let mut x = [0.0; MAX_LANES];
        let (v, _) = S::as_mut_simd_f64s(&mut x[..S::F64_LANES]);
        v[0] = self.v;
        x
    }

    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        F { v: self.s.sqrt_f64s(self.v), s: self.s }
    }

    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        F { v: self.s.abs_f64s(self.v), s: self.s }
    }

    #[inline(always)]
    pub(crate) fn lt(self, o: Self) -> M<S> {
        M { m: self.s.less_than_f64s(self.v, o.v), s: self.s }
    }

    #[inline(always)]
    pub(crate) fn le(self, o: Self) -> M<S> {
        M { m: self.s.less_than_or_equal_f64s(self.v, o.v), s: self.s }
    }

    #[inline(always)]
    pub(crate) fn gt(self, o: Self) -> M<S> {
        o.lt(self)
    }

    #[inline(always)]
    pub(crate) fn ge(self, o: Self) -> M<S> {
        o.le(self)
    }

    /// Where the lane is finite (not NaN, not infinite).
    #[inline(always)]
    pub(crate) fn is_finite(self) -> M<S> {
        self.abs().lt(F::splat(self.s, f64::INFINITY))
    }

    /// The lesser of the two, lane by lane (`self` where either is NaN: the same on every
    /// instruction set, unlike `min` instructions).
    #[inline(always)]
    pub(crate) fn min(self, o: Self) -> Self {
        M::select(o.lt(self), o, self)
    }

    /// The greater of the two (`self` where either is NaN).
    #[inline(always)]
    pub(crate) fn max(self, o: Self) -> Self {
        M::select(o.gt(self), o, self)
    }
}

impl<S: Simd> M<S> {
    #[inline(always)]
    pub(crate) fn splat(s: S, b: bool) -> Self {
        let z = F::splat(s, 0.0);
        if b { z.le(z) } else { z.lt(z) }
    }

    /// The condition `b[j]` in lane `j`.
    #[inline(always)]
    pub(crate) fn from_lanes(s: S, b: [bool; MAX_LANES]) -> Self {
        F::load(s, &b.map(|b| if b { 1.0 } else { 0.0 })).gt(F::splat(s, 0.0))
    }

    /// `a` where the condition holds, `b` elsewhere.
    #[inline(always)]
    pub(crate) fn select(m: Self, a: F<S>, b: F<S>) -> F<S> {
        F { v: m.s.select_f64s(m.m, a.v, b.v), s: m.s }
    }

    /// Whether the condition holds in any lane.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        self.s.first_true_m64s(self.m) < S::F64_LANES
    }

    /// The condition of each lane (`false` beyond [`F::LANES`]).
    #[inline(always)]
    pub(crate) fn lanes(self) -> [bool; MAX_LANES] {
        let x = M::select(self, F::splat(self.s, 1.0), F::splat(self.s, 0.0)).store();
        std::array::from_fn(|j| j < S::F64_LANES && x[j] != 0.0)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:ident) => {
        impl<S: Simd> $tr for F<S> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                F { v: self.s.$op(self.v, o.v), s: self.s }
            }
        }
        impl<S: Simd> $tr<f64> for F<S> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: f64) -> Self {
                F { v: self.s.$op(self.v, self.s.splat_f64s(o)), s: self.s }
            }
        }
    };
}
binop!(Add, add, add_f64s);
binop!(Sub, sub, sub_f64s);
binop!(Mul, mul, mul_f64s);
binop!(Div, div, div_f64s);

impl<S: Simd> Neg for F<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F { v: self.s.neg_f64s(self.v), s: self.s }
    }
}

impl<S: Simd> BitAnd for M<S> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        M { m: self.s.and_m64s(self.m, o.m), s: self.s }
    }
}

impl<S: Simd> BitOr for M<S> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        M { m: self.s.or_m64s(self.m, o.m), s: self.s }
    }
}

impl<S: Simd> Not for M<S> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        M { m: self.s.xor_m64s(self.m, M::splat(self.s, true).m), s: self.s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Check;
    impl pulp::WithSimd for Check {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, s: S) {
            let n = F::<S>::LANES;
            assert!((1..=MAX_LANES).contains(&n));
            let xs = std::array::from_fn(|j| [1.5, -2.0, f64::NAN, -0.0][j]);
            let x = F::load(s, &xs);
            let y = F::splat(s, 1.0);
            let got = (x * 2.0 + y - x / 4.0).store();
            let lt = x.lt(y).lanes();
            let fin = x.is_finite().lanes();
            let mn = x.min(y).store();
            let sel = M::select(!x.ge(y) & x.is_finite() | x.gt(F::splat(s, 6.0)), x.sqrt(), -y).store();
            for j in 0..n {
                let v = xs[j];
                assert_eq!(got[j].to_bits(), (v * 2.0 + 1.0 - v / 4.0).to_bits(), "lane {j}");
                assert_eq!(lt[j], v < 1.0);
                assert_eq!(fin[j], v.is_finite());
                assert_eq!(mn[j].to_bits(), if 1.0 < v { 1.0f64 } else { v }.to_bits());
                // `!(v >= 1)`: true for NaN too
                let below = v.partial_cmp(&1.0).is_none_or(std::cmp::Ordering::is_lt);
                let want = if (below && v.is_finite()) || v > 6.0 { v.sqrt() } else { -1.0 };
                assert_eq!(sel[j].to_bits(), want.to_bits(), "lane {j}");
            }
            assert!(x.gt(y).any() && !x.lt(F::splat(s, -100.0)).any());
            assert_eq!(x.lt(y).any(), n > 1);
            assert!(M::splat(s, true).lanes()[..n].iter().all(|&b| b));
            assert!(!M::splat(s, false).any());
        }
    }

    #[test]
    fn lanes_are_ieee_lane_by_lane_on_every_instruction_set() {
        Isa::detect().dispatch(Check);
        Isa::Scalar.dispatch(Check);
    }
}
