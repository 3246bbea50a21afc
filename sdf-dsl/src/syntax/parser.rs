//! The parser proper: syn's `ParseStream` underneath, values (not a syntax tree) on top.
//!
//! Expressions are evaluated as they are parsed: numbers fold, vectors are built and shapes
//! combine, with every value remembering the span of the text that made it. Binary operators
//! are parsed by precedence climbing with a loop per level, so the recursion depth is bounded
//! by (levels x nesting), and nesting is bounded by the pre-scan.
//!
//! Shapes are looked up in the language's table ([`crate::shape::table`]), which gives each
//! call's signature, its constructor and its arguments' rules; constant arguments are checked
//! against those rules here, so that `sphere(-1.0)` is reported with the scene's other faults.
//! A `let` whose value failed binds a poisoned value: later uses of the name add no errors.

use std::collections::HashMap;

use proc_macro2::{Span as Span2, TokenStream, TokenTree};
use syn::parse::{ParseBuffer, ParseStream, Parser};
use syn::{Ident, Token};

use super::Failed;
use super::error::{ParseError, span_of};
use crate::num::{Num, NumOp, ParamRange, V2, V3};
use crate::scene::{Camera, Scene};
use crate::shape::table::{self, ArgKind, ArgValue, Entry, Form};
use crate::shape::{Shape, ShapeOp};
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
    /// The values the parameter may take: the range of `param({ .. }, lo..hi)`, or
    /// `ParamRange::around(RUST_BLOCK_DEFAULT)` for a bare block. The lowered Program's
    /// parameter of this name has the same range.
    pub range: ParamRange,
    /// The value the compile-time checks use: [`RUST_BLOCK_DEFAULT`], clamped into `range`.
    pub default: f32,
}

type R<T> = Result<T, ParseError>;

/// The default a Rust block's parameter has for the compile-time checks (clamped into the
/// block's range where one is given).
pub const RUST_BLOCK_DEFAULT: f32 = 1.0;

/// Two ends of `lo..hi` (or `lo..=hi`, the same: both ends are included).
#[derive(Clone)]
struct RangeValue {
    lo: Num,
    lo_span: Span2,
    hi: Num,
    hi_span: Span2,
    span: Span2,
}

#[derive(Clone)]
enum Value {
    Num(Num),
    Vec(Vec<Num>),
    Shape(Shape),
    /// `lo..hi`: only the range of a `param`.
    Range(Box<RangeValue>),
    /// What statements like `camera(..)` give.
    Unit,
    /// The value of something that failed (and was reported): anything made from it is
    /// poisoned too, and reports nothing more.
    Poison,
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Vec(v) if v.len() == 2 => "a vec2",
            Value::Vec(_) => "a vec3",
            Value::Shape(_) => "a shape",
            Value::Range(_) => "a range",
            Value::Unit => "nothing (a statement)",
            Value::Poison => "a value that could not be computed",
        }
    }
    fn is_poison(&self) -> bool {
        matches!(self, Value::Poison)
    }
}

/// What an argument must be.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    N,
    V2,
    V3,
    S,
    Range,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::N => "a number",
            Kind::V2 => "a vec2",
            Kind::V3 => "a vec3",
            Kind::S => "a shape",
            Kind::Range => "a range `lo..hi`",
        }
    }
    fn of(kind: ArgKind) -> Kind {
        match kind {
            ArgKind::Num => Kind::N,
            ArgKind::V2 => Kind::V2,
            ArgKind::V3 => Kind::V3,
            // Never written by the user: the table sets it from the entry's name.
            ArgKind::Axis => Kind::N,
        }
    }
    fn accepts(self, v: &Value) -> bool {
        match (self, v) {
            (_, Value::Poison) => true,
            (Kind::N, Value::Num(_)) | (Kind::S, Value::Shape(_)) => true,
            (Kind::V2, Value::Vec(c)) => c.len() == 2,
            (Kind::V3, Value::Vec(c)) => c.len() == 3,
            (Kind::Range, Value::Range(_)) => true,
            _ => false,
        }
    }
}

use Kind::{N, V3 as K3};

