//! Lowering: a [`Shape`] tree becomes a [`Program`].
//!
//! The walk is iterative (an explicit task stack), so a union chain or a chain of transforms
//! 100,000 levels deep lowers without touching the call stack. Domain operations map the
//! evaluation point on the way down; combinations and distance corrections apply on the way
//! up. Arguments are checked as they are lowered, and every error carries the span of the
//! text (or Rust call) that caused it.

use rustc_hash::FxHashMap as HashMap;
use std::f64::consts::FRAC_PI_2;

use glam::DVec3;

use super::analysis::{Aabb, Exactness, ShapeInfo, hull_all, intersect_all};
use super::builder::FoldError;
use super::expr::{Cx, E};
use super::{Id, Inst, Outputs, Param, Program};
use crate::eval::Interval;
use crate::num::{Num, NumOp, ParamRange, V2, V3};
use crate::shape::{Shape, ShapeOp};
use crate::span::Span;

/// The distance reported by `empty()`: large, finite (WGSL has no infinity), and far beyond
/// any marching range.
pub const EMPTY_DISTANCE: f32 = 1.0e10;

/// Why a scene could not be lowered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{span}: {message}")]
pub struct LowerError {
    pub kind: LowerErrorKind,
    pub message: String,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LowerErrorKind {
    /// A constant is, or folds to, NaN or an infinity.
    NonFinite,
    /// An argument is out of its allowed range (a negative radius, a zero normal, ...).
    OutOfRange,
    /// An operation that needs a bounded shape (twist, bend) got an unbounded one.
    Unbounded,
    /// A parameter is declared twice with different defaults, or has a bad name.
    Param,
    /// The shape tree itself is malformed (a combination with the wrong number of children).
    Malformed,
}

fn error(kind: LowerErrorKind, span: Span, message: impl Into<String>) -> LowerError {
    LowerError {
        kind,
        message: message.into(),
        span,
    }
}

/// Lowers a shape to a Program: folded, shared, and with only what its outputs use.
pub fn lower(shape: &Shape) -> Result<Program, LowerError> {
    let cx = Cx::new();
    let mut l = Lowerer {
        cx: &cx,
        nums: HashMap::default(),
        params: HashMap::default(),
        memo: HashMap::default(),
        infos: Vec::new(),
    };
    let root = l.shape(shape)?;
    let infos = std::mem::take(&mut l.infos);
    let builder = cx.builder.into_inner();
    let program = Program {
        insts: builder.insts,
        types: builder.types,
        params: builder.params,
        outputs: Outputs {
            distance: root.dist,
            color: root.color,
        },
        shapes: {
            let mut s = infos;
            s.push((root.dist, root.info));
            s
        },
    };
    let (program, _) = program.slice(&[root.dist, root.color]);
    Ok(program)
}

#[derive(Clone)]
struct Lowered {
    dist: Id,
    color: Id,
    info: ShapeInfo,
}

enum Task<'s> {
    Enter(&'s Shape, Id),
    Exit(&'s Shape, Id),
}

/// How an argument is constrained.
#[derive(Clone, Copy, PartialEq)]
enum Rule {
    Any,
    Positive,
    NonNegative,
}

struct Lowerer<'c> {
    cx: &'c Cx,
    nums: HashMap<usize, Id>,
    params: HashMap<String, (u32, f32, ParamRange)>,
    memo: HashMap<(usize, Id), Lowered>,
    infos: Vec<(Id, ShapeInfo)>,
}

impl<'c> Lowerer<'c> {
    fn e(&self, id: Id) -> E<'c> {
        self.cx.e(id)
    }

    /// Turns a recorded fold error into a spanned error.
    fn check(&self, span: Span) -> Result<(), LowerError> {
        match self.cx.error.borrow_mut().take() {
            None => Ok(()),
            Some(FoldError::NonFinite(what)) => Err(error(
                LowerErrorKind::NonFinite,
                span,
                format!("this {what} gives a value that is not finite (NaN or infinity)"),
            )),
            Some(FoldError::Type(msg)) => Err(error(LowerErrorKind::Malformed, span, msg)),
        }
    }

