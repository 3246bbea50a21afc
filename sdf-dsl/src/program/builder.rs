//! Builds a Program one instruction at a time: type-checks, simplifies, folds constants and
//! shares identical instructions (hash-consing).

use rustc_hash::FxHashMap as HashMap;

use super::{Binary, Id, Inst, Param, Ty, Unary};
use crate::eval::{Lanes, Value, apply};

/// Why an instruction could not be added.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum FoldError {
    /// Folding constants gave NaN or an infinity (naga rejects them in constant expressions).
    NonFinite(&'static str),
    /// Operand types do not fit the operation: a bug in lowering, reported rather than panicking.
    Type(String),
}

#[derive(Default)]
pub(crate) struct Builder {
    pub(crate) insts: Vec<Inst>,
    pub(crate) types: Vec<Ty>,
    map: HashMap<Inst, Id>,
    pub(crate) params: Vec<Param>,
}

impl Builder {
    pub(crate) fn ty(&self, id: Id) -> Ty {
        self.types[id.index()]
    }

    /// The lanes of a constant value (scalar, vector or bool), if it is one.
    pub(crate) fn const_lanes(&self, id: Id) -> Option<Lanes<f32>> {
        let scalar = |id: Id| match self.insts[id.index()] {
            Inst::Const(bits) => Some(f32::from_bits(bits)),
            _ => None,
        };
        match self.insts[id.index()] {
            Inst::Const(bits) => Some([f32::from_bits(bits); 3]),
            Inst::Bool(b) => Some([if b { 1.0 } else { 0.0 }; 3]),
            Inst::Vec2(x, y) => {
                let (x, y) = (scalar(x)?, scalar(y)?);
                Some([x, y, y])
            }
            Inst::Vec3(x, y, z) => Some([scalar(x)?, scalar(y)?, scalar(z)?]),
            _ => None,
        }
    }

    pub(crate) fn const_scalar(&self, id: Id) -> Option<f32> {
        match self.insts[id.index()] {
            Inst::Const(bits) => Some(f32::from_bits(bits)),
            _ => None,
        }
    }

    /// Whether `id` is a constant (scalar or vector) with every lane equal to `value`.
    fn is_const(&self, id: Id, value: f32) -> bool {
        let width = self.ty(id).width();
        self.const_lanes(id)
            .is_some_and(|l| self.ty(id) != Ty::Bool && l[..width].iter().all(|&v| v == value))
    }

    /// The constant zero of a numeric type.
    fn zero(&mut self, ty: Ty) -> Result<Id, FoldError> {
        let z = self.push(Inst::constant(0.0))?;
        match ty {
            Ty::Vec2 => self.push(Inst::Vec2(z, z)),
            Ty::Vec3 => self.push(Inst::Vec3(z, z, z)),
            _ => Ok(z),
        }
    }

    fn type_of(&self, inst: &Inst) -> Result<Ty, FoldError> {
        let ty = |id: Id| self.ty(id);
        let numeric = |id: Id| ty(id) != Ty::Bool;
        let bad = || FoldError::Type(format!("ill-typed instruction {inst:?}"));
        Ok(match *inst {
            Inst::Point => Ty::Vec3,
            Inst::Const(_) | Inst::Param(_) => Ty::F32,
            Inst::Bool(_) => Ty::Bool,
            Inst::Vec2(x, y) if ty(x) == Ty::F32 && ty(y) == Ty::F32 => Ty::Vec2,
            Inst::Vec3(x, y, z) if [x, y, z].iter().all(|&a| ty(a) == Ty::F32) => Ty::Vec3,
            Inst::Extract(v, i) if numeric(v) && (i as usize) < ty(v).width() => Ty::F32,
            Inst::Unary(Unary::Length, a) if numeric(a) => Ty::F32,
            Inst::Unary(_, a) if numeric(a) => ty(a),
            Inst::Binary(Binary::Lt, a, b) if ty(a) == Ty::F32 && ty(b) == Ty::F32 => Ty::Bool,
            Inst::Binary(Binary::Dot, a, b) if numeric(a) && ty(a) == ty(b) => Ty::F32,
            Inst::Binary(_, a, b) if numeric(a) && numeric(b) => {
                let (wa, wb) = (ty(a).width(), ty(b).width());
                if wa == wb || wa == 1 || wb == 1 {
                    Ty::vector(wa.max(wb))
                } else {
                    return Err(bad());
                }
            }
            Inst::Select {
                if_false,
                if_true,
                cond,
            } if ty(cond) == Ty::Bool && ty(if_false) == ty(if_true) && numeric(if_true) => {
                ty(if_true)
            }
            _ => return Err(bad()),
        })
    }

