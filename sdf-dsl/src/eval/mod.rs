//! CPU evaluators of the Program: f32, f64, forward-mode gradients and intervals.
//!
//! All of them are one interpreter, generic over the [`Lane`] it computes with, so they cannot
//! disagree about what an instruction means. Scalars are stored broadcast to all three lanes,
//! which makes the scalar-with-vector arithmetic of the Program free.

mod bound;
mod dual;
mod interval;
mod lane;
mod pruned;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

pub use bound::{Accuracy, Bounded, CpuF32, MaybeBool, WgslF32};
pub use dual::Dual;
pub use interval::{Interval, TriBool};
pub use lane::{Lane, Real};
pub use pruned::Near;

use crate::program::{Binary, Id, Inst, Program, Unary};

/// The lanes of one value.
pub type Lanes<T> = [T; 3];

/// The result of one instruction.
pub(crate) enum Value<T: Lane> {
    Num(Lanes<T>),
    Bool(T::Bool),
}

/// Applies one instruction. `arg(k)` gives operand k's lanes, `cond(k)` its truth; `width` is
/// the result's lane count, `arg_width` operand 0's (for the reductions `length` and `dot`).
#[inline(always)]
pub(crate) fn apply<T: Lane>(
    inst: Inst,
    width: usize,
    arg_width: usize,
    arg: impl Fn(Id) -> Lanes<T>,
    cond: impl Fn(Id) -> T::Bool,
    point: &Lanes<T>,
    params: &[T],
) -> Value<T> {
    #[inline(always)]
    fn splat<T: Copy>(v: T) -> [T; 3] {
        [v, v, v]
    }
    #[inline(always)]
    fn lanewise<T: Lane>(width: usize, f: impl Fn(usize) -> T) -> Lanes<T> {
        match width {
            1 => splat(f(0)),
            2 => {
                let (x, y) = (f(0), f(1));
                [x, y, y]
            }
            _ => [f(0), f(1), f(2)],
        }
    }
    let num = Value::Num;
    match inst {
        Inst::Point => num(*point),
        Inst::Const(bits) => num(splat(T::from_f32(f32::from_bits(bits)))),
        Inst::Bool(b) => Value::Bool(T::truth(b)),
        Inst::Param(n) => num(splat(params[n as usize])),
        Inst::Vec2(x, y) => {
            let (x, y) = (arg(x)[0], arg(y)[0]);
            num([x, y, y])
        }
        Inst::Vec3(x, y, z) => num([arg(x)[0], arg(y)[0], arg(z)[0]]),
        Inst::Extract(v, i) => num(splat(arg(v)[i as usize])),
        Inst::Unary(op, a) => {
            let a = arg(a);
            let f: fn(T) -> T = match op {
                Unary::Neg => T::neg,
                Unary::Abs => T::abs,
                Unary::Sqrt => T::sqrt,
                Unary::Sin => T::sin,
                Unary::Cos => T::cos,
                Unary::Round => T::round,
                Unary::Sign => T::sign,
                Unary::Length => {
                    let mut s = a[0].square();
                    for lane in a.iter().take(arg_width).skip(1) {
                        s = s.add(lane.square());
                    }
                    return num(splat(s.sqrt()));
                }
            };
            num(lanewise(width, |l| f(a[l])))
        }
        Inst::Binary(op, a, b) => {
            let (a, b) = (arg(a), arg(b));
            let f: fn(T, T) -> T = match op {
                Binary::Add => T::add,
                Binary::Sub => T::sub,
                Binary::Mul => T::mul,
                Binary::Div => T::div,
                Binary::Min => T::min,
                Binary::Max => T::max,
                Binary::Lt => return Value::Bool(a[0].lt(b[0])),
                Binary::Dot => {
                    let mut s = a[0].mul(b[0]);
                    for l in 1..arg_width {
                        s = s.add(a[l].mul(b[l]));
                    }
                    return num(splat(s));
                }
            };
            num(lanewise(width, |l| f(a[l], b[l])))
        }
        Inst::Select {
            if_false,
            if_true,
            cond: c,
        } => {
            let (f, t, c) = (arg(if_false), arg(if_true), cond(c));
            num(lanewise(width, |l| T::select(c, t[l], f[l])))
        }
    }
}

