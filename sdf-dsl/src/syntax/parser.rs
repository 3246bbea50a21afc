//! The parser proper: syn's `ParseStream` underneath, values (not a syntax tree) on top.
//!
//! Expressions are evaluated as they are parsed: numbers fold, vectors are built and shapes
//! combine, with every value remembering the span of the text that made it. Binary operators
//! are parsed by precedence climbing with a loop per level, so the recursion depth is bounded
//! by (levels x nesting), and nesting is bounded by the pre-scan.

use std::collections::HashMap;

use proc_macro2::{Span as Span2, TokenStream};
use syn::parse::{ParseBuffer, ParseStream, Parser};
use syn::{Ident, Token};

use super::Failed;
use super::error::{ParseError, span_of};
use crate::num::{Num, NumOp, ParamRange, V2, V3};
use crate::scene::{Camera, Scene};
use crate::shape::{Axis, Shape, ShapeOp};
use crate::span::Span;

/// The result of parsing scene text.
pub struct Parsed {
    pub scene: Scene,
    /// The token spans that [`Span`]s of this parse index (`Origin::Text { token }`); the
    /// macro maps errors back to compiler spans with them.
    pub spans: Vec<Span2>,
    /// Braced Rust expressions that stand for numbers (only in `sdf!{}`), in order.
    pub rust_blocks: Vec<RustBlock>,
}

/// A `{ rust expression }` inside `sdf!{}`: a runtime parameter whose value Rust computes.
#[derive(Clone, Debug)]
pub struct RustBlock {
    /// The parameter it became: its `let` binding, or `block_N` (N counting from 0 in the
    /// order of appearance) where it has none.
    pub param: String,
    pub tokens: TokenStream,
}

type R<T> = Result<T, ParseError>;

/// The default a Rust block's parameter has for the compile-time checks.
pub const RUST_BLOCK_DEFAULT: f32 = 1.0;

#[derive(Clone)]
enum Value {
    Num(Num),
    Vec(Vec<Num>),
    Shape(Shape),
    /// What statements like `camera(..)` give.
    Unit,
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Vec(v) if v.len() == 2 => "a vec2",
            Value::Vec(_) => "a vec3",
            Value::Shape(_) => "a shape",
            Value::Unit => "nothing (a statement)",
        }
    }
}

/// What an argument must be.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    N,
    V2,
    V3,
    S,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::N => "a number",
            Kind::V2 => "a vec2",
            Kind::V3 => "a vec3",
            Kind::S => "a shape",
        }
    }
    fn accepts(self, v: &Value) -> bool {
        matches!(
            (self, v),
            (Kind::N, Value::Num(_)) | (Kind::S, Value::Shape(_))
        ) || matches!((self, v), (Kind::V2, Value::Vec(c)) if c.len() == 2)
            || matches!((self, v), (Kind::V3, Value::Vec(c)) if c.len() == 3)
    }
}

use Kind::{N, S, V2 as K2, V3 as K3};

/// Functions: name and (argument name, kind) list.
const FUNCTIONS: &[(&str, &[(&str, Kind)])] = &[
    ("vec2", &[("x", N), ("y", N)]),
    ("vec3", &[("x", N), ("y", N), ("z", N)]),
    ("deg", &[("degrees", N)]),
    ("sqrt", &[("x", N)]),
    ("sin", &[("x", N)]),
    ("cos", &[("x", N)]),
    ("abs", &[("x", N)]),
    ("min", &[("a", N), ("b", N)]),
    ("max", &[("a", N), ("b", N)]),
    ("param", &[("default", N)]),
    ("camera", &[("position", K3), ("look_at", K3), ("zoom", N)]),
    ("light", &[("direction", K3)]),
    ("empty", &[]),
    ("sphere", &[("r", N)]),
    ("box3", &[("half", K3)]),
    ("round_box", &[("half", K3), ("r", N)]),
    ("box_frame", &[("half", K3), ("e", N)]),
    ("torus", &[("major", N), ("minor", N)]),
    ("capped_torus", &[("angle", N), ("major", N), ("minor", N)]),
    ("link", &[("half_len", N), ("major", N), ("minor", N)]),
    ("cylinder", &[("r", N), ("half_h", N)]),
    ("infinite_cylinder", &[("r", N)]),
    ("cone", &[("angle", N), ("h", N)]),
    (
        "capped_cone",
        &[("half_h", N), ("r_bottom", N), ("r_top", N)],
    ),
    ("round_cone", &[("r_bottom", N), ("r_top", N), ("h", N)]),
    ("plane", &[("normal", K3), ("offset", N)]),
    ("hex_prism", &[("size", K2)]),
    ("tri_prism", &[("size", K2)]),
    ("capsule", &[("a", K3), ("b", K3), ("r", N)]),
    ("ellipsoid", &[("radii", K3)]),
    ("octahedron", &[("s", N)]),
    ("pyramid", &[("h", N)]),
    ("union", &[("a", S), ("b", S)]),
    ("intersect", &[("a", S), ("b", S)]),
    ("subtract", &[("a", S), ("b", S)]),
    ("xor", &[("a", S), ("b", S)]),
    ("smooth_union", &[("k", N), ("a", S), ("b", S)]),
    ("smooth_intersect", &[("k", N), ("a", S), ("b", S)]),
    ("smooth_subtract", &[("k", N), ("a", S), ("b", S)]),
];

