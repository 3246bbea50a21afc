//! What the compiler knows about each shape node: how exact its distance is, a Lipschitz
//! bound, an axis-aligned bounding box, and its mirror symmetries.
//!
//! The facts are computed bottom-up during lowering from the rules below. An argument that
//! reads runtime parameters is taken as the interval of every value it can have with each
//! parameter anywhere in its declared range (`Num::range`, outward-rounded interval
//! arithmetic), and each rule uses the end of that interval that makes it weakest: the largest
//! radius for a box, the largest |k| for a twist, the smallest period for a repetition's
//! cell. So every fact holds for every parameter value the Program accepts, and values
//! outside the ranges are refused where they enter (`Program::check_param_values`). Each rule
//! says why it holds.
//!
//! **Exactness.** `Exact` is the Euclidean distance to the surface; `Bound` never exceeds it
//! in magnitude (safe for sphere tracing); `NotBound` may. A field whose zero set is the
//! surface and whose Lipschitz constant is at most 1 is a bound (for a surface point q nearest
//! to p, |f(p)| = |f(p) - f(q)| <= |p - q|), so every rule ends with: L > 1 means `NotBound`.
//!
//! **Lipschitz bounds** (|f(a) - f(b)| <= L |a - b|):
//! - exact primitives, and the bound primitives used here (the triangular prism is a max of
//!   planes, the ellipsoid is `(|p / r| - 1) min(r)` whose gradient is at most 1): L = 1;
//!   `empty()` is constant: L = 0.
//! - min, max, negation and `abs` are 1-Lipschitz in each argument: union, intersection,
//!   subtraction, xor and onion keep max(L_a, L_b).
//! - the quadratic smooth minimum has partial derivatives w and 1 - w with w in [0, 1], so its
//!   gradient is a convex combination of the operands': max(L_a, L_b).
//! - translations and rotations are isometries; `scale(s)` evaluates `s d(p / s)`: L stays.
//! - `scale3(v)` evaluates `min(v) d(p / v)`: the map p -> p / v has norm 1 / min(v), so L stays.
//! - mirroring (`p.x = |p.x|`) and repetition (`p - c round(p / c)`) are 1-Lipschitz maps
//!   where continuous; repetition is continuous only if the shape is mirror-symmetric on each
//!   repeated axis and fits its cell (then it is exact as well); otherwise there is no bound.
//! - elongation evaluates d(sign(p) max(|p| - h, 0)) + min(max_i(|p_i| - h_i), 0), continuous
//!   and piecewise max(L, 1)-Lipschitz.
//! - twist by k: q(p) is a rotation by k y composed with a shear of size s = k r at radius r
//!   (dq/dy has the extra term k r along the tangent). The largest singular value of the 2x2
//!   block [[1, s], [0, 1]] is (s + sqrt(s^2 + 4)) / 2, so with R the bounding radius of the
//!   shape around Y and s = |k| R, L = L_child (s + sqrt(s^2 + 4)) / 2, valid inside the
//!   bounding cylinder r <= R (outside it the shear grows without bound).
//! - bend by k: the angle k x depends on a coordinate that is itself rotated, so this is not
//!   a pure shear. With R(θ) the rotation, R(θ)^-1 J = [[1 - k y, 0], [k x, 1]] in the XY
//!   plane = I + k [(-y, x), 0]: its norm is at most 1 + |k| r, attained at x = 0,
//!   y = -r sign(k). With R the bounding radius in the XY plane, L = L_child (1 + |k| R),
//!   valid inside that cylinder.
//! - displacement adds g = a sin(fx) sin(fy) sin(fz), whose gradient norm is at most |a f|
//!   (the sum of squared partials is multilinear in sin^2 and peaks at 1 on a vertex of the
//!   cube): L = L_child + |a f|.
//!
//! **Boxes and growth.** Outside its box a field is at least `growth` times the distance to
//! the box: G = 1 for an exact field (the surface lies in the box). A lemma used twice: for a
//! point p outside a box B grown by e on every side (B_e), dist(p, B) >= dist(p, B_e) + e
//! (the offsets from B are those from B_e plus e on every axis where p is beyond B_e, and one
//! such axis exists). Hence:
//! - offsets `round(r)`, `onion(t)`, `displace(a, ..)` and the smooth union's k/4 lower the
//!   field by at most e (r, t, |a|, k/4): it stays positive outside the box grown by e / G,
//!   with the same G, by the lemma. (Growing by e alone, as if every child were exact, fails
//!   around a bound child: a `scale3`d sphere grows slowly.)
//! - the ellipsoid `(|p / r| - 1) min(r)`: with u = p / r, |u| - 1 >= |(|u| - 1)+| (the lemma
//!   with B the unit cube, e = 1) and dist(p, box) <= max(r) |(|u| - 1)+|: G = min(r) / max(r).
//!   The triangular prism is a max of unit-normal planes; its worst corner (two faces at 120°
//!   and an end cap) gives 0.447: G = 0.4.
//! - `scale3(v)`: dist(p / v, B) >= dist(p, vB) / max(v): G times min(v) / max(v).
//! - union, xor and smooth union take the least G over the hull; an intersection of n boxes
//!   is within sqrt(n) max_k dist(p, B_k) of p (its per-axis offsets are the largest of the
//!   boxes'), so G / sqrt(n); a subtraction keeps its first operand's G.
//! - isometries, uniform scale, mirroring, repetition, elongation, twist and bend move the
//!   box with the space: G stays.

use glam::DVec3;

/// How the distance value relates to the true Euclidean distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Exactness {
    Exact,
    Bound,
    NotBound,
}