/// Which outputs of the Program an evaluator computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wanted {
    Distance,
    DistanceAndColor,
    /// The colour alone (of a scene whose colour does not depend on the point, this
    /// evaluates nothing of its shapes).
    Color,
}

/// A Program prepared for evaluation: only the instructions the chosen outputs need, with the
/// lane counts that the interpreter needs precomputed.
///
/// A Program with groups ([`crate::program::group`]) is evaluated pruned on the lanes that
/// allow it, with the unpruned result bit for bit; [`Tape::unpruned`] never prunes.
#[derive(Clone, Debug)]
pub struct Tape {
    program: Program,
    roots: Vec<Id>,
    widths: Vec<(u8, u8)>,
    param_defaults: Vec<f32>,
    pruning: Option<pruned::Pruning>,
    /// The primitives an unpruned evaluation runs: the scene's, or none where the outputs
    /// do not read the point (a colour alone, of a scene of one colour).
    primitives: u64,
}

impl Tape {
    pub fn new(program: &Program, wanted: Wanted) -> Tape {
        let mut tape = Tape::unpruned(program, wanted);
        tape.pruning = pruned::Pruning::new(&tape.program, &tape.roots);
        tape
    }

    /// A tape that evaluates every instruction of the Program, groups or not.
    pub fn unpruned(program: &Program, wanted: Wanted) -> Tape {
        let out = program.outputs();
        let roots = match wanted {
            Wanted::Distance => vec![out.distance],
            Wanted::DistanceAndColor => vec![out.distance, out.color],
            Wanted::Color => vec![out.color],
        };
        let (program, roots) = program.slice(&roots);
        let widths = program
            .ids()
            .map(|id| {
                let inst = program.inst(id);
                let arg_width = inst.args().next().map_or(1, |a| program.ty(a).width());
                (program.ty(id).width() as u8, arg_width as u8)
            })
            .collect();
        let param_defaults = program.params().iter().map(|p| p.default).collect();
        let reads_point = program.insts().contains(&Inst::Point);
        let primitives = if reads_point { program.primitives() } else { 0 };
        Tape {
            program,
            roots,
            widths,
            param_defaults,
            pruning: None,
            primitives,
        }
    }

    /// Whether evaluations on ordered lanes are pruned.
    pub fn is_pruned(&self) -> bool {
        self.pruning.is_some()
    }

    /// Distance only.
    pub fn distance(program: &Program) -> Tape {
        Tape::new(program, Wanted::Distance)
    }

    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Number of instructions evaluated per point.
    pub fn len(&self) -> usize {
        self.program.len()
    }
    pub fn is_empty(&self) -> bool {
        self.program.is_empty()
    }

    /// An evaluator with the parameters at their defaults.
    pub fn evaluator<T: Lane>(&self) -> Evaluator<'_, T> {
        self.evaluator_with(&self.param_defaults)
    }

    /// An evaluator with the given parameter values (in [`Program::params`] order; missing
    /// trailing values take their defaults).
    pub fn evaluator_with<T: Lane>(&self, params: &[f32]) -> Evaluator<'_, T> {
        let params = self
            .param_defaults
            .iter()
            .enumerate()
            .map(|(i, d)| T::from_f32(params.get(i).copied().unwrap_or(*d)))
            .collect();
        let zero = T::from_f32(0.0);
        Evaluator {
            tape: self,
            slots: vec![[zero; 3]; self.program.len()],
            bools: vec![T::truth(false); self.program.len()],
            params,
            scratch: pruned::Scratch::new(self.pruning.as_ref()),
            primitive_evaluations: 0,
        }
    }

    /// Distances at many points, split over all threads.
    pub fn par_distances(&self, points: &[Vec3], params: &[f32]) -> Vec<f32> {
        let mut out = vec![0.0; points.len()];
        out.par_chunks_mut(4096)
            .zip(points.par_chunks(4096))
            .for_each(|(out, points)| {
                self.evaluator_with::<f32>(params).distances(points, out);
            });
        out
    }
}