/// The functions of the language that are not shapes.
#[derive(Clone, Copy, PartialEq)]
enum Builtin {
    Vec2,
    Vec3,
    Deg,
    Sqrt,
    Sin,
    Cos,
    Abs,
    Min,
    Max,
    Param,
    Camera,
    Light,
}

/// Arguments: (name, kind) in order.
type Signature = &'static [(&'static str, Kind)];

/// The built-in functions: name, meaning and signature.
const BUILTINS: &[(&str, Builtin, Signature)] = &[
    ("vec2", Builtin::Vec2, &[("x", N), ("y", N)]),
    ("vec3", Builtin::Vec3, &[("x", N), ("y", N), ("z", N)]),
    ("deg", Builtin::Deg, &[("degrees", N)]),
    ("sqrt", Builtin::Sqrt, &[("x", N)]),
    ("sin", Builtin::Sin, &[("x", N)]),
    ("cos", Builtin::Cos, &[("x", N)]),
    ("abs", Builtin::Abs, &[("x", N)]),
    ("min", Builtin::Min, &[("a", N), ("b", N)]),
    ("max", Builtin::Max, &[("a", N), ("b", N)]),
    // The range is optional.
    (
        "param",
        Builtin::Param,
        &[("default", N), ("range", Kind::Range)],
    ),
    (
        "camera",
        Builtin::Camera,
        &[("position", K3), ("look_at", K3), ("zoom", N)],
    ),
    ("light", Builtin::Light, &[("direction", K3)]),
];

/// The named constants.
pub const CONSTANTS: &[(&str, f32)] =
    &[("PI", std::f32::consts::PI), ("TAU", std::f32::consts::TAU)];

/// The built-in functions that are not shapes (numbers, vectors, parameters, camera, light),
/// each as it is written: `vec3(x, y, z)`, `param(default, range)`.
pub fn builtin_signatures() -> Vec<String> {
    BUILTINS
        .iter()
        .map(|(name, _, sig)| {
            let args: Vec<&str> = sig.iter().map(|a| a.0).collect();
            format!("{name}({})", args.join(", "))
        })
        .collect()
}

