//! A small expression language over the [`Builder`], so that lowering reads like the shader
//! formulas it comes from (`(p.abs() - half).max(0.0).length()`).
//!
//! Instructions are added as the expressions are built; the first error (a non-finite fold)
//! is kept in the context and later ones are ignored, so formulas need no `?` on every step.

use std::cell::RefCell;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::builder::{Builder, FoldError};
use super::{Binary, Id, Inst, Ty, Unary};

use super::TINY;

pub(crate) struct Cx {
    pub(crate) builder: RefCell<Builder>,
    pub(crate) error: RefCell<Option<FoldError>>,
}

/// A value of the Program being built.
#[derive(Clone, Copy)]
pub(crate) struct E<'c> {
    pub(crate) id: Id,
    cx: &'c Cx,
}

impl Cx {
    pub(crate) fn new() -> Cx {
        Cx {
            builder: RefCell::new(Builder::default()),
            error: RefCell::new(None),
        }
    }

    pub(crate) fn fail(&self, e: FoldError) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    pub(crate) fn push(&self, inst: Inst) -> E<'_> {
        let result = self.builder.borrow_mut().push(inst);
        let id = match result {
            Ok(id) => id,
            Err(e) => {
                self.fail(e);
                self.builder
                    .borrow_mut()
                    .push(Inst::constant(0.0))
                    .expect("zero is a valid constant")
            }
        };
        E { id, cx: self }
    }

    pub(crate) fn e(&self, id: Id) -> E<'_> {
        E { id, cx: self }
    }

    pub(crate) fn c(&self, v: f32) -> E<'_> {
        self.push(Inst::constant(v))
    }

    pub(crate) fn vec2(&self, x: E<'_>, y: E<'_>) -> E<'_> {
        self.push(Inst::Vec2(x.id, y.id))
    }

    pub(crate) fn vec3(&self, x: E<'_>, y: E<'_>, z: E<'_>) -> E<'_> {
        self.push(Inst::Vec3(x.id, y.id, z.id))
    }

    pub(crate) fn vec3c(&self, v: [f32; 3]) -> E<'_> {
        self.vec3(self.c(v[0]), self.c(v[1]), self.c(v[2]))
    }

    /// `if cond { t } else { f }`.
    pub(crate) fn select<'c>(&'c self, cond: E<'c>, t: E<'c>, f: E<'c>) -> E<'c> {
        self.push(Inst::Select {
            if_false: f.id,
            if_true: t.id,
            cond: cond.id,
        })
    }
}

impl<'c> E<'c> {
    pub(crate) fn ty(self) -> Ty {
        self.cx.builder.borrow().ty(self.id)
    }
    pub(crate) fn as_const(self) -> Option<f32> {
        self.cx.builder.borrow().const_scalar(self.id)
    }
    fn un(self, op: Unary) -> E<'c> {
        self.cx.push(Inst::Unary(op, self.id))
    }
    fn bin(self, op: Binary, o: E<'c>) -> E<'c> {
        self.cx.push(Inst::Binary(op, self.id, o.id))
    }
    pub(crate) fn x(self) -> E<'c> {
        self.cx.push(Inst::Extract(self.id, 0))
    }
    pub(crate) fn y(self) -> E<'c> {
        self.cx.push(Inst::Extract(self.id, 1))
    }
    pub(crate) fn z(self) -> E<'c> {
        self.cx.push(Inst::Extract(self.id, 2))
    }
    pub(crate) fn comp(self, i: usize) -> E<'c> {
        self.cx.push(Inst::Extract(self.id, i as u8))
    }
    pub(crate) fn xy(self) -> E<'c> {
        self.cx.vec2(self.x(), self.y())
    }
    pub(crate) fn xz(self) -> E<'c> {
        self.cx.vec2(self.x(), self.z())
    }
    pub(crate) fn abs(self) -> E<'c> {
        self.un(Unary::Abs)
    }
    pub(crate) fn sqrt(self) -> E<'c> {
        self.un(Unary::Sqrt)
    }
    pub(crate) fn sin(self) -> E<'c> {
        self.un(Unary::Sin)
    }
    pub(crate) fn cos(self) -> E<'c> {
        self.un(Unary::Cos)
    }
    pub(crate) fn round(self) -> E<'c> {
        self.un(Unary::Round)
    }
    pub(crate) fn sign(self) -> E<'c> {
        self.un(Unary::Sign)
    }
    pub(crate) fn length(self) -> E<'c> {
        self.un(Unary::Length)
    }
    pub(crate) fn dot(self, o: E<'c>) -> E<'c> {
        self.bin(Binary::Dot, o)
    }
    pub(crate) fn min(self, o: impl IntoE<'c>) -> E<'c> {
        let o = o.into_e(self.cx);
        self.bin(Binary::Min, o)
    }
    pub(crate) fn max(self, o: impl IntoE<'c>) -> E<'c> {
        let o = o.into_e(self.cx);
        self.bin(Binary::Max, o)
    }
    pub(crate) fn clamp(self, lo: impl IntoE<'c>, hi: impl IntoE<'c>) -> E<'c> {
        self.max(lo).min(hi)
    }
    pub(crate) fn lt(self, o: impl IntoE<'c>) -> E<'c> {
        let o = o.into_e(self.cx);
        self.bin(Binary::Lt, o)
    }
    pub(crate) fn gt(self, o: impl IntoE<'c>) -> E<'c> {
        let o = o.into_e(self.cx);
        o.bin(Binary::Lt, self)
    }
    /// Largest component.
    pub(crate) fn max_comp(self) -> E<'c> {
        match self.ty().width() {
            2 => self.x().max(self.y()),
            3 => self.x().max(self.y().max(self.z())),
            _ => self,
        }
    }
    /// Smallest component.
    pub(crate) fn min_comp(self) -> E<'c> {
        match self.ty().width() {
            2 => self.x().min(self.y()),
            3 => self.x().min(self.y().min(self.z())),
            _ => self,
        }
    }
    pub(crate) fn dot2(self) -> E<'c> {
        self.dot(self)
    }
    /// A divisor that cannot be zero: each lane of magnitude below [`TINY`] becomes TINY.
    fn guarded(self) -> E<'c> {
        let cx = self.cx;
        let guard = |v: E<'c>| cx.select(v.abs().lt(TINY), cx.c(TINY), v);
        match self.ty().width() {
            2 => cx.vec2(guard(self.x()), guard(self.y())),
            3 => cx.vec3(guard(self.x()), guard(self.y()), guard(self.z())),
            _ => guard(self),
        }
    }
}

