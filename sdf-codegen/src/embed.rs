//! The expansion of `sdf!{}`, as a library function so that it can be tested and timed
//! outside rustc (the `sdf-macros` crate only forwards to [`expand`]).
//!
//! The body is scene language, parsed by the same parser that reads `.sdf` files, with one
//! addition: a braced Rust expression (`{ self.radius }`) may stand for a number. It becomes a
//! runtime parameter named after its `let` binding, or `block_N` where it has none (N is its
//! position among all the scene's blocks, counting from 0); the expression is evaluated where
//! the macro is written, and its value (f32 or f64) fills the parameter struct. For the
//! compile-time analysis such a parameter has a placeholder value (the parser's
//! `RUST_BLOCK_DEFAULT`) and a range (declared by `param({ .. }, lo..hi)`, else around the
//! placeholder), read from the lowered Program; the value Rust computes is checked against
//! that range when the scene is built, so an `sdf!{}` with Rust expressions gives
//! `Result<EmbeddedScene<P>, ParamError>`.
//!
//! The expansion is an `EmbeddedScene<P>` (or that `Result`): the scene, built directly by
//! generated calls of `__private::SceneBuilder` (one flat statement per number and shape
//! node, children first, nothing nested by the scene's depth, so a 10,000-term union
//! compiles), once, then shared; its WGSL (printed and validated by naga during expansion);
//! the parameter struct `P`, whose setters check each parameter's range; and native distance
//! functions in f32 and f64, compiled by rustc from the Program by [`crate::rust`], which
//! read the parameters from an array on the stack (no allocation per call).
//!
//! The generated code is in two blocks: the outer one evaluates the Rust expressions, where
//! the caller's names are all in scope and none of the expansion's items are; the inner one
//! holds the items (the struct, the functions) and the generated local names are
//! `mixed_site` (invisible to the caller's tokens).

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};
use sdf_dsl::Program;
use sdf_dsl::num::{Num, NumNode, NumOp, V2, V3};
use sdf_dsl::shape::{Axis, Shape, ShapeNode, ShapeOp};

use crate::{UniformLayout, WgslOptions, emit_scene};