/// Methods of shapes: name and (argument name, kind) list.
const METHODS: &[(&str, &[(&str, Kind)])] = &[
    ("translate", &[("v", K3)]),
    ("rotate", &[("axis", K3), ("angle", N)]),
    ("rotate_x", &[("angle", N)]),
    ("rotate_y", &[("angle", N)]),
    ("rotate_z", &[("angle", N)]),
    ("scale", &[("s", N)]),
    ("scale3", &[("v", K3)]),
    ("mirror_x", &[]),
    ("mirror_y", &[]),
    ("mirror_z", &[]),
    ("repeat", &[("period", K3)]),
    ("repeat_limited", &[("period", K3), ("count", K3)]),
    ("elongate", &[("v", K3)]),
    ("round", &[("r", N)]),
    ("onion", &[("t", N)]),
    ("twist", &[("k", N)]),
    ("bend", &[("k", N)]),
    ("displace", &[("amp", N), ("freq", N)]),
    ("color", &[("rgb", K3)]),
];

const CONSTANTS: &[(&str, f32)] = &[("PI", std::f32::consts::PI), ("TAU", std::f32::consts::TAU)];

pub(crate) fn parse(tokens: TokenStream, rust_blocks: bool) -> Result<Parsed, Failed> {
    let mut p = State {
        env: HashMap::new(),
        spans: Vec::new(),
        errors: Vec::new(),
        camera: None,
        light: None,
        rust_blocks: Vec::new(),
        allow_blocks: rust_blocks,
        binding: None,
    };
    let result = (|input: ParseStream| Ok(p.scene(input))).parse2(tokens);
    let shape = match result {
        Ok(Ok(shape)) if p.errors.is_empty() => Some(shape),
        Ok(Ok(_)) => None,
        Ok(Err(e)) => {
            p.errors.push(e);
            None
        }
        Err(e) => {
            let e = p.syn_error(e);
            p.errors.push(e);
            None
        }
    };
    let Some(shape) = shape else {
        return Err(Failed {
            errors: p.errors,
            spans: p.spans,
        });
    };
    Ok(Parsed {
        scene: Scene {
            shape,
            camera: p.camera,
            light: p.light,
        },
        spans: p.spans,
        rust_blocks: p.rust_blocks,
    })
}

struct State {
    env: HashMap<String, Value>,
    spans: Vec<Span2>,
    errors: Vec<ParseError>,
    camera: Option<Camera>,
    light: Option<glam::Vec3>,
    rust_blocks: Vec<RustBlock>,
    allow_blocks: bool,
    /// The name of the `let` being parsed, for `param(..)` and Rust blocks.
    binding: Option<String>,
}

fn parens<'a>(input: ParseStream<'a>) -> syn::Result<(Span2, ParseBuffer<'a>)> {
    let content;
    let p = syn::parenthesized!(content in input);
    Ok((p.span.join(), content))
}

fn braces<'a>(input: ParseStream<'a>) -> syn::Result<(Span2, ParseBuffer<'a>)> {
    let content;
    let b = syn::braced!(content in input);
    Ok((b.span.join(), content))
}

#[derive(Clone, Copy, PartialEq)]
enum BinOp {
    Or,
    And,
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    fn precedence(self) -> u8 {
        match self {
            BinOp::Or => 0,
            BinOp::And => 1,
            BinOp::Add | BinOp::Sub => 2,
            BinOp::Mul | BinOp::Div => 3,
        }
    }
    fn text(self) -> &'static str {
        match self {
            BinOp::Or => "|",
            BinOp::And => "&",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
}

impl State {
    fn span(&mut self, s: Span2) -> Span {
        let index = self.spans.len() as u32;
        self.spans.push(s);
        span_of(s, index)
    }

