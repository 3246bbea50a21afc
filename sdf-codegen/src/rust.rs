//! The Rust backend: a Program's distance as one straight-line Rust function, for `sdf!{}`.
//!
//! Every instruction becomes `let`s of scalars (a vector's lanes are separate variables, so
//! the code needs no vector type), and every operation is the evaluators' own `Lane` method,
//! so the native function computes exactly what the interpreter computes, in whatever lane
//! type it is instantiated with (f32 and f64, or the interpreter's others), while rustc
//! inlines and optimises it like hand-written code.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use sdf_dsl::program::{Binary, Id, Inst, Program, Ty, Unary};

/// A finite f32 as a Rust expression (`1.5f32`, `-0.25f32`).
pub(crate) fn f32_literal(v: f32) -> TokenStream {
    let lit = Literal::f32_suffixed(v.abs());
    if v < 0.0 { quote!(-#lit) } else { quote!(#lit) }
}

/// `fn #name<L: #krate::eval::Lane>(p: [L; 3], params: &[L; N]) -> L`, the signed distance
/// of `program`, N its number of parameters (in `Program::params` order).
pub fn distance_function(program: &Program, name: &Ident, krate: &TokenStream) -> TokenStream {
    let (program, roots) = program.slice(&[program.outputs().distance]);
    let n = program.params().len();
    let var = |id: Id, lane: usize| -> TokenStream {
        let text = match program.ty(id) {
            Ty::F32 | Ty::Bool => format!("v{}", id.index()),
            _ => format!("v{}_{lane}", id.index()),
        };
        let ident = Ident::new(&text, Span::call_site());
        quote!(#ident)
    };
    let width = |id: Id| program.ty(id).width();
    let mut body = TokenStream::new();
    for id in program.ids() {
        let w = width(id);
        let lanes: Vec<TokenStream> = (0..w).map(|l| var(id, l)).collect();
        let values: Vec<TokenStream> = match program.inst(id) {
            Inst::Point => (0..3usize).map(|l| quote!(p[#l])).collect(),
            Inst::Const(bits) => {
                let lit = f32_literal(f32::from_bits(bits));
                vec![quote!(L::from_f32(#lit))]
            }
            Inst::Bool(b) => vec![quote!(L::truth(#b))],
            Inst::Param(i) => {
                let i = i as usize;
                vec![quote!(params[#i])]
            }
            Inst::Vec2(x, y) => vec![var(x, 0), var(y, 0)],
            Inst::Vec3(x, y, z) => vec![var(x, 0), var(y, 0), var(z, 0)],
            Inst::Extract(v, i) => vec![var(v, i as usize)],
            Inst::Unary(Unary::Length, a) => {
                let mut s = {
                    let a0 = var(a, 0);
                    quote!(L::square(#a0))
                };
                for l in 1..width(a) {
                    let al = var(a, l);
                    s = quote!(L::add(#s, L::square(#al)));
                }
                vec![quote!(L::sqrt(#s))]
            }
            Inst::Unary(op, a) => {
                let f = Ident::new(
                    match op {
                        Unary::Neg => "neg",
                        Unary::Abs => "abs",
                        Unary::Sqrt => "sqrt",
                        Unary::Sin => "sin",
                        Unary::Cos => "cos",
                        Unary::Round => "round",
                        Unary::Sign => "sign",
                        Unary::Length => unreachable!("handled above"),
                    },
                    Span::call_site(),
                );
                (0..w)
                    .map(|l| {
                        let al = var(a, l.min(width(a) - 1));
                        quote!(L::#f(#al))
                    })
                    .collect()
            }
            Inst::Binary(Binary::Lt, a, b) => {
                let (a, b) = (var(a, 0), var(b, 0));
                vec![quote!(L::lt(#a, #b))]
            }
            Inst::Binary(Binary::Dot, a, b) => {
                let (a0, b0) = (var(a, 0), var(b, 0));
                let mut s = quote!(L::mul(#a0, #b0));
                for l in 1..width(a) {
                    let (al, bl) = (var(a, l), var(b, l));
                    s = quote!(L::add(#s, L::mul(#al, #bl)));
                }
                vec![s]
            }
            Inst::Binary(op, a, b) => {
                let f = Ident::new(
                    match op {
                        Binary::Add => "add",
                        Binary::Sub => "sub",
                        Binary::Mul => "mul",
                        Binary::Div => "div",
                        Binary::Min => "min",
                        Binary::Max => "max",
                        Binary::Lt | Binary::Dot => unreachable!("handled above"),
                    },
                    Span::call_site(),
                );
                // A scalar operand is broadcast to the other's width.
                (0..w)
                    .map(|l| {
                        let (al, bl) = (var(a, l.min(width(a) - 1)), var(b, l.min(width(b) - 1)));
                        quote!(L::#f(#al, #bl))
                    })
                    .collect()
            }
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => {
                let c = var(cond, 0);
                (0..w)
                    .map(|l| {
                        let (t, f) = (
                            var(if_true, l.min(width(if_true) - 1)),
                            var(if_false, l.min(width(if_false) - 1)),
                        );
                        quote!(L::select(#c, #t, #f))
                    })
                    .collect()
            }
        };
        for (lane, value) in lanes.iter().zip(values) {
            body.extend(quote!(let #lane = #value;));
        }
    }
    let result = var(roots[0], 0);
    quote! {
        #[allow(unused_variables, clippy::all, clippy::pedantic)]
        fn #name<L: #krate::eval::Lane>(p: [L; 3], params: &[L; #n]) -> L {
            #body
            #result
        }
    }
}