    /// Algebraic identities that return an existing value.
    fn simplify(&mut self, inst: Inst, ty: Ty) -> Result<Option<Id>, FoldError> {
        let same = |b: &Builder, id: Id| b.ty(id) == ty;
        Ok(match inst {
            Inst::Binary(Binary::Add, a, b) if self.is_const(b, 0.0) && same(self, a) => Some(a),
            Inst::Binary(Binary::Add, a, b) if self.is_const(a, 0.0) && same(self, b) => Some(b),
            Inst::Binary(Binary::Sub, a, b) if self.is_const(b, 0.0) && same(self, a) => Some(a),
            Inst::Binary(Binary::Sub, a, b) if self.is_const(a, 0.0) && same(self, b) => {
                Some(self.push(Inst::Unary(Unary::Neg, b))?)
            }
            Inst::Binary(Binary::Mul, a, b) if self.is_const(b, 1.0) && same(self, a) => Some(a),
            Inst::Binary(Binary::Mul, a, b) if self.is_const(a, 1.0) && same(self, b) => Some(b),
            Inst::Binary(Binary::Mul, a, b) if self.is_const(b, -1.0) && same(self, a) => {
                Some(self.push(Inst::Unary(Unary::Neg, a))?)
            }
            Inst::Binary(Binary::Mul, a, b) if self.is_const(a, -1.0) && same(self, b) => {
                Some(self.push(Inst::Unary(Unary::Neg, b))?)
            }
            Inst::Binary(Binary::Mul, a, b) if self.is_const(a, 0.0) || self.is_const(b, 0.0) => {
                Some(self.zero(ty)?)
            }
            Inst::Binary(Binary::Div, a, b) if self.is_const(b, 1.0) && same(self, a) => Some(a),
            Inst::Binary(Binary::Sub, a, b) if a == b => Some(self.zero(ty)?),
            Inst::Binary(Binary::Min | Binary::Max, a, b) if a == b => Some(a),
            Inst::Unary(Unary::Neg, a) => match self.insts[a.index()] {
                Inst::Unary(Unary::Neg, x) => Some(x),
                _ => None,
            },
            Inst::Unary(Unary::Abs, a) => match self.insts[a.index()] {
                Inst::Unary(Unary::Abs, _) => Some(a),
                Inst::Unary(Unary::Neg, x) => Some(self.push(Inst::Unary(Unary::Abs, x))?),
                _ => None,
            },
            Inst::Extract(v, i) => match self.insts[v.index()] {
                Inst::Vec2(x, y) => Some([x, y][i as usize]),
                Inst::Vec3(x, y, z) => Some([x, y, z][i as usize]),
                _ => None,
            },
            Inst::Vec3(x, y, z) => match [x, y, z].map(|c| self.insts[c.index()]) {
                [
                    Inst::Extract(v, 0),
                    Inst::Extract(w, 1),
                    Inst::Extract(u, 2),
                ] if v == w && w == u && self.ty(v) == Ty::Vec3 => Some(v),
                _ => None,
            },
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => match self.insts[cond.index()] {
                _ if if_false == if_true => Some(if_true),
                Inst::Bool(true) => Some(if_true),
                Inst::Bool(false) => Some(if_false),
                _ => None,
            },
            _ => None,
        })
    }

