//! The Rust backend: a Program's distance as one straight-line Rust function, for `sdf!{}`.
//!
//! Every lane of every instruction is computed by the evaluators' own `Lane` method, so the
//! native function computes exactly what the interpreter computes, in whatever lane type it is
//! instantiated with (f32 and f64, or the interpreter's others), while rustc inlines and
//! optimises it like hand-written code. A vector's lanes are separate values (the code needs no
//! vector type); vectors and extractions are only renamings; the point, constants and
//! parameters are written where they are used.
//!
//! The values live in two arrays of slots (`s` for numbers, `c` for comparisons), not in one
//! `let` each: a `let` opens a scope that lasts to the end of the function, so a function of
//! 100,000 `let`s nests 100,000 scopes, which overflows rustc's stack when it writes debug
//! information (a 1,000-term union already did). A slot is reused once its value is dead.
//! Instructions run in the Program's order or, where that keeps more than `MAX_SLOTS` (64)
//! values alive at once (a long union computes all its terms before its chain of minimums),
//! depth-first from the result, the operand with the longest chain behind it first, so that
//! even a 10,000-term union needs a handful of slots. The slot indices are constants, so the
//! optimiser keeps the slots in registers. A long function is cut into parts of `PART`
//! (1,000) statements that take the slots by reference (rustc's and LLVM's work on one
//! function grows faster than its length).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use sdf_dsl::program::{Binary, Id, Inst, Program, Unary};

/// The most statements of one generated function; longer code is cut into parts.
pub(crate) const PART: usize = 1000;