    fn syn_error(&mut self, e: syn::Error) -> ParseError {
        let span = self.span(e.span());
        ParseError::at(span, e.to_string())
    }

    fn err<T>(&mut self, s: Span2, message: impl Into<String>) -> R<T> {
        let span = self.span(s);
        Err(ParseError::at(span, message))
    }

    /// A scene: statements, then the shape.
    fn scene(&mut self, input: ParseStream) -> R<Shape> {
        let mut last: Option<(Value, Span2)> = None;
        let mut last_statement = input.span();
        while !input.is_empty() {
            last_statement = input.span();
            match self.statement(input) {
                Ok(Some(tail)) => last = Some(tail),
                Ok(None) => {}
                Err(e) => {
                    self.errors.push(e);
                    // Recover at the next `;` so that later faults are reported too.
                    while !input.is_empty() && !input.peek(Token![;]) {
                        let _ = input.parse::<proc_macro2::TokenTree>();
                    }
                    let _ = input.parse::<Token![;]>();
                }
            }
        }
        match last {
            Some((Value::Shape(s), _)) => Ok(s),
            Some((v, span)) => self.err(
                span,
                format!(
                    "the last expression of a scene must be a shape, got {}",
                    v.kind()
                ),
            ),
            // A last statement that failed was reported already: add nothing.
            None if !self.errors.is_empty() => {
                Ok(Shape::new(ShapeOp::Empty, Vec::new(), Span::default()))
            }
            None => self.err(
                last_statement,
                "a scene must end with a shape (an expression without `;`)",
            ),
        }
    }