    /// Evaluates an instruction whose operands are all constants.
    fn fold(&mut self, inst: Inst, ty: Ty) -> Result<Option<Id>, FoldError> {
        if matches!(inst, Inst::Const(_) | Inst::Bool(_)) {
            return Ok(None);
        }
        if matches!(inst, Inst::Point | Inst::Param(_)) {
            return Ok(None);
        }
        // Vectors of constants are already in their folded form.
        if matches!(inst, Inst::Vec2(..) | Inst::Vec3(..)) {
            return Ok(None);
        }
        let mut lanes = [(Id::default(), [0.0f32; 3]); 3];
        for (slot, a) in lanes.iter_mut().zip(inst.args()) {
            match self.const_lanes(a) {
                Some(l) => *slot = (a, l),
                None => return Ok(None),
            }
        }
        let get = |id: Id| {
            lanes
                .iter()
                .find(|(a, _)| *a == id)
                .map_or([0.0; 3], |(_, l)| *l)
        };
        let arg_width = inst.args().next().map_or(1, |a| self.ty(a).width());
        let what = inst_name(&inst);
        let value = apply::<f32>(
            inst,
            ty.width(),
            arg_width,
            get,
            |id| get(id)[0] != 0.0,
            &[0.0; 3],
            &[],
        );
        let id = match value {
            Value::Bool(b) => self.push(Inst::Bool(b))?,
            Value::Num(l) => {
                if l[..ty.width()].iter().any(|v| !v.is_finite()) {
                    return Err(FoldError::NonFinite(what));
                }
                let c: Vec<Id> = l[..ty.width()]
                    .iter()
                    .map(|&v| self.push(Inst::constant(v)))
                    .collect::<Result<_, _>>()?;
                match ty {
                    Ty::Vec2 => self.push(Inst::Vec2(c[0], c[1]))?,
                    Ty::Vec3 => self.push(Inst::Vec3(c[0], c[1], c[2]))?,
                    _ => c[0],
                }
            }
        };
        Ok(Some(id))
    }

    pub(crate) fn push(&mut self, inst: Inst) -> Result<Id, FoldError> {
        if let Inst::Const(bits) = inst
            && !f32::from_bits(bits).is_finite()
        {
            return Err(FoldError::NonFinite("constant"));
        }
        let ty = self.type_of(&inst)?;
        if let Some(id) = self.simplify(inst, ty)? {
            return Ok(id);
        }
        if let Some(id) = self.fold(inst, ty)? {
            return Ok(id);
        }
        let inst = match inst {
            Inst::Binary(op, a, b) if op.commutes() && b < a => Inst::Binary(op, b, a),
            other => other,
        };
        if let Some(&id) = self.map.get(&inst) {
            return Ok(id);
        }
        let id = Id(self.insts.len() as u32);
        self.insts.push(inst);
        self.types.push(ty);
        self.map.insert(inst, id);
        Ok(id)
    }
}

fn inst_name(inst: &Inst) -> &'static str {
    match inst {
        Inst::Unary(Unary::Sqrt, _) => "square root",
        Inst::Unary(_, _) => "operation",
        Inst::Binary(Binary::Div, _, _) => "division",
        Inst::Binary(Binary::Mul, _, _) => "multiplication",
        Inst::Binary(Binary::Add | Binary::Sub, _, _) => "addition",
        _ => "operation",
    }
}

#[cfg(test)]
mod tests {
    //! Each simplification rule fires on its pattern and keeps the value the instruction as
    //! written has (signed zeros aside: the rules may turn -0 into 0).

    use super::*;
    use crate::num::ParamRange;

    /// Every value of the builder, in order, at `point` with `params`.
    fn values(b: &Builder, point: Lanes<f32>, params: &[f32]) -> Vec<Value<f32>> {
        let mut out: Vec<Value<f32>> = Vec::new();
        for (i, &inst) in b.insts.iter().enumerate() {
            let v = written(b, inst, b.types[i], &out, point, params);
            out.push(v);
        }
        out
    }

    /// `inst` evaluated as written, over values computed so far.
    fn written(
        b: &Builder,
        inst: Inst,
        ty: Ty,
        done: &[Value<f32>],
        point: Lanes<f32>,
        params: &[f32],
    ) -> Value<f32> {
        let num = |id: Id| match done[id.index()] {
            Value::Num(l) => l,
            Value::Bool(_) => panic!("{id:?} is a bool"),
        };
        let cond = |id: Id| match done[id.index()] {
            Value::Bool(c) => c,
            Value::Num(_) => panic!("{id:?} is a number"),
        };
        let arg_width = inst.args().next().map_or(1, |a| b.ty(a).width());
        apply(inst, ty.width(), arg_width, num, cond, &point, params)
    }

    fn same(a: &Value<f32>, b: &Value<f32>, width: usize) -> bool {
        match (a, b) {
            (Value::Num(a), Value::Num(b)) => a[..width] == b[..width],
            (Value::Bool(a), Value::Bool(b)) => a == b,
            _ => false,
        }
    }

