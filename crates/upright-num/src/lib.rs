//! The scalar type that every numeric crate of upright is generic over.
//!
//! `upright-num` owns one trait, [`Real`], and its implementations for `f64` (simulation,
//! analysis) and `f32` (microcontrollers with a single-precision FPU). It is deliberately smaller
//! than `num_traits::Float`: only what fuzzy inference, estimation, control and the plant need,
//! so that a fixed-point type can implement it later without pretending to have NaNs or
//! infinities. It is `no_std`, allocation-free and depends on nothing but `libm` (for the
//! transcendental functions `core` lacks); it must never depend on another upright crate.
//!
//! With the cargo feature `fixed` it also offers [`Fixed64`], signed Q16.48 fixed point in an
//! `i64`, for microcontrollers without an FPU (the firmware's Cortex-M3 build); its module
//! documentation says what is exact, what saturates and what goes through `f64`.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "fixed")]
mod fixed;
#[cfg(feature = "fixed")]
pub use fixed::Fixed64;

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number as the control code sees it.
///
/// Conversions from `f64` exist so that parameters can be written once, in SI units, and
/// converted to the working precision at construction time (never inside a hot loop).
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
    + 'static
{
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// One half.
    const HALF: Self;
    /// Two.
    const TWO: Self;
    /// The largest finite value; used as a "no bound" sentinel where an infinity would not exist.
    const MAX: Self;

    /// Converts from `f64`, rounding to the nearest representable value.
    fn from_f64(x: f64) -> Self;
    /// Converts to `f64` exactly (for logging and analysis).
    fn to_f64(self) -> f64;
    /// Converts from `f32` (a sensor reading), rounding to the nearest representable value.
    /// The default goes through `f64`; types that can do better (no software double precision
    /// on a microcontroller) override it.
    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        Self::from_f64(f64::from(x))
    }
    /// Converts to `f32` (an actuator command), rounding to nearest; see [`Real::from_f32`].
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self.to_f64() as f32
    }
    /// Absolute value.
    fn abs(self) -> Self;
    /// Square root (of a non-negative number).
    fn sqrt(self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// `self` raised to the power `n` (`self ≥ 0` is the only case the crates use; `0⁰ = 1`,
    /// `0` to a negative power is `+∞` where the type has one). The default goes through `f64`
    /// and `libm::pow`; `f32` and `f64` call `libm` directly.
    #[inline(always)]
    fn powf(self, n: Self) -> Self {
        Self::from_f64(libm::pow(self.to_f64(), n.to_f64()))
    }
    /// Sine (radians).
    fn sin(self) -> Self;
    /// Cosine (radians).
    fn cos(self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Sine and cosine together (one argument reduction instead of two).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Hyperbolic sine.
    fn sinh(self) -> Self;
    /// Hyperbolic cosine.
    fn cosh(self) -> Self;
    /// `false` for NaN and the infinities.
    fn is_finite(self) -> bool;

    /// The smaller of two values: `other` if `other < self`, else `self` — so a NaN `other` is
    /// ignored and a NaN `self` is kept. (One `minsd`; callers put the trusted value first.)
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// The larger of two values: `other` if `other > self`, else `self` (NaN `other` ignored).
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
    /// Restricts `self` to `[lo, hi]` (`lo <= hi` is the caller's promise); NaN maps to `lo`.
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        let x = if self > lo { self } else { lo };
        if x < hi {
            x
        } else {
            hi
        }
    }
    /// `self * a + b`; a single rounding where the hardware fuses it is not promised.
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
}