/// Expands the tokens given to `sdf!` (optionally led by `@ path ;`, the path of `sdf_dsl` as
/// the caller sees it; `::sdf_dsl` otherwise). Every fault is a `syn::Error` at its tokens,
/// all of them combined.
pub fn expand(input: TokenStream) -> syn::Result<TokenStream> {
    let (krate, body) = split_crate_path(input)?;
    let parsed = sdf_dsl::syntax::parse_tokens(body, true).map_err(|failed| {
        combine(
            failed
                .errors
                .iter()
                .map(|e| error_at(e.span, &failed.spans, &e.message)),
        )
    })?;
    // Parameters are named: two Rust expressions of one `let` would be one parameter, with
    // the first one's value for both.
    let mut seen: Vec<&str> = Vec::new();
    let mut twice = Vec::new();
    for b in &parsed.rust_blocks {
        if seen.contains(&b.param.as_str()) {
            let at = b
                .tokens
                .clone()
                .into_iter()
                .next()
                .map_or_else(Span::call_site, |t| t.span());
            twice.push(syn::Error::new(
                at,
                format!(
                    "a second Rust expression for parameter `{}`: give each `{{ .. }}` its own `let`",
                    b.param
                ),
            ));
        }
        seen.push(&b.param);
    }
    if !twice.is_empty() {
        return Err(combine(twice));
    }
    let program = sdf_dsl::lower(&parsed.scene.shape)
        .map_err(|e| error_at(e.span, &parsed.spans, &e.message))?;
    let scene_wgsl = emit_scene(&program, &WgslOptions::default())
        .map_err(|e| syn::Error::new(Span::call_site(), e.to_string()))?;
    let wgsl = &scene_wgsl.source;

    // Generated local names, out of reach of the caller's tokens.
    let blocks_var = Ident::new("__sdf_blocks", Span::mixed_site());
    let block_count = parsed.rust_blocks.len();
    let block_values: Vec<TokenStream> = parsed
        .rust_blocks
        .iter()
        .map(|b| {
            let tokens = &b.tokens;
            quote!(#krate::__private::param_value({ #tokens }))
        })
        .collect();
    // Each Rust expression whose parameter the Program reads is checked against its range
    // (a table and a loop: nothing in the expansion grows deeper with the number of blocks).
    let checks: Vec<TokenStream> = parsed
        .rust_blocks
        .iter()
        .enumerate()
        .filter_map(|(i, b)| {
            let p = program.params().iter().find(|p| p.name == b.param)?;
            let (name, min, max) = (&p.name, f32_token(p.range.min), f32_token(p.range.max));
            Some(quote!((#name, #min, #max, #i)))
        })
        .collect();
    let block_of = |param: &str| {
        parsed
            .rust_blocks
            .iter()
            .position(|b| b.param == param)
            .map(|i| quote!(#blocks_var[#i]))
    };

    let native = crate::rust::distance_function(&program, &format_ident!("native"), &krate);
    let n = program.params().len();
    let (params_type, params_items, params_value) = match &scene_wgsl.uniforms {
        None => (quote!(()), TokenStream::new(), quote!(())),
        Some(u) => {
            let (items, value) = params_struct(&program, u, &block_of, &krate);
            (quote!(Params), items, value)
        }
    };
    let lanes = all_values(&program, scene_wgsl.uniforms.as_ref())
        .into_iter()
        .map(|v| quote!(L::from_f32(#v)));
    let build = scene_builder(&parsed.scene, &krate);
    let new_scene = quote! {
        #krate::EmbeddedScene::<#params_type>::__new(
            scene(),
            #wgsl,
            #params_value,
            native_f32,
            native_f64,
        )
    };
    let result = if block_count == 0 {
        new_scene
    } else {
        quote! {
            #krate::__private::check_blocks(&[#(#checks),*], &#blocks_var)
                .map(|()| #new_scene)
        }
    };
    let inner = quote! {
        #params_items
        #native
        /// Every parameter's value in `Program::params` order, in the lane type: an array on
        /// the stack, so that a native call allocates nothing.
        #[allow(unused_variables)]
        #[inline]
        fn lanes<L: #krate::eval::Lane>(params: &#params_type) -> [L; #n] {
            [#(#lanes),*]
        }
        fn native_f32(params: &#params_type, p: [f32; 3]) -> f32 {
            native::<f32>(p, &lanes::<f32>(params))
        }
        fn native_f64(params: &#params_type, p: [f64; 3]) -> f64 {
            native::<f64>(p, &lanes::<f64>(params))
        }
        #build
        #result
    };
    Ok(if block_count == 0 {
        quote! {{ #inner }}
    } else {
        quote! {{
            let #blocks_var: [f32; #block_count] = [#(#block_values),*];
            { #inner }
        }}
    })
}

/// An f32 as a Rust expression, exactly (non-finite values by their bits).
fn f32_token(v: f32) -> TokenStream {
    if v.is_finite() {
        crate::rust::f32_literal(v)
    } else {
        let bits = v.to_bits();
        quote!(f32::from_bits(#bits))
    }
}

/// The field name of a parameter in the struct.
fn field(name: &str) -> Ident {
    syn::parse_str::<Ident>(name).unwrap_or_else(|_| format_ident!("r#{}", name))
}

/// The parameter struct (one field per uniform field, in its order, then the padding), its
/// impls, and its value: the defaults, and each Rust block's value.
fn params_struct(
    program: &Program,
    u: &UniformLayout,
    block_of: &dyn Fn(&str) -> Option<TokenStream>,
    krate: &TokenStream,
) -> (TokenStream, TokenStream) {
    let names: Vec<Ident> = u.fields.iter().map(|f| field(&f.param)).collect();
    let pad = u.size as usize / 4 - u.fields.len();
    let pad_field = (pad > 0).then(|| quote!(_pad: [f32; #pad],));
    let pad_value = (pad > 0).then(|| quote!(_pad: [0.0; #pad],));
    let values: Vec<TokenStream> = u
        .fields
        .iter()
        .map(|f| block_of(&f.param).unwrap_or_else(|| crate::rust::f32_literal(f.default)))
        .collect();
    let setters: Vec<Ident> = u
        .fields
        .iter()
        .map(|f| format_ident!("set_{}", f.param))
        .collect();
    let setter_names: Vec<String> = setters.iter().map(|s| s.to_string()).collect();
    let mut methods = TokenStream::new();
    for ((f, name), setter) in u.fields.iter().zip(&names).zip(&setters) {
        let param = &program.params()[f.index as usize];
        let (min, max) = (param.range.min, param.range.max);
        let (min_t, max_t) = (f32_token(min), f32_token(max));
        let text = &f.param;
        let set_doc = format!(
            "Sets `{text}` to `value`, or refuses it (changing nothing) where it is outside \
             the parameter's range, {min}..={max}, over which the compiler's analyses hold."
        );
        methods.extend(quote! {
            #[doc = #set_doc]
            pub fn #setter(&mut self, value: f32) -> ::core::result::Result<(), #krate::ParamError> {
                #krate::__private::check_param(#text, value, #min_t, #max_t)?;
                self.#name = value;
                ::core::result::Result::Ok(())
            }
        });
        // A getter named after the parameter, unless that is another parameter's setter.
        if !setter_names.contains(text) {
            let get_doc = format!(
                "The value of `{text}`, at byte {} of the WGSL uniform.",
                f.offset
            );
            methods.extend(quote! {
                #[doc = #get_doc]
                pub fn #name(&self) -> f32 {
                    self.#name
                }
            });
        }
    }
    let size = u.size as usize;
    let all = all_values(program, Some(u));
    let items = quote! {
        /// The scene's parameters, laid out as its WGSL uniform struct. The fields are set
        /// through the setters, which check each parameter's range.
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[allow(dead_code)]
        pub struct Params {
            #( #names: f32, )*
            #pad_field
        }
        // One f32 after another, padded explicitly to the uniform's size: no implicit padding.
        const _: () = assert!(::core::mem::size_of::<Params>() == #size);
        unsafe impl #krate::__private::bytemuck::Zeroable for Params {}
        unsafe impl #krate::__private::bytemuck::Pod for Params {}
        impl #krate::ParamValues for Params {
            fn values(&self) -> ::std::vec::Vec<f32> {
                let params = self;
                ::std::vec![#(#all),*]
            }
            fn uniform_bytes(&self) -> &[u8] {
                #krate::__private::bytemuck::bytes_of(self)
            }
        }
        #[allow(dead_code)]
        impl Params {
            #methods
        }
    };
    let value = quote!(Params { #( #names: #values, )* #pad_value });
    (items, value)
}

/// Every parameter's value in `Program::params` order: the struct's field where the uniform
/// has one (`params.NAME`), the default otherwise.
fn all_values(program: &Program, u: Option<&UniformLayout>) -> Vec<TokenStream> {
    program
        .params()
        .iter()
        .enumerate()
        .map(
            |(i, p)| match u.and_then(|u| u.fields.iter().find(|f| f.index as usize == i)) {
                Some(f) => {
                    let name = field(&f.param);
                    quote!(params.#name)
                }
                None => crate::rust::f32_literal(p.default),
            },
        )
        .collect()
}

/// `fn scene() -> Scene`: the parsed scene rebuilt by flat `SceneBuilder` calls (numbers and
/// shapes children first, each named by its position), built once and cloned.
fn scene_builder(scene: &sdf_dsl::Scene, krate: &TokenStream) -> TokenStream {
    let mut e = Encoder {
        krate: krate.clone(),
        spans: Vec::new(),
        span_ids: HashMap::new(),
        nums: HashMap::new(),
        num_count: 0,
        shapes: HashMap::new(),
        shape_count: 0,
        stmts: Vec::new(),
    };
    e.shape(&scene.shape);
    let camera = match scene.camera {
        Some(c) => {
            let v = [
                c.position.x,
                c.position.y,
                c.position.z,
                c.look_at.x,
                c.look_at.y,
                c.look_at.z,
                c.zoom,
            ]
            .map(f32_token);
            quote!(::core::option::Option::Some([#(#v),*]))
        }
        None => quote!(::core::option::Option::None),
    };
    let light = match scene.light {
        Some(l) => {
            let v = l.to_array().map(f32_token);
            quote!(::core::option::Option::Some([#(#v),*]))
        }
        None => quote!(::core::option::Option::None),
    };
    let spans = e.spans.iter().map(|s| quote!([#(#s),*]));
    let span_count = e.spans.len();
    // In parts of bounded length, as the native function (rustc's work per function grows
    // faster than its length).
    let parts = e
        .stmts
        .chunks(crate::rust::PART)
        .enumerate()
        .map(|(i, part)| {
            let f = Ident::new(&format!("part_{i}"), Span::call_site());
            quote! {
                fn #f(b: &mut #krate::__private::SceneBuilder) {
                    #(#part)*
                }
                #f(&mut b);
            }
        });
    quote! {
        #[allow(clippy::all, clippy::pedantic)]
        fn build() -> #krate::Scene {
            static SPANS: [[u32; 4]; #span_count] = [#(#spans),*];
            let mut b = #krate::__private::SceneBuilder::new(::core::file!(), &SPANS);
            #(#parts)*
            b.finish(#camera, #light)
        }
        fn scene() -> #krate::Scene {
            static SCENE: ::std::sync::OnceLock<#krate::Scene> = ::std::sync::OnceLock::new();
            SCENE.get_or_init(build).clone()
        }
    }
}

/// Writes the `SceneBuilder` calls of a scene, each node once (shared subtrees stay shared),
/// by explicit stacks.
struct Encoder {
    krate: TokenStream,
    spans: Vec<[u32; 4]>,
    span_ids: HashMap<[u32; 4], u32>,
    nums: HashMap<*const NumNode, u32>,
    num_count: u32,
    shapes: HashMap<*const ShapeNode, u32>,
    shape_count: u32,
    stmts: Vec<TokenStream>,
}

fn index(i: u32) -> Literal {
    Literal::u32_unsuffixed(i)
}

impl Encoder {
    fn span(&mut self, span: sdf_dsl::Span) -> Literal {
        let key = match span.origin {
            // Lines and columns of the file that wrote `sdf!{}`.
            sdf_dsl::span::Origin::Text { .. } => {
                [span.line, span.column, span.end_line, span.end_column]
            }
            _ => [0; 4],
        };
        let next = self.spans.len() as u32;
        let id = *self.span_ids.entry(key).or_insert(next);
        if id == next {
            self.spans.push(key);
        }
        index(id)
    }

    /// The position of `n` among the numbers built, building it (and what it reads) first.
    fn num(&mut self, n: &Num) -> u32 {
        let key = |m: &Num| m.node() as *const NumNode;
        let mut stack: Vec<(&NumNode, bool)> = vec![(n.node(), false)];
        while let Some((node, ready)) = stack.pop() {
            if self.nums.contains_key(&(node as *const NumNode)) {
                continue;
            }
            if !ready {
                stack.push((node, true));
                for a in node.args.iter().rev() {
                    if !self.nums.contains_key(&key(a)) {
                        stack.push((a.node(), false));
                    }
                }
                continue;
            }
            let span = self.span(node.span);
            let stmt = match &node.op {
                NumOp::Const(v) => {
                    let v = f32_token(*v);
                    quote!(b.constant(#v, #span);)
                }
                NumOp::Param {
                    name,
                    default,
                    range,
                } => {
                    let name: &str = name;
                    let (d, min, max) = (
                        f32_token(*default),
                        f32_token(range.min),
                        f32_token(range.max),
                    );
                    quote!(b.param(#name, #d, #min, #max, #span);)
                }
                op => {
                    let op = num_op(op);
                    let krate = &self.krate;
                    let args = node.args.iter().map(|a| index(self.nums[&key(a)]));
                    quote!(b.op(#krate::num::NumOp::#op, &[#(#args),*], #span);)
                }
            };
            self.stmts.push(stmt);
            self.nums.insert(node as *const NumNode, self.num_count);
            self.num_count += 1;
        }
        self.nums[&key(n)]
    }

    fn field(&mut self, n: &Num) -> TokenStream {
        let i = index(self.num(n));
        quote!(b.num(#i))
    }

    fn v2(&mut self, v: &V2) -> TokenStream {
        let (x, y) = (self.field(&v.x), self.field(&v.y));
        let krate = &self.krate;
        quote!(#krate::num::V2 { x: #x, y: #y })
    }

    fn v3(&mut self, v: &V3) -> TokenStream {
        let (x, y, z) = (self.field(&v.x), self.field(&v.y), self.field(&v.z));
        let krate = &self.krate;
        quote!(#krate::num::V3 { x: #x, y: #y, z: #z })
    }

    fn axis(&mut self, a: &Axis) -> TokenStream {
        let krate = &self.krate;
        let a = match a {
            Axis::X => quote!(X),
            Axis::Y => quote!(Y),
            Axis::Z => quote!(Z),
        };
        quote!(#krate::shape::Axis::#a)
    }

    /// Builds every shape node of the tree, children before parents.
    fn shape(&mut self, root: &Shape) {
        let key = |s: &Shape| s.node() as *const ShapeNode;
        let mut stack: Vec<(&Shape, bool)> = vec![(root, false)];
        while let Some((shape, ready)) = stack.pop() {
            if self.shapes.contains_key(&key(shape)) {
                continue;
            }
            if !ready {
                stack.push((shape, true));
                for c in shape.children().iter().rev() {
                    if !self.shapes.contains_key(&key(c)) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let op = self.op(shape.op());
            let children = shape.children().iter().map(|c| index(self.shapes[&key(c)]));
            let children: Vec<Literal> = children.collect();
            let span = self.span(shape.span());
            self.stmts
                .push(quote!(b.shape(#op, &[#(#children),*], #span);));
            self.shapes.insert(key(shape), self.shape_count);
            self.shape_count += 1;
        }
    }

    /// The operation as a `ShapeOp` expression, its numbers built first.
    fn op(&mut self, op: &ShapeOp) -> TokenStream {
        // One arm per variant: `Variant { field (kind), .. }`, a field's kind saying how its
        // value is written. A new variant of `ShapeOp` fails to compile here until listed.
        macro_rules! ops {
            ($($variant:ident { $($f:ident: $kind:ident),* }),* $(,)?) => {
                match op {
                    $(ShapeOp::$variant { $($f),* } => {
                        $(let $f = self.$kind($f);)*
                        let krate = &self.krate;
                        quote!(#krate::shape::ShapeOp::$variant { $($f: #$f),* })
                    })*
                }
            };
        }
        ops! {
            Empty {},
            Sphere { r: field },
            Box3 { half: v3 },
            RoundBox { half: v3, r: field },
            BoxFrame { half: v3, e: field },
            Torus { major: field, minor: field },
            CappedTorus { angle: field, major: field, minor: field },
            Link { half_len: field, major: field, minor: field },
            Cylinder { r: field, half_h: field },
            InfiniteCylinder { r: field },
            Cone { angle: field, h: field },
            CappedCone { half_h: field, r_bottom: field, r_top: field },
            RoundCone { r_bottom: field, r_top: field, h: field },
            Plane { normal: v3, offset: field },
            HexPrism { size: v2 },
            TriPrism { size: v2 },
            Capsule { a: v3, b: v3, r: field },
            Ellipsoid { radii: v3 },
            Octahedron { s: field },
            Pyramid { h: field },
            Union {},
            Intersect {},
            Subtract {},
            Xor {},
            SmoothUnion { k: field },
            SmoothIntersect { k: field },
            SmoothSubtract { k: field },
            Translate { v: v3 },
            Rotate { axis: v3, angle: field },
            Scale { s: field },
            Scale3 { v: v3 },
            Mirror { axis: axis },
            Repeat { period: v3 },
            RepeatLimited { period: v3, count: v3 },
            Elongate { v: v3 },
            Round { r: field },
            Onion { t: field },
            Twist { k: field },
            Bend { k: field },
            Displace { amp: field, freq: field },
            Color { rgb: v3 },
        }
    }
}

/// The variant name of an operation on numbers (not a constant or a parameter).
fn num_op(op: &NumOp) -> Ident {
    let name = match op {
        NumOp::Const(_) | NumOp::Param { .. } => unreachable!("leaves are written apart"),
        NumOp::Neg => "Neg",
        NumOp::Add => "Add",
        NumOp::Sub => "Sub",
        NumOp::Mul => "Mul",
        NumOp::Div => "Div",
        NumOp::Sqrt => "Sqrt",
        NumOp::Sin => "Sin",
        NumOp::Cos => "Cos",
        NumOp::Abs => "Abs",
        NumOp::Min => "Min",
        NumOp::Max => "Max",
    };
    Ident::new(name, Span::call_site())
}

/// Splits off the `@ path ;` that `sdf_runtime::sdf!` puts in front of the scene.
fn split_crate_path(input: TokenStream) -> syn::Result<(TokenStream, TokenStream)> {
    let mut tokens = input.into_iter().peekable();
    match tokens.peek() {
        Some(TokenTree::Punct(p)) if p.as_char() == '@' => {
            tokens.next();
            let mut path = TokenStream::new();
            for t in tokens.by_ref() {
                match &t {
                    TokenTree::Punct(p) if p.as_char() == ';' => {
                        return Ok((path, tokens.collect()));
                    }
                    _ => path.extend([t]),
                }
            }
            Err(syn::Error::new(
                Span::call_site(),
                "expected `;` after the crate path",
            ))
        }
        _ => Ok((quote!(::sdf_dsl), tokens.collect())),
    }
}

/// A compile error at the tokens behind a scene span.
fn error_at(span: sdf_dsl::Span, spans: &[Span], message: &str) -> syn::Error {
    let at = match span.origin {
        sdf_dsl::span::Origin::Text { token } => spans.get(token as usize).copied(),
        _ => None,
    };
    syn::Error::new(at.unwrap_or_else(Span::call_site), message)
}

fn combine(errors: impl IntoIterator<Item = syn::Error>) -> syn::Error {
    let mut errors = errors.into_iter();
    let mut first = errors
        .next()
        .unwrap_or_else(|| syn::Error::new(Span::call_site(), "the scene has an error"));
    for e in errors {
        first.combine(e);
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The deepest nesting of groups (`( )`, `[ ]`, `{ }`) in a token stream, by a loop.
    fn depth(tokens: TokenStream) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(tokens.into_iter(), 0usize)];
        while let Some((mut iter, d)) = stack.pop() {
            deepest = deepest.max(d);
            if let Some(t) = iter.next() {
                stack.push((iter, d));
                if let TokenTree::Group(g) = t {
                    stack.push((g.stream().into_iter(), d + 1));
                }
            }
        }
        deepest
    }

    fn expand_text(text: &str) -> TokenStream {
        expand(text.parse().expect("tokens")).expect("expands")
    }

    /// A 10,000-term union, a 10,000-long chain of transforms and 10,000 additions of a
    /// parameter expand to code whose nesting does not grow with the scene: rustc (and the
    /// stack of the code it compiles) never meets the scene's depth.
    #[test]
    fn the_expansion_is_flat_however_deep_the_scene() {
        let terms = |n: usize| {
            let t: Vec<String> = (0..n)
                .map(|i| format!("sphere(0.5).translate(vec3({i}.0, 0.0, 0.0))"))
                .collect();
            t.join(" | ")
        };
        let chain = |n: usize| {
            format!(
                "sphere(1.0){}",
                ".translate(vec3(0.001, 0.0, 0.0))".repeat(n)
            )
        };
        let sum = |n: usize| format!("let r = param(0.5); sphere(r{})", " + 0.00001".repeat(n));
        for scene in [&terms as &dyn Fn(usize) -> String, &chain, &sum] {
            let (small, large) = (expand_text(&scene(2)), expand_text(&scene(10_000)));
            let (d, d_small) = (depth(large.clone()), depth(small.clone()));
            assert!(d <= d_small + 2, "nesting {d}, against {d_small} for 2");
            // Each `let` opens a scope to the end of its block: their number must not grow
            // with the scene either (rustc's debug information nests one scope in the next).
            let (l, l_small) = (lets(large), lets(small));
            assert_eq!(l, l_small, "`let`s: {l}, against {l_small} for 2");
        }
    }

    /// The number of `let` tokens, at any depth.
    fn lets(tokens: TokenStream) -> usize {
        let mut count = 0;
        let mut stack = vec![tokens];
        while let Some(t) = stack.pop() {
            for tree in t {
                match tree {
                    TokenTree::Ident(i) if i == "let" => count += 1,
                    TokenTree::Group(g) => stack.push(g.stream()),
                    _ => {}
                }
            }
        }
        count
    }

    #[test]
    fn rust_expressions_make_the_expansion_a_result() {
        let plain = expand_text("let r = param(0.8); sphere(r)").to_string();
        assert!(!plain.contains("check_blocks"));
        assert!(!plain.contains("__sdf_blocks"));
        let with_block = expand_text("let r = { 0.8 }; sphere(r)").to_string();
        assert!(
            with_block.contains("check_blocks (& [(\"r\" ,"),
            "{with_block}"
        );
    }

    #[test]
    fn two_rust_expressions_of_one_let_are_refused() {
        let e =
            expand("let r = { 0.5 } + { 0.6 }; sphere(r)".parse().unwrap()).expect_err("refused");
        assert!(
            e.to_string()
                .contains("second Rust expression for parameter `r`"),
            "{e}"
        );
    }
}