/// Things that can stand for a value in a formula: values and f32 constants.
pub(crate) trait IntoE<'c> {
    fn into_e(self, cx: &'c Cx) -> E<'c>;
}
impl<'c> IntoE<'c> for E<'c> {
    fn into_e(self, _: &'c Cx) -> E<'c> {
        self
    }
}
impl<'c> IntoE<'c> for f32 {
    fn into_e(self, cx: &'c Cx) -> E<'c> {
        cx.c(self)
    }
}

macro_rules! e_binop {
    ($trait:ident, $method:ident, $op:ident) => {
        impl<'c, T: IntoE<'c>> $trait<T> for E<'c> {
            type Output = E<'c>;
            fn $method(self, o: T) -> E<'c> {
                let o = o.into_e(self.cx);
                self.bin(Binary::$op, o)
            }
        }
        impl<'c> $trait<E<'c>> for f32 {
            type Output = E<'c>;
            fn $method(self, o: E<'c>) -> E<'c> {
                o.cx.c(self).bin(Binary::$op, o)
            }
        }
    };
}
e_binop!(Add, add, Add);
e_binop!(Sub, sub, Sub);
e_binop!(Mul, mul, Mul);

impl<'c, T: IntoE<'c>> Div<T> for E<'c> {
    type Output = E<'c>;
    /// Division by a constant becomes a multiplication by its reciprocal (a zero constant is a
    /// fold error); by anything else, a guarded division.
    fn div(self, o: T) -> E<'c> {
        let o = o.into_e(self.cx);
        let lanes = constant_lanes(o);
        match lanes {
            Some(l) if l.contains(&0.0) => {
                self.cx.fail(FoldError::NonFinite("division by zero"));
                self
            }
            Some(l) => {
                let w = o.ty().width();
                let recip = match w {
                    1 => self.cx.c(1.0 / l[0]),
                    2 => self.cx.vec2(self.cx.c(1.0 / l[0]), self.cx.c(1.0 / l[1])),
                    _ => self.cx.vec3c([1.0 / l[0], 1.0 / l[1], 1.0 / l[2]]),
                };
                self * recip
            }
            None => self.bin(Binary::Div, o.guarded()),
        }
    }
}

impl<'c> Div<E<'c>> for f32 {
    type Output = E<'c>;
    fn div(self, o: E<'c>) -> E<'c> {
        o.cx.c(self) / o
    }
}

impl<'c> Neg for E<'c> {
    type Output = E<'c>;
    fn neg(self) -> E<'c> {
        self.un(Unary::Neg)
    }
}

/// The lanes of a constant scalar or vector (without adding instructions).
fn constant_lanes(e: E<'_>) -> Option<Vec<f32>> {
    let w = e.ty().width();
    let lanes = e.cx.builder.borrow().const_lanes(e.id)?;
    Some(lanes[..w].to_vec())
}
