//! Interval arithmetic in f64 with outward rounding: every result contains the value of the
//! operation at every point of its operands' intervals.
//!
//! Used for bounds, pruning and certified root finding. Each operation widens its result by
//! one ULP on each side (`next_down`/`next_up`), which covers the rounding of the endpoint
//! computations; NaN endpoints (from `inf - inf`, `0 * inf`) become infinite.

use std::f64::consts::{FRAC_PI_2, TAU};

use super::lane::Lane;

/// A closed interval [lo, hi] of reals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// The truth of a comparison of intervals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriBool {
    True,
    False,
    Maybe,
}

impl Interval {
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    pub fn new(lo: f64, hi: f64) -> Interval {
        Interval { lo, hi }
    }
    pub fn point(v: f64) -> Interval {
        Interval { lo: v, hi: v }
    }
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }
    pub fn hull(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }
    /// Widens outward by one ULP a side and clears NaN endpoints.
    fn out(lo: f64, hi: f64) -> Interval {
        let lo = if lo.is_nan() {
            f64::NEG_INFINITY
        } else {
            lo.next_down()
        };
        let hi = if hi.is_nan() {
            f64::INFINITY
        } else {
            hi.next_up()
        };
        Interval { lo, hi }
    }
    /// Does the interval contain `base + k * period` for some integer k?
    fn hits(&self, base: f64, period: f64) -> bool {
        let k = ((self.lo - base) / period).ceil();
        base + k * period <= self.hi
    }
    fn sin_impl(self, phase: f64) -> Interval {
        // sin(x + phase); cos is sin shifted by pi/2.
        let (lo, hi) = (self.lo + phase, self.hi + phase);
        if (hi - lo).is_nan() || hi - lo >= TAU {
            return Interval::new(-1.0, 1.0);
        }
        let x = Interval::new(lo, hi);
        let (a, b) = (lo.sin(), hi.sin());
        let mut r_lo = a.min(b);
        let mut r_hi = a.max(b);
        if x.hits(FRAC_PI_2, TAU) {
            r_hi = 1.0;
        }
        if x.hits(-FRAC_PI_2, TAU) {
            r_lo = -1.0;
        }
        // libm's sin is within an ULP or so; the phase shift adds rounding: pad generously.
        let pad = 4.0 * f64::EPSILON * (1.0 + lo.abs().max(hi.abs()));
        Interval::new((r_lo - pad).max(-1.0), (r_hi + pad).min(1.0))
    }
}

impl Lane for Interval {
    type Bool = TriBool;
    fn from_f32(c: f32) -> Interval {
        Interval::point(c as f64)
    }
    fn truth(b: bool) -> TriBool {
        if b { TriBool::True } else { TriBool::False }
    }
    fn add(self, o: Interval) -> Interval {
        Interval::out(self.lo + o.lo, self.hi + o.hi)
    }
    fn sub(self, o: Interval) -> Interval {
        Interval::out(self.lo - o.hi, self.hi - o.lo)
    }
    fn mul(self, o: Interval) -> Interval {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        if p.iter().any(|v| v.is_nan()) {
            return Interval::ENTIRE;
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::out(lo, hi)
    }
    fn div(self, o: Interval) -> Interval {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Interval::ENTIRE;
        }
        self.mul(Interval::out(1.0 / o.hi, 1.0 / o.lo))
    }
    fn min(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.min(o.hi))
    }
    fn max(self, o: Interval) -> Interval {
        Interval::new(self.lo.max(o.lo), self.hi.max(o.hi))
    }
    fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }
    fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Interval::new(0.0, (-self.lo).max(self.hi))
        }
    }
    fn sqrt(self) -> Interval {
        let lo = self.lo.max(0.0).sqrt();
        let hi = self.hi.max(0.0).sqrt();
        Interval::out(lo, hi).max(Interval::point(0.0))
    }
    fn square(self) -> Interval {
        let a = self.abs();
        Interval::out(a.lo * a.lo, a.hi * a.hi).max(Interval::point(0.0))
    }
    fn sin(self) -> Interval {
        // Range reduction only changes the argument by a multiple of TAU (up to the rounding
        // of the reduction, which the GPU tolerance accounts for): the real sine is periodic.
        self.sin_impl(0.0)
    }
    fn cos(self) -> Interval {
        self.sin_impl(FRAC_PI_2).hull_if_wide(self)
    }
    fn round(self) -> Interval {
        Interval::new(self.lo.round_ties_even(), self.hi.round_ties_even())
    }
    fn sign(self) -> Interval {
        Interval::new(Lane::sign(self.lo), Lane::sign(self.hi))
    }
    fn lt(self, o: Interval) -> TriBool {
        if self.hi < o.lo {
            TriBool::True
        } else if self.lo >= o.hi {
            TriBool::False
        } else {
            TriBool::Maybe
        }
    }
    fn select(cond: TriBool, if_true: Interval, if_false: Interval) -> Interval {
        match cond {
            TriBool::True => if_true,
            TriBool::False => if_false,
            TriBool::Maybe => if_true.hull(if_false),
        }
    }
}

impl Interval {
    /// cos via a shifted sine loses a little precision at huge arguments; fall back to [-1, 1]
    /// where the shift itself is inexact.
    fn hull_if_wide(self, arg: Interval) -> Interval {
        if arg.lo.abs().max(arg.hi.abs()) > 1e15 {
            Interval::new(-1.0, 1.0)
        } else {
            self
        }
    }
}