macro_rules! impl_real {
    ($t:ty, $sqrt:path, $exp:path, $sin:path, $cos:path, $sincos:path, $atan2:path, $sinh:path, $cosh:path, $pow:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const HALF: Self = 0.5;
            const TWO: Self = 2.0;
            const MAX: Self = <$t>::MAX;

            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn from_f32(x: f32) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline(always)]
            fn sin(self) -> Self {
                $sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                $sincos(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline(always)]
            fn sinh(self) -> Self {
                $sinh(self)
            }
            #[inline(always)]
            fn cosh(self) -> Self {
                $cosh(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn powf(self, n: Self) -> Self {
                $pow(self, n)
            }
        }
    };
}

impl_real!(
    f64,
    libm::sqrt,
    libm::exp,
    libm::sin,
    libm::cos,
    libm::sincos,
    libm::atan2,
    libm::sinh,
    libm::cosh,
    libm::pow
);
impl_real!(
    f32,
    libm::sqrtf,
    libm::expf,
    f32_trig::sin,
    f32_trig::cos,
    f32_trig::sin_cos,
    f32_trig::atan2,
    libm::sinhf,
    libm::coshf,
    libm::powf
);

/// `f32`'s sine, cosine and arctangent: [`single`]'s on a chip whose FPU is single precision
/// (the hard-float ABI), libm's everywhere else — on a chip with no FPU at all both are software
/// and cost about the same, and libm's measured less stack there (736 bytes against 1,288 in
/// the ride's step on the Cortex-M3); a host has double precision in hardware.
#[cfg(all(target_os = "none", target_abi = "eabihf"))]
use single as f32_trig;
#[cfg(not(all(target_os = "none", target_abi = "eabihf")))]
mod f32_trig {
    pub use libm::atan2f as atan2;
    pub use libm::cosf as cos;
    pub use libm::sincosf as sin_cos;
    pub use libm::sinf as sin;
}

/// Sine, cosine and arctangent in single precision *computed in single precision*: Cephes'
/// `sinf`/`cosf` (a three-part Cody–Waite reduction by π/4, degree-7 and degree-8
/// polynomials) and `atanf` (reduction to |t| ≤ tan π/8, a degree-9 odd polynomial), as Moshier
/// published them. libm's `f32` functions are musl's, which compute in `f64` for correct
/// rounding: on a chip whose FPU is single precision (the Cortex-M4F) every one of those
/// operations is a software library call, and one `cosf` costs about a thousand instructions —
/// a third of the control step's budget. These cost a few dozen and stay within 2 ulp of the
/// correctly rounded result over the ranges the firmware uses (tested against `f64`); inputs
/// they were not written for (beyond ±8192 rad, non-finite, a zero `x` in `atan2`) go to libm.
#[cfg_attr(not(all(target_os = "none", target_abi = "eabihf")), allow(dead_code))]
mod single {
    const FOPI: f32 = 1.273_239_5; // 4/π
    const DP1: f32 = 0.785_156_25;
    const DP2: f32 = 2.418_756_5e-4;
    const DP3: f32 = 3.774_895e-8;
    const FRAC_PI_2: f32 = core::f32::consts::FRAC_PI_2;
    const FRAC_PI_4: f32 = core::f32::consts::FRAC_PI_4;
    const PI: f32 = core::f32::consts::PI;

    // Out of line: inlined into a large caller on a chip without an FPU, its dozen live
    // temporaries spill into the caller's frame (measured: 440 more bytes of stack in the
    // ride's step on the Cortex-M3).
    #[inline(never)]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        if x.is_nan() || x.abs() > 8192.0 {
            return libm::sincosf(x);
        }
        let ax = x.abs();
        // The octant, rounded up to even: x = j·π/4 + r, |r| ≤ π/4, j = 2q.
        #[allow(clippy::as_conversions, clippy::cast_possible_truncation)]
        let mut j = (ax * FOPI) as i32;
        j += j & 1;
        #[allow(clippy::as_conversions, clippy::cast_precision_loss)]
        let y = j as f32;
        let r = ((ax - y * DP1) - y * DP2) - y * DP3;
        let z = r * r;
        let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
        let c =
            ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
        let (sin_ax, cos_ax) = match (j >> 1) & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        };
        (if x < 0.0 { -sin_ax } else { sin_ax }, cos_ax)
    }

    #[inline]
    pub fn sin(x: f32) -> f32 {
        sin_cos(x).0
    }

    #[inline]
    pub fn cos(x: f32) -> f32 {
        sin_cos(x).1
    }

    #[inline]
    fn atan(x: f32) -> f32 {
        let ax = x.abs();
        let (y0, t) = if ax > 2.414_213_6 {
            (FRAC_PI_2, -1.0 / ax)
        } else if ax > 0.414_213_57 {
            (FRAC_PI_4, (ax - 1.0) / (ax + 1.0))
        } else {
            (0.0, ax)
        };
        let z = t * t;
        let a = (((8.053_744_5e-2 * z - 1.387_768_5e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1)
            * z
            * t
            + t
            + y0;
        if x < 0.0 {
            -a
        } else {
            a
        }
    }

    #[inline(never)]
    pub fn atan2(y: f32, x: f32) -> f32 {
        if !(x.is_finite() && y.is_finite()) || x == 0.0 {
            return libm::atan2f(y, x);
        }
        let a = atan(y / x);
        if x > 0.0 {
            a
        } else if y.is_sign_negative() {
            a - PI
        } else {
            a + PI
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{single, Real};

    #[test]
    fn min_max_ignore_a_nan_other_and_clamp_maps_nan_low() {
        assert_eq!(Real::min(2.0f64, f64::NAN), 2.0);
        assert!(Real::min(f64::NAN, 2.0).is_nan());
        assert_eq!(Real::max(2.0f64, f64::NAN), 2.0);
        assert_eq!(Real::min(3.0f64, 2.0), 2.0);
        assert_eq!(Real::max(3.0f32, 2.0), 3.0);
        assert_eq!(f64::NAN.clamp_to(-1.0, 1.0), -1.0);
        assert_eq!(5.0f32.clamp_to(-1.0, 1.0), 1.0);
    }

    /// The single-precision functions against `f64`'s, over a sweep (every angle a chair
    /// reaches and far beyond, ±66 rad; ratios across every quadrant and octant boundary):
    /// within 2 ulp of the exact value (near a zero of the sine or cosine, within 2 ulp of 1/2:
    /// the reduction's absolute error), and libm's answers at the edges.
    #[test]
    fn single_precision_functions_are_within_two_ulp() {
        let ulp = |v: f64| f64::from(f32::EPSILON) * v.abs().max(0.5);
        for k in -200_000..=200_000 {
            let x = k as f32 * 3.3e-4;
            let xd = f64::from(x);
            let (s, c) = single::sin_cos(x);
            for (got, want) in [(s, xd.sin()), (c, xd.cos())] {
                let e = (f64::from(got) - want).abs();
                assert!(e <= 2.0 * ulp(want), "x = {x}: {got} vs {want}");
            }
            assert_eq!((single::sin(x), single::cos(x)), (s, c));
        }
        for i in -300..=300 {
            for j in -300..=300 {
                let (y, x) = (i as f32 * 0.037, j as f32 * 0.041);
                let got = single::atan2(y, x);
                let want = f64::from(y).atan2(f64::from(x));
                let e = (f64::from(got) - want).abs();
                let bound = 2.0 * f64::from(f32::EPSILON) * want.abs();
                assert!(e <= bound.max(1e-12), "atan2({y}, {x}) = {got}, not {want}");
            }
        }
        assert!(Real::sin_cos(f32::NAN).0.is_nan());
        assert!(Real::atan2(1.0f32, f32::NAN).is_nan());
        assert_eq!(Real::atan2(0.0f32, 0.0), 0.0);
        assert_eq!(Real::atan2(1.0f32, 0.0), core::f32::consts::FRAC_PI_2);
        assert_eq!(Real::atan2(0.0f32, -1.0), core::f32::consts::PI);
        assert!(
            (Real::atan2(f32::INFINITY, f32::INFINITY) - core::f32::consts::FRAC_PI_4).abs() < 1e-7
        );
        assert_eq!(Real::sin_cos(1.0e6f32), libm::sincosf(1.0e6));
    }

    #[test]
    fn transcendental_functions_match_std() {
        for &x in &[-3.0f64, -0.5, 0.0, 0.25, 2.0] {
            assert!((Real::exp(x) - x.exp()).abs() < 1e-15 * x.exp().max(1.0));
            assert!((Real::sin(x) - x.sin()).abs() < 1e-15);
            assert!((Real::cosh(x) - x.cosh()).abs() < 1e-14 * x.cosh());
            assert!((Real::atan2(x, 0.7) - x.atan2(0.7)).abs() < 1e-15);
            let (s, c) = Real::sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15);
        }
    }
}