/// A finite f32 as a Rust expression (`1.5f32`, `-0.25f32`).
pub(crate) fn f32_literal(v: f32) -> TokenStream {
    let lit = Literal::f32_suffixed(v.abs());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// A lane value as an operand.
#[derive(Clone, Copy, PartialEq)]
enum Operand {
    /// Computed into a slot: its value number (an index into the values table).
    Value(usize),
    /// Lane `l` of the point.
    Point(usize),
    Const(f32),
    Bool(bool),
    Param(usize),
}

/// One computed lane: what it applies, to which operands, and whether it is a comparison.
struct Op {
    code: OpCode,
    args: Vec<Operand>,
    boolean: bool,
}

enum OpCode {
    Unary(&'static str),
    Binary(&'static str),
    Length,
    Dot,
    Lt,
    Select,
}

/// How many number slots the Program's own order may take before the depth-first order is
/// tried: the Program's order keeps all the terms of a union alive until its chain of
/// minimums, but runs a few percent faster where they are few.
const MAX_SLOTS: usize = 64;

/// `fn #name<L: #krate::eval::Lane>(p: [L; 3], params: &[L; N]) -> L`, the signed distance
/// of `program`, N its number of parameters (in `Program::params` order).
pub fn distance_function(program: &Program, name: &Ident, krate: &TokenStream) -> TokenStream {
    let (program, roots) = program.slice(&[program.outputs().distance]);
    let n = program.params().len();
    let mut code = straight_line(&program, roots[0], program.ids().collect());
    if code.slots[0] > MAX_SLOTS {
        let deep = straight_line(&program, roots[0], depth_first(&program, roots[0]));
        if deep.slots[0] < code.slots[0] {
            code = deep;
        }
    }
    let Code {
        statements,
        slots: [numbers, comparisons],
        result,
    } = code;
    let body = if statements.len() <= PART {
        quote!(#(#statements)*)
    } else {
        // The same statements in parts, each reading and writing the slots by reference.
        let mut body = TokenStream::new();
        for (i, part) in statements.chunks(PART).enumerate() {
            let f = Ident::new(&format!("part_{i}"), Span::call_site());
            body.extend(quote! {
                #[allow(unused_variables)]
                fn #f<L: #krate::eval::Lane>(
                    p: &[L; 3],
                    params: &[L; #n],
                    s: &mut [L; #numbers],
                    c: &mut [L::Bool; #comparisons],
                ) {
                    #(#part)*
                }
                #f(&p, params, &mut s, &mut c);
            });
        }
        body
    };
    quote! {
        #[allow(unused_variables, unused_mut, unused_assignments, clippy::all, clippy::pedantic)]
        fn #name<L: #krate::eval::Lane>(p: [L; 3], params: &[L; #n]) -> L {
            let mut s: [L; #numbers] = [L::from_f32(0.0); #numbers];
            let mut c: [L::Bool; #comparisons] = [L::truth(false); #comparisons];
            #body
            #result
        }
    }
}

/// The instructions depth-first from `root`, by an explicit stack; the operand with the
/// longest chain behind it first, so that a long chain is walked down before the short
/// branches hanging off it are computed (and each is computed just before it is used).
fn depth_first(program: &Program, root: Id) -> Vec<Id> {
    // The longest chain of instructions behind each one (arguments come first in a Program).
    let mut height = vec![0usize; program.len()];
    for id in program.ids() {
        height[id.index()] = program
            .inst(id)
            .args()
            .map(|a| height[a.index()] + 1)
            .max()
            .unwrap_or(0);
    }
    let mut order = Vec::new();
    let mut done = vec![false; program.len()];
    let mut stack = vec![(root, false)];
    while let Some((id, expanded)) = stack.pop() {
        if done[id.index()] {
            continue;
        }
        if expanded {
            done[id.index()] = true;
            order.push(id);
            continue;
        }
        stack.push((id, true));
        let mut args: Vec<Id> = program
            .inst(id)
            .args()
            .filter(|a| !done[a.index()])
            .collect();
        args.sort_by_key(|a| height[a.index()]);
        stack.extend(args.into_iter().map(|a| (a, false)));
    }
    order
}

/// The statements computing `root` with the instructions in `order` (each after its
/// operands), the slots they need (numbers, comparisons), and the result's expression.
struct Code {
    statements: Vec<TokenStream>,
    slots: [usize; 2],
    result: TokenStream,
}

fn straight_line(program: &Program, root: Id, order: Vec<Id>) -> Code {
    let width = |id: Id| program.ty(id).width();
    // Every lane of every scheduled instruction as an operand; the computed ones as ops.
    let mut lanes: Vec<Vec<Operand>> = vec![Vec::new(); program.len()];
    let mut ops: Vec<Op> = Vec::new();
    for &id in &order {
        let w = width(id);
        let arg = |a: Id, l: usize| lanes[a.index()][l.min(width(a) - 1)];
        let computed = |code: OpCode, args: Vec<Operand>, boolean: bool| Op {
            code,
            args,
            boolean,
        };
        // Values are numbered in the order they are computed, across instructions.
        let base = ops.len();
        let mut new_ops: Vec<Op> = Vec::new();
        let operands: Vec<Operand> = match program.inst(id) {
            Inst::Point => (0..3).map(Operand::Point).collect(),
            Inst::Const(bits) => vec![Operand::Const(f32::from_bits(bits))],
            Inst::Bool(b) => vec![Operand::Bool(b)],
            Inst::Param(i) => vec![Operand::Param(i as usize)],
            Inst::Vec2(x, y) => vec![arg(x, 0), arg(y, 0)],
            Inst::Vec3(x, y, z) => vec![arg(x, 0), arg(y, 0), arg(z, 0)],
            Inst::Extract(v, i) => vec![lanes[v.index()][i as usize]],
            Inst::Unary(Unary::Length, a) => {
                let args = (0..width(a)).map(|l| arg(a, l)).collect();
                new_ops.push(computed(OpCode::Length, args, false));
                vec![Operand::Value(base)]
            }
            Inst::Binary(Binary::Dot, a, b) => {
                let args = (0..width(a)).flat_map(|l| [arg(a, l), arg(b, l)]).collect();
                new_ops.push(computed(OpCode::Dot, args, false));
                vec![Operand::Value(base)]
            }
            Inst::Binary(Binary::Lt, a, b) => {
                new_ops.push(computed(OpCode::Lt, vec![arg(a, 0), arg(b, 0)], true));
                vec![Operand::Value(base)]
            }
            Inst::Unary(op, a) => {
                let f = match op {
                    Unary::Neg => "neg",
                    Unary::Abs => "abs",
                    Unary::Sqrt => "sqrt",
                    Unary::Sin => "sin",
                    Unary::Cos => "cos",
                    Unary::Round => "round",
                    Unary::Sign => "sign",
                    Unary::Length => unreachable!("handled above"),
                };
                (0..w)
                    .map(|l| {
                        new_ops.push(computed(OpCode::Unary(f), vec![arg(a, l)], false));
                        Operand::Value(base + new_ops.len() - 1)
                    })
                    .collect()
            }
            Inst::Binary(op, a, b) => {
                let f = match op {
                    Binary::Add => "add",
                    Binary::Sub => "sub",
                    Binary::Mul => "mul",
                    Binary::Div => "div",
                    Binary::Min => "min",
                    Binary::Max => "max",
                    Binary::Lt | Binary::Dot => unreachable!("handled above"),
                };
                // A scalar operand is broadcast to the other's width.
                (0..w)
                    .map(|l| {
                        let args = vec![arg(a, l), arg(b, l)];
                        new_ops.push(computed(OpCode::Binary(f), args, false));
                        Operand::Value(base + new_ops.len() - 1)
                    })
                    .collect()
            }
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => (0..w)
                .map(|l| {
                    let args = vec![arg(cond, 0), arg(if_true, l), arg(if_false, l)];
                    new_ops.push(computed(OpCode::Select, args, false));
                    Operand::Value(base + new_ops.len() - 1)
                })
                .collect(),
        };
        lanes[id.index()] = operands;
        ops.extend(new_ops);
    }
    let result = lanes[root.index()][0];

    // How often each value is read by a value that is itself read (the result once, by the
    // return): backwards, as operands come before what reads them.
    let mut uses = vec![0usize; ops.len()];
    if let Operand::Value(v) = result {
        uses[v] += 1;
    }
    for (v, op) in ops.iter().enumerate().rev() {
        if uses[v] > 0 {
            for a in &op.args {
                if let Operand::Value(u) = *a {
                    uses[u] += 1;
                }
            }
        }
    }

    // Slots: a value takes a free slot of its kind and gives it back after its last read.
    let mut slot = vec![usize::MAX; ops.len()];
    let mut free: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    let mut count = [0usize; 2];
    let mut statements: Vec<TokenStream> = Vec::new();
    let operand = |o: Operand, slot: &[usize], ops: &[Op]| -> TokenStream {
        match o {
            Operand::Value(v) => {
                let i = Literal::usize_unsuffixed(slot[v]);
                if ops[v].boolean {
                    quote!(c[#i])
                } else {
                    quote!(s[#i])
                }
            }
            Operand::Point(l) => {
                let l = Literal::usize_unsuffixed(l);
                quote!(p[#l])
            }
            Operand::Const(v) => {
                let lit = f32_literal(v);
                quote!(L::from_f32(#lit))
            }
            Operand::Bool(b) => quote!(L::truth(#b)),
            Operand::Param(i) => {
                let i = Literal::usize_unsuffixed(i);
                quote!(params[#i])
            }
        }
    };
    for (v, op) in ops.iter().enumerate() {
        if uses[v] == 0 {
            continue; // a lane nothing reads (the interpreter computes it; no one sees it)
        }
        let args: Vec<TokenStream> = op.args.iter().map(|&a| operand(a, &slot, &ops)).collect();
        let value = match &op.code {
            OpCode::Unary(f) => {
                let f = Ident::new(f, Span::call_site());
                let a = &args[0];
                quote!(L::#f(#a))
            }
            OpCode::Binary(f) => {
                let f = Ident::new(f, Span::call_site());
                let (a, b) = (&args[0], &args[1]);
                quote!(L::#f(#a, #b))
            }
            OpCode::Length => {
                let a0 = &args[0];
                let mut s = quote!(L::square(#a0));
                for al in &args[1..] {
                    s = quote!(L::add(#s, L::square(#al)));
                }
                quote!(L::sqrt(#s))
            }
            OpCode::Dot => {
                let (a0, b0) = (&args[0], &args[1]);
                let mut s = quote!(L::mul(#a0, #b0));
                for pair in args[2..].chunks(2) {
                    let (al, bl) = (&pair[0], &pair[1]);
                    s = quote!(L::add(#s, L::mul(#al, #bl)));
                }
                s
            }
            OpCode::Lt => {
                let (a, b) = (&args[0], &args[1]);
                quote!(L::lt(#a, #b))
            }
            OpCode::Select => {
                let (c, t, f) = (&args[0], &args[1], &args[2]);
                quote!(L::select(#c, #t, #f))
            }
        };
        // The operands' slots are given back only after the value is stored, so a value never
        // takes the slot of its own operand (each lane is its own statement).
        let kind = op.boolean as usize;
        let target = free[kind].pop().unwrap_or_else(|| {
            count[kind] += 1;
            count[kind] - 1
        });
        slot[v] = target;
        let t = Literal::usize_unsuffixed(target);
        statements.push(if op.boolean {
            quote!(c[#t] = #value;)
        } else {
            quote!(s[#t] = #value;)
        });
        for a in &op.args {
            if let Operand::Value(u) = *a {
                uses[u] -= 1;
                if uses[u] == 0 {
                    free[ops[u].boolean as usize].push(slot[u]);
                }
            }
        }
    }
    Code {
        statements,
        slots: count,
        result: operand(result, &slot, &ops),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn union(terms: usize) -> Program {
        let text: Vec<String> = (0..terms)
            .map(|i| format!("sphere(0.5).translate(vec3({i}.0, 0.0, 0.0))"))
            .collect();
        let scene = sdf_dsl::parse_scene(&text.join(" | ")).expect("parses");
        sdf_dsl::lower(&scene.shape).expect("lowers")
    }

    /// The number slots the function declares (`let mut s: [L; N]`).
    fn slots(f: &TokenStream) -> usize {
        let text = f.to_string();
        let at = text.find("let mut s : [L ;").expect("the slots") + "let mut s : [L ;".len();
        let n: String = text[at..]
            .trim_start()
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        n.parse().expect("a number")
    }

    #[test]
    fn a_long_union_takes_a_handful_of_slots() {
        let name = Ident::new("f", Span::call_site());
        let krate = quote!(::sdf_dsl);
        // Few terms: the Program's order.
        let small = union(8);
        let (sliced, roots) = small.slice(&[small.outputs().distance]);
        let in_order = straight_line(&sliced, roots[0], sliced.ids().collect());
        assert_eq!(
            slots(&distance_function(&small, &name, &krate)),
            in_order.slots[0]
        );
        // Many: the Program's order would keep every term alive; depth-first does not.
        let large = union(10_000);
        let (sliced, roots) = large.slice(&[large.outputs().distance]);
        let in_order = straight_line(&sliced, roots[0], sliced.ids().collect());
        assert!(in_order.slots[0] > 10_000, "{}", in_order.slots[0]);
        let f = distance_function(&large, &name, &krate);
        assert!(slots(&f) <= 8, "{} slots", slots(&f));
    }
}
