//! The scalar types the evaluators run on, and the semantics of every operation.
//!
//! One generic interpreter (`super::apply`) runs the Program over any [`Lane`]: f32 and f64
//! numbers, forward-mode [`Dual`](super::Dual) numbers and [`Interval`](super::Interval)s.
//! Where WGSL and Rust differ, the lanes follow WGSL: `round` ties to even, `sign(0) = 0`,
//! `select(false_value, true_value, condition)`, and the guarded square root of the Program.

/// A number type the Program can be evaluated on.
pub trait Lane: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// What a comparison yields (a bool, or "maybe" for intervals).
    type Bool: Copy + Send + Sync + std::fmt::Debug;

    fn from_f32(c: f32) -> Self;
    fn truth(b: bool) -> Self::Bool;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn neg(self) -> Self;
    fn abs(self) -> Self;
    /// `sqrt(max(x, 0))`.
    fn sqrt(self) -> Self;
    /// `x * x` (tighter than `mul` for intervals).
    fn square(self) -> Self;
    /// Sine after range reduction `x - TAU * round(x / TAU)`.
    fn sin(self) -> Self;
    /// Cosine after the same range reduction.
    fn cos(self) -> Self;
    /// Round half to even.
    fn round(self) -> Self;
    /// -1, 0 or 1.
    fn sign(self) -> Self;
    fn lt(self, o: Self) -> Self::Bool;
    fn select(cond: Self::Bool, if_true: Self, if_false: Self) -> Self;

    /// Whether a group's union may be pruned on this lane by comparing [`value`](Lane::value)s:
    /// f32, f64 and dual numbers, which hold one number, and error bounds, which hold one
    /// number and how far f32 may be from it ([`error`](Lane::error)); not intervals, which
    /// evaluate every member.
    const PRUNES: bool = false;
    /// The number, exactly, for a lane that [`PRUNES`](Lane::PRUNES).
    fn value(self) -> f64 {
        f64::NAN
    }
    /// How far the evaluation this lane stands for may be from [`value`](Lane::value): zero
    /// for a lane that is that evaluation.
    fn error(self) -> f64 {
        0.0
    }
    /// `self` with an error that covers `other`'s too: where a union skipped members, its
    /// value is the nearest member's and its error the largest of those it evaluated (the
    /// error of a minimum is at most the largest of its arguments').
    fn with_error_of(self, _other: Self) -> Self {
        self
    }
}

/// The plain floating-point types (f32 and f64), on which [`Dual`](super::Dual) is built.
pub trait Real: Lane<Bool = bool> + PartialOrd {
    const ZERO: Self;
    const ONE: Self;
    fn to_f64(self) -> f64;
    fn from_f64(v: f64) -> Self;
    /// Sine and cosine of an argument already range-reduced.
    fn sin_cos_reduced(self) -> (Self, Self);
    /// The range-reduced argument.
    fn reduce(self) -> Self;
}

macro_rules! real_lane {
    ($t:ident, $tau:expr) => {
        impl Lane for $t {
            type Bool = bool;
            #[inline]
            fn from_f32(c: f32) -> $t {
                c as $t
            }
            #[inline]
            fn truth(b: bool) -> bool {
                b
            }
            #[inline]
            fn add(self, o: $t) -> $t {
                self + o
            }
            #[inline]
            fn sub(self, o: $t) -> $t {
                self - o
            }
            #[inline]
            fn mul(self, o: $t) -> $t {
                self * o
            }
            #[inline]
            fn div(self, o: $t) -> $t {
                self / o
            }
            // The first operand on ties, zeros of either sign included (as the dual
            // numbers and the WGSL gradient choose), and the other where one is NaN.
            #[inline]
            fn min(self, o: $t) -> $t {
                if o < self || self.is_nan() { o } else { self }
            }
            #[inline]
            fn max(self, o: $t) -> $t {
                if o > self || self.is_nan() { o } else { self }
            }
            #[inline]
            fn neg(self) -> $t {
                -self
            }
            #[inline]
            fn abs(self) -> $t {
                $t::abs(self)
            }
            #[inline]
            fn sqrt(self) -> $t {
                $t::max(self, 0.0).sqrt()
            }
            #[inline]
            fn square(self) -> $t {
                self * self
            }
            #[inline]
            fn sin(self) -> $t {
                self.reduce().sin()
            }
            #[inline]
            fn cos(self) -> $t {
                self.reduce().cos()
            }
            #[inline]
            fn round(self) -> $t {
                self.round_ties_even()
            }
            #[inline]
            fn sign(self) -> $t {
                if self > 0.0 {
                    1.0
                } else if self < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            #[inline]
            fn lt(self, o: $t) -> bool {
                self < o
            }
            #[inline]
            fn select(cond: bool, if_true: $t, if_false: $t) -> $t {
                if cond { if_true } else { if_false }
            }
            const PRUNES: bool = true;
            #[inline]
            fn value(self) -> f64 {
                self as f64
            }
        }

        impl Real for $t {
            const ZERO: $t = 0.0;
            const ONE: $t = 1.0;
            fn to_f64(self) -> f64 {
                self as f64
            }
            fn from_f64(v: f64) -> $t {
                v as $t
            }
            #[inline]
            fn sin_cos_reduced(self) -> ($t, $t) {
                self.sin_cos()
            }
            /// `x - TAU * round(x * (1 / TAU))`, written exactly so in the generated WGSL.
            #[inline]
            fn reduce(self) -> $t {
                self - $tau * (self * (1.0 / $tau)).round_ties_even()
            }
        }
    };
}

real_lane!(f32, std::f32::consts::TAU);
real_lane!(f64, std::f64::consts::TAU);

#[cfg(test)]
mod tests {
    use super::Lane;

    /// The first operand on ties, zeros of either sign included; the other where one is NaN.
    #[test]
    fn min_and_max_return_the_first_operand_on_ties() {
        let bits = |v: f32| v.to_bits();
        assert_eq!(bits(Lane::min(-0.0f32, 0.0)), bits(-0.0));
        assert_eq!(bits(Lane::min(0.0f32, -0.0)), bits(0.0));
        assert_eq!(bits(Lane::max(-0.0f32, 0.0)), bits(-0.0));
        assert_eq!(bits(Lane::max(0.0f32, -0.0)), bits(0.0));
        assert_eq!(Lane::min(2.0f64, 1.0), 1.0);
        assert_eq!(Lane::max(2.0f64, 1.0), 2.0);
        assert_eq!(Lane::min(f32::NAN, 1.0), 1.0);
        assert_eq!(Lane::max(1.0f32, f32::NAN), 1.0);
    }
}
