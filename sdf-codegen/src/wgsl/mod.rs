//! The WGSL backend: a scene's functions as straight-line WGSL.
//!
//! Every instruction of the Program becomes one `let` (constants, the point and parameters
//! are written in place), so no expression nests more than a few levels however large the
//! scene; naga's parser stops at depth 200. Only the parameters that the printed functions
//! read become uniform fields, and a scene without parameters has no uniform at all (WGSL
//! forbids empty structs). Every module is validated by naga before it is returned.

mod chunk;
mod gradient;
mod groups;
mod names;
mod outline;

use std::fmt::Write;

use rustc_hash::FxHashMap as HashMap;
use sdf_dsl::program::group::Outside;
use sdf_dsl::program::{Binary, Id, Inst, Program, Ty, Unary};

use crate::{CodegenError, validate_wgsl};
use chunk::Stmt;

/// How the scene's functions are named and bound.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WgslOptions {
    /// Put in front of every generated name (`{prefix}sdf`, `{prefix}Params`, ...), to keep
    /// them apart from the names of the shader they are included in.
    pub prefix: String,
    /// Bind group of the parameter uniform.
    pub group: u32,
    /// Binding of the parameter uniform within its group.
    pub binding: u32,
    /// Also print `{prefix}sdf_grad`, the forward-mode gradient (for analytic normals). Off by
    /// default: the kernel asks for it only when it computes normals that way.
    pub gradient: bool,
    /// Where the table of a scene with groups lives (`Program::groups`: unions of many
    /// members, evaluated from the members their bounds cannot rule out).
    pub table: TableBinding,
    /// Count the primitive formulas and bound tests the functions run (the kernel's cost
    /// outputs): the module declares `var<private> {prefix}primitive_evaluations: u32` and
    /// `fn {prefix}primitive_count(evaluations: u32) -> u32`, the count since the counter was
    /// last set to 0 over that many evaluations. Without groups every evaluation runs every
    /// primitive, and nothing is counted as it runs. Off by default: standalone functions
    /// count nothing.
    pub count: bool,
    /// Let the normal's samples evaluate only the members near its point, for the unions
    /// that keep near sets (`sdf_dsl::program::group::Group::near`): the module declares
    /// `var<private> {prefix}near_mode: u32` where one does ([`SceneWgsl::near`]). Off by
    /// default: standalone functions are stateless.
    pub near: bool,
}

/// Where the scene's table (its groups' members and bounds) lives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TableBinding {
    /// A `const` array in the module: no binding, so standalone functions stay
    /// self-contained (drivers may copy it per invocation: for correctness, not speed).
    #[default]
    Const,
    /// `var<storage, read> {prefix}table: array<vec4<f32>>` at this group and binding (four numbers a
    /// row, so that the walks read a bound in two loads).
    Storage { group: u32, binding: u32 },
}

/// The scene's table, for a scene with groups.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneTable {
    pub data: Vec<f32>,
    /// `Some((group, binding))` where it is a storage buffer to bind.
    pub binding: Option<(u32, u32)>,
}

impl Default for WgslOptions {
    /// No prefix; parameters at `@group(1) @binding(0)` (group 0 belongs to the kernel).
    fn default() -> WgslOptions {
        WgslOptions {
            prefix: String::new(),
            group: 1,
            binding: 0,
            gradient: false,
            table: TableBinding::Const,
            count: false,
            near: false,
        }
    }
}

/// One field of the parameter uniform.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformField {
    /// The parameter's name in the scene.
    pub param: String,
    /// Its index in [`Program::params`].
    pub index: u32,
    /// The field name in WGSL (the scene name unless WGSL reserves it).
    pub wgsl_name: String,
    /// Byte offset in the uniform buffer (every field is an f32).
    pub offset: u32,
    pub default: f32,
    /// The values it may take (the analyses behind the shader hold over this range).
    pub range: sdf_dsl::ParamRange,
}

/// The layout of the parameter uniform struct.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformLayout {
    pub struct_name: String,
    pub var_name: String,
    pub group: u32,
    pub binding: u32,
    pub fields: Vec<UniformField>,
    /// Size of the buffer to bind: the fields rounded up to 16 bytes.
    pub size: u32,
}