/// Evaluates a [`Tape`] at points; holds the scratch space, so reuse it across points.
pub struct Evaluator<'t, T: Lane> {
    tape: &'t Tape,
    slots: Vec<Lanes<T>>,
    bools: Vec<T::Bool>,
    params: Vec<T>,
    scratch: pruned::Scratch<T>,
    /// Primitive evaluations so far: every primitive formula and every bound test that ran.
    pub primitive_evaluations: u64,
}

impl<T: Lane> Evaluator<'_, T> {
    /// Runs the tape at `point` and returns the lanes of each output.
    pub fn eval(&mut self, point: Lanes<T>) -> impl Iterator<Item = Lanes<T>> + '_ {
        let tape = self.tape;
        match &tape.pruning {
            Some(pruning) if T::PRUNES => {
                self.primitive_evaluations += pruning.run(
                    tape,
                    &point,
                    &self.params,
                    &mut self.slots,
                    &mut self.bools,
                    &mut self.scratch,
                );
            }
            _ => {
                for i in 0..tape.len() {
                    pruned::exec(
                        tape,
                        i,
                        &point,
                        &self.params,
                        &mut self.slots,
                        &mut self.bools,
                    );
                }
                self.primitive_evaluations += tape.primitives;
            }
        }
        tape.roots.iter().map(|r| self.slots[r.index()])
    }

    /// What the unions that keep near sets do at the next points (`Near::Off` to begin
    /// with): for a normal, collect at its point, then use the set at its samples.
    pub fn set_near(&mut self, near: Near) {
        self.scratch.near = near;
    }

    /// Whether some union of the tape keeps near sets ([`Near`]) in this evaluator's lanes.
    pub fn keeps_near_sets(&self) -> bool {
        T::PRUNES
            && self
                .tape
                .pruning
                .as_ref()
                .is_some_and(|p| p.keeps_near_sets())
    }

    /// The first output (the distance).
    pub fn eval_distance(&mut self, point: Lanes<T>) -> T {
        self.eval(point).next().expect("a tape has a distance")[0]
    }
}

impl Evaluator<'_, f32> {
    pub fn distance(&mut self, p: Vec3) -> f32 {
        self.eval_distance(p.to_array())
    }
    /// Distance and colour (the tape must have been made with [`Wanted::DistanceAndColor`]).
    pub fn distance_color(&mut self, p: Vec3) -> (f32, Vec3) {
        let mut out = self.eval(p.to_array());
        let d = out.next().expect("distance")[0];
        let c = out.next().map_or(Vec3::ONE, Vec3::from_array);
        (d, c)
    }
    /// Distances at many points, on this thread.
    pub fn distances(&mut self, points: &[Vec3], out: &mut [f32]) {
        for (p, o) in points.iter().zip(out) {
            *o = self.distance(*p);
        }
    }
}

impl Evaluator<'_, f64> {
    pub fn distance(&mut self, p: DVec3) -> f64 {
        self.eval_distance(p.to_array())
    }
}

impl<R: Real> Evaluator<'_, Dual<R>> {
    /// Distance and its gradient (forward mode).
    pub fn gradient(&mut self, p: [R; 3]) -> (R, [R; 3]) {
        let point = [0, 1, 2].map(|axis| Dual::variable(p[axis], axis));
        let d = self.eval_distance(point);
        (d.v, d.d)
    }
}

impl<A: Accuracy> Evaluator<'_, Bounded<A>> {
    /// The f64 value at `p` and a bound on the error of an f32 evaluation there (with the
    /// accuracy `A`).
    pub fn bounded(&mut self, p: Vec3) -> (f64, f64) {
        let d = self.eval_distance(p.to_array().map(|c| Bounded::new(c as f64, 0.0)));
        (d.v, d.e)
    }
}

impl Evaluator<'_, Interval> {
    /// An enclosure of the distance over the box `x × y × z`.
    pub fn interval(&mut self, x: Interval, y: Interval, z: Interval) -> Interval {
        self.eval_distance([x, y, z])
    }
}
