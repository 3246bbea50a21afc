//! The forward-mode gradient of the distance, as WGSL: the same rules as the CPU's `Dual`
//! numbers (`sdf_dsl::eval::Dual`), instruction by instruction.
//!
//! Each value `vN` with a non-zero derivative gets `gN`: a `vec3<f32>` (d/dp of a scalar) or a
//! matrix whose column j is d/dp of lane j (`mat2x3<f32>`, `mat3x3<f32>`). Values whose
//! derivative is zero (constants, parameters, rounding) get none, so nothing is computed for
//! them.

use rustc_hash::FxHashMap as HashMap;
use sdf_dsl::program::group::Outside;
use sdf_dsl::program::{Binary, Id, Inst, Ty, Unary};

use super::chunk::Stmt;
use super::{Printer, literal, wgsl_type};

const ZERO: &str = "vec3<f32>(0.0)";

use sdf_dsl::program::TINY;

/// A value whose gradient comes without its instructions.
pub(crate) enum Given {
    /// A group's output: `function(p, q)` returns its gradient and value as a `vec4<f32>`
    /// (as `sdf_grad` does), `q` the group's point.
    Call { function: String, point: Id },
    /// An input of the function (a link's operand), its gradient under this name.
    Seed(String),
}

/// The statements of a gradient function (`sdf_grad`, or a group's form or link) and the
/// expression it returns, `vec4<f32>(gradient, value)` of `root`; the values in `given` come
/// without their instructions (and then a group's output makes its group's members dead).
pub(crate) fn statements(
    printer: &mut Printer,
    root: Id,
    given: &HashMap<Id, Given>,
) -> (Vec<Stmt>, String) {
    printer.clear_inlining();
    let program = printer.program;
    let live = if given.values().any(|g| matches!(g, Given::Call { .. })) {
        Outside::new(program, &[root]).live
    } else {
        program.live(&[root])
    };
    // The text of d/dp of each lane of each value, `None` where it is zero. A lane that is
    // just another value's lane (extraction, vector construction, `x + 0`) is an alias, not
    // a new `let`.
    let mut grads: Vec<Option<Vec<Option<String>>>> = vec![None; program.len()];
    let mut stmts = Vec::new();
    for id in program.ids() {
        if !live[id.index()] {
            continue;
        }
        match given.get(&id) {
            Some(Given::Call { function, point }) => {
                let both = format!("v{}_g", id.index());
                stmts.push(Stmt {
                    name: both.clone(),
                    ty: "vec4<f32>".into(),
                    text: format!("{function}(p, {})", printer.operand(*point)),
                });
                stmts.push(Stmt {
                    name: format!("v{}", id.index()),
                    ty: "f32".into(),
                    text: format!("{both}.w"),
                });
                grads[id.index()] = Some(vec![Some(format!("{both}.xyz"))]);
                continue;
            }
            Some(Given::Seed(name)) => {
                grads[id.index()] = Some(vec![Some(name.clone())]);
                continue;
            }
            None => {}
        }
        if !printer.is_inline(id) {
            let ty = wgsl_type(program.ty(id)).into();
            stmts.push(Stmt {
                name: format!("v{}", id.index()),
                ty,
                text: printer.expr(id),
            });
        }
        if program.ty(id) == Ty::Bool {
            continue;
        }
        let width = program.ty(id).width();
        let lanes: Vec<Option<String>> = (0..width)
            .map(|j| lane_grad(printer, &grads, id, j))
            .collect();
        if lanes.iter().all(Option::is_none) {
            continue;
        }
        let simple = |l: &Option<String>| l.as_deref().is_none_or(is_name);
        if lanes.iter().all(simple) {
            grads[id.index()] = Some(lanes);
            continue;
        }
        let name = format!("g{}", id.index());
        let (text, ty, named) = if width == 1 {
            (
                lanes[0].clone().expect("checked"),
                "vec3<f32>".to_string(),
                vec![Some(name.clone())],
            )
        } else {
            let cols: Vec<String> = lanes
                .iter()
                .map(|l| l.clone().unwrap_or_else(|| ZERO.into()))
                .collect();
            let named = (0..width).map(|j| Some(format!("{name}[{j}]"))).collect();
            (
                format!("mat{width}x3<f32>({})", cols.join(", ")),
                format!("mat{width}x3<f32>"),
                named,
            )
        };
        stmts.push(Stmt { name, ty, text });
        grads[id.index()] = Some(named);
    }
    let g = grads[root.index()]
        .as_ref()
        .and_then(|l| l[0].clone())
        .unwrap_or_else(|| ZERO.into());
    (stmts, format!("vec4<f32>({g}, {})", printer.operand(root)))
}

/// Whether a gradient text names a value (or a constant) rather than computing one.
fn is_name(s: &str) -> bool {
    s.chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '[' || c == ']')
        || UNIT.contains(&s)
}

const UNIT: [&str; 3] = [
    "vec3<f32>(1.0, 0.0, 0.0)",
    "vec3<f32>(0.0, 1.0, 0.0)",
    "vec3<f32>(0.0, 0.0, 1.0)",
];

type Grads = [Option<Vec<Option<String>>>];