    /// Lowers a number (iteratively: parameter arithmetic can be deep).
    fn num(&mut self, n: &Num) -> Result<E<'c>, LowerError> {
        // Most numbers are constants: no tree to walk.
        if let Some(c) = n.as_const()
            && c.is_finite()
        {
            return Ok(self.cx.c(c));
        }
        let mut stack = vec![(n, false)];
        while let Some((m, ready)) = stack.pop() {
            if self.nums.contains_key(&m.key()) {
                continue;
            }
            let node = m.node();
            if !ready && !node.args.is_empty() {
                stack.push((m, true));
                stack.extend(node.args.iter().rev().map(|a| (a, false)));
                continue;
            }
            let args: Vec<E<'c>> = node
                .args
                .iter()
                .map(|a| self.e(self.nums[&a.key()]))
                .collect();
            let a = |i: usize| args[i];
            let e = match &node.op {
                NumOp::Const(c) => {
                    if !c.is_finite() {
                        return Err(error(
                            LowerErrorKind::NonFinite,
                            node.span,
                            format!("this number is not finite ({c})"),
                        ));
                    }
                    self.cx.c(*c)
                }
                NumOp::Param {
                    name,
                    default,
                    range,
                } => self.param(name, *default, *range, node.span)?,
                NumOp::Neg => -a(0),
                NumOp::Add => a(0) + a(1),
                NumOp::Sub => a(0) - a(1),
                NumOp::Mul => a(0) * a(1),
                NumOp::Div => a(0) / a(1),
                NumOp::Sqrt => a(0).sqrt(),
                NumOp::Sin => a(0).sin(),
                NumOp::Cos => a(0).cos(),
                NumOp::Abs => a(0).abs(),
                NumOp::Min => a(0).min(a(1)),
                NumOp::Max => a(0).max(a(1)),
            };
            self.check(node.span)?;
            self.nums.insert(m.key(), e.id);
        }
        Ok(self.e(self.nums[&n.key()]))
    }

    fn param(
        &mut self,
        name: &str,
        default: f32,
        range: ParamRange,
        span: Span,
    ) -> Result<E<'c>, LowerError> {
        if !is_identifier(name) {
            return Err(error(
                LowerErrorKind::Param,
                span,
                format!("parameter name `{name}` is not an identifier (letters, digits, `_`)"),
            ));
        }
        if !default.is_finite() {
            return Err(error(
                LowerErrorKind::NonFinite,
                span,
                format!("the default of parameter `{name}` is not finite ({default})"),
            ));
        }
        if !range.is_valid() {
            return Err(error(
                LowerErrorKind::Param,
                span,
                format!(
                    "the range of parameter `{name}` must have finite ends, the first no larger than the second, got {range}"
                ),
            ));
        }
        if !range.contains(default) {
            return Err(error(
                LowerErrorKind::Param,
                span,
                format!(
                    "the default of parameter `{name}` ({default}) is outside its range {range}"
                ),
            ));
        }
        let index = match self.params.get(name) {
            Some(&(index, d, r)) if d == default && r == range => index,
            Some(&(_, d, r)) => {
                return Err(error(
                    LowerErrorKind::Param,
                    span,
                    format!(
                        "parameter `{name}` is declared twice: with default {d} and range {r}, and with default {default} and range {range}"
                    ),
                ));
            }
            None => {
                let mut b = self.cx.builder.borrow_mut();
                let index = b.params.len() as u32;
                b.params.push(Param {
                    name: name.to_string(),
                    default,
                    range,
                });
                drop(b);
                self.params
                    .insert(name.to_string(), (index, default, range));
                index
            }
        };
        Ok(self.cx.push(Inst::Param(index)))
    }

    /// Lowers an argument and checks it against `rule` for every value of the parameters it
    /// reads (their ranges), returning the interval of values it can take: the analyses use
    /// that interval, so what they prove holds wherever the parameters may be set.
    fn arg(
        &mut self,
        n: &Num,
        rule: Rule,
        what: &str,
        op: &ShapeOp,
    ) -> Result<(E<'c>, Interval), LowerError> {
        let e = self.num(n)?;
        let v = n.range();
        let bad = match rule {
            Rule::Any => None,
            Rule::Positive if v.lo.is_nan() || v.lo <= 0.0 => Some("positive"),
            Rule::NonNegative if v.lo.is_nan() || v.lo < 0.0 => Some("zero or positive"),
            _ => None,
        };
        if let Some(must) = bad {
            let message = format!("the {what} of `{}` must be {must}", op.name());
            return Err(out_of_range(n, message, v.lo));
        }
        Ok((e, v))
    }

    fn arg2(
        &mut self,
        v: &V2,
        rule: Rule,
        what: &str,
        op: &ShapeOp,
    ) -> Result<(E<'c>, [Interval; 2]), LowerError> {
        let (x, vx) = self.arg(&v.x, rule, what, op)?;
        let (y, vy) = self.arg(&v.y, rule, what, op)?;
        Ok((self.cx.vec2(x, y), [vx, vy]))
    }

    /// A vector argument and the box of values it can take.
    fn arg3(
        &mut self,
        v: &V3,
        rule: Rule,
        what: &str,
        op: &ShapeOp,
    ) -> Result<(E<'c>, Aabb), LowerError> {
        let (x, vx) = self.arg(&v.x, rule, what, op)?;
        let (y, vy) = self.arg(&v.y, rule, what, op)?;
        let (z, vz) = self.arg(&v.z, rule, what, op)?;
        let range = Aabb::new(
            DVec3::new(vx.lo, vy.lo, vz.lo),
            DVec3::new(vx.hi, vy.hi, vz.hi),
        );
        Ok((self.cx.vec3(x, y, z), range))
    }

    /// A vector argument that must not be zero (a rotation axis, a plane normal) for any
    /// value of its parameters.
    fn direction(&mut self, v: &V3, what: &str, op: &ShapeOp) -> Result<E<'c>, LowerError> {
        let (e, range) = self.arg3(v, Rule::Any, what, op)?;
        if range.contains(DVec3::ZERO) {
            let message = if v.as_const().is_some() {
                format!("the {what} of `{}` is zero", op.name())
            } else {
                format!(
                    "the {what} of `{}` can be zero for some values of its parameters in their ranges",
                    op.name()
                )
            };
            return Err(error(LowerErrorKind::OutOfRange, v.span(), message));
        }
        Ok(e)
    }

    fn white(&self) -> Id {
        self.cx.vec3c([1.0; 3]).id
    }

    fn shape(&mut self, root: &Shape) -> Result<Lowered, LowerError> {
        let point = self.cx.push(Inst::Point).id;
        let mut tasks = vec![Task::Enter(root, point)];
        let mut values: Vec<Lowered> = Vec::new();
        while let Some(task) = tasks.pop() {
            match task {
                Task::Enter(s, p) => {
                    if s.is_shared()
                        && let Some(done) = self.memo.get(&(s.key(), p))
                    {
                        values.push(done.clone());
                        continue;
                    }
                    if s.children().is_empty() {
                        let l = self.leaf(s, p)?;
                        self.check(s.span())?;
                        self.finish(s, p, l, &mut values);
                        continue;
                    }
                    let points = self.child_points(s, p)?;
                    self.check(s.span())?;
                    tasks.push(Task::Exit(s, p));
                    for (child, q) in s.children().iter().zip(points).rev() {
                        tasks.push(Task::Enter(child, q));
                    }
                }
                Task::Exit(s, p) => {
                    let first = values.len() - s.children().len();
                    let l = self.combine(s, p, &values[first..])?;
                    values.truncate(first);
                    self.check(s.span())?;
                    self.finish(s, p, l, &mut values);
                }
            }
        }
        Ok(values.pop().expect("the root shape leaves one value"))
    }

    fn finish(&mut self, s: &Shape, p: Id, l: Lowered, values: &mut Vec<Lowered>) {
        self.infos.push((l.dist, l.info.clone()));
        // Only a subtree reachable twice can be met again.
        if s.is_shared() {
            self.memo.insert((s.key(), p), l.clone());
        }
        values.push(l);
    }

    fn malformed(s: &Shape, expected: &str) -> LowerError {
        error(
            LowerErrorKind::Malformed,
            s.span(),
            format!(
                "`{}` takes {expected}, got {}",
                s.op().name(),
                s.children().len()
            ),
        )
    }

    /// Where each child of a non-leaf shape is evaluated.
    fn child_points(&mut self, s: &Shape, p: Id) -> Result<Vec<Id>, LowerError> {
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
                let (v, _) = self.arg3(v, Rule::Any, "offset", op)?;
                one(p - v)
            }
            Rotate { axis, angle } => {
                let k = self.direction(axis, "axis", op)?;
                let (a, _) = self.arg(angle, Rule::Any, "angle", op)?;
                one(rotate_inverse(cx, p, k, a))
            }
            Scale { s: f } => {
                let (f, _) = self.arg(f, Rule::Positive, "factor", op)?;
                one(p / f)
            }
            Scale3 { v } => {
                let (v, _) = self.arg3(v, Rule::Positive, "factors", op)?;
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
                let (c, _) = self.arg3(period, Rule::NonNegative, "period", op)?;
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
                let (c, _) = self.arg3(period, Rule::NonNegative, "period", op)?;
                let (l, _) = self.arg3(count, Rule::NonNegative, "count", op)?;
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
                let (h, _) = self.arg3(v, Rule::NonNegative, "extent", op)?;
                let q = p.abs() - h;
                one(p.sign() * q.max(0.0))
            }
            Round { .. } | Onion { .. } | Displace { .. } | Color { .. } => one(p),
            Twist { k } => {
                let (k, _) = self.arg(k, Rule::Any, "rate", op)?;
                let a = k * p.y();
                let (c, sn) = (a.cos(), a.sin());
                one(cx.vec3(c * p.x() - sn * p.z(), p.y(), sn * p.x() + c * p.z()))
            }
            Bend { k } => {
                let (k, _) = self.arg(k, Rule::Any, "rate", op)?;
                let a = k * p.x();
                let (c, sn) = (a.cos(), a.sin());
                one(cx.vec3(c * p.x() - sn * p.y(), sn * p.x() + c * p.y(), p.z()))
            }
            _ => Err(Self::malformed(s, "no shapes")),
        }
    }

    /// Combines the lowered children of a non-leaf shape.
    fn combine(&mut self, s: &Shape, p: Id, kids: &[Lowered]) -> Result<Lowered, LowerError> {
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
                lowered(
                    dist,
                    color,
                    ShapeInfo::combine(&infos, Exactness::Bound, aabb),
                )
            }
            Subtract => {
                let nb = -d(1);
                let color = cx.select(d(0).lt(nb), c(1), c(0));
                lowered(
                    d(0).max(nb),
                    color,
                    ShapeInfo::combine(&infos, Exactness::Bound, infos[0].aabb),
                )
            }
            Xor => {
                let near = d(1).lt(d(0));
                let dist = d(0).min(d(1)).max(-(d(0).max(d(1))));
                let info = ShapeInfo::combine(&infos, Exactness::Bound, hull_all(boxes()));
                lowered(dist, cx.select(near, c(1), c(0)), info)
            }
            SmoothUnion { k } | SmoothIntersect { k } | SmoothSubtract { k } => {
                let (k, kv) = self.arg(k, Rule::Positive, "blend radius", op)?;
                let (a, b) = (d(0), d(1));
                let (dist, color, aabb) = match op {
                    SmoothUnion { .. } => {
                        let (dist, color) = smooth_min(k, a, b, c(0), c(1));
                        (
                            dist,
                            color,
                            hull_all(boxes()).map(|b| b.expand(kv.hi / 4.0)),
                        )
                    }
                    SmoothIntersect { .. } => {
                        let (dist, color) = smooth_min(k, -a, -b, c(0), c(1));
                        (-dist, color, intersect_all(boxes()))
                    }
                    _ => {
                        let (dist, color) = smooth_min(k, -a, b, c(0), c(1));
                        (-dist, color, infos[0].aabb)
                    }
                };
                lowered(
                    dist,
                    color,
                    ShapeInfo::combine(&infos, Exactness::Bound, aabb),
                )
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
                let (f, fv) = self.arg(f, Rule::Positive, "factor", op)?;
                let mut info = child.expect("one child");
                // Every coordinate of a corner scales monotonically: the two ends bound it.
                info.aabb = info.aabb.map(|b| {
                    b.map_corners(|q| q * fv.lo)
                        .hull(b.map_corners(|q| q * fv.hi))
                });
                unary(d(0) * f, info)
            }
            Scale3 { v } => {
                let (f, fv) = self.arg3(v, Rule::Positive, "factors", op)?;
                let mut info = child.expect("one child");
                info.aabb = info.aabb.map(|b| {
                    b.map_corners(|q| q * fv.min)
                        .hull(b.map_corners(|q| q * fv.max))
                });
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
                        let reach = magnitudes(c) * magnitudes(range3(count));
                        info.aabb.map(|b| Aabb::new(b.min - reach, b.max + reach))
                    }
                    _ if c.min == DVec3::ZERO && c.max == DVec3::ZERO => info.aabb,
                    _ => None,
                };
                unary(d(0), info)
            }
            Elongate { v } => {
                let (h, hv) = self.arg3(v, Rule::NonNegative, "extent", op)?;
                let q = p.abs() - h;
                let mut info = child.expect("one child");
                let hv = hv.max;
                info.aabb = info.aabb.map(|b| Aabb::new(b.min - hv, b.max + hv));
                let symmetric = (0..3).all(|i| hv[i] == 0.0 || info.symmetric[i]);
                if !symmetric {
                    info.exactness = info.exactness.max(Exactness::Bound);
                }
                info.lipschitz = info.lipschitz.max(1.0);
                unary(d(0) + q.max_comp().min(0.0), info.settle())
            }
            Round { r } => {
                let (r, rv) = self.arg(r, Rule::NonNegative, "radius", op)?;
                let mut info = child.expect("one child");
                info.aabb = info.aabb.map(|b| b.expand(rv.hi));
                unary(d(0) - r, info)
            }
            Onion { t } => {
                let (t, tv) = self.arg(t, Rule::Positive, "thickness", op)?;
                let mut info = child.expect("one child");
                info.aabb = info.aabb.map(|b| b.expand(tv.hi));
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
                let (a, av) = self.arg(amp, Rule::Any, "amplitude", op)?;
                let (f, fv) = self.arg(freq, Rule::Any, "frequency", op)?;
                let g = a * (f * p.x()).sin() * (f * p.y()).sin() * (f * p.z()).sin();
                let mut info = child.expect("one child");
                let (av, fv) = (magnitude(av), magnitude(fv));
                info.aabb = info.aabb.map(|b| b.expand(av));
                info.lipschitz += av * fv;
                if av * fv != 0.0 {
                    info.exactness = info.exactness.max(Exactness::Bound);
                    info.symmetric = [false; 3];
                }
                unary(d(0) + g, info.settle())
            }
            Color { rgb } => {
                let (color, cv) = self.arg3(rgb, Rule::NonNegative, "colour", op)?;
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

    /// Lowers a primitive.
    fn leaf(&mut self, s: &Shape, p: Id) -> Result<Lowered, LowerError> {
        let cx = self.cx;
        let op = s.op();
        let p = self.e(p);
        use Exactness::{Bound, Exact};
        use Rule::{NonNegative as NonNeg, Positive as Pos};
        use ShapeOp::*;
        const ALL: [bool; 3] = [true; 3];
        const XZ: [bool; 3] = [true, false, true];
        let sym = Aabb::symmetric;
        let (dist, info) = match op {
            Empty => (
                cx.c(EMPTY_DISTANCE),
                ShapeInfo {
                    lipschitz: 0.0,
                    ..ShapeInfo::primitive(Bound, Some(Aabb::EMPTY), ALL)
                },
            ),
            Sphere { r } => {
                let (r, rv) = self.arg(r, Pos, "radius", op)?;
                let rv = rv.hi;
                (
                    p.length() - r,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::splat(rv))), ALL),
                )
            }
            Box3 { half } => {
                let (b, bv) = self.arg3(half, NonNeg, "half-extents", op)?;
                let bv = bv.max;
                let q = p.abs() - b;
                let d = q.max(0.0).length() + q.max_comp().min(0.0);
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            RoundBox { half, r } => {
                let (b, bv) = self.arg3(half, NonNeg, "half-extents", op)?;
                let (r, rv) = self.arg(r, NonNeg, "radius", op)?;
                // Over the parameters' ranges: the largest radius against the smallest extent.
                let (rv, bv) = (rv.hi, bv);
                if rv > bv.min.min_element() {
                    return Err(error(
                        LowerErrorKind::OutOfRange,
                        s.span(),
                        format!(
                            "the rounding radius {rv} of `round_box` exceeds its smallest half-extent {}",
                            bv.min.min_element()
                        ),
                    ));
                }
                let bv = bv.max;
                let q = p.abs() - b + r;
                let d = q.max(0.0).length() + q.max_comp().min(0.0) - r;
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            BoxFrame { half, e } => {
                let (b, bv) = self.arg3(half, NonNeg, "half-extents", op)?;
                let bv = bv.max;
                let (e, _) = self.arg(e, Pos, "edge thickness", op)?;
                let p = p.abs() - b;
                let q = (p + e).abs() - e;
                let part = |v: E<'c>| v.max(0.0).length() + v.max_comp().min(0.0);
                let d = part(cx.vec3(p.x(), q.y(), q.z()))
                    .min(part(cx.vec3(q.x(), p.y(), q.z())))
                    .min(part(cx.vec3(q.x(), q.y(), p.z())));
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            Torus { major, minor } => {
                let (ra, rav) = self.arg(major, NonNeg, "major radius", op)?;
                let rav = rav.hi;
                let (rb, rbv) = self.arg(minor, Pos, "minor radius", op)?;
                let rbv = rbv.hi;
                let q = cx.vec2(p.xz().length() - ra, p.y());
                let b = DVec3::new(rav + rbv, rbv, rav + rbv);
                (
                    q.length() - rb,
                    ShapeInfo::primitive(Exact, Some(sym(b)), ALL),
                )
            }
            CappedTorus {
                angle,
                major,
                minor,
            } => {
                let (a, _) = self.arg(angle, Pos, "angle", op)?;
                let (ra, rav) = self.arg(major, NonNeg, "major radius", op)?;
                let rav = rav.hi;
                let (rb, rbv) = self.arg(minor, Pos, "minor radius", op)?;
                let rbv = rbv.hi;
                let (sx, sy) = (a.sin(), a.cos());
                let px = p.x().abs();
                let q = cx.vec3(px, p.y(), p.z());
                let sc = cx.vec2(sx, sy);
                // IQ's sqrt(p.p + ra^2 - 2 ra k), with the two choices of k written as the
                // squared distances they are (to the end circle's centre, and to the ring's
                // core): the same value without the cancellation near the core.
                let z2 = p.z() * p.z();
                let to_end = (q.xy() - sc * ra).dot2() + z2;
                let ring = q.xy().length() - ra;
                let to_core = ring * ring + z2;
                let d = cx.select((sy * px).gt(sx * p.y()), to_end, to_core).sqrt() - rb;
                let b = DVec3::new(rav + rbv, rav + rbv, rbv);
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(b)), [true, false, true]),
                )
            }
            Link {
                half_len,
                major,
                minor,
            } => {
                let (le, lev) = self.arg(half_len, NonNeg, "half-length", op)?;
                let lev = lev.hi;
                let (r1, r1v) = self.arg(major, NonNeg, "major radius", op)?;
                let r1v = r1v.hi;
                let (r2, r2v) = self.arg(minor, Pos, "minor radius", op)?;
                let r2v = r2v.hi;
                let q = cx.vec3(p.x(), (p.y().abs() - le).max(0.0), p.z());
                let d = cx.vec2(q.xy().length() - r1, q.z()).length() - r2;
                let b = DVec3::new(r1v + r2v, lev + r1v + r2v, r2v);
                (d, ShapeInfo::primitive(Exact, Some(sym(b)), ALL))
            }
            Cylinder { r, half_h } => {
                let (r, rv) = self.arg(r, Pos, "radius", op)?;
                let rv = rv.hi;
                let (h, hv) = self.arg(half_h, Pos, "half-height", op)?;
                let hv = hv.hi;
                let d = cx.vec2(p.xz().length(), p.y()).abs() - cx.vec2(r, h);
                let dist = d.max_comp().min(0.0) + d.max(0.0).length();
                (
                    dist,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::new(rv, hv, rv))), ALL),
                )
            }
            InfiniteCylinder { r } => {
                let (r, _) = self.arg(r, Pos, "radius", op)?;
                (p.xz().length() - r, ShapeInfo::primitive(Exact, None, ALL))
            }
            Cone { angle, h } => {
                let (a, av) = self.arg(angle, Pos, "angle", op)?;
                let av = av.hi;
                if av >= FRAC_PI_2 {
                    let message = "the angle of `cone` must be below pi/2".to_string();
                    return Err(out_of_range(angle, message, av));
                }
                let (h, hv) = self.arg(h, Pos, "height", op)?;
                let hv = hv.hi;
                let q = cx.vec2(h * (a.sin() / a.cos()), -h);
                let w = cx.vec2(p.xz().length(), p.y());
                let aa = w - q * (w.dot(q) / q.dot2()).clamp(0.0, 1.0);
                let bb = w - q * cx.vec2((w.x() / q.x()).clamp(0.0, 1.0), cx.c(1.0));
                let k = q.y().sign();
                let d = aa.dot2().min(bb.dot2());
                let sgn = (k * (w.x() * q.y() - w.y() * q.x())).max(k * (w.y() - q.y()));
                let base = hv * av.tan();
                let b = Aabb::new(DVec3::new(-base, -hv, -base), DVec3::new(base, 0.0, base));
                (
                    d.sqrt() * sgn.sign(),
                    ShapeInfo::primitive(Exact, Some(b), XZ),
                )
            }
            CappedCone {
                half_h,
                r_bottom,
                r_top,
            } => {
                let (h, hv) = self.arg(half_h, Pos, "half-height", op)?;
                let hv = hv.hi;
                let (r1, r1v) = self.arg(r_bottom, NonNeg, "bottom radius", op)?;
                let r1v = r1v.hi;
                let (r2, r2v) = self.arg(r_top, NonNeg, "top radius", op)?;
                let r2v = r2v.hi;
                let q = cx.vec2(p.xz().length(), p.y());
                let k1 = cx.vec2(r2, h);
                let k2 = cx.vec2(r2 - r1, 2.0 * h);
                let rr = cx.select(q.y().lt(0.0), r1, r2);
                let ca = cx.vec2(q.x() - q.x().min(rr), q.y().abs() - h);
                let cb = q - k1 + k2 * ((k1 - q).dot(k2) / k2.dot2()).clamp(0.0, 1.0);
                let inside = cb.x().max(ca.y()).lt(0.0);
                let sgn = cx.select(inside, cx.c(-1.0), cx.c(1.0));
                let d = sgn * ca.dot2().min(cb.dot2()).sqrt();
                let rm = r1v.max(r2v);
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::new(rm, hv, rm))), XZ),
                )
            }
            RoundCone { r_bottom, r_top, h } => {
                let (r1, r1v) = self.arg(r_bottom, NonNeg, "bottom radius", op)?;
                let (r2, r2v) = self.arg(r_top, NonNeg, "top radius", op)?;
                let (h, hv) = self.arg(h, Pos, "height", op)?;
                // The widest gap between the radii against the smallest height.
                let gap = (r1v.hi - r2v.lo).max(r2v.hi - r1v.lo);
                if gap >= hv.lo {
                    let message = if [r1v, r2v, hv].iter().all(|v| v.lo == v.hi) {
                        format!(
                            "`round_cone` needs |r_bottom - r_top| < h, got |{} - {}| >= {}",
                            r1v.lo, r2v.lo, hv.lo
                        )
                    } else {
                        format!(
                            "`round_cone` needs |r_bottom - r_top| < h for every value of its parameters, but the gap reaches {gap} and h falls to {}",
                            hv.lo
                        )
                    };
                    return Err(error(LowerErrorKind::OutOfRange, s.span(), message));
                }
                let (r1v, r2v, hv) = (r1v.hi, r2v.hi, hv.hi);
                let b = (r1 - r2) / h;
                let a = (1.0 - b * b).sqrt();
                let q = cx.vec2(p.xz().length(), p.y());
                let k = q.dot(cx.vec2(-b, a));
                let side = q.dot(cx.vec2(a, b)) - r1;
                let top = (q - cx.vec2(cx.c(0.0), h)).length() - r2;
                let bottom = q.length() - r1;
                let d = cx.select(k.lt(0.0), bottom, cx.select(k.gt(a * h), top, side));
                let rm = r1v.max(r2v);
                let bx = Aabb::new(DVec3::new(-rm, -r1v, -rm), DVec3::new(rm, hv + r2v, rm));
                (d, ShapeInfo::primitive(Exact, Some(bx), XZ))
            }
            Plane { normal, offset } => {
                let n = self.direction(normal, "normal", op)?;
                let (h, _) = self.arg(offset, Rule::Any, "offset", op)?;
                let n = n / n.length();
                (p.dot(n) + h, ShapeInfo::primitive(Exact, None, [false; 3]))
            }
            HexPrism { size } => {
                let (h, hv) = self.arg2(size, Pos, "size", op)?;
                let hv = hv.map(|v| v.hi);
                let (kx, ky, kz) = (-0.866_025_4_f32, 0.5_f32, 0.577_350_27_f32);
                let p = p.abs();
                let kxy = cx.vec2(cx.c(kx), cx.c(ky));
                let pxy = p.xy() - kxy * (2.0 * kxy.dot(p.xy()).min(0.0));
                let hx = h.x();
                let dx = (pxy - cx.vec2(pxy.x().clamp(-kz * hx, kz * hx), hx)).length()
                    * (pxy.y() - hx).sign();
                let d = cx.vec2(dx, p.z() - h.y());
                let dist = d.max_comp().min(0.0) + d.max(0.0).length();
                let b = DVec3::new(hv[0] * 2.0 / 3f64.sqrt(), hv[0], hv[1]);
                (dist, ShapeInfo::primitive(Exact, Some(sym(b)), ALL))
            }
            TriPrism { size } => {
                let (h, hv) = self.arg2(size, Pos, "size", op)?;
                let hv = hv.map(|v| v.hi);
                let q = p.abs();
                let d = (q.z() - h.y())
                    .max((q.x() * 0.866_025_f32 + p.y() * 0.5).max(-p.y()) - h.x() * 0.5);
                let b = Aabb::new(
                    DVec3::new(-0.866_025 * hv[0], -0.5 * hv[0], -hv[1]),
                    DVec3::new(0.866_025 * hv[0], hv[0], hv[1]),
                );
                (d, ShapeInfo::primitive(Bound, Some(b), XZ))
            }
            Capsule { a, b, r } => {
                let (a, av) = self.arg3(a, Rule::Any, "end a", op)?;
                let (b, bv) = self.arg3(b, Rule::Any, "end b", op)?;
                let (r, rv) = self.arg(r, Pos, "radius", op)?;
                let (pa, ba) = (p - a, b - a);
                // A zero-length capsule is a sphere: the guard keeps h at 0 there.
                let h = (pa.dot(ba) / ba.dot2().max(super::TINY)).clamp(0.0, 1.0);
                let d = (pa - ba * h).length() - r;
                let bx = av.hull(bv).expand(rv.hi);
                (d, ShapeInfo::primitive(Exact, Some(bx), [false; 3]))
            }
            Ellipsoid { radii } => {
                let (r, rv) = self.arg3(radii, Pos, "radii", op)?;
                let rv = rv.max;
                // (|p / r| - 1) min(r): 1-Lipschitz, hence a bound (see the analysis notes).
                let d = ((p / r).length() - 1.0) * r.min_comp();
                (d, ShapeInfo::primitive(Bound, Some(sym(rv)), ALL))
            }
            Octahedron { s: size } => {
                let (sz, sv) = self.arg(size, Pos, "size", op)?;
                let sv = sv.hi;
                let p = p.abs();
                let m = p.x() + p.y() + p.z() - sz;
                let tail = |q: E<'c>| {
                    let k = (0.5 * (q.z() - q.y() + sz)).clamp(0.0, sz);
                    cx.vec3(q.x(), q.y() - sz + k, q.z() - k).length()
                };
                let (x, y, z) = (p.x(), p.y(), p.z());
                let dx = tail(p);
                let dy = tail(cx.vec3(y, z, x));
                let dz = tail(cx.vec3(z, x, y));
                let flat = m * 0.577_350_27_f32;
                let d = cx.select(
                    (3.0 * x).lt(m),
                    dx,
                    cx.select((3.0 * y).lt(m), dy, cx.select((3.0 * z).lt(m), dz, flat)),
                );
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::splat(sv))), ALL),
                )
            }
            Pyramid { h } => {
                let (h, hv) = self.arg(h, Pos, "height", op)?;
                let hv = hv.hi;
                let m2 = h * h + 0.25;
                let (ax, az) = (p.x().abs(), p.z().abs());
                let swap = az.gt(ax);
                let (px, pz) = (cx.select(swap, az, ax) - 0.5, cx.select(swap, ax, az) - 0.5);
                let py = p.y();
                let q = cx.vec3(pz, h * py - 0.5 * px, h * px + 0.5 * py);
                let sv = (-q.x()).max(0.0);
                let t = ((q.y() - 0.5 * pz) / (m2 + 0.25)).clamp(0.0, 1.0);
                let a = m2 * (q.x() + sv) * (q.x() + sv) + q.y() * q.y();
                let b = m2 * (q.x() + 0.5 * t) * (q.x() + 0.5 * t)
                    + (q.y() - m2 * t) * (q.y() - m2 * t);
                let d2 = cx.select(
                    q.y().min(-q.x() * m2 - q.y() * 0.5).gt(0.0),
                    cx.c(0.0),
                    a.min(b),
                );
                // IQ's formula measures to the four faces only (its sign is
                // sign(max(q.z, -p.y)), which is sign(q.z) wherever p.y >= 0). Below the base
                // plane the nearest point of the solid is on the base square (the solid
                // projects into it), and inside, the base bounds the depth: add both.
                let faces = ((d2 + q.z() * q.z()) / m2).sqrt() * q.z().sign();
                let base = cx
                    .vec3((ax - 0.5).max(0.0), py, (az - 0.5).max(0.0))
                    .length();
                let d = cx.select(py.lt(0.0), base, faces.max(-py));
                let bx = Aabb::new(DVec3::new(-0.5, 0.0, -0.5), DVec3::new(0.5, hv, 0.5));
                (d, ShapeInfo::primitive(Exact, Some(bx), XZ))
            }
            _ => return Err(Self::malformed(s, "at least one shape")),
        };
        Ok(Lowered {
            dist: dist.id,
            color: self.white(),
            info,
        })
    }
}