/// The scene's WGSL functions, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneWgsl {
    pub source: String,
    /// `fn {prefix}sdf(p: vec3<f32>) -> f32`: the signed distance.
    pub sdf: String,
    /// `fn {prefix}sdf_color(p: vec3<f32>) -> {prefix}Sample`: distance and surface colour.
    pub sdf_color: String,
    /// `fn {prefix}color(p: vec3<f32>) -> vec3<f32>`: the surface colour alone. Where it does
    /// not depend on the point ([`SceneWgsl::color_varies`]) it evaluates no shape.
    pub color: String,
    /// Whether the colour depends on the point (`Program::color_varies`): else shading
    /// takes it without evaluating the scene, and counts no evaluation for it.
    pub color_varies: bool,
    /// The struct `sdf_color` returns: `{ distance: f32, color: vec3<f32> }`.
    pub sample: String,
    /// `fn {prefix}sdf_grad(p: vec3<f32>) -> vec4<f32>`: the gradient (xyz) and distance (w),
    /// by forward-mode differentiation of the Program; printed if [`WgslOptions::gradient`].
    pub sdf_grad: Option<String>,
    /// The parameter uniform, if the scene reads any parameter.
    pub uniforms: Option<UniformLayout>,
    /// The table of the scene's groups, if it has any.
    pub table: Option<SceneTable>,
    /// Whether some union keeps near sets, driven by `{prefix}near_mode` ([`WgslOptions::near`]).
    pub near: bool,
}

