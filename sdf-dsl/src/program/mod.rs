//! The Program: one flat, hash-consed SSA of typed instructions that every backend reads.
//!
//! Values are addressed by [`Id`]s (printed `v3`, as Cranelift prints its values). An
//! instruction only refers to earlier ones, so evaluation and printing are single forward
//! passes, never recursions. Lowering ([`lower`]) folds constants, shares common
//! subexpressions and keeps only what the outputs use.

mod analysis;
mod builder;
mod display;
mod expr;
pub mod group;
mod lower;

use std::fmt;

pub use analysis::{Aabb, Exactness, ShapeInfo};
pub use group::Group;
pub use lower::{LowerError, LowerErrorKind, lower};

/// Index of an instruction (and of the value it produces) in a [`Program`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub(crate) u32);

/// The one small magnitude every backend guards with: a runtime divisor below it becomes it,
/// a vector whose squared length is below it is treated as zero, and the derivative of a
/// square root or length is taken as zero there (`Dual`, `sdf_grad`, the kernel). A normal
/// f32, so it survives every backend's flush-to-zero.
pub const TINY: f32 = 1e-30;

impl Id {
    pub fn index(self) -> usize {
        self.0 as usize
    }
    /// The id of instruction `index`.
    pub fn new(index: usize) -> Id {
        Id(index as u32)
    }
}

impl fmt::Display for Id {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "v{}", self.0)
    }
}

/// The type of a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Ty {
    F32,
    Vec2,
    Vec3,
    Bool,
}

impl Ty {
    /// Number of f32 lanes.
    pub fn width(self) -> usize {
        match self {
            Ty::F32 | Ty::Bool => 1,
            Ty::Vec2 => 2,
            Ty::Vec3 => 3,
        }
    }
    fn vector(width: usize) -> Ty {
        match width {
            1 => Ty::F32,
            2 => Ty::Vec2,
            _ => Ty::Vec3,
        }
    }
}

/// Lane-wise operations of one operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unary {
    Neg,
    Abs,
    /// `sqrt(max(x, 0))`: guarded, since WGSL leaves the square root of a negative undefined.
    Sqrt,
    /// `sin` of the argument range-reduced to [-π, π] as `x - TAU * round(x / TAU)`, the same on
    /// every backend (WGSL defines sin's accuracy only on [-π, π]).
    Sin,
    /// `cos`, range-reduced as [`Unary::Sin`].
    Cos,
    /// Round half to even, as WGSL's `round`.
    Round,
    /// -1, 0 or 1, as WGSL's `sign` (0 for 0, unlike Rust's `signum`).
    Sign,
    /// Euclidean length: a scalar.
    Length,
}

/// Operations of two operands. Arithmetic and min/max are lane-wise, with a scalar operand
/// broadcast to the other's width.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Binary {
    Add,
    Sub,
    Mul,
    /// Division. Lowering emits it only with a divisor that cannot be zero (a checked constant
    /// becomes a multiplication by its reciprocal; anything else is guarded first).
    Div,
    Min,
    Max,
    /// Dot product: a scalar.
    Dot,
    /// `a < b` on scalars: a bool.
    Lt,
}

impl Binary {
    /// Whether the operands may be swapped. Not `Min` and `Max`: on a tie they return their
    /// first operand, whose derivative (and sign of zero) may differ from the second's, and
    /// a union's chain keeps the earlier member on ties, as its pruned evaluation does.
    pub fn commutes(self) -> bool {
        matches!(self, Binary::Add | Binary::Mul | Binary::Dot)
    }
}

/// One instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Inst {
    /// The point the field is evaluated at (vec3).
    Point,
    /// A finite f32 constant, stored as its bits so instructions can be hashed.
    Const(u32),
    /// A boolean constant (the fold of a comparison of constants).
    Bool(bool),
    /// Runtime parameter number n (see [`Program::params`]).
    Param(u32),
    Vec2(Id, Id),
    Vec3(Id, Id, Id),
    /// Component n (0 = x) of a vector.
    Extract(Id, u8),
    Unary(Unary, Id),
    Binary(Binary, Id, Id),
    /// `if cond { if_true } else { if_false }`, as WGSL's `select(if_false, if_true, cond)`.
    Select {
        if_false: Id,
        if_true: Id,
        cond: Id,
    },
}