    /// One statement; returns the value of a trailing expression (no `;`).
    fn statement(&mut self, input: ParseStream) -> R<Option<(Value, Span2)>> {
        // Doc comments (`///`) arrive as attributes: skip them like comments.
        while input.peek(Token![#]) {
            let _ = input.parse::<Token![#]>();
            let _ = input.parse::<proc_macro2::Group>();
        }
        if input.is_empty() {
            return Ok(None);
        }
        if input.peek(Token![let]) {
            input
                .parse::<Token![let]>()
                .map_err(|e| self.syn_error(e))?;
            let name: Ident = input.parse().map_err(|e| self.syn_error(e))?;
            input.parse::<Token![=]>().map_err(|e| self.syn_error(e))?;
            self.binding = Some(name.to_string());
            let value = self.expr(input);
            self.binding = None;
            let (value, span) = value?;
            if let Value::Unit = value {
                return self.err(span, "this statement has no value to bind");
            }
            if input.parse::<Token![;]>().is_err() {
                let at = input.span();
                return self.err(at, "expected `;` after `let`");
            }
            self.env.insert(name.to_string(), value);
            return Ok(None);
        }
        let (value, span) = self.expr(input)?;
        if input.peek(Token![;]) {
            let _ = input.parse::<Token![;]>();
            return match value {
                Value::Unit => Ok(None),
                v => self.err(
                    span,
                    format!("this statement computes {} and drops it; bind it with `let` or remove the `;` to make it the scene's shape", v.kind()),
                ),
            };
        }
        if input.is_empty() {
            return Ok(Some((value, span)));
        }
        let at = input.span();
        self.err(at, "expected `;` or the end of the scene")
    }

    fn expr(&mut self, input: ParseStream) -> R<(Value, Span2)> {
        self.binary(input, 0)
    }

    fn peek_op(input: ParseStream) -> Option<BinOp> {
        if input.peek(Token![||]) || input.peek(Token![&&]) {
            return None;
        }
        if input.peek(Token![|]) {
            Some(BinOp::Or)
        } else if input.peek(Token![&]) {
            Some(BinOp::And)
        } else if input.peek(Token![+]) {
            Some(BinOp::Add)
        } else if input.peek(Token![-]) {
            Some(BinOp::Sub)
        } else if input.peek(Token![*]) {
            Some(BinOp::Mul)
        } else if input.peek(Token![/]) {
            Some(BinOp::Div)
        } else {
            None
        }
    }

    fn binary(&mut self, input: ParseStream, min_prec: u8) -> R<(Value, Span2)> {
        let mut lhs = self.unary(input)?;
        loop {
            if input.peek(Token![||]) || input.peek(Token![&&]) {
                let at = input.span();
                return self.err(
                    at,
                    "`||` and `&&` are not scene operators; use `|` (union) or `&` (intersection)",
                );
            }
            let Some(op) = Self::peek_op(input) else {
                break;
            };
            if op.precedence() < min_prec {
                break;
            }
            let op_span = input.span();
            let _ = input.parse::<proc_macro2::Punct>();
            let rhs = self.binary(input, op.precedence() + 1)?;
            lhs = self.apply(op, op_span, lhs, rhs)?;
        }
        Ok(lhs)
    }

    fn apply(
        &mut self,
        op: BinOp,
        op_span: Span2,
        (a, sa): (Value, Span2),
        (b, sb): (Value, Span2),
    ) -> R<(Value, Span2)> {
        let whole = sa.join(sb).unwrap_or(op_span);
        let span = self.span(whole);
        let num_op = match op {
            BinOp::Add => Some(NumOp::Add),
            BinOp::Sub => Some(NumOp::Sub),
            BinOp::Mul => Some(NumOp::Mul),
            BinOp::Div => Some(NumOp::Div),
            _ => None,
        };
        let value = match (op, a, b) {
            (BinOp::Or, Value::Shape(a), Value::Shape(b)) => {
                Value::Shape(a.combine(b, ShapeOp::Union, span))
            }
            (BinOp::And, Value::Shape(a), Value::Shape(b)) => {
                Value::Shape(a.combine(b, ShapeOp::Intersect, span))
            }
            (BinOp::Sub, Value::Shape(a), Value::Shape(b)) => {
                Value::Shape(Shape::new(ShapeOp::Subtract, vec![a, b], span))
            }
            (_, Value::Num(a), Value::Num(b)) if num_op.is_some() => {
                Value::Num(Num::new(num_op.expect("checked"), vec![a, b], span))
            }
            (_, Value::Vec(a), Value::Vec(b)) if num_op.is_some() && a.len() == b.len() => {
                let op = num_op.expect("checked");
                Value::Vec(
                    a.into_iter()
                        .zip(b)
                        .map(|(x, y)| Num::new(op.clone(), vec![x, y], span))
                        .collect(),
                )
            }
            (BinOp::Mul | BinOp::Div, Value::Vec(a), Value::Num(s)) => {
                let op = num_op.expect("arithmetic");
                Value::Vec(
                    a.into_iter()
                        .map(|x| Num::new(op.clone(), vec![x, s.clone()], span))
                        .collect(),
                )
            }
            (BinOp::Mul, Value::Num(s), Value::Vec(b)) => Value::Vec(
                b.into_iter()
                    .map(|x| Num::new(NumOp::Mul, vec![s.clone(), x], span))
                    .collect(),
            ),
            (op, a, b) => {
                return self.err(
                    op_span,
                    format!(
                        "cannot apply `{}` to {} and {}",
                        op.text(),
                        a.kind(),
                        b.kind()
                    ),
                );
            }
        };
        Ok((value, whole))
    }

    fn unary(&mut self, input: ParseStream) -> R<(Value, Span2)> {
        // Prefix minus signs are counted in a loop, not recursed on.
        let mut negations = Vec::new();
        while input.peek(Token![-]) {
            negations.push(input.span());
            let _ = input.parse::<Token![-]>();
        }
        let (mut value, mut span) = self.postfix(input)?;
        while let Some(minus) = negations.pop() {
            span = minus.join(span).unwrap_or(minus);
            let s = self.span(span);
            value = match value {
                Value::Num(n) => Value::Num(Num::new(NumOp::Neg, vec![n], s)),
                Value::Vec(v) => Value::Vec(
                    v.into_iter()
                        .map(|n| Num::new(NumOp::Neg, vec![n], s))
                        .collect(),
                ),
                other => return self.err(minus, format!("cannot negate {}", other.kind())),
            };
        }
        Ok((value, span))
    }

    fn postfix(&mut self, input: ParseStream) -> R<(Value, Span2)> {
        let (mut value, mut span) = self.primary(input)?;
        while input.peek(Token![.]) {
            let _ = input.parse::<Token![.]>();
            let name: Ident = input.parse().map_err(|e| self.syn_error(e))?;
            if !input.peek(syn::token::Paren) {
                return self.err(
                    name.span(),
                    format!("expected `(` after the method name `{name}`"),
                );
            }
            let (args, close) = self.args(input)?;
            let whole = span.join(close).unwrap_or(close);
            value = self.method(value, span, &name, args, whole)?;
            span = whole;
        }
        Ok((value, span))
    }

    /// A parenthesised, comma-separated argument list.
    fn args(&mut self, input: ParseStream) -> R<(Vec<(Value, Span2)>, Span2)> {
        let (span, content) = parens(input).map_err(|e| self.syn_error(e))?;
        let mut args = Vec::new();
        while !content.is_empty() {
            args.push(self.expr(&content)?);
            if content.is_empty() {
                break;
            }
            if content.parse::<Token![,]>().is_err() {
                let at = content.span();
                return self.err(at, "expected `,` or `)` after an argument");
            }
        }
        Ok((args, span))
    }

    fn primary(&mut self, input: ParseStream) -> R<(Value, Span2)> {
        // A literal, looked at through the cursor: syn's `peek(LitFloat)` parses the token
        // text on every call, which dominated parsing.
        if input.cursor().literal().is_some() {
            let lit: proc_macro2::Literal = input.parse().map_err(|e| self.syn_error(e))?;
            let span = lit.span();
            let text = lit.to_string();
            let digits = text.strip_suffix("f32").unwrap_or(&text).replace('_', "");
            let value: f32 = match digits.parse() {
                Ok(v) => v,
                Err(_) => {
                    return self.err(
                        span,
                        format!("`{text}` is not a number (write decimal f32 literals)"),
                    );
                }
            };
            if !value.is_finite() {
                return self.err(span, format!("`{text}` is out of the range of f32"));
            }
            let s = self.span(span);
            return Ok((Value::Num(Num::constant_at(value, s)), span));
        }
        if input.peek(syn::token::Paren) {
            let (span, content) = parens(input).map_err(|e| self.syn_error(e))?;
            if content.is_empty() {
                return self.err(span, "expected an expression inside `(` `)`");
            }
            let (value, _) = self.expr(&content)?;
            if !content.is_empty() {
                let at = content.span();
                return self.err(at, "expected `)`");
            }
            return Ok((value, span));
        }
        if input.peek(syn::token::Brace) {
            let (span, content) = braces(input).map_err(|e| self.syn_error(e))?;
            let tokens: TokenStream = content.parse().map_err(|e| self.syn_error(e))?;
            if !self.allow_blocks {
                return self.err(
                    span,
                    "braces `{ .. }` (a Rust expression) are only allowed inside `sdf!{}`",
                );
            }
            let name = match self.binding.clone() {
                Some(name) => name,
                None => format!("block_{}", self.rust_blocks.len()),
            };
            self.rust_blocks.push(RustBlock {
                param: name.clone(),
                tokens,
            });
            let s = self.span(span);
            // Its value is known only at run time; the compile-time checks of arguments
            // (positive, non-zero) see 1.
            return Ok((Value::Num(param_num(&name, RUST_BLOCK_DEFAULT, s)), span));
        }
        if input.peek(Ident) {
            let name: Ident = input.parse().map_err(|e| self.syn_error(e))?;
            if input.peek(syn::token::Paren) {
                let (args, close) = self.args(input)?;
                let whole = name.span().join(close).unwrap_or(close);
                let value = self.call(&name, args, whole)?;
                return Ok((value, whole));
            }
            let text = name.to_string();
            if let Some(v) = self.env.get(&text).cloned() {
                // A bound number is reported where it is used, not where it was bound.
                let at = self.span(name.span());
                let v = match v {
                    Value::Num(n) => Value::Num(n.with_span(at)),
                    Value::Vec(c) => Value::Vec(c.into_iter().map(|n| n.with_span(at)).collect()),
                    other => other,
                };
                return Ok((v, name.span()));
            }
            if let Some((_, c)) = CONSTANTS.iter().find(|(n, _)| *n == text) {
                let s = self.span(name.span());
                return Ok((Value::Num(Num::constant_at(*c, s)), name.span()));
            }
            if FUNCTIONS.iter().any(|(n, _)| *n == text) {
                return self.err(
                    name.span(),
                    format!("`{text}` is a function: call it with `(..)`"),
                );
            }
            let known: Vec<&str> = self
                .env
                .keys()
                .map(String::as_str)
                .chain(CONSTANTS.iter().map(|c| c.0))
                .collect();
            return self.err(
                name.span(),
                format!("unknown name `{text}`{}", suggest(&text, known)),
            );
        }
        let at = input.span();
        if input.is_empty() {
            return self.err(at, "expected an expression, found the end of the input");
        }
        self.err(at, "expected a number, a name, a call or `(`")
    }

    /// Checks arguments against a signature.
    fn check_args(
        &mut self,
        what: &str,
        sig: &[(&str, Kind)],
        args: &[(Value, Span2)],
        span: Span2,
    ) -> R<()> {
        if args.len() != sig.len() {
            let names: Vec<&str> = sig.iter().map(|a| a.0).collect();
            let plural = if sig.len() == 1 { "" } else { "s" };
            return self.err(
                span,
                format!(
                    "`{what}` takes {} argument{plural} ({}), got {}",
                    sig.len(),
                    names.join(", "),
                    args.len()
                ),
            );
        }
        for (i, ((name, kind), (value, s))) in sig.iter().zip(args).enumerate() {
            if !kind.accepts(value) {
                return self.err(
                    *s,
                    format!(
                        "argument {} of `{what}` ({name}) must be {}, got {}",
                        i + 1,
                        kind.name(),
                        value.kind()
                    ),
                );
            }
        }
        Ok(())
    }

    fn call(&mut self, name: &Ident, args: Vec<(Value, Span2)>, span: Span2) -> R<Value> {
        let text = name.to_string();
        let s = self.span(span);
        if text == "union" || text == "intersect" {
            if args.is_empty() {
                return self.err(span, format!("`{text}` needs at least one shape"));
            }
            let mut shapes = Vec::new();
            for (i, (v, vs)) in args.into_iter().enumerate() {
                match v {
                    Value::Shape(sh) => shapes.push(sh),
                    other => {
                        return self.err(
                            vs,
                            format!(
                                "argument {} of `{text}` must be a shape, got {}",
                                i + 1,
                                other.kind()
                            ),
                        );
                    }
                }
            }
            let op = if text == "union" {
                ShapeOp::Union
            } else {
                ShapeOp::Intersect
            };
            return Ok(Value::Shape(Shape::new(op, shapes, s)));
        }
        let Some((_, sig)) = FUNCTIONS.iter().find(|(n, _)| *n == text) else {
            let known = FUNCTIONS.iter().map(|f| f.0).chain(["union", "intersect"]);
            let hint = if METHODS.iter().any(|m| m.0 == text) {
                format!("; `{text}` is a method: write `shape.{text}(..)`")
            } else {
                suggest(&text, known.collect())
            };
            return self.err(name.span(), format!("unknown function `{text}`{hint}"));
        };
        self.check_args(&text, sig, &args, span)?;
        let mut a = Args(args.into_iter().map(|(v, _)| v).collect());
        let shape = |op: ShapeOp, children: Vec<Shape>| Value::Shape(Shape::new(op, children, s));
        let num1 = |op: NumOp, a: &mut Args| Value::Num(Num::new(op, vec![a.num(0)], s));
        Ok(match text.as_str() {
            "vec2" => Value::Vec(vec![a.num(0), a.num(1)]),
            "vec3" => Value::Vec(vec![a.num(0), a.num(1), a.num(2)]),
            "deg" => Value::Num(Num::new(
                NumOp::Mul,
                vec![a.num(0), Num::constant_at(std::f32::consts::PI / 180.0, s)],
                s,
            )),
            "sqrt" => num1(NumOp::Sqrt, &mut a),
            "sin" => num1(NumOp::Sin, &mut a),
            "cos" => num1(NumOp::Cos, &mut a),
            "abs" => num1(NumOp::Abs, &mut a),
            "min" => Value::Num(Num::new(NumOp::Min, vec![a.num(0), a.num(1)], s)),
            "max" => Value::Num(Num::new(NumOp::Max, vec![a.num(0), a.num(1)], s)),
            "param" => {
                let Some(binding) = self.binding.take() else {
                    return self.err(span, "`param(..)` must be the value of a `let`, which names it: `let r = param(1.0);`");
                };
                let default = a.num(0);
                let Some(d) = default.as_const() else {
                    return self.err(span, "the default of `param(..)` must be a constant");
                };
                if !d.is_finite() {
                    return self.err(
                        span,
                        format!("the default of parameter `{binding}` is not finite ({d})"),
                    );
                }
                Value::Num(param_num(&binding, d, s))
            }
            "camera" => {
                let (pos, at, zoom) = (a.v3(0), a.v3(1), a.num(2));
                let (Some(position), Some(look_at), Some(zoom)) =
                    (pos.as_const(), at.as_const(), zoom.as_const())
                else {
                    return self.err(
                        span,
                        "the camera must be constant (it is a kernel input, not a parameter)",
                    );
                };
                let camera = Camera {
                    position,
                    look_at,
                    zoom,
                };
                if let Err(why) = camera.validate() {
                    return self.err(span, why);
                }
                self.camera = Some(camera);
                Value::Unit
            }
            "light" => {
                let Some(dir) = a.v3(0).as_const() else {
                    return self.err(span, "the light direction must be constant");
                };
                if dir.length() == 0.0 || !dir.is_finite() {
                    return self.err(span, "the light direction must be a non-zero finite vector");
                }
                self.light = Some(dir);
                Value::Unit
            }
            "empty" => shape(ShapeOp::Empty, vec![]),
            "sphere" => shape(ShapeOp::Sphere { r: a.num(0) }, vec![]),
            "box3" => shape(ShapeOp::Box3 { half: a.v3(0) }, vec![]),
            "round_box" => shape(
                ShapeOp::RoundBox {
                    half: a.v3(0),
                    r: a.num(1),
                },
                vec![],
            ),
            "box_frame" => shape(
                ShapeOp::BoxFrame {
                    half: a.v3(0),
                    e: a.num(1),
                },
                vec![],
            ),
            "torus" => shape(
                ShapeOp::Torus {
                    major: a.num(0),
                    minor: a.num(1),
                },
                vec![],
            ),
            "capped_torus" => shape(
                ShapeOp::CappedTorus {
                    angle: a.num(0),
                    major: a.num(1),
                    minor: a.num(2),
                },
                vec![],
            ),
            "link" => shape(
                ShapeOp::Link {
                    half_len: a.num(0),
                    major: a.num(1),
                    minor: a.num(2),
                },
                vec![],
            ),
            "cylinder" => shape(
                ShapeOp::Cylinder {
                    r: a.num(0),
                    half_h: a.num(1),
                },
                vec![],
            ),
            "infinite_cylinder" => shape(ShapeOp::InfiniteCylinder { r: a.num(0) }, vec![]),
            "cone" => shape(
                ShapeOp::Cone {
                    angle: a.num(0),
                    h: a.num(1),
                },
                vec![],
            ),
            "capped_cone" => shape(
                ShapeOp::CappedCone {
                    half_h: a.num(0),
                    r_bottom: a.num(1),
                    r_top: a.num(2),
                },
                vec![],
            ),
            "round_cone" => shape(
                ShapeOp::RoundCone {
                    r_bottom: a.num(0),
                    r_top: a.num(1),
                    h: a.num(2),
                },
                vec![],
            ),
            "plane" => shape(
                ShapeOp::Plane {
                    normal: a.v3(0),
                    offset: a.num(1),
                },
                vec![],
            ),
            "hex_prism" => shape(ShapeOp::HexPrism { size: a.v2(0) }, vec![]),
            "tri_prism" => shape(ShapeOp::TriPrism { size: a.v2(0) }, vec![]),
            "capsule" => shape(
                ShapeOp::Capsule {
                    a: a.v3(0),
                    b: a.v3(1),
                    r: a.num(2),
                },
                vec![],
            ),
            "ellipsoid" => shape(ShapeOp::Ellipsoid { radii: a.v3(0) }, vec![]),
            "octahedron" => shape(ShapeOp::Octahedron { s: a.num(0) }, vec![]),
            "pyramid" => shape(ShapeOp::Pyramid { h: a.num(0) }, vec![]),
            "subtract" => shape(ShapeOp::Subtract, vec![a.shape(0), a.shape(1)]),
            "xor" => shape(ShapeOp::Xor, vec![a.shape(0), a.shape(1)]),
            "smooth_union" => shape(
                ShapeOp::SmoothUnion { k: a.num(0) },
                vec![a.shape(1), a.shape(2)],
            ),
            "smooth_intersect" => shape(
                ShapeOp::SmoothIntersect { k: a.num(0) },
                vec![a.shape(1), a.shape(2)],
            ),
            "smooth_subtract" => shape(
                ShapeOp::SmoothSubtract { k: a.num(0) },
                vec![a.shape(1), a.shape(2)],
            ),
            other => return self.err(name.span(), format!("`{other}` cannot be called here")),
        })
    }

    fn method(
        &mut self,
        receiver: Value,
        receiver_span: Span2,
        name: &Ident,
        args: Vec<(Value, Span2)>,
        span: Span2,
    ) -> R<Value> {
        let text = name.to_string();
        let Some((_, sig)) = METHODS.iter().find(|(n, _)| *n == text) else {
            let known = METHODS.iter().map(|m| m.0).collect();
            return self.err(
                name.span(),
                format!("unknown method `{text}`{}", suggest(&text, known)),
            );
        };
        let Value::Shape(child) = receiver else {
            return self.err(
                receiver_span,
                format!(
                    "`.{text}(..)` applies to a shape, not to {}",
                    receiver.kind()
                ),
            );
        };
        self.check_args(&text, sig, &args, span)?;
        let s = self.span(span);
        let mut a = Args(args.into_iter().map(|(v, _)| v).collect());
        let unit = |x: f32, y: f32, z: f32| V3 {
            x: Num::constant_at(x, s),
            y: Num::constant_at(y, s),
            z: Num::constant_at(z, s),
        };
        let op = match text.as_str() {
            "translate" => ShapeOp::Translate { v: a.v3(0) },
            "rotate" => ShapeOp::Rotate {
                axis: a.v3(0),
                angle: a.num(1),
            },
            "rotate_x" => ShapeOp::Rotate {
                axis: unit(1.0, 0.0, 0.0),
                angle: a.num(0),
            },
            "rotate_y" => ShapeOp::Rotate {
                axis: unit(0.0, 1.0, 0.0),
                angle: a.num(0),
            },
            "rotate_z" => ShapeOp::Rotate {
                axis: unit(0.0, 0.0, 1.0),
                angle: a.num(0),
            },
            "scale" => ShapeOp::Scale { s: a.num(0) },
            "scale3" => ShapeOp::Scale3 { v: a.v3(0) },
            "mirror_x" => ShapeOp::Mirror { axis: Axis::X },
            "mirror_y" => ShapeOp::Mirror { axis: Axis::Y },
            "mirror_z" => ShapeOp::Mirror { axis: Axis::Z },
            "repeat" => ShapeOp::Repeat { period: a.v3(0) },
            "repeat_limited" => ShapeOp::RepeatLimited {
                period: a.v3(0),
                count: a.v3(1),
            },
            "elongate" => ShapeOp::Elongate { v: a.v3(0) },
            "round" => ShapeOp::Round { r: a.num(0) },
            "onion" => ShapeOp::Onion { t: a.num(0) },
            "twist" => ShapeOp::Twist { k: a.num(0) },
            "bend" => ShapeOp::Bend { k: a.num(0) },
            "displace" => ShapeOp::Displace {
                amp: a.num(0),
                freq: a.num(1),
            },
            _ => ShapeOp::Color { rgb: a.v3(0) },
        };
        Ok(Value::Shape(Shape::new(op, vec![child], s)))
    }
}

/// Type-checked arguments, taken out by position.
struct Args(Vec<Value>);

impl Args {
    fn take(&mut self, i: usize) -> Value {
        std::mem::replace(&mut self.0[i], Value::Unit)
    }
    fn num(&mut self, i: usize) -> Num {
        match self.take(i) {
            Value::Num(n) => n,
            _ => unreachable!("arguments are checked against the signature first"),
        }
    }
    fn vec(&mut self, i: usize) -> Vec<Num> {
        match self.take(i) {
            Value::Vec(v) => v,
            _ => unreachable!("arguments are checked against the signature first"),
        }
    }
    fn v2(&mut self, i: usize) -> V2 {
        let mut v = self.vec(i).into_iter();
        let (x, y) = (v.next().expect("2"), v.next().expect("2"));
        V2 { x, y }
    }
    fn v3(&mut self, i: usize) -> V3 {
        let mut v = self.vec(i).into_iter();
        let (x, y, z) = (
            v.next().expect("3"),
            v.next().expect("3"),
            v.next().expect("3"),
        );
        V3 { x, y, z }
    }
    fn shape(&mut self, i: usize) -> Shape {
        match self.take(i) {
            Value::Shape(s) => s,
            _ => unreachable!("arguments are checked against the signature first"),
        }
    }
}

fn param_num(name: &str, default: f32, span: Span) -> Num {
    Num::param_at(name, default, ParamRange::around(default), span)
}

/// "; did you mean `x`?" for the closest known name within two edits.
fn suggest(name: &str, known: Vec<&str>) -> String {
    known
        .into_iter()
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, k)| format!("; did you mean `{k}`?"))
        .unwrap_or_default()
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