/// Prints the scene's functions and validates them with naga.
pub fn emit_scene(program: &Program, options: &WgslOptions) -> Result<SceneWgsl, CodegenError> {
    if !names::is_prefix(&options.prefix) {
        return Err(CodegenError::BadPrefix(options.prefix.clone()));
    }
    let p = &options.prefix;
    let out = program.outputs();
    let uniforms = uniform_layout(program, &[out.distance, out.color], options);
    let (sdf, sdf_color, color, sample) = (
        format!("{p}sdf"),
        format!("{p}sdf_color"),
        format!("{p}color"),
        format!("{p}Sample"),
    );
    let sdf_grad = options.gradient.then(|| format!("{p}sdf_grad"));

    let mut src = header(
        &sdf,
        &sdf_color,
        &color,
        sdf_grad.as_deref(),
        &sample,
        uniforms.as_ref(),
    );
    if let Some(u) = &uniforms {
        writeln!(src, "struct {} {{", u.struct_name).unwrap();
        for f in &u.fields {
            writeln!(src, "    {}: f32,", f.wgsl_name).unwrap();
        }
        writeln!(src, "}}\n").unwrap();
        writeln!(
            src,
            "@group({}) @binding({}) var<uniform> {}: {};\n",
            u.group, u.binding, u.var_name, u.struct_name
        )
        .unwrap();
    }
    writeln!(
        src,
        "struct {sample} {{\n    distance: f32,\n    color: vec3<f32>,\n}}\n"
    )
    .unwrap();

    // Groups: their functions, the table they read, and calls in place of their outputs.
    let outside = Outside::new(program, &[out.distance, out.color]);
    let used: Vec<bool> = program
        .groups()
        .iter()
        .map(|g| g.own_outputs()[0].is_some_and(|d| outside.live[d.index()]))
        .collect();
    let table_name = format!("{p}table");
    let table_at = format!("{p}table_at");
    let counter = format!("{p}primitive_evaluations");
    let grouped = used.iter().any(|&u| u);
    if options.count {
        let count = match grouped {
            true => counter.clone(),
            false => format!("evaluations * {}u", program.primitives()),
        };
        writeln!(
            src,
            "var<private> {counter}: u32;\n\n\
             fn {p}primitive_count(evaluations: u32) -> u32 {{\n    return {count};\n}}\n"
        )
        .unwrap();
    }
    let counter = (options.count && grouped).then_some(counter);
    // The primitives a function evaluates outside its groups, added on every call (a
    // group's function counts its own).
    let count_outside = |roots: &[Id]| match &counter {
        Some(c) => format!(
            "    {c} += {}u;\n",
            Outside::new(program, roots).primitives(program)
        ),
        None => String::new(),
    };
    let groups = groups::print(
        program,
        &used,
        uniforms.as_ref(),
        &table_at,
        counter.as_deref(),
        options,
    );
    let table = (!groups.table.is_empty()).then(|| {
        let binding = match options.table {
            TableBinding::Const => {
                // Rows of a fixed length: Tint refuses array constructors of more than 32,767
                // elements.
                let row = groups.table.len().min(TABLE_ROW);
                let rows: Vec<String> = groups
                    .table
                    .chunks(row)
                    .map(|numbers| {
                        let mut values: Vec<String> =
                            numbers.iter().map(|&v| literal(v)).collect();
                        values.resize(row, "0.0".into());
                        format!("array<f32, {row}>({})", values.join(", "))
                    })
                    .collect();
                writeln!(
                    src,
                    "const {table_name} = array<array<f32, {row}>, {}>({});\n\n\
                     fn {table_at}(i: u32) -> f32 {{\n    return {table_name}[i / {row}u][i % {row}u];\n}}\n\n\
                     fn {table_at}4(i: u32) -> vec4<f32> {{\n    \
                     return vec4<f32>({table_at}(4u * i), {table_at}(4u * i + 1u), {table_at}(4u * i + 2u), {table_at}(4u * i + 3u));\n}}\n",
                    rows.len(),
                    rows.join(",\n")
                )
                .unwrap();
                None
            }
            TableBinding::Storage { group, binding } => {
                writeln!(
                    src,
                    "@group({group}) @binding({binding}) var<storage, read> {table_name}: array<vec4<f32>>;\n\n\
                     fn {table_at}(i: u32) -> f32 {{\n    return {table_name}[i >> 2u][i & 3u];\n}}\n\n\
                     fn {table_at}4(i: u32) -> vec4<f32> {{\n    return {table_name}[i];\n}}\n"
                )
                .unwrap();
                Some((group, binding))
            }
        };
        SceneTable {
            data: groups.table.clone(),
            binding,
        }
    });
    src.push_str(&groups.functions);

    let mut printer = Printer::new(program, uniforms.as_ref());
    printer.outline(&mut src, p, &outside_of(program, out.distance));
    printer.group_calls(&groups.calls, None);
    let body = printer.statements(&[out.distance], true);
    let counted = count_outside(&[out.distance]);
    let ret = printer.operand(out.distance);
    chunk::function(&mut src, &sdf, "f32", &counted, body, &ret);

    // Where the colour does not depend on the point (no `.color(..)` in the scene, or one
    // colour for all of it), sdf_color reuses sdf instead of repeating its work.
    let color_varies = program.color_varies();
    if color_varies {
        // Colour needs the distances of every operand: printed in full, without helpers.
        printer.clear_inlining();
        printer.group_calls(&groups.calls, Some(&sample));
        let body = printer.statements(&[out.distance, out.color], true);
        let ret = format!(
            "{sample}({}, {})",
            printer.operand(out.distance),
            printer.operand(out.color)
        );
        let counted = count_outside(&[out.distance, out.color]);
        chunk::function(&mut src, &sdf_color, &sample, &counted, body, &ret);
        let ret = format!("{sdf_color}(p).color");
        chunk::function(&mut src, &color, "vec3<f32>", "", Vec::new(), &ret);
    } else {
        // The colour alone evaluates no shape; `sdf_color` adds the distance (`sdf` counts
        // its own).
        let body = printer.statements(&[out.color], true);
        let ret = printer.operand(out.color);
        chunk::function(&mut src, &color, "vec3<f32>", "", body, &ret);
        let ret = format!("{sample}({sdf}(p), {color}(p))");
        chunk::function(&mut src, &sdf_color, &sample, "", Vec::new(), &ret);
    }

    if let Some(name) = &sdf_grad {
        // Each group's output, with its gradient, from its pruned walk (which counts its own).
        let given: HashMap<Id, gradient::Given> = program
            .groups()
            .iter()
            .zip(&groups.calls)
            .filter_map(|(group, call)| {
                let function = call.as_ref()?.gradient.clone()?;
                let distance = group.own_outputs()[0]?;
                let point = group.point;
                Some((distance, gradient::Given::Call { function, point }))
            })
            .collect();
        let counted = count_outside(&[out.distance]);
        let (body, ret) = gradient::statements(&mut printer, out.distance, &given);
        chunk::function(&mut src, name, "vec4<f32>", &counted, body, &ret);
    }
    src.truncate(src.trim_end().len() + 1);

    validate_wgsl(&src)?;
    Ok(SceneWgsl {
        source: src,
        sdf,
        sdf_color,
        color,
        color_varies,
        sample,
        sdf_grad,
        uniforms,
        table,
        near: groups.near,
    })
}

