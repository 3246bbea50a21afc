//! Forward-mode automatic differentiation: a value and its gradient with respect to the point.

use super::lane::{Lane, Real};

/// A value with its partial derivatives d/dx, d/dy, d/dz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<R> {
    pub v: R,
    pub d: [R; 3],
}

impl<R: Real> Dual<R> {
    pub fn constant(v: R) -> Dual<R> {
        Dual { v, d: [R::ZERO; 3] }
    }
    /// Coordinate `axis` of the point: its derivative is the unit vector of that axis.
    pub fn variable(v: R, axis: usize) -> Dual<R> {
        let mut d = [R::ZERO; 3];
        d[axis] = R::ONE;
        Dual { v, d }
    }
    fn scale_d(self, s: R) -> [R; 3] {
        self.d.map(|x| x.mul(s))
    }
    fn with(v: R, d: [R; 3]) -> Dual<R> {
        Dual { v, d }
    }
}

fn zip<R: Real>(a: [R; 3], b: [R; 3], f: impl Fn(R, R) -> R) -> [R; 3] {
    [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2])]
}

impl<R: Real> Lane for Dual<R> {
    type Bool = bool;
    fn from_f32(c: f32) -> Self {
        Dual::constant(R::from_f32(c))
    }
    fn truth(b: bool) -> bool {
        b
    }
    fn add(self, o: Self) -> Self {
        Dual::with(self.v.add(o.v), zip(self.d, o.d, R::add))
    }
    fn sub(self, o: Self) -> Self {
        Dual::with(self.v.sub(o.v), zip(self.d, o.d, R::sub))
    }
    fn mul(self, o: Self) -> Self {
        let d = zip(self.scale_d(o.v), o.scale_d(self.v), R::add);
        Dual::with(self.v.mul(o.v), d)
    }
    fn div(self, o: Self) -> Self {
        // (a / b)' = (a' - (a / b) b') / b
        let v = self.v.div(o.v);
        let d = zip(self.d, o.scale_d(v), R::sub).map(|x| x.div(o.v));
        Dual::with(v, d)
    }
    // As the plain lanes choose: the first operand on ties, the other where one is NaN.
    fn min(self, o: Self) -> Self {
        if o.v < self.v || self.v.to_f64().is_nan() {
            o
        } else {
            self
        }
    }
    fn max(self, o: Self) -> Self {
        if o.v > self.v || self.v.to_f64().is_nan() {
            o
        } else {
            self
        }
    }
    fn neg(self) -> Self {
        Dual::with(self.v.neg(), self.d.map(R::neg))
    }
    fn abs(self) -> Self {
        if self.v < R::ZERO { self.neg() } else { self }
    }
    fn sqrt(self) -> Self {
        let v = self.v.sqrt();
        // d sqrt(x) = dx / (2 sqrt(x)); zero where the guard clamps (x <= 0).
        if v > R::ZERO {
            let s = R::from_f64(0.5).div(v);
            Dual::with(v, self.scale_d(s))
        } else {
            Dual::constant(v)
        }
    }
    fn square(self) -> Self {
        Dual::with(self.v.mul(self.v), self.scale_d(self.v.add(self.v)))
    }
    fn sin(self) -> Self {
        let (s, c) = self.v.reduce().sin_cos_reduced();
        Dual::with(s, self.scale_d(c))
    }
    fn cos(self) -> Self {
        let (s, c) = self.v.reduce().sin_cos_reduced();
        Dual::with(c, self.scale_d(s.neg()))
    }
    fn round(self) -> Self {
        Dual::constant(self.v.round())
    }
    fn sign(self) -> Self {
        Dual::constant(self.v.sign())
    }
    fn lt(self, o: Self) -> bool {
        self.v < o.v
    }
    fn select(cond: bool, if_true: Self, if_false: Self) -> Self {
        if cond { if_true } else { if_false }
    }
    const PRUNES: bool = true;
    fn value(self) -> f64 {
        self.v.to_f64()
    }
}