    #[test]
    fn every_rule_fires_and_keeps_the_value() {
        let mut b = Builder::default();
        for name in ["x", "y"] {
            b.params.push(Param {
                name: name.into(),
                default: 1.0,
                range: ParamRange::new(-10.0, 10.0),
            });
        }
        let push = |b: &mut Builder, inst: Inst| b.push(inst).expect("well typed");
        let x = push(&mut b, Inst::Param(0));
        let y = push(&mut b, Inst::Param(1));
        let p = push(&mut b, Inst::Point);
        let zero = push(&mut b, Inst::constant(0.0));
        let one = push(&mut b, Inst::constant(1.0));
        let minus_one = push(&mut b, Inst::constant(-1.0));
        let yes = push(&mut b, Inst::Bool(true));
        let no = push(&mut b, Inst::Bool(false));
        let v = push(&mut b, Inst::Vec3(x, y, x));
        let less = push(&mut b, Inst::Binary(Binary::Lt, x, y));
        let neg_x = push(&mut b, Inst::Unary(Unary::Neg, x));
        let abs_x = push(&mut b, Inst::Unary(Unary::Abs, x));
        let px = push(&mut b, Inst::Extract(p, 0));
        let py = push(&mut b, Inst::Extract(p, 1));
        let pz = push(&mut b, Inst::Extract(p, 2));
        let bin = |op, a, c| Inst::Binary(op, a, c);
        let cases = [
            ("x + 0", bin(Binary::Add, x, zero)),
            ("0 + x", bin(Binary::Add, zero, x)),
            ("x - 0", bin(Binary::Sub, x, zero)),
            ("0 - x", bin(Binary::Sub, zero, x)),
            ("x * 1", bin(Binary::Mul, x, one)),
            ("1 * x", bin(Binary::Mul, one, x)),
            ("x * -1", bin(Binary::Mul, x, minus_one)),
            ("-1 * x", bin(Binary::Mul, minus_one, x)),
            ("x * 0", bin(Binary::Mul, x, zero)),
            ("0 * p", bin(Binary::Mul, zero, p)),
            ("x / 1", bin(Binary::Div, x, one)),
            ("x - x", bin(Binary::Sub, x, x)),
            ("min(x, x)", bin(Binary::Min, x, x)),
            ("max(x, x)", bin(Binary::Max, x, x)),
            ("-(-x)", Inst::Unary(Unary::Neg, neg_x)),
            ("abs(abs(x))", Inst::Unary(Unary::Abs, abs_x)),
            ("abs(-x)", Inst::Unary(Unary::Abs, neg_x)),
            ("vec3(x, y, x).y", Inst::Extract(v, 1)),
            ("vec3(p.x, p.y, p.z)", Inst::Vec3(px, py, pz)),
            (
                "select(x, x, x < y)",
                Inst::Select {
                    if_false: x,
                    if_true: x,
                    cond: less,
                },
            ),
            (
                "select(x, y, true)",
                Inst::Select {
                    if_false: x,
                    if_true: y,
                    cond: yes,
                },
            ),
            (
                "select(x, y, false)",
                Inst::Select {
                    if_false: x,
                    if_true: y,
                    cond: no,
                },
            ),
        ];
        for (what, inst) in cases {
            let ty = b.type_of(&inst).expect("well typed");
            let id = push(&mut b, inst);
            assert_ne!(b.insts[id.index()], inst, "{what}: no rule fired");
            for (xv, yv) in [
                (-2.5, 1.5),
                (-0.0, -4.0),
                (0.0, 0.25),
                (0.7, 0.7),
                (3.0, -1e-3),
            ] {
                let (point, params) = ([0.3, -1.2, 2.0], [xv, yv]);
                let all = values(&b, point, &params);
                let expected = written(&b, inst, ty, &all, point, &params);
                assert!(
                    same(&all[id.index()], &expected, ty.width()),
                    "{what} at x = {xv}, y = {yv}"
                );
            }
        }
    }

    /// `min` and `max` keep their operands in the order written (the first wins ties, so a
    /// union's chain keeps its earlier member), while `+` is put in a canonical order.
    #[test]
    fn min_and_max_keep_their_operands_in_order() {
        let mut b = Builder::default();
        let p = b.push(Inst::Point).expect("a point");
        let x = b.push(Inst::Extract(p, 0)).expect("x");
        let y = b.push(Inst::Extract(p, 1)).expect("y");
        for op in [Binary::Min, Binary::Max] {
            let id = b.push(Inst::Binary(op, y, x)).expect("well typed");
            assert_eq!(b.insts[id.index()], Inst::Binary(op, y, x), "{op:?}");
        }
        let sum = b.push(Inst::Binary(Binary::Add, y, x)).expect("well typed");
        assert_eq!(b.insts[sum.index()], Inst::Binary(Binary::Add, x, y));
    }
}