/// What the distance needs outside its groups.
fn outside_of(program: &Program, root: Id) -> Vec<bool> {
    Outside::new(program, &[root]).live
}

fn header(
    sdf: &str,
    sdf_color: &str,
    color: &str,
    sdf_grad: Option<&str>,
    sample: &str,
    uniforms: Option<&UniformLayout>,
) -> String {
    let mut h = String::from("// Generated by sdf-codegen from an SDF scene. Functions:\n");
    writeln!(h, "//   {sdf}(p: vec3<f32>) -> f32: signed distance").unwrap();
    writeln!(
        h,
        "//   {sdf_color}(p: vec3<f32>) -> {sample}: distance and surface colour"
    )
    .unwrap();
    writeln!(h, "//   {color}(p: vec3<f32>) -> vec3<f32>: surface colour").unwrap();
    if let Some(g) = sdf_grad {
        writeln!(
            h,
            "//   {g}(p: vec3<f32>) -> vec4<f32>: gradient (xyz) and distance (w)"
        )
        .unwrap();
    }
    match uniforms {
        None => h.push_str("// Bindings: none (the scene has no runtime parameters).\n"),
        Some(u) => {
            writeln!(
                h,
                "// Bindings: @group({}) @binding({}) var<uniform> {}: {} ({} bytes):",
                u.group, u.binding, u.var_name, u.struct_name, u.size
            )
            .unwrap();
            for f in &u.fields {
                writeln!(
                    h,
                    "//   offset {:>3}: {}: f32 (parameter `{}`, default {:?}, range {})",
                    f.offset, f.wgsl_name, f.param, f.default, f.range
                )
                .unwrap();
            }
        }
    }
    h.push('\n');
    h
}

fn uniform_layout(program: &Program, roots: &[Id], options: &WgslOptions) -> Option<UniformLayout> {
    let used = program.params_used(roots);
    if used.is_empty() {
        return None;
    }
    let mut fields: Vec<UniformField> = Vec::new();
    for (slot, &index) in used.iter().enumerate() {
        let param = &program.params()[index as usize];
        let mut name = names::field_name(&param.name);
        // Two parameters may sanitise to the same name: keep fields distinct.
        while fields.iter().any(|f| f.wgsl_name == name) {
            name = format!("{name}_{index}");
        }
        fields.push(UniformField {
            param: param.name.clone(),
            index,
            wgsl_name: name,
            offset: 4 * slot as u32,
            default: param.default,
            range: param.range,
        });
    }
    let size = (4 * fields.len() as u32).div_ceil(16) * 16;
    Some(UniformLayout {
        struct_name: format!("{}Params", options.prefix),
        var_name: format!("{}params", options.prefix),
        group: options.group,
        binding: options.binding,
        fields,
        size,
    })
}

/// `f32` constants as WGSL literals: Rust's shortest round-trip form, which WGSL reads back to
/// the same f32 (`1.0`, `0.1`, `1e-30`), negatives parenthesised.
pub(crate) fn literal(v: f32) -> String {
    let s = format!("{v:?}");
    if v < 0.0 { format!("({s})") } else { s }
}

const TAU: f32 = std::f32::consts::TAU;

/// A `const` table is printed in rows of this many numbers.
const TABLE_ROW: usize = 4096;

/// Values written in place of their single use nest at most this deep.
const MAX_INLINE_DEPTH: u32 = 6;

/// Prints values of one Program.
pub(crate) struct Printer<'a> {
    pub(crate) program: &'a Program,
    uniforms: Option<&'a UniformLayout>,
    /// For each value written in place of its only use (in the function being printed): its
    /// parenthesised text and how deep it nests.
    inlined: Vec<Option<(String, u32)>>,
    /// Values computed by a call of an outlined helper or a group: the call.
    calls: Vec<Option<String>>,
    /// The value a group's call reads (its point), which must be computed before it.
    call_inputs: Vec<Option<Id>>,
    /// Values named for the whole sample of a group's call (of this type), read as
    /// `.distance` where used and `.color` by the group's colour: one call for both.
    samples: Vec<Option<String>>,
    /// Operands printed under another name: (instruction, operand position) to the name of a
    /// helper's parameter, inside that helper (or a table read, inside a group's form).
    pub(crate) arg_names: rustc_hash::FxHashMap<(Id, u8), String>,
}