/// d/dp of lane `j` of value `a`, if not known to be zero (scalars broadcast).
fn grad(grads: &Grads, printer: &Printer, a: Id, j: usize) -> Option<String> {
    let lanes = grads[a.index()].as_ref()?;
    let j = if printer.program.ty(a).width() == 1 {
        0
    } else {
        j
    };
    lanes[j].clone()
}

fn sum(a: Option<String>, b: Option<String>, minus: bool) -> Option<String> {
    let op = if minus { "-" } else { "+" };
    match (a, b) {
        (None, None) => None,
        (Some(a), None) => Some(a),
        (None, Some(b)) => Some(if minus { format!("-{b}") } else { b }),
        (Some(a), Some(b)) => Some(format!("{a} {op} {b}")),
    }
}

fn scaled(g: Option<String>, factor: &str) -> Option<String> {
    match factor {
        "0.0" => None,
        "1.0" => g,
        _ => g.map(|g| {
            if is_name(&g) {
                format!("{g} * {factor}")
            } else {
                format!("({g}) * {factor}")
            }
        }),
    }
}

fn or_zero(g: &Option<String>) -> String {
    g.clone().unwrap_or_else(|| ZERO.into())
}

/// The derivative of lane `j` of instruction `id`.
fn lane_grad(printer: &Printer, has: &Grads, id: Id, j: usize) -> Option<String> {
    let program = printer.program;
    // Lane `k` of operand `pos`, `a` (a helper, a form or a link renames some operands).
    let at = |pos: u8, a: Id, k: usize| match printer.arg_names.get(&(id, pos)) {
        Some(name) if program.ty(a).width() == 1 => name.clone(),
        Some(name) => format!("({name}).{}", ["x", "y", "z"][k]),
        None => printer.lane(a, k),
    };
    let v = |pos: u8, a: Id| at(pos, a, j);
    let g = |a: Id| grad(has, printer, a, j);
    match program.inst(id) {
        Inst::Point => Some(UNIT[j].into()),
        Inst::Const(_) | Inst::Bool(_) | Inst::Param(_) => None,
        Inst::Vec2(x, y) => g([x, y][j]),
        Inst::Vec3(x, y, z) => g([x, y, z][j]),
        Inst::Extract(vec, k) => grad(has, printer, vec, k as usize),
        Inst::Unary(op, a) => match op {
            Unary::Neg => g(a).map(|d| format!("-{d}")),
            Unary::Abs => g(a).map(|d| format!("select({d}, -{d}, {} < 0.0)", v(0, a))),
            Unary::Sqrt => g(a).map(|d| {
                let r = printer.lane(id, j);
                format!(
                    "select({ZERO}, ({d}) * (0.5 / max({r}, {})), {r} > 0.0)",
                    literal(TINY)
                )
            }),
            Unary::Sin => scaled(g(a), &format!("cos{}", printer.reduced(&v(0, a)))),
            Unary::Cos => scaled(g(a), &format!("(-sin{})", printer.reduced(&v(0, a)))),
            Unary::Round | Unary::Sign => None,
            Unary::Length => {
                let width = program.ty(a).width();
                let terms = (0..width).fold(None, |acc, k| {
                    let t = scaled(grad(has, printer, a, k), &at(0, a, k));
                    sum(acc, t, false)
                });
                let r = printer.operand(id);
                terms.map(|t| {
                    format!(
                        "select({ZERO}, ({t}) / max({r}, {}), {r} > 0.0)",
                        literal(TINY)
                    )
                })
            }
        },
        Inst::Binary(op, a, b) => match op {
            Binary::Add => sum(g(a), g(b), false),
            Binary::Sub => sum(g(a), g(b), true),
            Binary::Mul => sum(scaled(g(a), &v(1, b)), scaled(g(b), &v(0, a)), false),
            Binary::Div => {
                let r = printer.lane(id, j);
                sum(g(a), scaled(g(b), &r), true).map(|n| format!("({n}) / {}", v(1, b)))
            }
            Binary::Min | Binary::Max => {
                let (da, db) = (g(a), g(b));
                if da.is_none() && db.is_none() {
                    return None;
                }
                let cmp = if op == Binary::Min { "<" } else { ">" };
                Some(format!(
                    "select({}, {}, {} {cmp} {})",
                    or_zero(&da),
                    or_zero(&db),
                    v(1, b),
                    v(0, a)
                ))
            }
            Binary::Dot => {
                let width = program.ty(a).width();
                (0..width).fold(None, |acc, k| {
                    let da = scaled(grad(has, printer, a, k), &at(1, b, k));
                    let db = scaled(grad(has, printer, b, k), &at(0, a, k));
                    sum(sum(acc, da, false), db, false)
                })
            }
            Binary::Lt => None,
        },
        Inst::Select {
            if_false,
            if_true,
            cond,
        } => {
            let (df, dt) = (g(if_false), g(if_true));
            if df.is_none() && dt.is_none() {
                return None;
            }
            Some(format!(
                "select({}, {}, {})",
                or_zero(&df),
                or_zero(&dt),
                printer
                    .arg_names
                    .get(&(id, 2))
                    .cloned()
                    .unwrap_or_else(|| printer.operand(cond))
            ))
        }
    }
}