pub(crate) fn parse(tokens: TokenStream, rust_blocks: bool) -> Result<Parsed, Failed> {
    // The last token: errors at the end of the input point just past it.
    let end = tokens.clone().into_iter().last().map(|t| match t {
        TokenTree::Group(g) => g.span_close(),
        t => t.span(),
    });
    let mut p = State {
        env: HashMap::new(),
        spans: Vec::new(),
        errors: Vec::new(),
        camera: None,
        light: None,
        rust_blocks: Vec::new(),
        block_keys: Vec::new(),
        allow_blocks: rust_blocks,
        binding: None,
        end,
        depth: 0,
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
        // Faults found while evaluating (constant arguments) are pushed as they are met:
        // report everything in the order of the text.
        p.errors
            .sort_by_key(|e| (e.span.line, e.span.column, e.span.end_line));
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
    /// The identity ([`Num`]'s key) of each Rust block's parameter, by block.
    block_keys: Vec<usize>,
    allow_blocks: bool,
    /// The name of the `let` being parsed, for `param(..)` and Rust blocks.
    binding: Option<String>,
    /// The span of the last token of the input.
    end: Option<Span2>,
    /// How many groups (parentheses) the parser is inside.
    depth: u32,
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

/// Whether a range (`..`, `..=`, `...`) comes next.
fn peek_range(input: ParseStream) -> bool {
    input.peek(Token![..])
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

    /// Whether `input` is the whole scene's stream, used up: syn places errors there at
    /// line 1, column 1, and the parser places them just past the last token instead.
    fn at_end(&self, input: ParseStream) -> bool {
        self.depth == 0 && input.is_empty() && self.end.is_some()
    }

    /// The place just past the last token of the input (its token, for the macro).
    fn end_span(&mut self) -> Span {
        let last = self.end.unwrap_or_else(Span2::call_site);
        let mut span = self.span(last);
        let end = last.end();
        span.line = end.line as u32;
        span.column = end.column as u32 + 1;
        span.end_line = span.line;
        span.end_column = span.column + 1;
        span
    }

    /// An error at what comes next in `input` (past the last token at the end of the input).
    fn err_next<T>(&mut self, input: ParseStream, message: impl Into<String>) -> R<T> {
        if self.at_end(input) {
            let span = self.end_span();
            return Err(ParseError::at(span, message));
        }
        let at = input.span();
        self.err(at, message)
    }

    /// A syn error met while parsing `input`.
    fn syn_error_in(&mut self, input: ParseStream, e: syn::Error) -> ParseError {
        if self.at_end(input) {
            let span = self.end_span();
            return ParseError::at(span, e.to_string());
        }
        self.syn_error(e)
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
        let nothing =
            || -> R<Shape> { Ok(Shape::new(ShapeOp::Empty, Vec::new(), Span::default())) };
        match last {
            Some((Value::Shape(s), _)) => Ok(s),
            // A poisoned shape was reported already: add nothing.
            Some((Value::Poison, _)) if !self.errors.is_empty() => nothing(),
            Some((v, span)) => self.err(
                span,
                format!(
                    "the last expression of a scene must be a shape, got {}",
                    v.kind()
                ),
            ),
            // A last statement that failed was reported already: add nothing.
            None if !self.errors.is_empty() => nothing(),
            None => self.err(
                last_statement,
                "a scene must end with a shape (an expression without `;`)",
            ),
        }
    }

    fn range_outside_param<T>(&mut self, input: ParseStream) -> R<T> {
        let at = input.span();
        self.err(
            at,
            "a range `lo..hi` is only allowed as the range of a parameter: `param(0.5, 0.1..2.0)`",
        )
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
                .map_err(|e| self.syn_error_in(input, e))?;
            let name: Ident = input.parse().map_err(|e| self.syn_error_in(input, e))?;
            input
                .parse::<Token![=]>()
                .map_err(|e| self.syn_error_in(input, e))?;
            let name = name.to_string();
            self.binding = Some(name.clone());
            let value = self.expr(input);
            self.binding = None;
            // From here on a failure leaves the name bound to a poisoned value, so that its
            // uses report nothing more.
            let (value, span) = match value {
                Ok(v) => v,
                Err(e) => {
                    self.env.insert(name, Value::Poison);
                    return Err(e);
                }
            };
            if peek_range(input) {
                self.env.insert(name, Value::Poison);
                return self.range_outside_param(input);
            }
            if let Value::Unit = value {
                self.env.insert(name, Value::Poison);
                return self.err(span, "this statement has no value to bind");
            }
            // The value is good even where the `;` is missing.
            self.env.insert(name, value);
            if input.parse::<Token![;]>().is_err() {
                return self.err_next(input, "expected `;` after `let`");
            }
            return Ok(None);
        }
        let (value, span) = self.expr(input)?;
        if peek_range(input) {
            return self.range_outside_param(input);
        }
        if input.peek(Token![;]) {
            let _ = input.parse::<Token![;]>();
            return match value {
                Value::Unit | Value::Poison => Ok(None),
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
        if a.is_poison() || b.is_poison() {
            return Ok((Value::Poison, whole));
        }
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
                Value::Poison => Value::Poison,
                other => return self.err(minus, format!("cannot negate {}", other.kind())),
            };
        }
        Ok((value, span))
    }

    fn postfix(&mut self, input: ParseStream) -> R<(Value, Span2)> {
        let (mut value, mut span) = self.primary(input)?;
        while input.peek(Token![.]) && !peek_range(input) {
            let _ = input.parse::<Token![.]>();
            let name: Ident = input.parse().map_err(|e| self.syn_error_in(input, e))?;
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
        self.depth += 1;
        let args = self.arg_list(&content);
        self.depth -= 1;
        Ok((args?, span))
    }

    fn arg_list(&mut self, content: ParseStream) -> R<Vec<(Value, Span2)>> {
        let mut args = Vec::new();
        while !content.is_empty() {
            if peek_range(content) {
                let at = content.span();
                return self.err(at, "a range needs its lower end: write `lo..hi`");
            }
            let arg = self.expr(content)?;
            let arg = if peek_range(content) {
                self.range(content, arg)?
            } else {
                arg
            };
            args.push(arg);
            if content.is_empty() {
                break;
            }
            if content.parse::<Token![,]>().is_err() {
                let at = content.span();
                return self.err(at, "expected `,` or `)` after an argument");
            }
        }
        Ok(args)
    }

    /// The rest of `lo..hi` or `lo..=hi`, after `lo`.
    fn range(&mut self, content: ParseStream, (lo, lo_span): (Value, Span2)) -> R<(Value, Span2)> {
        let dots = content.span();
        if content.peek(Token![...]) {
            return self.err(
                dots,
                "write a range as `lo..hi` (or `lo..=hi`), not `lo...hi`",
            );
        }
        let parsed = if content.peek(Token![..=]) {
            content.parse::<Token![..=]>().map(|_| ())
        } else {
            content.parse::<Token![..]>().map(|_| ())
        };
        parsed.map_err(|e| self.syn_error(e))?;
        if content.is_empty() || content.peek(Token![,]) {
            return self.err(dots, "a range needs its upper end: write `lo..hi`");
        }
        let (hi, hi_span) = self.expr(content)?;
        if peek_range(content) {
            let at = content.span();
            return self.err(at, "a range has two ends: write `lo..hi`");
        }
        let whole = lo_span.join(hi_span).unwrap_or(lo_span);
        match (lo, hi) {
            (Value::Poison, _) | (_, Value::Poison) => Ok((Value::Poison, whole)),
            (Value::Num(lo), Value::Num(hi)) => Ok((
                Value::Range(Box::new(RangeValue {
                    lo,
                    lo_span,
                    hi,
                    hi_span,
                    span: whole,
                })),
                whole,
            )),
            (Value::Num(_), other) => self.err(
                hi_span,
                format!("the ends of a range must be numbers, got {}", other.kind()),
            ),
            (other, _) => self.err(
                lo_span,
                format!("the ends of a range must be numbers, got {}", other.kind()),
            ),
        }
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
            self.depth += 1;
            let inner = self.parenthesised(&content);
            self.depth -= 1;
            return Ok((inner?, span));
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
            let range = ParamRange::around(RUST_BLOCK_DEFAULT);
            self.rust_blocks.push(RustBlock {
                param: name.clone(),
                tokens,
                range,
                default: RUST_BLOCK_DEFAULT,
            });
            let s = self.span(span);
            // Its value is known only at run time; the compile-time checks of arguments
            // (positive, non-zero) see RUST_BLOCK_DEFAULT. `param({ .. }, lo..hi)` gives it
            // a range (see `param`).
            let num = Num::param_at(&name, RUST_BLOCK_DEFAULT, range, s);
            self.block_keys.push(num.key());
            return Ok((Value::Num(num), span));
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
            match table::find(&text) {
                Some(e) if e.form == Form::Method => {
                    return self.err(
                        name.span(),
                        format!("`{text}` is a method: write `shape.{text}(..)`"),
                    );
                }
                Some(_) => {
                    return self.err(
                        name.span(),
                        format!("`{text}` is a function: call it with `(..)`"),
                    );
                }
                None if BUILTINS.iter().any(|b| b.0 == text) => {
                    return self.err(
                        name.span(),
                        format!("`{text}` is a function: call it with `(..)`"),
                    );
                }
                None => {}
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
        if input.is_empty() {
            return self.err_next(input, "expected an expression, found the end of the input");
        }
        let at = input.span();
        self.err(at, "expected a number, a name, a call or `(`")
    }

    /// The inside of `( .. )`.
    fn parenthesised(&mut self, content: ParseStream) -> R<Value> {
        let (value, _) = self.expr(content)?;
        if peek_range(content) {
            return self.range_outside_param(content);
        }
        if !content.is_empty() {
            let at = content.span();
            return self.err(at, "expected `)`");
        }
        Ok(value)
    }

    /// Checks arguments against a signature; the arguments from `required` on may be left
    /// out.
    fn check_args(
        &mut self,
        what: &str,
        sig: &[(&str, Kind)],
        required: usize,
        args: &[(Value, Span2)],
        span: Span2,
    ) -> R<()> {
        if args.len() < required || args.len() > sig.len() {
            let names: Vec<&str> = sig.iter().map(|a| a.0).collect();
            let plural = if sig.len() == 1 { "" } else { "s" };
            let count = if required < sig.len() {
                format!("{required} or {}", sig.len())
            } else {
                sig.len().to_string()
            };
            return self.err(
                span,
                format!(
                    "`{what}` takes {count} argument{plural} ({}), got {}",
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
        if let Some(&(_, builtin, sig)) = BUILTINS.iter().find(|b| b.0 == text) {
            return self.builtin(builtin, &text, sig, args, span);
        }
        if let Some(entry) = table::find(&text) {
            return self.shape_call(entry, name, args, span);
        }
        let known = BUILTINS.iter().map(|b| b.0).chain(
            table::ENTRIES
                .iter()
                .filter(|e| e.form != Form::Method)
                .map(|e| e.name),
        );
        let hint = suggest(&text, known.collect());
        self.err(name.span(), format!("unknown function `{text}`{hint}"))
    }

    /// A built-in function: arithmetic, vectors, `param`, `camera`, `light`.
    fn builtin(
        &mut self,
        builtin: Builtin,
        text: &str,
        sig: &[(&str, Kind)],
        args: Vec<(Value, Span2)>,
        span: Span2,
    ) -> R<Value> {
        let required = if builtin == Builtin::Param {
            1
        } else {
            sig.len()
        };
        self.check_args(text, sig, required, &args, span)?;
        if args.iter().any(|(v, _)| v.is_poison()) {
            return Ok(match builtin {
                Builtin::Camera | Builtin::Light => Value::Unit,
                _ => Value::Poison,
            });
        }
        let s = self.span(span);
        let spans: Vec<Span2> = args.iter().map(|a| a.1).collect();
        let mut a = Args(args.into_iter().map(|(v, _)| v).collect());
        let num1 = |op: NumOp, a: &mut Args| Value::Num(Num::new(op, vec![a.num(0)], s));
        let num2 = |op: NumOp, a: &mut Args| Value::Num(Num::new(op, vec![a.num(0), a.num(1)], s));
        Ok(match builtin {
            Builtin::Vec2 => Value::Vec(vec![a.num(0), a.num(1)]),
            Builtin::Vec3 => Value::Vec(vec![a.num(0), a.num(1), a.num(2)]),
            Builtin::Deg => Value::Num(Num::new(
                NumOp::Mul,
                vec![a.num(0), Num::constant_at(std::f32::consts::PI / 180.0, s)],
                s,
            )),
            Builtin::Sqrt => num1(NumOp::Sqrt, &mut a),
            Builtin::Sin => num1(NumOp::Sin, &mut a),
            Builtin::Cos => num1(NumOp::Cos, &mut a),
            Builtin::Abs => num1(NumOp::Abs, &mut a),
            Builtin::Min => num2(NumOp::Min, &mut a),
            Builtin::Max => num2(NumOp::Max, &mut a),
            Builtin::Param => {
                let Some(binding) = self.binding.take() else {
                    return self.err(span, "`param(..)` must be the value of a `let`, which names it: `let r = param(1.0);`");
                };
                let default = a.num(0);
                let range = a.range(1);
                self.param(binding, default, spans[0], range, s, span)?
            }
            Builtin::Camera => {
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
                    return self.err(span, why.to_string());
                }
                self.camera = Some(camera);
                Value::Unit
            }
            Builtin::Light => {
                let Some(dir) = a.v3(0).as_const() else {
                    return self.err(span, "the light direction must be constant");
                };
                if dir.length() == 0.0 || !dir.is_finite() {
                    return self.err(span, "the light direction must be a non-zero finite vector");
                }
                self.light = Some(dir);
                Value::Unit
            }
        })
    }

    /// `let name = param(default)` or `param(default, lo..hi)`; the default may be a Rust
    /// block (inside `sdf!{}`), which then takes the range.
    fn param(
        &mut self,
        name: String,
        default: Num,
        default_span: Span2,
        range: Option<RangeValue>,
        s: Span,
        span: Span2,
    ) -> R<Value> {
        let block = self.block_of(&default, &name);
        let d = match (default.as_const(), block) {
            (Some(d), _) => d,
            (None, Some(_)) => RUST_BLOCK_DEFAULT,
            (None, None) => {
                let what = if self.allow_blocks {
                    "the default of `param(..)` must be a constant or a braced Rust expression `{ .. }`"
                } else {
                    "the default of `param(..)` must be a constant"
                };
                return self.err(default_span, what);
            }
        };
        if !d.is_finite() {
            return self.err(
                span,
                format!("the default of parameter `{name}` is not finite ({d})"),
            );
        }
        let range = match range {
            None => ParamRange::around(d),
            Some(r) => self.range_of(&name, &r)?,
        };
        let d = match block {
            Some(i) => {
                let d = RUST_BLOCK_DEFAULT.clamp(range.min, range.max);
                self.rust_blocks[i].range = range;
                self.rust_blocks[i].default = d;
                d
            }
            None if !range.contains(d) => {
                return self.err(
                    default_span,
                    format!("the default of parameter `{name}` ({d}) is outside its range {range}"),
                );
            }
            None => d,
        };
        Ok(Value::Num(Num::param_at(&name, d, range, s)))
    }

    /// The Rust block whose parameter `n` is, if it is one (and named `name`).
    fn block_of(&self, n: &Num, name: &str) -> Option<usize> {
        let i = self.block_keys.iter().rposition(|&k| k == n.key())?;
        (self.rust_blocks[i].param == name).then_some(i)
    }

    /// The range of parameter `name`: constant, finite ends, the first no larger.
    fn range_of(&mut self, name: &str, r: &RangeValue) -> R<ParamRange> {
        let mut end = |n: &Num, at: Span2, which: &str| -> R<f32> {
            match n.as_const() {
                None => self.err(
                    at,
                    format!(
                        "the {which} end of the range of parameter `{name}` must be a constant"
                    ),
                ),
                Some(v) if !v.is_finite() => self.err(
                    at,
                    format!(
                        "the {which} end of the range of parameter `{name}` is not finite ({v})"
                    ),
                ),
                Some(v) => Ok(v),
            }
        };
        let lo = end(&r.lo, r.lo_span, "lower")?;
        let hi = end(&r.hi, r.hi_span, "upper")?;
        if lo > hi {
            return self.err(
                r.span,
                format!(
                    "the range of parameter `{name}` is reversed ({lo} > {hi}): write the smaller end first"
                ),
            );
        }
        Ok(ParamRange::new(lo, hi))
    }

    /// A call of a primitive or combination from the table.
    fn shape_call(
        &mut self,
        entry: &'static Entry,
        name: &Ident,
        args: Vec<(Value, Span2)>,
        span: Span2,
    ) -> R<Value> {
        let text = entry.name;
        match entry.form {
            Form::Method => {
                return self.err(
                    name.span(),
                    format!(
                        "unknown function `{text}`; `{text}` is a method: write `shape.{text}(..)`"
                    ),
                );
            }
            Form::Nary => {
                if args.is_empty() {
                    return self.err(span, format!("`{text}` needs at least one shape"));
                }
                let mut shapes = Vec::new();
                let mut poisoned = false;
                for (i, (v, vs)) in args.into_iter().enumerate() {
                    match v {
                        Value::Shape(sh) => shapes.push(sh),
                        Value::Poison => poisoned = true,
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
                if poisoned {
                    return Ok(Value::Poison);
                }
                let s = self.span(span);
                let op = self.build(entry, Vec::new(), s, span)?;
                return Ok(Value::Shape(Shape::new(op, shapes, s)));
            }
            Form::Primitive | Form::Binary => {}
        }
        let sig = signature(entry);
        self.check_args(text, &sig, sig.len(), &args, span)?;
        if args.iter().any(|(v, _)| v.is_poison()) {
            return Ok(Value::Poison);
        }
        let s = self.span(span);
        let mut values = args.into_iter().map(|(v, _)| v);
        let params: Vec<Value> = values.by_ref().take(entry.params.len()).collect();
        let children: Vec<Shape> = values
            .filter_map(|v| match v {
                Value::Shape(sh) => Some(sh),
                _ => None,
            })
            .collect();
        let op = self.build(entry, params, s, span)?;
        Ok(Value::Shape(Shape::new(op, children, s)))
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
        let entry = match table::find(&text) {
            Some(e) if e.form == Form::Method => e,
            Some(_) => {
                return self.err(
                    name.span(),
                    format!("unknown method `{text}`; `{text}` is a function: write `{text}(..)`"),
                );
            }
            None => {
                let known = table::ENTRIES
                    .iter()
                    .filter(|e| e.form == Form::Method)
                    .map(|e| e.name)
                    .collect();
                return self.err(
                    name.span(),
                    format!("unknown method `{text}`{}", suggest(&text, known)),
                );
            }
        };
        let child = match receiver {
            Value::Shape(child) => Some(child),
            Value::Poison => None,
            other => {
                return self.err(
                    receiver_span,
                    format!("`.{text}(..)` applies to a shape, not to {}", other.kind()),
                );
            }
        };
        let sig = signature(entry);
        self.check_args(&text, &sig, sig.len(), &args, span)?;
        let Some(child) = child else {
            return Ok(Value::Poison);
        };
        if args.iter().any(|(v, _)| v.is_poison()) {
            return Ok(Value::Poison);
        }
        let s = self.span(span);
        let params = args.into_iter().map(|(v, _)| v).collect();
        let op = self.build(entry, params, s, span)?;
        Ok(Value::Shape(Shape::new(op, vec![child], s)))
    }

    /// Builds an entry's operation from type-checked arguments, and checks its constant
    /// arguments against the table's rules (the faults are recorded; the shape is still
    /// built, so that parsing goes on without cascading errors).
    fn build(
        &mut self,
        entry: &'static Entry,
        params: Vec<Value>,
        s: Span,
        span: Span2,
    ) -> R<ShapeOp> {
        let values: Option<Vec<ArgValue>> = params.into_iter().map(arg_value).collect();
        let Some(op) = values.and_then(|v| entry.build(v, s)) else {
            return self.err(
                span,
                format!(
                    "internal error: the arguments of `{}` do not fit its table entry",
                    entry.name
                ),
            );
        };
        let name = op.name();
        for arg in op.args() {
            for fault in arg.check_constants(name) {
                self.errors.push(ParseError::at(fault.span, fault.message));
            }
        }
        Ok(op)
    }
}

/// An entry's argument list as the parser checks it: its parameters, then its shapes.
fn signature(entry: &Entry) -> Vec<(&'static str, Kind)> {
    let mut sig: Vec<(&str, Kind)> = entry
        .params
        .iter()
        .map(|f| (f.name, Kind::of(f.kind)))
        .collect();
    if entry.form == Form::Binary {
        sig.extend([("a", Kind::S), ("b", Kind::S)]);
    }
    sig
}

/// A type-checked number or vector as the table's constructors take it.
fn arg_value(v: Value) -> Option<ArgValue> {
    match v {
        Value::Num(n) => Some(ArgValue::Num(n)),
        Value::Vec(c) => {
            let mut c = c.into_iter();
            match (c.next(), c.next(), c.next(), c.next()) {
                (Some(x), Some(y), None, None) => Some(ArgValue::V2(V2 { x, y })),
                (Some(x), Some(y), Some(z), None) => Some(ArgValue::V3(V3 { x, y, z })),
                _ => None,
            }
        }
        _ => None,
    }
}

/// Type-checked arguments of a built-in, taken out by position.
struct Args(Vec<Value>);

impl Args {
    fn take(&mut self, i: usize) -> Value {
        match self.0.get_mut(i) {
            Some(v) => std::mem::replace(v, Value::Unit),
            None => Value::Unit,
        }
    }
    fn num(&mut self, i: usize) -> Num {
        match self.take(i) {
            Value::Num(n) => n,
            _ => unreachable!("arguments are checked against the signature first"),
        }
    }
    fn range(&mut self, i: usize) -> Option<RangeValue> {
        match self.take(i) {
            Value::Range(r) => Some(*r),
            _ => None,
        }
    }
    fn v3(&mut self, i: usize) -> V3 {
        match self.take(i) {
            Value::Vec(v) => {
                let mut v = v.into_iter();
                let (x, y, z) = (
                    v.next().expect("3"),
                    v.next().expect("3"),
                    v.next().expect("3"),
                );
                V3 { x, y, z }
            }
            _ => unreachable!("arguments are checked against the signature first"),
        }
    }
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
