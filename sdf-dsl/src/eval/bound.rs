//! Error bounds of f32 evaluation, propagated through the Program instruction by instruction.
//!
//! [`Bounded`] evaluates in f64 and carries, next to each value, a bound on how far an f32
//! evaluation of the same instruction sequence can be from it: every input error is
//! propagated through the operation (so cancellation near a surface widens the bound where it
//! happens, instead of one fixed relative tolerance), and every operation adds its own
//! rounding, as the [`Accuracy`] profile allows. Comparisons whose operands are within their
//! errors of each other are "uncertain"; a `select` on one is charged the distance between its
//! branches.
//!
//! Two profiles: [`CpuF32`] (IEEE-754 f32 as Rust computes it: correctly rounded arithmetic,
//! libm's sine) and [`WgslF32`] (what the WGSL spec allows a GPU: division to 2.5 ULP,
//! `inverseSqrt` to 2 ULP with `sqrt` inherited from `1 / inverseSqrt`, `sin`/`cos` to 2^-11
//! absolute on [-π, π], `a * b + c` possibly fused, subnormals possibly flushed to zero).

use std::marker::PhantomData;

use super::lane::Lane;

/// How accurate each operation of an f32 implementation is, in ULPs (1 ULP = 2^-23 |x|).
pub trait Accuracy: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// `+ - *` (0.5: correctly rounded).
    const ARITH_ULP: f64;
    const DIV_ULP: f64;
    const SQRT_ULP: f64;
    /// Absolute error of `sin` and `cos` on [-π, π].
    const SIN_ABS: f64;
    /// Whether results that would be subnormal may be flushed to zero.
    const FLUSH: bool;
}

/// f32 arithmetic on the CPU (IEEE-754, as Rust computes it).
#[derive(Clone, Copy, Debug)]
pub struct CpuF32;
impl Accuracy for CpuF32 {
    const ARITH_ULP: f64 = 0.5;
    const DIV_ULP: f64 = 0.5;
    const SQRT_ULP: f64 = 0.5;
    // libm's sinf/cosf are within 1 ULP of a result of magnitude at most 1.
    const SIN_ABS: f64 = 1.2e-7;
    const FLUSH: bool = false;
}

/// The accuracy the WGSL specification guarantees (section "Floating Point Accuracy").
#[derive(Clone, Copy, Debug)]
pub struct WgslF32;
impl Accuracy for WgslF32 {
    // A fused a * b + c skips the product's rounding; the bound below charges each operation
    // its full rounding, which covers both the fused and the unfused result.
    const ARITH_ULP: f64 = 0.5;
    const DIV_ULP: f64 = 2.5;
    // sqrt inherits from 1.0 / inverseSqrt(x): 2 ULP, then a division of 2.5 ULP.
    const SQRT_ULP: f64 = 4.5;
    const SIN_ABS: f64 = 1.0 / 2048.0;
    const FLUSH: bool = true;
}

const ULP: f64 = 1.0 / 8_388_608.0; // 2^-23
const SMALLEST_NORMAL: f64 = 1.175_494_350_822_287_5e-38;
const SMALLEST_SUBNORMAL: f64 = 1.401_298_464_324_817e-45;

/// A value (computed in f64) and a bound on the error of an f32 evaluation of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounded<A> {
    pub v: f64,
    pub e: f64,
    _accuracy: PhantomData<A>,
}

/// A comparison and whether the f32 evaluation may decide it the other way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaybeBool {
    pub value: bool,
    pub uncertain: bool,
}

impl<A: Accuracy> Bounded<A> {
    pub fn new(v: f64, e: f64) -> Self {
        Bounded {
            v,
            e,
            _accuracy: PhantomData,
        }
    }
    /// The rounding of a result whose magnitude may be up to `magnitude`.
    fn round(magnitude: f64, ulps: f64) -> f64 {
        let floor = if A::FLUSH {
            SMALLEST_NORMAL
        } else {
            SMALLEST_SUBNORMAL
        };
        ulps * ULP * magnitude + floor
    }
    fn result(v: f64, propagated: f64, ulps: f64) -> Self {
        let e = propagated + Self::round(v.abs() + propagated, ulps);
        Bounded::new(v, if e.is_nan() { f64::INFINITY } else { e })
    }
    fn reduced_sin(self, f: fn(f64) -> f64) -> Self {
        // The f32 reduction x - TAU_f32 round(x / TAU_f32) differs from the exact one by the
        // error of TAU_f32 (2^-24 relative, times the number of turns) and three roundings:
        // about 4 u |x|. sin and cos are 1-Lipschitz.
        let reduction = 4.0 * 0.5 * ULP * (self.v.abs() + self.e);
        let v = f(self.v);
        Bounded::new(
            v,
            self.e + reduction + A::SIN_ABS + Self::round(1.0, A::ARITH_ULP),
        )
    }
}