/// The quadratic polynomial smooth minimum and the matching blend of colours.
fn smooth_min<'c>(k: E<'c>, a: E<'c>, b: E<'c>, ca: E<'c>, cb: E<'c>) -> (E<'c>, E<'c>) {
    let h = (k - (a - b).abs()).max(0.0) / k;
    let d = a.min(b) - h * h * k * 0.25;
    let m = (0.5 + 0.5 * (a - b) / k).clamp(0.0, 1.0);
    (d, ca + (cb - ca) * m)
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

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The error for an argument `n` whose value can be `reached` and breaks `message`'s rule:
/// the value itself for a constant, else the parameters that reach it and their ranges.
fn out_of_range(n: &Num, message: String, reached: f64) -> LowerError {
    let message = if n.is_const() {
        format!("{message}, got {reached}")
    } else {
        let params: Vec<String> = params_read(n)
            .iter()
            .map(|(name, range)| format!("`{name}` in {range}"))
            .collect();
        format!(
            "{message} for every value of its parameters, but reaches {reached} ({})",
            params.join(", ")
        )
    };
    error(LowerErrorKind::OutOfRange, n.span(), message)
}

/// The parameters a number reads, in the order first met (iteratively).
fn params_read(n: &Num) -> Vec<(std::sync::Arc<str>, ParamRange)> {
    let mut found: Vec<(std::sync::Arc<str>, ParamRange)> = Vec::new();
    let mut seen: HashMap<usize, ()> = HashMap::default();
    let mut stack = vec![n];
    while let Some(m) = stack.pop() {
        if seen.insert(m.key(), ()).is_some() {
            continue;
        }
        if let NumOp::Param { name, range, .. } = &m.node().op
            && !found.iter().any(|(n, _)| n == name)
        {
            found.push((name.clone(), *range));
        }
        stack.extend(m.node().args.iter().rev());
    }
    found
}

/// The box of values a vector can take with its parameters in their ranges.
fn range3(v: &V3) -> Aabb {
    let [x, y, z] = v.components().map(Num::range);
    Aabb::new(DVec3::new(x.lo, y.lo, z.lo), DVec3::new(x.hi, y.hi, z.hi))
}

/// The largest magnitude in an interval.
fn magnitude(v: Interval) -> f64 {
    v.lo.abs().max(v.hi.abs())
}

/// The largest magnitude of each component of a box of vectors.
fn magnitudes(b: Aabb) -> DVec3 {
    b.min.abs().max(b.max.abs())
}
