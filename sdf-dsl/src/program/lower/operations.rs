//! The operations: where each child of a combination or transform is evaluated (on the way
//! down) and how the children's distances, colours and facts combine (on the way up).

use glam::DVec3;

use super::super::analysis::{Aabb, Exactness, ShapeInfo};
use super::super::analysis::{hull_all, intersect_all};
use super::super::expr::{Cx, E};
use super::super::{Id, Inst, Outputs, Program};
use super::{LowerError, LowerErrorKind, Lowered, Lowerer, error, magnitude, magnitudes, range3};
use crate::shape::{Shape, ShapeOp};

impl<'c> Lowerer<'c> {
    /// Where each child of a non-leaf shape is evaluated.
    pub(super) fn child_points(&mut self, s: &Shape, p: Id) -> Result<Vec<Id>, LowerError> {
        let cx = self.cx;
        let op = s.op();
        let n = s.children().len();
        let p = self.e(p);
        let one = |q: E<'c>| -> Result<Vec<Id>, LowerError> {
            if n == 1 {
                Ok(vec![q.id])
            } else {
                Err(Self::malformed(s, "one shape"))
            }
        };
        use ShapeOp::*;
        match op {
            Union | Intersect if n >= 1 => Ok(vec![p.id; n]),
            Subtract
            | Xor
            | SmoothUnion { .. }
            | SmoothIntersect { .. }
            | SmoothSubtract { .. } => {
                if n == 2 {
                    Ok(vec![p.id; 2])
                } else {
                    Err(Self::malformed(s, "two shapes"))
                }
            }
            Translate { v } => {
                let (v, _) = self.arg3(v)?;
                one(p - v)
            }
            Rotate { axis, angle } => {
                let k = self.arg3(axis)?.0;
                let (a, _) = self.arg(angle)?;
                one(rotate_inverse(cx, p, k, a))
            }
            Scale { s: f } => {
                let (f, _) = self.arg(f)?;
                one(p / f)
            }
            Scale3 { v } => {
                let (v, _) = self.arg3(v)?;
                one(p / v)
            }
            Mirror { axis } => {
                let c = [0, 1, 2].map(|i| {
                    if i == axis.index() {
                        p.comp(i).abs()
                    } else {
                        p.comp(i)
                    }
                });
                one(cx.vec3(c[0], c[1], c[2]))
            }
            Repeat { period } => {
                let (c, _) = self.arg3(period)?;
                let q = [0, 1, 2].map(|i| {
                    let (pi, ci) = (p.comp(i), c.comp(i));
                    if ci.as_const() == Some(0.0) {
                        pi
                    } else {
                        pi - ci * (pi / ci).round()
                    }
                });
                one(cx.vec3(q[0], q[1], q[2]))
            }
            RepeatLimited { period, count } => {
                let (c, _) = self.arg3(period)?;
                let (l, _) = self.arg3(count)?;
                if let Some(n) = count.as_const()
                    && n.fract() != glam::Vec3::ZERO
                {
                    return Err(error(
                        LowerErrorKind::OutOfRange,
                        count.span(),
                        format!("the counts of `repeat_limited` must be whole numbers, got {n}"),
                    ));
                }
                // A parameter count is rounded, so that every value of it repeats whole
                // copies on the lattice (a count between whole numbers would cut the outer
                // copy off mid-cell, and the field would jump there).
                let l = l.round();
                let q = [0, 1, 2].map(|i| {
                    let (pi, ci, li) = (p.comp(i), c.comp(i), l.comp(i));
                    if ci.as_const() == Some(0.0) {
                        pi
                    } else {
                        pi - ci * (pi / ci).round().clamp(-li, li)
                    }
                });
                one(cx.vec3(q[0], q[1], q[2]))
            }
            Elongate { v } => {
                let (h, _) = self.arg3(v)?;
                let q = p.abs() - h;
                one(p.sign() * q.max(0.0))
            }
            Round { .. } | Onion { .. } | Displace { .. } | Color { .. } => one(p),
            Twist { k } => {
                let (k, _) = self.arg(k)?;
                let a = k * p.y();
                let (c, sn) = (a.cos(), a.sin());
                one(cx.vec3(c * p.x() - sn * p.z(), p.y(), sn * p.x() + c * p.z()))
            }
            Bend { k } => {
                let (k, _) = self.arg(k)?;
                let a = k * p.x();
                let (c, sn) = (a.cos(), a.sin());
                one(cx.vec3(c * p.x() - sn * p.y(), sn * p.x() + c * p.y(), p.z()))
            }
            _ => Err(Self::malformed(s, "no shapes")),
        }
    }

    /// A chain of subtractions `((a - b1) - b2) ... - bn` (`kids`: `a`, then each `bi`),
    /// lowered as `-union(-a, b1, ..., bn)`: the same maximum of `a` and every `-bi`, bit for
    /// bit (negation is exact), and the same colour (the first operand to reach it: the chain
    /// takes `bi`'s where `-bi` exceeds all before it, the union the earliest nearest), but as
    /// a union that evaluators prune. `-a` is a member without a bound, evaluated first, so
    /// that every `bi` whose bound lies above `-a` is skipped (outside a drilled slab, all of
    /// them). Where `a` may hold a group of its own (one that a member's cut would swallow),
    /// it stays outside: `a - union(b1, ..., bn)`.
    pub(super) fn subtract_all(&mut self, p: Id, kids: &[Lowered]) -> Lowered {
        let cx = self.cx;
        let a = &kids[0];
        let inside = (a.info.primitives as usize) < super::groups::MIN_MEMBERS;
        let mut members = kids[usize::from(!inside)..].to_vec();
        if inside {
            let unbounded = ShapeInfo {
                aabb: None,
                ..a.info.clone()
            };
            members[0] = Lowered {
                dist: (-cx.e(a.dist)).id,
                color: a.color,
                info: unbounded,
            };
        }
        let (mut dist, mut color) = (cx.e(members[0].dist), cx.e(members[0].color));
        for m in &members[1..] {
            let (d, c) = (cx.e(m.dist), cx.e(m.color));
            color = cx.select(d.lt(dist), c, color);
            dist = dist.min(d);
        }
        let union = Lowered {
            dist: dist.id,
            color: color.id,
            // Read by nothing: a group's bounds are its members'.
            info: a.info.clone(),
        };
        self.groups.union(p, &members, &union);
        let infos: Vec<ShapeInfo> = kids.iter().map(|k| k.info.clone()).collect();
        let mut info = ShapeInfo::combine(&infos, Exactness::Bound, a.info.aabb);
        info.growth = a.info.growth;
        let (dist, color) = match inside {
            true => (-dist, color),
            false => {
                let nb = -dist;
                let color = cx.select(cx.e(a.dist).lt(nb), color, cx.e(a.color));
                (cx.e(a.dist).max(nb), color)
            }
        };
        Lowered {
            dist: dist.id,
            color: color.id,
            info,
        }
    }

    /// Combines the lowered children of a non-leaf shape.
    pub(super) fn combine(
        &mut self,
        s: &Shape,
        p: Id,
        kids: &[Lowered],
    ) -> Result<Lowered, LowerError> {
        let cx = self.cx;
        let op = s.op();
        let p = self.e(p);
        let infos: Vec<ShapeInfo> = kids.iter().map(|k| k.info.clone()).collect();
        let boxes = || infos.iter().map(|i| i.aabb);
        let d = |i: usize| cx.e(kids[i].dist);
        let c = |i: usize| cx.e(kids[i].color);
        let lowered = |dist: E<'c>, color: E<'c>, info: ShapeInfo| Lowered {
            dist: dist.id,
            color: color.id,
            info,
        };
        use ShapeOp::*;
        let child = kids.first().map(|k| k.info.clone());
        let unary = |dist: E<'c>, info: ShapeInfo| lowered(dist, c(0), info);
        Ok(match op {
            Union | Intersect => {
                let union = matches!(op, Union);
                let (mut dist, mut color) = (d(0), c(0));
                for i in 1..kids.len() {
                    // The nearer (union) or farther (intersection) operand gives its colour;
                    // ties keep the earlier one.
                    let take = if union { d(i).lt(dist) } else { dist.lt(d(i)) };
                    color = cx.select(take, c(i), color);
                    dist = if union {
                        dist.min(d(i))
                    } else {
                        dist.max(d(i))
                    };
                }
                let aabb = if union {
                    hull_all(boxes())
                } else {
                    intersect_all(boxes())
                };
                let mut info = ShapeInfo::combine(&infos, Exactness::Bound, aabb);
                if !union {
                    info.growth /= (kids.len() as f64).sqrt();
                }
                let out = lowered(dist, color, info);
                if union {
                    self.groups.union(p.id, kids, &out);
                }
                out
            }
            Subtract => {
                let nb = -d(1);
                let color = cx.select(d(0).lt(nb), c(1), c(0));
                let mut info = ShapeInfo::combine(&infos, Exactness::Bound, infos[0].aabb);
                info.growth = infos[0].growth;
                lowered(d(0).max(nb), color, info)
            }
            Xor => {
                let near = d(1).lt(d(0));
                let dist = d(0).min(d(1)).max(-(d(0).max(d(1))));
                let info = ShapeInfo::combine(&infos, Exactness::Bound, hull_all(boxes()));
                lowered(dist, cx.select(near, c(1), c(0)), info)
            }
            SmoothUnion { k } | SmoothIntersect { k } | SmoothSubtract { k } => {
                let (k, kv) = self.arg(k)?;
                let (a, b) = (d(0), d(1));
                // The smooth union reads at most k/4 below the union; the smooth intersection
                // and subtraction read no lower than their sharp forms.
                let mut info = ShapeInfo::combine(&infos, Exactness::Bound, None);
                let (dist, color) = match op {
                    SmoothUnion { .. } => {
                        info.aabb = hull_all(boxes());
                        info.aabb = info.offset_box(kv.hi / 4.0);
                        let (dist, color) = smooth_min(cx, k, a, b, c(0), c(1));
                        if let Some(k) = k.as_const() {
                            let out = lowered(dist, color, info.clone());
                            self.groups.smooth_link(p.id, k, kids, &out);
                        }
                        (dist, color)
                    }
                    SmoothIntersect { .. } => {
                        info.aabb = intersect_all(boxes());
                        info.growth /= 2f64.sqrt();
                        let (dist, color) = smooth_min(cx, k, -a, -b, c(0), c(1));
                        (-dist, color)
                    }
                    _ => {
                        (info.aabb, info.growth) = (infos[0].aabb, infos[0].growth);
                        let (dist, color) = smooth_min(cx, k, -a, b, c(0), c(1));
                        (-dist, color)
                    }
                };
                lowered(dist, color, info)
            }
            Translate { v } => {
                // The box moves by every offset the parameters allow: a Minkowski sum.
                let off = range3(v);
                let mut info = child.expect("one child");
                info.aabb = info.aabb.map(|b| {
                    if b.is_empty() {
                        b
                    } else {
                        Aabb::new(b.min + off.min, b.max + off.max)
                    }
                });
                for i in 0..3 {
                    info.symmetric[i] &= off.min[i] == 0.0 && off.max[i] == 0.0;
                }
                unary(d(0), info)
            }
            Rotate { axis, angle } => {
                let mut info = child.expect("one child");
                let unit = [DVec3::X, DVec3::Y, DVec3::Z];
                match (axis.as_const(), angle.as_const()) {
                    (Some(k), Some(a)) => {
                        let k = k.as_dvec3().normalize();
                        let rot = glam::DQuat::from_axis_angle(k, a as f64);
                        info.aabb = info.aabb.map(|b| b.map_corners(|q| rot * q));
                        info.symmetric =
                            [0, 1, 2].map(|i| info.symmetric[i] && (k == unit[i] || a == 0.0));
                    }
                    (k, _) => {
                        // Some rotation of a range: the box holds the ball through the
                        // farthest corner, which holds every rotation about the origin.
                        info.aabb = info.aabb.map(|b| {
                            if b.is_empty() {
                                return b;
                            }
                            let r = b.corners().iter().map(|c| c.length()).fold(0.0, f64::max);
                            Aabb::symmetric(DVec3::splat(r))
                        });
                        let k = k.map(|k| k.as_dvec3().normalize());
                        info.symmetric = [0, 1, 2].map(|i| info.symmetric[i] && k == Some(unit[i]));
                    }
                }
                unary(d(0), info)
            }
            Scale { s: f } => {
                let (f, fv) = self.arg(f)?;
                let mut info = child.expect("one child");
                // Every coordinate of a corner scales monotonically: the two ends bound it.
                info.aabb = info.aabb.map(|b| {
                    b.map_corners(|q| q * fv.lo)
                        .hull(b.map_corners(|q| q * fv.hi))
                });
                unary(d(0) * f, info)
            }
            Scale3 { v } => {
                let (f, fv) = self.arg3(v)?;
                let mut info = child.expect("one child");
                info.aabb = info.aabb.map(|b| {
                    b.map_corners(|q| q * fv.min)
                        .hull(b.map_corners(|q| q * fv.max))
                });
                info.growth *= fv.min.min_element() / fv.max.max_element();
                info.exactness = info.exactness.max(Exactness::Bound);
                unary(d(0) * f.min_comp(), info.settle())
            }
            Mirror { axis } => {
                let i = axis.index();
                let mut info = child.expect("one child");
                let inside = info.aabb.is_some_and(|b| b.min[i] >= 0.0);
                if !inside {
                    info.exactness = info.exactness.max(Exactness::Bound);
                }
                info.aabb = info.aabb.map(|b| {
                    if b.is_empty() || b.max[i] <= 0.0 {
                        return Aabb::EMPTY;
                    }
                    let mut b = b;
                    b.min[i] = -b.max[i];
                    b
                });
                info.symmetric[i] = true;
                unary(d(0), info.settle())
            }
            Repeat { period } | RepeatLimited { period, .. } => {
                let c = range3(period);
                let mut info = child.expect("one child");
                // The shape must fit the smallest cell the period can give.
                let fits = (0..3).all(|i| {
                    (c.min[i] == 0.0 && c.max[i] == 0.0)
                        || (info.symmetric[i]
                            && c.min[i] > 0.0
                            && info.aabb.is_some_and(|b| {
                                b.is_empty()
                                    || (b.max[i] <= c.min[i] / 2.0 && b.min[i] >= -c.min[i] / 2.0)
                            }))
                });
                if !fits {
                    info.exactness = Exactness::NotBound;
                    info.lipschitz = f64::INFINITY;
                }
                info.aabb = match op {
                    RepeatLimited { count, .. } => {
                        // The count is rounded (half to even): at most its end plus a half.
                        let copies = (magnitudes(range3(count)) + 0.5).floor();
                        let reach = magnitudes(c) * copies;
                        info.aabb.map(|b| Aabb::new(b.min - reach, b.max + reach))
                    }
                    _ if c.min == DVec3::ZERO && c.max == DVec3::ZERO => info.aabb,
                    _ => None,
                };
                unary(d(0), info)
            }
            Elongate { v } => {
                let (h, hv) = self.arg3(v)?;
                let q = p.abs() - h;
                let mut info = child.expect("one child");
                let hv = hv.max;
                // Outside the grown box the added term min(max_i(|p_i| - h_i), 0) is 0 where
                // the child's box holds the origin; elsewhere it reads down to -min(h).
                let holds_origin = info.aabb.is_some_and(|b| b.contains(DVec3::ZERO));
                info.aabb = info.aabb.map(|b| Aabb::new(b.min - hv, b.max + hv));
                if !holds_origin {
                    info.aabb = info.offset_box(hv.min_element());
                }
                let symmetric = (0..3).all(|i| hv[i] == 0.0 || info.symmetric[i]);
                if !symmetric {
                    info.exactness = info.exactness.max(Exactness::Bound);
                }
                info.lipschitz = info.lipschitz.max(1.0);
                unary(d(0) + q.max_comp().min(0.0), info.settle())
            }
            Round { r } => {
                let (r, rv) = self.arg(r)?;
                let mut info = child.expect("one child");
                info.aabb = info.offset_box(rv.hi);
                unary(d(0) - r, info)
            }
            Onion { t } => {
                let (t, tv) = self.arg(t)?;
                let mut info = child.expect("one child");
                info.aabb = info.offset_box(tv.hi);
                unary(d(0).abs() - t, info)
            }
            Twist { k } | Bend { k } => {
                // The factor grows with |k|: the largest rate the range allows bounds it.
                let kv = magnitude(k.range());
                let twist = matches!(op, Twist { .. });
                let mut info = child.expect("one child");
                let Some(b) = info.aabb else {
                    return Err(error(
                        LowerErrorKind::Unbounded,
                        s.span(),
                        format!(
                            "`{}` needs a bounded shape (its Lipschitz bound grows with the radius), but this one is unbounded",
                            op.name()
                        ),
                    ));
                };
                // Twist turns around Y; bend turns in the XY plane (around Z).
                let axis = if twist { 1 } else { 2 };
                let r = b.radius_around(axis);
                info.lipschitz *= if twist {
                    ShapeInfo::twist_factor(kv, r)
                } else {
                    ShapeInfo::bend_factor(kv, r)
                };
                info.aabb = Some(if b.is_empty() {
                    b
                } else if twist {
                    Aabb::new(DVec3::new(-r, b.min.y, -r), DVec3::new(r, b.max.y, r))
                } else {
                    Aabb::new(DVec3::new(-r, -r, b.min.z), DVec3::new(r, r, b.max.z))
                });
                info.symmetric = [false, false, !twist && info.symmetric[2]];
                if kv != 0.0 {
                    info.exactness = info.exactness.max(Exactness::Bound);
                }
                unary(d(0), info.settle())
            }
            Displace { amp, freq } => {
                let (a, av) = self.arg(amp)?;
                let (f, fv) = self.arg(freq)?;
                let g = a * (f * p.x()).sin() * (f * p.y()).sin() * (f * p.z()).sin();
                let mut info = child.expect("one child");
                let (av, fv) = (magnitude(av), magnitude(fv));
                info.aabb = info.offset_box(av);
                info.lipschitz += av * fv;
                if av * fv != 0.0 {
                    info.exactness = info.exactness.max(Exactness::Bound);
                    info.symmetric = [false; 3];
                }
                unary(d(0) + g, info.settle())
            }
            Color { rgb } => {
                let (color, cv) = self.arg3(rgb)?;
                if cv.max.max_element() > 1.0 {
                    let message = if rgb.as_const().is_some() {
                        format!("colour components must be in 0..1, got {}", cv.max)
                    } else {
                        format!(
                            "colour components must be in 0..1 for every value of their parameters, but reach {}",
                            cv.max.max_element()
                        )
                    };
                    return Err(error(LowerErrorKind::OutOfRange, rgb.span(), message));
                }
                lowered(d(0), color, child.expect("one child"))
            }
            _ => return Err(Self::malformed(s, "no shapes")),
        })
    }
}