impl Inst {
    pub fn constant(value: f32) -> Inst {
        // +0 and -0 are shared: no instruction distinguishes them.
        Inst::Const(if value == 0.0 { 0 } else { value.to_bits() })
    }

    /// The operands, in order.
    pub fn args(&self) -> impl Iterator<Item = Id> + '_ {
        let (a, b, c) = match *self {
            Inst::Point | Inst::Const(_) | Inst::Bool(_) | Inst::Param(_) => (None, None, None),
            Inst::Vec2(x, y) => (Some(x), Some(y), None),
            Inst::Vec3(x, y, z) => (Some(x), Some(y), Some(z)),
            Inst::Extract(v, _) | Inst::Unary(_, v) => (Some(v), None, None),
            Inst::Binary(_, a, b) => (Some(a), Some(b), None),
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => (Some(if_false), Some(if_true), Some(cond)),
        };
        a.into_iter().chain(b).chain(c)
    }

    fn map_args(self, f: impl Fn(Id) -> Id) -> Inst {
        match self {
            Inst::Point | Inst::Const(_) | Inst::Bool(_) | Inst::Param(_) => self,
            Inst::Vec2(x, y) => Inst::Vec2(f(x), f(y)),
            Inst::Vec3(x, y, z) => Inst::Vec3(f(x), f(y), f(z)),
            Inst::Extract(v, i) => Inst::Extract(f(v), i),
            Inst::Unary(op, v) => Inst::Unary(op, f(v)),
            Inst::Binary(op, a, b) => Inst::Binary(op, f(a), f(b)),
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => Inst::Select {
                if_false: f(if_false),
                if_true: f(if_true),
                cond: f(cond),
            },
        }
    }
}

/// A runtime parameter of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The name as written in the scene (an identifier).
    pub name: String,
    pub default: f32,
    /// The values it may take; every analysis of the Program holds over it.
    pub range: crate::num::ParamRange,
}

impl Param {
    /// Whether `value` may be given to this parameter: finite and within its range.
    pub fn check(&self, value: f32) -> Result<(), crate::num::ParamError> {
        if self.range.contains(value) {
            return Ok(());
        }
        Err(crate::num::ParamError {
            name: self.name.clone(),
            value,
            range: self.range,
        })
    }
}

/// The outputs of a Program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Signed distance (f32).
    pub distance: Id,
    /// Surface colour (vec3), of the shape nearest the point.
    pub color: Id,
}

/// The lowered form of a scene.
#[derive(Clone, Debug)]
pub struct Program {
    insts: Vec<Inst>,
    types: Vec<Ty>,
    params: Vec<Param>,
    outputs: Outputs,
    /// Analysis results for the distance value of every shape node, in lowering order.
    shapes: Vec<(Id, ShapeInfo)>,
    /// The unions an evaluator may prune, none inside another's members.
    groups: Vec<Group>,
}