impl<'a> Printer<'a> {
    pub(crate) fn new(program: &'a Program, uniforms: Option<&'a UniformLayout>) -> Printer<'a> {
        Printer {
            program,
            uniforms,
            inlined: vec![None; program.len()],
            calls: vec![None; program.len()],
            call_inputs: vec![None; program.len()],
            samples: vec![None; program.len()],
            arg_names: Default::default(),
        }
    }

    /// Forgets the inlining of the last function printed: every value is named again.
    pub(crate) fn clear_inlining(&mut self) {
        self.inlined = vec![None; self.program.len()];
        self.calls = vec![None; self.program.len()];
        self.call_inputs = vec![None; self.program.len()];
        self.samples = vec![None; self.program.len()];
    }

    /// Computes each printed group's own outputs by a call of its function: the distance
    /// alone, or (`color`) distance and colour from one call of the full one, whose result
    /// (a `sample`) the distance's value holds.
    fn group_calls(&mut self, calls: &[Option<groups::GroupCall>], color: Option<&str>) {
        for (group, call) in self.program.groups().iter().zip(calls) {
            let Some(call) = call else { continue };
            let [distance, own_color] = group.own_outputs();
            let q = self.operand(group.point);
            let mut set = |id: Id, text: String| {
                self.calls[id.index()] = Some(text);
                self.call_inputs[id.index()] = Some(group.point);
            };
            match (distance, own_color) {
                (Some(d), Some(c)) if color.is_some() => {
                    set(d, format!("{}(p, {q})", call.full));
                    self.samples[d.index()] = color.map(str::to_string);
                    self.calls[c.index()] = Some(format!("v{}.color", d.index()));
                    self.call_inputs[c.index()] = Some(d);
                }
                (Some(d), _) => set(d, format!("{}(p, {q})", call.distance)),
                _ => {}
            }
        }
    }

    /// Prints the outlined helpers of the distance function and makes their instances calls.
    /// The helpers of the instructions `live` marks (the distance's, outside its groups).
    fn outline(&mut self, out: &mut String, prefix: &str, live: &[bool]) {
        let program = self.program;
        let helpers = outline::find(program, live);
        for (n, helper) in helpers.iter().enumerate() {
            let name = format!("{prefix}sdf_h{n}");
            let first = &helper.instances[0];
            let mut params = vec!["p: vec3<f32>".to_string()];
            self.arg_names.clear();
            for &(id, pos, k) in &helper.occurrences {
                let slot = helper.param_of[k as usize];
                if let Some(j) = slot {
                    self.arg_names.insert((id, pos), format!("s{j}"));
                }
            }
            for (j, &k) in helper.params.iter().enumerate() {
                params.push(format!("s{j}: {}", wgsl_type(program.ty(first.slots[k]))));
            }
            let body = self.statements(&[first.output], true);
            writeln!(out, "fn {name}({}) -> f32 {{", params.join(", ")).unwrap();
            out.push_str(&chunk::lets(&body));
            writeln!(out, "    return {};\n}}\n", self.operand(first.output)).unwrap();
            self.arg_names.clear();
            for instance in &helper.instances {
                let args: Vec<String> = std::iter::once("p".to_string())
                    .chain(
                        helper
                            .params
                            .iter()
                            .map(|&k| self.operand(instance.slots[k])),
                    )
                    .collect();
                self.calls[instance.output.index()] = Some(format!("{name}({})", args.join(", ")));
            }
        }
    }

    /// The statements that compute `roots`. With `inline`, a value used once is written in
    /// place of its use where that nests at most [`MAX_INLINE_DEPTH`] levels.
    pub(crate) fn statements(&mut self, roots: &[Id], inline: bool) -> Vec<Stmt> {
        let program = self.program;
        let order = self.schedule(roots);
        let mut uses = vec![0u32; program.len()];
        for &id in &order {
            if let Some(input) = self.call_inputs[id.index()] {
                uses[input.index()] += 2;
            }
            if self.calls[id.index()].is_none() {
                // An extraction is written out at every use of its own, so a vector read
                // through one is never used "once": it keeps its name.
                let weight = if matches!(program.inst(id), Inst::Extract(..)) {
                    2
                } else {
                    1
                };
                for a in program.inst(id).args() {
                    uses[a.index()] += weight;
                }
            }
        }
        for r in roots {
            uses[r.index()] += 2;
        }
        self.inlined = vec![None; program.len()];
        let mut stmts = Vec::new();
        for id in order {
            if self.is_inline(id) {
                continue;
            }
            let text = self.expr(id);
            let depth = 1 + program
                .inst(id)
                .args()
                .filter_map(|a| self.inlined[a.index()].as_ref().map(|x| x.1))
                .max()
                .unwrap_or(0);
            if inline && uses[id.index()] == 1 && depth <= MAX_INLINE_DEPTH {
                let text = if is_call(&text) {
                    text
                } else {
                    format!("({text})")
                };
                self.inlined[id.index()] = Some((text, depth));
            } else {
                let ty = match &self.samples[id.index()] {
                    Some(sample) => sample.clone(),
                    None => wgsl_type(program.ty(id)).into(),
                };
                stmts.push(Stmt {
                    name: format!("v{}", id.index()),
                    ty,
                    text,
                });
            }
        }
        stmts
    }

    /// The instructions `roots` need, each after its operands and otherwise as close to its
    /// first use as a depth-first walk puts it (so a union's running minimum is computed as
    /// its operands come, not all at the end). Values computed by helper calls are leaves.
    fn schedule(&self, roots: &[Id]) -> Vec<Id> {
        let program = self.program;
        let mut state = vec![0u8; program.len()]; // 0 new, 1 open, 2 done
        let mut order = Vec::new();
        for &root in roots {
            let mut stack = vec![root];
            while let Some(&id) = stack.last() {
                match state[id.index()] {
                    0 => {
                        state[id.index()] = 1;
                        if self.calls[id.index()].is_none() {
                            let args: Vec<Id> = program.inst(id).args().collect();
                            stack.extend(args.into_iter().rev().filter(|a| state[a.index()] == 0));
                        } else if let Some(input) = self.call_inputs[id.index()]
                            && state[input.index()] == 0
                        {
                            stack.push(input);
                        }
                    }
                    1 => {
                        state[id.index()] = 2;
                        order.push(id);
                        stack.pop();
                    }
                    _ => {
                        stack.pop();
                    }
                }
            }
        }
        order
    }

    /// Whether an instruction is written in place rather than bound with `let`.
    pub(crate) fn is_inline(&self, id: Id) -> bool {
        if self.calls[id.index()].is_some() {
            return false; // a helper call is computed once, by name
        }
        match self.program.inst(id) {
            // Extraction reads a name (`v3.x`), so writing it in place nests nothing.
            Inst::Point | Inst::Const(_) | Inst::Bool(_) | Inst::Param(_) | Inst::Extract(..) => {
                true
            }
            Inst::Vec2(..) | Inst::Vec3(..) => self
                .program
                .inst(id)
                .args()
                .all(|a| self.program.const_value(a).is_some()),
            _ => false,
        }
    }

    /// The text that stands for a value.
    pub(crate) fn operand(&self, id: Id) -> String {
        match self.program.inst(id) {
            Inst::Point => "p".into(),
            Inst::Const(bits) => literal(f32::from_bits(bits)),
            Inst::Bool(b) => b.to_string(),
            Inst::Param(n) => {
                let u = self
                    .uniforms
                    .expect("a program that reads parameters has a uniform");
                let f = u
                    .fields
                    .iter()
                    .find(|f| f.index == n)
                    .expect("every used parameter has a field");
                format!("{}.{}", u.var_name, f.wgsl_name)
            }
            _ if self.is_inline(id) => self.expr(id),
            _ => match (&self.inlined[id.index()], &self.samples[id.index()]) {
                (Some((text, _)), _) => text.clone(),
                (None, Some(_)) => format!("v{}.distance", id.index()),
                (None, None) => format!("v{}", id.index()),
            },
        }
    }

    /// A lane of a value: the value itself for scalars (which broadcast).
    pub(crate) fn lane(&self, id: Id, lane: usize) -> String {
        match (self.program.ty(id), self.program.inst(id)) {
            (Ty::F32 | Ty::Bool, _) => self.operand(id),
            (_, Inst::Vec2(x, y)) if self.is_inline(id) => self.operand([x, y][lane]),
            (_, Inst::Vec3(x, y, z)) if self.is_inline(id) => self.operand([x, y, z][lane]),
            _ => format!("{}.{}", self.operand(id), ["x", "y", "z"][lane]),
        }
    }

    /// The range-reduced argument of sin and cos, exactly as the CPU evaluators compute it.
    pub(crate) fn reduced(&self, a: &str) -> String {
        format!(
            "({a} - {} * round({a} * {}))",
            literal(TAU),
            literal(1.0 / TAU)
        )
    }

    /// The expression of one instruction, over operands only.
    pub(crate) fn expr(&self, id: Id) -> String {
        if let Some(call) = &self.calls[id.index()] {
            return call.clone();
        }
        let width = self.program.ty(id).width();
        // Operand `pos` of this instruction (a helper renames some occurrences).
        let o = |pos: u8, a: Id| match self.arg_names.get(&(id, pos)) {
            Some(name) => name.clone(),
            None => self.operand(a),
        };
        let splat = |pos: u8, a: Id| {
            let text = o(pos, a);
            if width > 1 && self.program.ty(a) == Ty::F32 {
                format!("vec{width}<f32>({text})")
            } else {
                text
            }
        };
        match self.program.inst(id) {
            Inst::Point | Inst::Const(_) | Inst::Bool(_) | Inst::Param(_) => self.operand(id),
            Inst::Vec2(x, y) => format!("vec2<f32>({}, {})", o(0, x), o(1, y)),
            Inst::Vec3(x, y, z) => format!("vec3<f32>({}, {}, {})", o(0, x), o(1, y), o(2, z)),
            Inst::Extract(v, i) => format!("{}.{}", o(0, v), ["x", "y", "z"][i as usize]),
            Inst::Unary(op, a) => {
                let a = o(0, a);
                match op {
                    Unary::Neg => format!("-{a}"),
                    Unary::Abs => format!("abs({a})"),
                    Unary::Sqrt => format!("sqrt(max({a}, {}))", self.zero(width)),
                    Unary::Sin => format!("sin{}", self.reduced(&a)),
                    Unary::Cos => format!("cos{}", self.reduced(&a)),
                    Unary::Round => format!("round({a})"),
                    Unary::Sign => format!("sign({a})"),
                    Unary::Length => format!("length({a})"),
                }
            }
            Inst::Binary(op, a, b) => {
                let (sa, sb) = (splat(0, a), splat(1, b));
                match op {
                    Binary::Add => format!("{sa} + {sb}"),
                    Binary::Sub => format!("{sa} - {sb}"),
                    Binary::Mul => format!("{sa} * {sb}"),
                    Binary::Div => format!("{sa} / {sb}"),
                    Binary::Min => format!("min({sa}, {sb})"),
                    Binary::Max => format!("max({sa}, {sb})"),
                    Binary::Dot => format!("dot({}, {})", o(0, a), o(1, b)),
                    Binary::Lt => format!("{} < {}", o(0, a), o(1, b)),
                }
            }
            Inst::Select {
                if_false,
                if_true,
                cond,
            } => {
                format!(
                    "select({}, {}, {})",
                    o(0, if_false),
                    o(1, if_true),
                    o(2, cond)
                )
            }
        }
    }

    fn zero(&self, width: usize) -> String {
        if width == 1 {
            "0.0".into()
        } else {
            format!("vec{width}<f32>(0.0)")
        }
    }
}

/// The WGSL type of a Program value.
pub(crate) fn wgsl_type(ty: Ty) -> &'static str {
    match ty {
        Ty::F32 => "f32",
        Ty::Vec2 => "vec2<f32>",
        Ty::Vec3 => "vec3<f32>",
        Ty::Bool => "bool",
    }
}

/// Whether an expression is one call, `f(..)`, which needs no parentheses as an operand.
fn is_call(text: &str) -> bool {
    let Some(open) = text.find('(') else {
        return false;
    };
    let head = &text[..open];
    if head.is_empty()
        || !head
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '<' || c == '>')
    {
        return false;
    }
    let mut depth = 0;
    for (i, c) in text.char_indices().skip(open) {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return i == text.len() - 1;
                }
            }
            _ => {}
        }
    }
    false
}