/// The quadratic polynomial smooth minimum and the matching blend of colours.
/// One link of a chain of smooth unions of radius `k`, as lowering writes it: parameters 0
/// and 1 are the running and the new operand's distance, 2 to 4 and 5 to 7 their colours; the
/// outputs are the link's distance and colour (see [`Combine::SmoothUnion`]).
///
/// [`Combine::SmoothUnion`]: crate::program::group::Combine::SmoothUnion
pub(super) fn smooth_link(k: f32) -> Program {
    let cx = Cx::new();
    let input = |n: u32| cx.push(Inst::Param(n));
    let (a, b) = (input(0), input(1));
    let ca = cx.vec3(input(2), input(3), input(4));
    let cb = cx.vec3(input(5), input(6), input(7));
    let (d, c) = smooth_min(&cx, cx.c(k), a, b, ca, cb);
    let (distance, color) = (d.id, c.id);
    let builder = cx.builder.into_inner();
    Program {
        insts: builder.insts,
        types: builder.types,
        params: Vec::new(),
        outputs: Outputs { distance, color },
        shapes: vec![(
            distance,
            ShapeInfo::primitive(Exactness::Bound, None, [false; 3]),
        )],
        groups: Vec::new(),
    }
}

fn smooth_min<'c>(
    cx: &'c Cx,
    k: E<'c>,
    a: E<'c>,
    b: E<'c>,
    ca: E<'c>,
    cb: E<'c>,
) -> (E<'c>, E<'c>) {
    let h = (k - (a - b).abs()).max(0.0) / k;
    let d = a.min(b) - h * h * k * 0.25;
    let m = (0.5 + 0.5 * (a - b) / k).clamp(0.0, 1.0);
    // A weight of exactly 0 or 1 gives one colour exactly, whatever the other (a pruned fold
    // that skips a member, or restarts at one, is the chain bit for bit), and two colours
    // the same give that colour.
    (d, cx.select(m.lt(1.0), ca + (cb - ca) * m, cb))
}

/// `p` rotated by `-angle` around `axis` (Rodrigues' formula), i.e. where a shape rotated by
/// `angle` is evaluated. Rotations about a coordinate axis take the short 2D form.
fn rotate_inverse<'c>(cx: &'c Cx, p: E<'c>, axis: E<'c>, angle: E<'c>) -> E<'c> {
    let k = axis / axis.length();
    let (c, s) = (angle.cos(), angle.sin());
    let lanes = [0, 1, 2].map(|i| k.comp(i).as_const());
    for (i, unit) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        .iter()
        .enumerate()
    {
        if lanes == unit.map(Some) {
            let (u, v) = ((i + 1) % 3, (i + 2) % 3);
            let (pu, pv) = (p.comp(u), p.comp(v));
            let mut out = [p.x(), p.y(), p.z()];
            out[u] = c * pu + s * pv;
            out[v] = c * pv - s * pu;
            return cx.vec3(out[0], out[1], out[2]);
        }
    }
    let cross = cx.vec3(
        k.y() * p.z() - k.z() * p.y(),
        k.z() * p.x() - k.x() * p.z(),
        k.x() * p.y() - k.y() * p.x(),
    );
    p * c - cross * s + k * (k.dot(p) * (1.0 - c))
}
