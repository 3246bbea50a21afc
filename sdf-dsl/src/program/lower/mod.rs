//! Lowering: a [`Shape`] tree becomes a [`Program`].
//!
//! The walk is iterative (an explicit task stack), so a union chain or a chain of transforms
//! 100,000 levels deep lowers without touching the call stack. Domain operations map the
//! evaluation point on the way down; combinations and distance corrections apply on the way
//! up. Arguments are checked as they are lowered, and every error carries the span of the
//! text (or Rust call) that caused it.

mod groups;
mod operations;
mod primitives;

use rustc_hash::FxHashMap as HashMap;

use glam::DVec3;

use super::analysis::{Aabb, ShapeInfo};
use super::builder::FoldError;
use super::expr::{Cx, E};
use super::{Id, Inst, Outputs, Param, Program};
use crate::eval::Interval;
use crate::num::{Num, NumOp, ParamRange, V2, V3};
use crate::shape::table::Rule as ArgRule;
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
        groups: groups::Groups::default(),
    };
    let root = l.shape(shape)?;
    let infos = std::mem::take(&mut l.infos);
    let found = std::mem::take(&mut l.groups);
    let builder = cx.builder.into_inner();
    let mut program = Program {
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
        groups: Vec::new(),
    };
    program.groups = found.finish(&program);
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
    /// The end of a chain of subtractions ([`subtraction_chain`]) of this many operands.
    ExitChain(&'s Shape, Id, usize),
}

struct Lowerer<'c> {
    cx: &'c Cx,
    nums: HashMap<usize, Id>,
    params: HashMap<String, (u32, f32, ParamRange)>,
    memo: HashMap<(usize, Id), Lowered>,
    infos: Vec<(Id, ShapeInfo)>,
    groups: groups::Groups,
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

    /// Lowers an argument (checked by [`check_args`] already), with the interval of values
    /// it can take over its parameters' ranges: the analyses use that interval, so what they
    /// prove holds wherever the parameters may be set.
    fn arg(&mut self, n: &Num) -> Result<(E<'c>, Interval), LowerError> {
        Ok((self.num(n)?, n.range()))
    }

    fn arg2(&mut self, v: &V2) -> Result<(E<'c>, [Interval; 2]), LowerError> {
        let (x, vx) = self.arg(&v.x)?;
        let (y, vy) = self.arg(&v.y)?;
        Ok((self.cx.vec2(x, y), [vx, vy]))
    }

    /// A vector argument and the box of values it can take.
    fn arg3(&mut self, v: &V3) -> Result<(E<'c>, Aabb), LowerError> {
        let (x, _) = self.arg(&v.x)?;
        let (y, _) = self.arg(&v.y)?;
        let (z, _) = self.arg(&v.z)?;
        Ok((self.cx.vec3(x, y, z), range3(v)))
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
                    check_args(s.op())?;
                    if s.children().is_empty() {
                        let l = self.leaf(s, p)?;
                        self.check(s.span())?;
                        self.finish(s, p, l, &mut values);
                        continue;
                    }
                    if let Some(operands) = subtraction_chain(s) {
                        tasks.push(Task::ExitChain(s, p, operands.len()));
                        tasks.extend(operands.into_iter().rev().map(|o| Task::Enter(o, p)));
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
                Task::ExitChain(s, p, n) => {
                    let first = values.len() - n;
                    let l = self.subtract_all(p, &values[first..]);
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
}

/// The operands of a left-fold chain of subtractions ending at `s`,
/// `((a - b1) - b2) ... - bn`: `a`, then each `bi` in order; `None` where the chain is shorter
/// than a group's members or `s` is no subtraction. A link used elsewhere too ends the chain
/// (it is lowered once, as itself).
fn subtraction_chain(s: &Shape) -> Option<Vec<&Shape>> {
    let is_link = |x: &Shape| matches!(x.op(), ShapeOp::Subtract) && x.children().len() == 2;
    let mut subtracted = Vec::new();
    let mut x = s;
    while is_link(x) && (std::ptr::eq(x, s) || !x.is_shared()) {
        subtracted.push(&x.children()[1]);
        x = &x.children()[0];
    }
    (subtracted.len() >= groups::MIN_MEMBERS).then(|| {
        std::iter::once(x)
            .chain(subtracted.into_iter().rev())
            .collect()
    })
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Checks every argument of `op` against its rule in the table of operations, for every
/// value of the parameters it reads: a radius must be positive over the whole range of the
/// parameters that make it, a plane's normal can be zero for none of their values.
fn check_args(op: &ShapeOp) -> Result<(), LowerError> {
    for arg in op.args() {
        let rule = arg.field.rule;
        let message = || rule.message(arg.field.what, op.name());
        match rule {
            ArgRule::Any => {}
            ArgRule::NonZero => {
                let ranges: Vec<Interval> = arg.value.components().map(Num::range).collect();
                let lo: Vec<f64> = ranges.iter().map(|r| r.lo).collect();
                let hi: Vec<f64> = ranges.iter().map(|r| r.hi).collect();
                if !rule.admits_vector(&lo, &hi) {
                    let message = if arg.value.components().all(Num::is_const) {
                        message()
                    } else {
                        format!(
                            "{} for some values of its parameters in their ranges",
                            message()
                        )
                    };
                    let span = arg.value.components().map(Num::span).reduce(Span::join);
                    let span = span.expect("a vector has components");
                    return Err(error(LowerErrorKind::OutOfRange, span, message));
                }
            }
            _ => {
                for n in arg.value.components() {
                    let v = n.range();
                    if !rule.admits(v.lo, v.hi) {
                        return Err(out_of_range(n, message(), v.lo));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The error for an argument `n` whose value can be `reached` and breaks `message`'s rule:
/// the value itself for a constant, else the parameters that reach it and their ranges.
fn out_of_range(n: &Num, message: String, reached: f64) -> LowerError {
    // As f32, the numbers of the scene (the parser prints constants so too).
    let reached = reached as f32;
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