impl<A: Accuracy> Lane for Bounded<A> {
    type Bool = MaybeBool;
    fn from_f32(c: f32) -> Self {
        Bounded::new(c as f64, 0.0)
    }
    fn truth(b: bool) -> MaybeBool {
        MaybeBool {
            value: b,
            uncertain: false,
        }
    }
    fn add(self, o: Self) -> Self {
        Self::result(self.v + o.v, self.e + o.e, A::ARITH_ULP)
    }
    fn sub(self, o: Self) -> Self {
        Self::result(self.v - o.v, self.e + o.e, A::ARITH_ULP)
    }
    fn mul(self, o: Self) -> Self {
        let p = self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e;
        Self::result(self.v * o.v, p, A::ARITH_ULP)
    }
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        let room = o.v.abs() - o.e;
        let p = if room > 0.0 {
            (self.e + q.abs() * o.e) / room
        } else {
            f64::INFINITY
        };
        Self::result(q, p, A::DIV_ULP)
    }
    fn min(self, o: Self) -> Self {
        Bounded::new(self.v.min(o.v), self.e.max(o.e))
    }
    fn max(self, o: Self) -> Self {
        Bounded::new(self.v.max(o.v), self.e.max(o.e))
    }
    fn neg(self) -> Self {
        Bounded::new(-self.v, self.e)
    }
    fn abs(self) -> Self {
        Bounded::new(self.v.abs(), self.e)
    }
    fn sqrt(self) -> Self {
        let x = self.v.max(0.0);
        let v = x.sqrt();
        // |sqrt(x + d) - sqrt(x)| <= min(sqrt|d|, |d| / (sqrt(x) + sqrt(x - |d|))).
        let below = (x - self.e).max(0.0).sqrt();
        let p = self.e.sqrt().min(self.e / (v + below));
        let p = if p.is_nan() { 0.0 } else { p };
        Self::result(v, p, A::SQRT_ULP)
    }
    fn square(self) -> Self {
        let p = self.e * (2.0 * self.v.abs() + self.e);
        Self::result(self.v * self.v, p, A::ARITH_ULP)
    }
    fn sin(self) -> Self {
        self.reduced_sin(f64::sin)
    }
    fn cos(self) -> Self {
        self.reduced_sin(f64::cos)
    }
    fn round(self) -> Self {
        let v = self.v.round_ties_even();
        // Rounding jumps by 1 at half-integers: charged only if one lies within the error.
        let nearest_half = (self.v - 0.5).round_ties_even() + 0.5;
        let crosses = (self.v - nearest_half).abs() <= self.e;
        Bounded::new(v, if crosses { self.e + 1.0 } else { 0.0 })
    }
    fn sign(self) -> Self {
        let v = Lane::sign(self.v);
        Bounded::new(v, if self.v.abs() <= self.e { 2.0 } else { 0.0 })
    }
    fn lt(self, o: Self) -> MaybeBool {
        MaybeBool {
            value: self.v < o.v,
            uncertain: (self.v - o.v).abs() <= self.e + o.e,
        }
    }
    fn select(c: MaybeBool, if_true: Self, if_false: Self) -> Self {
        let chosen = if c.value { if_true } else { if_false };
        if c.uncertain {
            let e = if_true.e.max(if_false.e) + (if_true.v - if_false.v).abs();
            Bounded::new(chosen.v, e)
        } else {
            chosen
        }
    }
    const PRUNES: bool = true;
    fn value(self) -> f64 {
        self.v
    }
    fn error(self) -> f64 {
        self.e
    }
    fn with_error_of(self, other: Self) -> Self {
        Bounded::new(self.v, self.e.max(other.e))
    }
}
