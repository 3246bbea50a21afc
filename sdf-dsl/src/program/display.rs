//! The text form of a Program, one instruction a line, as Cranelift prints its IR:
//!
//! ```text
//! v0 = point
//! v1 = length v0
//! v2 = const 1.0
//! v3 = sub v1, v2
//! ```

use std::fmt;

use super::{Inst, Program};

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in self.params() {
            writeln!(f, "param {} = {:?} in {}", p.name, p.default, p.range)?;
        }
        for id in self.ids() {
            write!(f, "{id} = ")?;
            match self.inst(id) {
                Inst::Point => write!(f, "point")?,
                Inst::Const(bits) => write!(f, "const {:?}", f32::from_bits(bits))?,
                Inst::Bool(b) => write!(f, "const {b}")?,
                Inst::Param(n) => write!(f, "param {}", self.params()[n as usize].name)?,
                Inst::Vec2(x, y) => write!(f, "vec2 {x}, {y}")?,
                Inst::Vec3(x, y, z) => write!(f, "vec3 {x}, {y}, {z}")?,
                Inst::Extract(v, i) => write!(f, "extract {v}.{}", ["x", "y", "z"][i as usize])?,
                Inst::Unary(op, a) => write!(f, "{} {a}", format!("{op:?}").to_lowercase())?,
                Inst::Binary(op, a, b) => {
                    write!(f, "{} {a}, {b}", format!("{op:?}").to_lowercase())?
                }
                Inst::Select {
                    if_false,
                    if_true,
                    cond,
                } => write!(f, "select {cond} ? {if_true} : {if_false}")?,
            }
            writeln!(f, "  ; {:?}", self.ty(id))?;
        }
        let out = self.outputs();
        writeln!(f, "distance {}, color {}", out.distance, out.color)
    }
}