impl Program {
    pub fn insts(&self) -> &[Inst] {
        &self.insts
    }
    pub fn inst(&self, id: Id) -> Inst {
        self.insts[id.index()]
    }
    pub fn ty(&self, id: Id) -> Ty {
        self.types[id.index()]
    }
    pub fn len(&self) -> usize {
        self.insts.len()
    }
    pub fn is_empty(&self) -> bool {
        self.insts.is_empty()
    }
    pub fn ids(&self) -> impl Iterator<Item = Id> {
        (0..self.insts.len() as u32).map(Id)
    }
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// Checks parameter values given in [`Program::params`] order (missing ones take their
    /// defaults): each must lie in its parameter's range, where the analyses hold. Values past
    /// the last parameter belong to none and are not looked at here (`View::validate_for`
    /// refuses them).
    pub fn check_param_values(&self, values: &[f32]) -> Result<(), crate::num::ParamError> {
        self.params
            .iter()
            .zip(values)
            .try_for_each(|(p, &v)| p.check(v))
    }
    pub fn outputs(&self) -> Outputs {
        self.outputs
    }
    /// What the analyses found for the whole scene.
    pub fn info(&self) -> &ShapeInfo {
        &self.shapes.last().expect("a program has a root shape").1
    }
    /// What the analyses found for each shape node: its distance value and its info.
    pub fn shape_infos(&self) -> &[(Id, ShapeInfo)] {
        &self.shapes
    }
    /// The unions an evaluator may prune ([`group`]).
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }
    /// The Program with no groups: every evaluator evaluates all of it.
    pub fn without_groups(&self) -> Program {
        self.with_groups_where(|_| false)
    }

    /// The Program keeping only the groups `keep` accepts (the others are evaluated whole,
    /// as their chains spell out).
    pub fn with_groups_where(&self, keep: impl Fn(&Group) -> bool) -> Program {
        Program {
            groups: self.groups.iter().filter(|g| keep(g)).cloned().collect(),
            ..self.clone()
        }
    }

    /// The primitives the scene evaluates at every point, unpruned.
    pub fn primitives(&self) -> u64 {
        self.info().primitives as u64
    }

    /// The value of a constant instruction.
    pub fn const_value(&self, id: Id) -> Option<f32> {
        match self.inst(id) {
            Inst::Const(bits) => Some(f32::from_bits(bits)),
            _ => None,
        }
    }

    /// Whether the surface colour depends on the point: a scene of one colour (or of none,
    /// or one set by parameters alone) reads it only for its distance, so that its shading
    /// need not evaluate the scene again.
    pub fn color_varies(&self) -> bool {
        let live = self.live(&[self.outputs.color]);
        self.ids()
            .any(|id| live[id.index()] && self.inst(id) == Inst::Point)
    }

    /// Marks the instructions that `roots` depend on (a single backward pass).
    pub fn live(&self, roots: &[Id]) -> Vec<bool> {
        let mut live = vec![false; self.insts.len()];
        for r in roots {
            live[r.index()] = true;
        }
        for i in (0..self.insts.len()).rev() {
            if live[i] {
                for a in self.insts[i].args() {
                    live[a.index()] = true;
                }
            }
        }
        live
    }

    /// The program restricted to what `roots` need, renumbered densely. Returns it and the new
    /// ids of the roots. Shape annotations whose values are dropped go with them.
    pub fn slice(&self, roots: &[Id]) -> (Program, Vec<Id>) {
        let live = self.live(roots);
        let mut remap = vec![Id(u32::MAX); self.insts.len()];
        let mut insts = Vec::new();
        let mut types = Vec::new();
        for (i, inst) in self.insts.iter().enumerate() {
            if live[i] {
                remap[i] = Id(insts.len() as u32);
                insts.push(inst.map_args(|a| remap[a.index()]));
                types.push(self.types[i]);
            }
        }
        let map = |id: Id| remap[id.index()];
        let new_roots: Vec<Id> = roots.iter().map(|&r| map(r)).collect();
        let outputs = Outputs {
            distance: if live[self.outputs.distance.index()] {
                map(self.outputs.distance)
            } else {
                new_roots[0]
            },
            color: if live[self.outputs.color.index()] {
                map(self.outputs.color)
            } else {
                new_roots[0]
            },
        };
        let mut shapes: Vec<(Id, ShapeInfo)> = self
            .shapes
            .iter()
            .filter(|(id, _)| live[id.index()])
            .map(|(id, info)| (map(*id), info.clone()))
            .collect();
        if shapes.is_empty() || shapes.last().map(|s| s.0) != Some(outputs.distance) {
            shapes.push((outputs.distance, self.info().clone()));
        }
        let groups = self
            .groups
            .iter()
            .filter(|g| live[g.distance.index()] && live[g.point.index()])
            .map(|g| Group {
                point: map(g.point),
                distance: map(g.distance),
                color: g.color.filter(|c| live[c.index()]).map(map),
                ..g.clone()
            })
            .collect();
        let program = Program {
            insts,
            types,
            params: self.params.clone(),
            outputs,
            shapes,
            groups,
        };
        (program, new_roots)
    }

    /// Indices of the parameters that `roots` read.
    pub fn params_used(&self, roots: &[Id]) -> Vec<u32> {
        let live = self.live(roots);
        let mut used: Vec<u32> = self
            .insts
            .iter()
            .enumerate()
            .filter_map(|(i, inst)| match inst {
                Inst::Param(n) if live[i] => Some(*n),
                _ => None,
            })
            .collect();
        used.sort_unstable();
        used.dedup();
        used
    }
}