/// An axis-aligned box; `min > max` on some axis means empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn new(min: DVec3, max: DVec3) -> Aabb {
        Aabb { min, max }
    }
    /// The box [-h, h].
    pub fn symmetric(h: DVec3) -> Aabb {
        Aabb::new(-h, h)
    }
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
    pub fn hull(self, o: Aabb) -> Aabb {
        if self.is_empty() {
            return o;
        }
        if o.is_empty() {
            return self;
        }
        Aabb::new(self.min.min(o.min), self.max.max(o.max))
    }
    pub fn intersect(self, o: Aabb) -> Aabb {
        let b = Aabb::new(self.min.max(o.min), self.max.min(o.max));
        if b.is_empty() { Aabb::EMPTY } else { b }
    }
    pub fn expand(self, r: f64) -> Aabb {
        if self.is_empty() {
            return self;
        }
        Aabb::new(self.min - r, self.max + r)
    }
    pub fn corners(&self) -> [DVec3; 8] {
        let (a, b) = (self.min, self.max);
        [0, 1, 2, 3, 4, 5, 6, 7].map(|i| {
            DVec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            )
        })
    }
    /// The box of the image of this box under `f`, taken through its corners (exact for
    /// linear maps).
    pub fn map_corners(&self, f: impl Fn(DVec3) -> DVec3) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let c = self.corners().map(f);
        let mut b = Aabb::new(c[0], c[0]);
        for p in &c[1..] {
            b = Aabb::new(b.min.min(*p), b.max.max(*p));
        }
        b
    }
    /// The largest distance of the box from the axis `axis` (0 = X, 1 = Y, 2 = Z).
    pub fn radius_around(&self, axis: usize) -> f64 {
        self.corners()
            .iter()
            .map(|c| {
                let mut c = *c;
                c[axis] = 0.0;
                c.length()
            })
            .fold(0.0, f64::max)
    }
}

/// The facts about one shape node.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeInfo {
    pub exactness: Exactness,
    /// A Lipschitz bound of the distance; `f64::INFINITY` where none is known (a repetition of
    /// a shape that does not fit its cell is discontinuous). For twist and bend it holds inside
    /// the bounding cylinder only.
    pub lipschitz: f64,
    /// A box outside which the distance is positive; `None` if the shape is unbounded.
    pub aabb: Option<Aabb>,
    /// Whether the field is mirror-symmetric across the plane x = 0 (y = 0, z = 0).
    pub symmetric: [bool; 3],
    /// Outside `aabb`, the field is at least `growth` times the distance to it: 1 for an exact
    /// field, less for some bounds (see the module notes).
    pub growth: f64,
    /// The primitives the shape evaluates (its leaves in the shape tree).
    pub primitives: u32,
}

impl ShapeInfo {
    pub(crate) fn primitive(
        exactness: Exactness,
        aabb: Option<Aabb>,
        symmetric: [bool; 3],
    ) -> Self {
        ShapeInfo {
            exactness,
            lipschitz: 1.0,
            aabb,
            symmetric,
            growth: 1.0,
            primitives: 1,
        }
    }

    /// The box grown by `by` on every side for a field lowered by at most `by`: by `by` over
    /// the growth (unbounded where the growth is not known).
    pub(crate) fn offset_box(&self, by: f64) -> Option<Aabb> {
        match self.aabb {
            Some(b) if by == 0.0 || b.is_empty() => Some(b),
            Some(b) if self.growth > 0.0 => Some(b.expand(by / self.growth)),
            _ => None,
        }
    }

    /// Applies the closing rule: a Lipschitz constant above 1 means not a bound.
    pub(crate) fn settle(mut self) -> ShapeInfo {
        if self.lipschitz > 1.0 + 1e-12 {
            self.exactness = Exactness::NotBound;
        } else if self.exactness == Exactness::NotBound && self.lipschitz <= 1.0 {
            self.exactness = Exactness::Bound;
        }
        self
    }

    /// The info of a combination of `children` whose distance is at least as far from exact
    /// as `exactness`.
    pub(crate) fn combine(
        children: &[ShapeInfo],
        exactness: Exactness,
        aabb: Option<Aabb>,
    ) -> Self {
        let worst = children
            .iter()
            .map(|c| c.exactness)
            .max()
            .unwrap_or(Exactness::Exact);
        ShapeInfo {
            exactness: worst.max(exactness),
            lipschitz: children.iter().map(|c| c.lipschitz).fold(0.0, f64::max),
            aabb,
            symmetric: [0, 1, 2].map(|i| children.iter().all(|c| c.symmetric[i])),
            growth: children.iter().map(|c| c.growth).fold(1.0, f64::min),
            primitives: children.iter().map(|c| c.primitives).sum(),
        }
        .settle()
    }

    /// The Lipschitz factor of a twist of rate `k` within radius `r`: the norm of a shear of
    /// size s = |k| r.
    pub fn twist_factor(k: f64, r: f64) -> f64 {
        let s = (k * r).abs();
        (s + (s * s + 4.0).sqrt()) / 2.0
    }

    /// The Lipschitz factor of a bend of rate `k` within radius `r`.
    pub fn bend_factor(k: f64, r: f64) -> f64 {
        1.0 + (k * r).abs()
    }
}

/// Hull of boxes; unbounded if any is.
pub(crate) fn hull_all(boxes: impl IntoIterator<Item = Option<Aabb>>) -> Option<Aabb> {
    let mut acc = Aabb::EMPTY;
    for b in boxes {
        acc = acc.hull(b?);
    }
    Some(acc)
}

/// Intersection of boxes; unbounded only if all are.
pub(crate) fn intersect_all(boxes: impl IntoIterator<Item = Option<Aabb>>) -> Option<Aabb> {
    boxes.into_iter().flatten().reduce(Aabb::intersect)
}
