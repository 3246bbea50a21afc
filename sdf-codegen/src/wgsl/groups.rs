//! Groups in WGSL: a union of many members evaluated from the members its bounds cannot rule
//! out, the same algorithm as the CPU mirror's (`sdf_dsl::eval`, pruned), with the members as
//! data so that the code does not grow with their count.
//!
//! Members whose instructions are the same up to their constants share a *form*: one function
//! `{p}sdf_fN(p, e, b)` whose constants are read from the member's record in the scene's
//! table, in the order they occur: the first two from `e`, the record's first row, the others
//! from `b` on. Each group is a function `{p}sdf_gN(p, q)` (and `_d` for the distance alone,
//! and `_g` for the gradient with the distance, of forms and links printed with their
//! gradients, where `sdf_grad` is asked for) that walks its tree of bounds from the table,
//! nearest first for a union and in source order for a smooth union (by the shell walk where
//! its members allow restarts), as `sdf_dsl::program::group` describes, and calls each
//! member's form. The table is one array of numbers, in rows of four (`vec4<f32>` in a
//! storage buffer), so that a bound is two loads: for each group a record per member (its
//! number and form, then the constants it reads, all the group's records as long as the
//! longest, so that a member's constants come with the row that names its form rather than
//! from a load that waits for it) in the order of the tree's leaves and then of its unbounded
//! members, and its nodes (`bound_rows`: the box's corners, the growth, the margin, negative
//! where the field is not exact, and the corners' largest magnitude). A union's inner node
//! holds both children's bounds, so that its walk reads them in one round of loads and goes
//! on to the nearer child without a trip through its stack.
//! Whole numbers are stored exactly as f32 (below 2^24).
//!
//! The bound tests run in f32 here and in f64 on the CPU: both are lower bounds, with margins
//! (`Bound::margin`) far above either's rounding, so the pictures are the same; which nodes a
//! test skips, and so the count of primitive evaluations, may differ where a bound is within
//! rounding of the running value (5 of 148,748 on a 100-primitive grid). Where the options ask
//! for counting, each bound test adds 1 and each member its primitives to the private
//! counter, as the CPU's pruned evaluator counts.

use std::fmt::Write;

use rustc_hash::FxHashMap as HashMap;

use sdf_dsl::program::group::{
    Bound, Combine, Group, NEAR_CAPACITY, NEAR_RADIUS, NodeKind, SHELL_WIDTH, SMOOTH_SLACK,
};
use sdf_dsl::program::{Aabb, Id, Inst, Program, Ty};

use super::chunk::lets;
use super::gradient::Given;
use super::{Printer, UniformLayout, WgslOptions, literal};

/// The text for numbers no field reaches: WGSL has no infinity.
const HUGE: &str = "3.0e38";
/// The bound a smooth union's walk stacks with a node it has not tested: above any bound.
const UNTESTED: &str = "3.3e38";

/// The groups' functions and the scene's table.
pub(crate) struct Groups {
    /// The forms', links', bound test's and groups' functions.
    pub(crate) functions: String,
    pub(crate) table: Vec<f32>,
    /// For each group of the Program: its function names (full, distance) and point.
    pub(crate) calls: Vec<Option<GroupCall>>,
    /// Whether some union keeps near sets, driven by `{prefix}near_mode`.
    pub(crate) near: bool,
}

pub(crate) struct GroupCall {
    pub(crate) full: String,
    pub(crate) distance: String,
    /// The gradient and distance (`vec4<f32>`, as `sdf_grad` returns), where asked for.
    pub(crate) gradient: Option<String>,
}

/// A member's constants in occurrence order, and the text of its form's functions' bodies
/// (the first two identify the form; the gradient's follows from them).
struct Cut {
    constants: Vec<f32>,
    full: String,
    distance: String,
    /// The gradient and distance, `vec4<f32>`, where asked for.
    gradient: Option<String>,
}

/// Prints the functions of the groups `used` of `program` (the others get none) reading the
/// table through the function `table` (`fn(i: u32) -> f32`), adding every bound test and
/// every member's primitives to the private `counter` if given; with the options' `gradient`,
/// each also as a function of the gradient (`_g`), for `sdf_grad`; with their `near`, the
/// unions' near sets.
pub(crate) fn print(
    program: &Program,
    used: &[bool],
    uniforms: Option<&UniformLayout>,
    table: &str,
    counter: Option<&str>,
    options: &WgslOptions,
) -> Groups {
    let (p, gradient, near) = (options.prefix.as_str(), options.gradient, options.near);
    let sample = format!("{p}Sample");
    let mut out = String::new();
    let mut data: Vec<f32> = Vec::new();
    // Every used group's members by form (their bodies and primitive count, which a counting
    // form adds) and constants; then each form printed once, with the constants that are the
    // same in all its members written in place, so that only the others are read.
    let mut forms: HashMap<(String, String, u32), u32> = HashMap::default();
    let mut cuts: Vec<(Cut, u32)> = Vec::new();
    let mut members: Vec<Vec<(u32, Vec<f32>)>> = Vec::new();
    for (g, group) in program.groups().iter().enumerate() {
        members.push(Vec::new());
        if !used[g] {
            continue;
        }
        for member in &group.members {
            let cut = cut(&member.program, uniforms, table, gradient);
            let key = (cut.full.clone(), cut.distance.clone(), member.primitives);
            let next = forms.len() as u32;
            let form = *forms.entry(key).or_insert(next);
            let constants = cut.constants.clone();
            if form == next {
                cuts.push((cut, member.primitives));
            }
            members[g].push((form, constants));
        }
    }
    let mut shared: Vec<Vec<Option<u32>>> = cuts
        .iter()
        .map(|(cut, _)| cut.constants.iter().map(|c| Some(c.to_bits())).collect())
        .collect();
    for (form, constants) in members.iter().flatten() {
        for (slot, c) in shared[*form as usize].iter_mut().zip(constants) {
            if *slot != Some(c.to_bits()) {
                *slot = None;
            }
        }
    }
    for (n, (cut, primitives)) in cuts.iter().enumerate() {
        let count = counter.map(|c| (c, *primitives));
        let cut = cut.with_shared(&shared[n], table);
        write_form(&mut out, p, &sample, n as u32, &cut, count);
    }
    let mut calls = Vec::new();
    let mut any = false;
    let mut any_near = false;
    for (g, group) in program.groups().iter().enumerate() {
        if !used[g] {
            calls.push(None);
            continue;
        }
        any = true;
        let name = format!("{p}sdf_g{g}");
        // In rows of four numbers: a record per member in the order of the tree's leaves and
        // of the unbounded members (its number, its form and the constants it reads, all
        // records of the group as long as the longest), then the nodes.
        let records: Vec<Vec<f32>> = members[g]
            .iter()
            .enumerate()
            .map(|(m, (form, constants))| {
                let read = shared[*form as usize].iter().zip(constants);
                let read = read.filter(|(s, _)| s.is_none()).map(|(_, &c)| c);
                [m as f32, *form as f32].into_iter().chain(read).collect()
            })
            .collect();
        let stride = records
            .iter()
            .map(Vec::len)
            .max()
            .unwrap_or(0)
            .div_ceil(4)
            .max(1);
        let mut group_forms: Vec<u32> = members[g].iter().map(|(form, _)| *form).collect();
        group_forms.sort_unstable();
        group_forms.dedup();
        let row = |data: &Vec<f32>| data.len() / 4;
        let push = |data: &mut Vec<f32>, members: &[u32]| {
            for &m in members {
                let start = data.len();
                data.extend(&records[m as usize]);
                data.resize(start + 4 * stride, 0.0);
            }
        };
        // Records start on a multiple of their length, so that one of two rows is one
        // 32-byte sector of memory.
        data.resize(data.len().next_multiple_of(4 * stride), 0.0);
        let order = row(&data);
        push(&mut data, &group.order);
        let unbounded = row(&data);
        push(&mut data, &group.unbounded);
        let nodes = row(&data);
        match group.combine {
            Combine::Union => push_union_nodes(&mut data, &group.nodes),
            Combine::SmoothUnion { .. } => {
                for node in &group.nodes {
                    push_node(&mut data, &node.bound, node.kind);
                }
            }
        }
        let layout = Layout {
            table,
            stack: match group.combine {
                Combine::Union => depth(&group.nodes, 0).max(1),
                Combine::SmoothUnion { .. } => depth(&group.nodes, 0) + 1,
            },
            nodes,
            tree: !group.nodes.is_empty(),
            order,
            stride,
            unbounded,
            unbounded_len: group.unbounded.len(),
        };
        let variants = Variants::new(&sample, gradient);
        write_dispatch(&mut out, p, &name, &variants, &group_forms);
        match &group.combine {
            Combine::Union => {
                let sets = NearSets::of(group).filter(|_| near);
                any_near |= sets.is_some();
                write_union(&mut out, &name, &variants, p, &layout, sets.as_ref());
            }
            Combine::SmoothUnion { k, link } => {
                write_link(&mut out, &name, &sample, link, gradient);
                let smooth = Smooth::new(*k, group.restarts(), group.members.len());
                write_smooth(&mut out, &name, &variants, p, &layout, &smooth);
            }
        }
        calls.push(Some(GroupCall {
            distance: format!("{name}_d"),
            gradient: gradient.then(|| format!("{name}_g")),
            full: name,
        }));
    }
    if any {
        let mut lower = String::new();
        write_lower(&mut lower, p, table, counter);
        if any_near {
            writeln!(
                lower,
                "// What the unions that keep near sets do (the mirror's `Near`): 0 walk, 1 walk and\n\
                 // collect, 2 use the set near where it was collected (`near_begin`).\n\
                 var<private> {p}near_mode: u32;\n"
            )
            .unwrap();
        }
        out.insert_str(0, &lower);
    }
    Groups {
        functions: out,
        table: data,
        calls,
        near: any_near,
    }
}

/// Where a group's parts lie in the table, in rows of four numbers.
struct Layout<'a> {
    table: &'a str,
    /// The most nodes a walk holds on its stack at once: a union's walk goes on to the nearer
    /// child and pushes the other, so the tree's inner levels (at least one); a smooth
    /// union's pops one node and pushes two, so one more. WGSL zeroes a function's arrays at
    /// every call, so they are no longer than that.
    stack: usize,
    /// The tree's first row (a union's root, then its inner nodes; a smooth union's nodes).
    nodes: usize,
    /// Whether the tree has nodes (a group may hold only unbounded members).
    tree: bool,
    /// The members' records in the order of the leaves, then the unbounded members', each
    /// `stride` rows long.
    order: usize,
    stride: usize,
    unbounded: usize,
    unbounded_len: usize,
}

/// Whether a value of a member is one of its constants (a number or a vector of numbers).
fn is_constant(program: &Program, id: Id) -> bool {
    match program.inst(id) {
        Inst::Const(_) => true,
        Inst::Vec2(..) | Inst::Vec3(..) => program
            .inst(id)
            .args()
            .all(|a| program.const_value(a).is_some()),
        _ => false,
    }
}

/// The lanes of a constant value.
fn lanes(program: &Program, id: Id) -> Vec<f32> {
    match program.inst(id) {
        Inst::Const(bits) => vec![f32::from_bits(bits)],
        inst => inst
            .args()
            .map(|a| program.const_value(a).expect("a constant lane"))
            .collect(),
    }
}

/// The text that reads a constant of `width` lanes at offset `k` after `b`.
fn read(table: &str, k: usize, ty: Ty) -> String {
    let at = |i: usize| format!("{table}(b + {}u)", k + i);
    match ty {
        Ty::Vec2 => format!("vec2<f32>({}, {})", at(0), at(1)),
        Ty::Vec3 => format!("vec3<f32>({}, {}, {})", at(0), at(1), at(2)),
        _ => at(0),
    }
}

/// A member's form: its bodies with every constant operand read from the table.
fn cut(member: &Program, uniforms: Option<&UniformLayout>, table: &str, gradient: bool) -> Cut {
    let mut printer = Printer::new(member, uniforms);
    let mut constants = Vec::new();
    let out = member.outputs();
    let live = member.live(&[out.distance, out.color]);
    let slot = |constants: &mut Vec<f32>, id: Id| {
        let k = constants.len();
        constants.extend(lanes(member, id));
        read(table, k, member.ty(id))
    };
    for id in member.ids().filter(|id| live[id.index()]) {
        if is_constant(member, id) {
            continue;
        }
        let args: Vec<Id> = member.inst(id).args().collect();
        for (pos, a) in args.into_iter().enumerate() {
            if is_constant(member, a) {
                let text = slot(&mut constants, a);
                printer.arg_names.insert((id, pos as u8), text);
            }
        }
    }
    // An output that is itself a constant is read as one too.
    let result = |printer: &Printer, constants: &mut Vec<f32>, id: Id| {
        if is_constant(member, id) {
            slot(constants, id)
        } else {
            printer.operand(id)
        }
    };
    let body = |printer: &mut Printer, roots: &[Id]| lets(&printer.statements(roots, true));
    let mut distance = body(&mut printer, &[out.distance]);
    let d = result(&printer, &mut constants, out.distance);
    writeln!(distance, "    return {d};").unwrap();
    let constant_distance = is_constant(member, out.distance).then(|| d.clone());
    let mut full = body(&mut printer, &[out.distance, out.color]);
    let (d, c) = (
        result(&printer, &mut constants, out.distance),
        result(&printer, &mut constants, out.color),
    );
    writeln!(full, "    return RESULT({d}, {c});").unwrap();
    let gradient = gradient.then(|| {
        let (mut text, ret) = match constant_distance {
            Some(d) => (String::new(), format!("vec4<f32>(vec3<f32>(0.0), {d})")),
            None => {
                let given = HashMap::default();
                let (stmts, ret) = super::gradient::statements(&mut printer, out.distance, &given);
                (lets(&stmts), ret)
            }
        };
        writeln!(text, "    return {ret};").unwrap();
        renumbered(&text)
    });
    Cut {
        constants,
        full: renumbered(&full),
        distance: renumbered(&distance),
        gradient,
    }
}

impl Cut {
    /// The form with each constant `shared` marks (its bits, the same in every member)
    /// written in place and the others read from the table in order.
    fn with_shared(&self, shared: &[Option<u32>], table: &str) -> Cut {
        let mut next = 0;
        let mut edits = Vec::new();
        for (k, s) in shared.iter().enumerate() {
            let text = match s {
                Some(bits) => literal(f32::from_bits(*bits)),
                // The first two are in the record's first row, which the walk loaded.
                None => {
                    next += 1;
                    match next - 1 {
                        0 => "e.z".into(),
                        1 => "e.w".into(),
                        i => format!("{table}(b + {}u)", i - 2),
                    }
                }
            };
            edits.push((format!("{table}(b + {k}u)"), text));
        }
        // Every read ends in `u)`, so no read's text is a prefix of another's; reads are
        // renamed to placeholders first, since a new index may be an old one.
        let rewrite = |body: &str| {
            let mut body = body.to_string();
            for (k, (from, _)) in edits.iter().enumerate() {
                body = body.replace(from, &format!("\u{1}{k}\u{1}"));
            }
            for (k, (_, to)) in edits.iter().enumerate() {
                body = body.replace(&format!("\u{1}{k}\u{1}"), to);
            }
            body
        };
        Cut {
            constants: Vec::new(),
            full: rewrite(&self.full),
            distance: rewrite(&self.distance),
            gradient: self.gradient.as_deref().map(rewrite),
        }
    }
}

/// `text` with its values (`v12`) named in order of first appearance (`v0`, `v1`, ...), so
/// that members whose instructions differ only in where their constants were numbered print
/// the same text.
fn renumbered(text: &str) -> String {
    let mut names: HashMap<&str, usize> = HashMap::default();
    let mut out = String::with_capacity(text.len());
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let starts_name = bytes[i] == b'v'
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'))
            && bytes.get(i + 1).is_some_and(u8::is_ascii_digit);
        if starts_name {
            let end = (i + 1..bytes.len())
                .find(|&j| !bytes[j].is_ascii_digit())
                .unwrap_or(bytes.len());
            let boundary = bytes
                .get(end)
                .is_none_or(|c| !(c.is_ascii_alphanumeric() || *c == b'_'));
            if boundary {
                let next = names.len();
                let n = *names.entry(&text[i..end]).or_insert(next);
                write!(out, "v{n}").unwrap();
                i = end;
                continue;
            }
        }
        out.push(bytes[i] as char);
        i += 1;
    }
    out
}

/// The line that adds `n` to `counter`, if counting.
fn counting(counter: Option<(&str, u32)>) -> String {
    counter.map_or(String::new(), |(c, n)| format!("    {c} += {n}u;\n"))
}

fn write_form(
    out: &mut String,
    p: &str,
    sample: &str,
    n: u32,
    cut: &Cut,
    count: Option<(&str, u32)>,
) {
    let full = cut.full.replace("RESULT(", &format!("{sample}("));
    let count = counting(count);
    writeln!(
        out,
        "fn {p}sdf_f{n}(p: vec3<f32>, e: vec4<f32>, b: u32) -> {sample} {{\n{count}{full}}}\n"
    )
    .unwrap();
    writeln!(
        out,
        "fn {p}sdf_f{n}_d(p: vec3<f32>, e: vec4<f32>, b: u32) -> f32 {{\n{count}{}}}\n",
        cut.distance
    )
    .unwrap();
    if let Some(gradient) = &cut.gradient {
        writeln!(
            out,
            "fn {p}sdf_f{n}_g(p: vec3<f32>, e: vec4<f32>, b: u32) -> vec4<f32> {{\n{count}{gradient}}}\n"
        )
        .unwrap();
    }
}

/// The functions printed of each group and form: what they return (full, distance alone,
/// and where asked for the gradient with the distance), by suffix.
struct Variants(Vec<Variant>);

struct Variant {
    suffix: &'static str,
    ty: String,
    /// The distance of a value `x` of this type, for `x` the text.
    distance: fn(&str) -> String,
    /// A value of this type with distance `d`, nothing else.
    of: fn(&str, &str) -> String,
}

impl Variants {
    fn new(sample: &str, gradient: bool) -> Variants {
        let mut all = vec![
            Variant {
                suffix: "",
                ty: sample.to_string(),
                distance: |x| format!("{x}.distance"),
                of: |sample, d| format!("{sample}({d}, vec3<f32>(0.0))"),
            },
            Variant {
                suffix: "_d",
                ty: "f32".into(),
                distance: |x| x.to_string(),
                of: |_, d| d.to_string(),
            },
        ];
        if gradient {
            all.push(Variant {
                suffix: "_g",
                ty: "vec4<f32>".into(),
                distance: |x| format!("{x}.w"),
                of: |_, d| format!("vec4<f32>(0.0, 0.0, 0.0, {d})"),
            });
        }
        Variants(all)
    }
}

/// Rounds outward, so the f32 box holds the f64 one.
fn down(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 > v { f.next_down() } else { f }
}
fn up(v: f64) -> f32 {
    let f = v as f32;
    if (f as f64) < v { f.next_up() } else { f }
}

/// A bound in the table: two rows, its box's lower corner and the growth (negative where
/// the bound is unbounded), its upper corner and the margin (negative where the field is
/// not exact); and the largest magnitude of the corners' coordinates, which the margin's
/// term needs (`Bound::lower`), stored so that the walk does not compute it per test.
fn bound_rows(bound: &Bound) -> ([f32; 8], f32) {
    let mut rows = [0.0f32; 8];
    match bound.aabb() {
        Some(b) if b.min.is_finite() && b.max.is_finite() => {
            for i in 0..3 {
                rows[i] = down(b.min[i]);
                rows[4 + i] = up(b.max[i]);
            }
            rows[3] = down(bound.growth());
            let margin = up(bound.margin());
            rows[7] = if bound.exact() { margin } else { -margin };
        }
        _ => rows[3] = -1.0,
    }
    let magnitude = rows[..3]
        .iter()
        .chain(&rows[4..7])
        .fold(0.0f32, |m, v| m.max(v.abs()));
    (rows, magnitude)
}

/// Rows of a bound and the row after it: a smooth union's node, and a union's root.
const NODE: usize = 3;

/// A smooth union's node (`NODE` rows): its bound, then a row of the magnitude and its
/// children (or the leaf's first member and its length, negated).
fn push_node(data: &mut Vec<f32>, bound: &Bound, kind: NodeKind) {
    let (rows, magnitude) = bound_rows(bound);
    let (a, c) = match kind {
        NodeKind::Inner(a, b) => (a as f32, b as f32),
        NodeKind::Leaf { first, len } => (first as f32, -(len as f32)),
    };
    data.extend(rows);
    data.extend([magnitude, a, c, 0.0]);
}

/// Rows of a union's inner node: both children's bounds (so that one node's loads serve both
/// tests), then a row of their magnitudes and references.
const UNION_NODE: usize = 5;

/// How a leaf's reference packs its first member and length (`-(first * 8 + len)`): leaves
/// hold at most `LEAF_MEMBERS` members.
const LEAF_SHIFT: u32 = 3;
const _: () = assert!(sdf_dsl::program::group::LEAF_MEMBERS < 1 << LEAF_SHIFT);

/// A union's tree: the root's bound and reference (`NODE` rows), then each inner node's
/// children (`UNION_NODE` rows). A reference is an inner node's number, or a leaf's members
/// packed as a negative number (`LEAF_SHIFT`).
fn push_union_nodes(data: &mut Vec<f32>, nodes: &[sdf_dsl::program::group::Node]) {
    let Some(root) = nodes.first() else { return };
    let mut inner = vec![0u32; nodes.len()];
    let mut next = 0;
    for (n, node) in nodes.iter().enumerate() {
        if let NodeKind::Inner(..) = node.kind {
            inner[n] = next;
            next += 1;
        }
    }
    let reference = |n: u32| match nodes[n as usize].kind {
        NodeKind::Inner(..) => inner[n as usize] as f32,
        NodeKind::Leaf { first, len } => -(((first << LEAF_SHIFT) + len) as f32),
    };
    let (rows, magnitude) = bound_rows(&root.bound);
    data.extend(rows);
    data.extend([magnitude, reference(0), 0.0, 0.0]);
    for node in nodes {
        if let NodeKind::Inner(a, c) = node.kind {
            let (rows_a, magnitude_a) = bound_rows(&nodes[a as usize].bound);
            let (rows_c, magnitude_c) = bound_rows(&nodes[c as usize].bound);
            data.extend(rows_a);
            data.extend(rows_c);
            data.extend([magnitude_a, magnitude_c, reference(a), reference(c)]);
        }
    }
}

/// `{p}group_bound(lg, hm, magnitude, q, qm)`: the lower bound at `q` of a bound of the table
/// (`bound_rows`; `qm` is the largest magnitude of `q`'s coordinates), as `Bound::lower`
/// computes it; and `{p}group_node_bound(n, q, qm)`, that of a smooth union's node at row
/// `n`.
fn write_lower(out: &mut String, p: &str, t: &str, counter: Option<&str>) {
    let count = counting(counter.map(|c| (c, 1)));
    writeln!(
        out,
        "fn {p}group_bound(lg: vec4<f32>, hm: vec4<f32>, magnitude: f32, q: vec3<f32>, qm: f32) -> f32 {{
{count}    let growth = lg.w;
    if growth <= 0.0 {{
        return -{HUGE};
    }}
    let beyond = max(lg.xyz - q, q - hm.xyz);
    let outside = length(max(beyond, vec3<f32>(0.0)));
    let margin = hm.w;
    var real = growth * outside;
    if outside <= 0.0 {{
        if margin < 0.0 {{
            return -{HUGE};
        }}
        real = max(beyond.x, max(beyond.y, beyond.z));
    }}
    return real - abs(margin) * (1.0 + max(qm, magnitude));
}}

fn {p}group_node_bound(n: u32, q: vec3<f32>, qm: f32) -> f32 {{
    return {p}group_bound({t}4(n), {t}4(n + 1u), {t}4(n + 2u).x, q, qm);
}}
"
    )
    .unwrap();
}

/// `{name}_member(p, entry, row)`, `{name}_member_d(p, entry, row)` (and `_g`): the member
/// whose record starts at `row` of the table, `entry` (its number and form, then its first two
/// constants), by its form, which reads the others from the record's next row on (`b`).
fn write_dispatch(out: &mut String, prefix: &str, name: &str, variants: &Variants, forms: &[u32]) {
    for v in &variants.0 {
        let (suffix, ty) = (v.suffix, &v.ty);
        let none = (v.of)(ty, "0.0");
        writeln!(
            out,
            "fn {name}_member{suffix}(p: vec3<f32>, entry: vec4<f32>, row: u32) -> {ty} {{
    let b = 4u * row + 4u;
    switch u32(entry.y) {{"
        )
        .unwrap();
        for f in forms {
            writeln!(
                out,
                "        case {f}u: {{\n            return {prefix}sdf_f{f}{suffix}(p, entry, b);\n        }}"
            )
            .unwrap();
        }
        writeln!(
            out,
            "        default: {{}}\n    }}\n    return {none};\n}}\n"
        )
        .unwrap();
    }
}

/// The union's walk, nearest subtree first, the earlier member on ties. It goes on to the
/// nearer child at once and pushes the other, which visits the nodes in the order of the
/// CPU's walk (push both, the nearer last, pop).
fn write_union(
    out: &mut String,
    name: &str,
    variants: &Variants,
    p: &str,
    l: &Layout,
    near: Option<&NearSets>,
) {
    for v in &variants.0 {
        let (suffix, ty) = (v.suffix, &v.ty);
        // The distance's walk hands over to the near walk while the normal asks for one.
        let hand_over = match near {
            Some(_) if suffix == "_d" => {
                format!("    if {p}near_mode != 0u {{\n        return {name}_near(p, q);\n    }}\n")
            }
            _ => String::new(),
        };
        writeln!(
            out,
            "fn {name}{suffix}(p: vec3<f32>, q: vec3<f32>) -> {ty} {{\n{hand_over}{}    return best;\n}}\n",
            union_walk(v, name, p, l, None)
        )
        .unwrap();
    }
    if let Some(near) = near {
        let v = variants
            .0
            .iter()
            .find(|v| v.suffix == "_d")
            .expect("a distance variant");
        write_near(out, name, p, l, v, near);
    }
}

/// The text of a union's walk for variant `v`, into `best`: the unbounded members, then the
/// tree's, nearer subtrees first, skipping what lies beyond the running value (and `near`'s
/// widening, keeping what lies within it, where the walk collects a near set).
fn union_walk(v: &Variant, name: &str, p: &str, l: &Layout, near: Option<&str>) -> String {
    let t = l.table;
    let (get, best_d) = ((v.distance)("s"), (v.distance)("best"));
    let best_init = (v.of)(&v.ty, HUGE);
    let beyond = match near {
        Some(_) => format!("{best_d} + widening"),
        None => best_d.clone(),
    };
    let evaluate = |row: &str, indent: &str, keep: &str| offer(v, name, t, row, indent, keep);
    let mut walk = format!(
        "    var best = {best_init};
    var best_m = 4294967295u;
    for (var i = 0u; i < {ub_len}u; i++) {{
{unbounded}    }}
",
        ub_len = l.unbounded_len,
        unbounded = evaluate(&l.record(l.unbounded, "i"), "        ", ""),
    );
    if !l.tree {
        return walk;
    }
    let keep = match near {
        Some(set) => format!(
            "                    if widening > 0.0 && {get} <= {best_d} + widening {{
                        if {set}_len < {NEAR_CAPACITY}u {{
                            {set}[{set}_len] = vec2<f32>(f32(row), {get});
                        }}
                        {set}_len = min({set}_len + 1u, {NEAR_CAPACITY}u + 1u);
                    }}
"
        ),
        None => String::new(),
    };
    writeln!(
        walk,
        "    let qm = max(abs(q.x), max(abs(q.y), abs(q.z)));
    // Each pushed node's reference and bound.
    var stack: array<vec2<f32>, {stack}>;
    var top = 0u;
    var node = {t}4({root}u + 2u).y;
    var bound = {p}group_node_bound({root}u, q, qm);
    loop {{
        if best_m == 4294967295u || !(bound > {beyond}) {{
            if node < 0.0 {{
                let leaf = u32(-node);
                let first = leaf >> {LEAF_SHIFT}u;
                for (var i = 0u; i < (leaf & {mask}u); i++) {{
{leaf}                }}
            }} else {{
                let n = {inner}u + {UNION_NODE}u * u32(node);
                let refs = {t}4(n + 4u);
                let la = {p}group_bound({t}4(n), {t}4(n + 1u), refs.x, q, qm);
                let lc = {p}group_bound({t}4(n + 2u), {t}4(n + 3u), refs.y, q, qm);
                var far = refs.w;
                var far_bound = lc;
                node = refs.z;
                bound = la;
                if !(la <= lc) {{
                    far = refs.z;
                    far_bound = la;
                    node = refs.w;
                    bound = lc;
                }}
                // A node already ruled out would be popped only to be skipped (the running
                // value only falls), so it is not pushed.
                if best_m == 4294967295u || !(far_bound > {beyond}) {{
                    stack[top] = vec2<f32>(far, far_bound);
                    top += 1u;
                }}
                continue;
            }}
        }}
        if top == 0u {{
            break;
        }}
        top -= 1u;
        node = stack[top].x;
        bound = stack[top].y;
    }}",
        stack = l.stack,
        root = l.nodes,
        inner = l.nodes + NODE,
        mask = (1u32 << LEAF_SHIFT) - 1,
        leaf = evaluate(
            &l.record(l.order, "first + i"),
            "                    ",
            &keep
        ),
    )
    .unwrap();
    walk
}

/// The text that evaluates the member whose record starts at row `row` of table `t` for
/// variant `v` and keeps it in `best` if it is nearer (or as near and earlier), then runs
/// `keep`.
fn offer(v: &Variant, name: &str, t: &str, row: &str, indent: &str, keep: &str) -> String {
    let (get, best_d) = ((v.distance)("s"), (v.distance)("best"));
    let suffix = v.suffix;
    format!(
        "{indent}let row = {row};
{indent}let e = {t}4(row);
{indent}let m = u32(e.x);
{indent}let s = {name}_member{suffix}(p, e, row);
{indent}if {get} < {best_d} || ({get} == {best_d} && m < best_m) {{
{indent}    best = s;
{indent}    best_m = m;
{indent}}}
{keep}"
    )
}

/// A union's near sets ([`sdf_dsl::program::group::Group::near`]): the terms of the widening
/// of the walk that collects them, rounded up.
struct NearSets {
    base: f32,
    slope: f32,
    magnitude: f32,
}

impl NearSets {
    fn of(group: &Group) -> Option<NearSets> {
        let root = group.nodes.first().filter(|_| group.near())?;
        let w = root.bound.near_widening()?;
        Some(NearSets {
            base: up(w.base),
            slope: up(w.slope),
            magnitude: up(w.magnitude),
        })
    }
}

/// `{name}_near(p, q)`: the union's distance while a normal asks for near sets (the
/// mirror's `Near`): where `{p}near_mode` is 2 and `q` lies within `NEAR_RADIUS` of where the
/// set was collected, the nearest of the unbounded members and the set's; else its walk,
/// widened and keeping the set where the mode is 1.
fn write_near(out: &mut String, name: &str, p: &str, l: &Layout, v: &Variant, near: &NearSets) {
    let set = format!("{name}_near_set");
    let walk = union_walk(v, name, p, l, Some(&set));
    writeln!(
        out,
        "// The members that may be the nearest within `NEAR_RADIUS` of `{set}_at`: those of `{set}`
// (their records' rows, and the value at `{set}_at`) at most `{set}_limit` there; a length past
// {NEAR_CAPACITY} means more were near.
var<private> {set}: array<vec2<f32>, {NEAR_CAPACITY}>;
var<private> {set}_len: u32;
var<private> {set}_at: vec3<f32>;
var<private> {set}_limit: f32;

fn {name}_near(p: vec3<f32>, q: vec3<f32>) -> f32 {{
    if {p}near_mode == 2u && {set}_len <= {NEAR_CAPACITY}u && length(q - {set}_at) <= {radius} {{
        // The walk's choice among them: the nearest, the earlier on ties.
        var best = {HUGE};
        var best_m = 4294967295u;
        for (var i = 0u; i < {ub_len}u; i++) {{
{unbounded}        }}
        for (var i = 0u; i < {set}_len; i++) {{
            if {set}[i].y <= {set}_limit {{
{kept}            }}
        }}
        return best;
    }}
    var widening = 0.0;
    if {p}near_mode == 1u {{
        {set}_len = 0u;
        let qm = max(abs(q.x), max(abs(q.y), abs(q.z)));
        widening = {base} + {slope} * (1.0 + max(qm, {magnitude}));
    }}
{walk}
    if widening > 0.0 {{
        {set}_at = q;
        {set}_limit = best + widening;
    }}
    return best;
}}
",
        radius = literal(up(NEAR_RADIUS)),
        base = literal(near.base),
        slope = literal(near.slope),
        magnitude = literal(near.magnitude),
        ub_len = l.unbounded_len,
        unbounded = offer(v, name, l.table, &l.record(l.unbounded, "i"), "            ", ""),
        kept = offer(v, name, l.table, &format!("u32({set}[i].x)"), "                ", ""),
    )
    .unwrap();
}

/// `{name}_link(acc, s)` and `{name}_link_d(a, b)`: one link of the smooth union's chain, as
/// the Program writes it; with `gradient`, `{name}_link_g(acc, s)` of the gradients and
/// distances (`vec4<f32>`), by the chain rule through the link.
fn write_link(out: &mut String, name: &str, sample: &str, link: &Program, gradient: bool) {
    let mut printer = Printer::new(link, None);
    let names = ["a", "b", "ca.x", "ca.y", "ca.z", "cb.x", "cb.y", "cb.z"];
    for id in link.ids() {
        let args: Vec<Id> = link.inst(id).args().collect();
        for (pos, a) in args.into_iter().enumerate() {
            if let Inst::Param(n) = link.inst(a) {
                printer
                    .arg_names
                    .insert((id, pos as u8), names[n as usize].into());
            }
        }
    }
    let out_ids = link.outputs();
    let body = |printer: &mut Printer, roots: &[Id]| lets(&printer.statements(roots, true));
    let distance = body(&mut printer, &[out_ids.distance]);
    writeln!(
        out,
        "fn {name}_link_d(a: f32, b: f32) -> f32 {{\n{distance}    return {};\n}}\n",
        printer.operand(out_ids.distance)
    )
    .unwrap();
    let full = body(&mut printer, &[out_ids.distance, out_ids.color]);
    writeln!(
        out,
        "fn {name}_link(acc: {sample}, s: {sample}) -> {sample} {{
    let a = acc.distance;
    let b = s.distance;
    let ca = acc.color;
    let cb = s.color;
{full}    return {sample}({}, {});
}}
",
        printer.operand(out_ids.distance),
        printer.operand(out_ids.color)
    )
    .unwrap();
    if gradient {
        // Operands a and b (parameters 0 and 1) carry the gradients ga and gb.
        let given: HashMap<Id, Given> = link
            .ids()
            .filter_map(|id| match link.inst(id) {
                Inst::Param(n @ (0 | 1)) => {
                    Some((id, Given::Seed(["ga", "gb"][n as usize].into())))
                }
                _ => None,
            })
            .collect();
        let (stmts, ret) = super::gradient::statements(&mut printer, out_ids.distance, &given);
        let text = lets(&stmts);
        writeln!(
            out,
            "fn {name}_link_g(acc: vec4<f32>, s: vec4<f32>) -> vec4<f32> {{
    let a = acc.w;
    let b = s.w;
    let ga = acc.xyz;
    let gb = s.xyz;
{text}    return {ret};
}}
"
        )
        .unwrap();
    }
}

impl Layout<'_> {
    /// The first row of record `i` (a WGSL expression) of the records from row `start`.
    fn record(&self, start: usize, i: &str) -> String {
        match self.stride {
            1 => format!("{start}u + {i}"),
            n => format!("{start}u + {n}u * ({i})"),
        }
    }

    /// A smooth union's inner levels, the length of its descent (at least one: WGSL has no
    /// empty arrays).
    fn levels(&self) -> usize {
        (self.stack - 1).max(1)
    }
}

/// What a smooth union's walk needs beyond its layout: the radius, the skip test's threshold
/// (`k` and the slack, rounded up), and the restarts' terms where its members allow them.
struct Smooth {
    k: f32,
    skip: f32,
    restarts: Option<Restarts>,
}

/// The terms of the shell walk's restart test (`Bound::chain_drift`, rounded up).
struct Restarts {
    /// The links over 2^21.
    drift: f32,
    two_k: f32,
    /// The largest magnitude of the root box's corners.
    magnitude: f32,
    /// How far past the descent's bound the first shell and the second start.
    shell: f32,
    wider: f32,
}

impl Smooth {
    /// `root`: the root's box where the walk restarts (`Group::restarts`).
    fn new(k: f32, root: Option<Aabb>, links: usize) -> Smooth {
        let restarts = root.map(|b| Restarts {
            drift: up(links as f64 / f64::from(1u32 << 21)),
            two_k: up(2.0 * k as f64),
            magnitude: up(b.min.abs().max(b.max.abs()).max_element()),
            shell: up(SHELL_WIDTH * k as f64),
            wider: up(2.0 * SHELL_WIDTH * k as f64),
        });
        Smooth {
            k,
            skip: ((k as f64 * (1.0 + SMOOTH_SLACK)) as f32).next_up(),
            restarts,
        }
    }
}

/// `{name}_shell(q, qm, &descent)`: where the shell walk's shells start, the bound of the leaf
/// that one descent to the least bound reaches, and the root's bound (the CPU's `shell`); the
/// bounds of both children of each node it goes through go into `descent`, level by level,
/// so that the folds test no node twice.
fn write_shell(out: &mut String, name: &str, p: &str, l: &Layout) {
    let t = l.table;
    writeln!(
        out,
        "fn {name}_shell(q: vec3<f32>, qm: f32, descent: ptr<function, array<vec2<f32>, {levels}>>) -> vec2<f32> {{
    var n = {nodes}u;
    let root = {p}group_node_bound(n, q, qm);
    var bound = root;
    var level = 0u;
    loop {{
        let r = {t}4(n + 2u);
        if r.z < 0.0 {{
            break;
        }}
        let a = {nodes}u + {NODE}u * u32(r.y);
        let c = {nodes}u + {NODE}u * u32(r.z);
        let la = {p}group_node_bound(a, q, qm);
        let lc = {p}group_node_bound(c, q, qm);
        (*descent)[level] = vec2<f32>(la, lc);
        level += 1u;
        if la <= lc {{
            n = a;
            bound = la;
        }} else {{
            n = c;
            bound = lc;
        }}
    }}
    return vec2<f32>(bound, root);
}}
",
        nodes = l.nodes,
        levels = l.levels(),
    )
    .unwrap();
}

/// The smooth union's fold in source order, skipping runs of members that leave it unchanged;
/// where its members allow restarts, the CPU's shell walk: nodes whose bound reaches the
/// shell are folded into a lower bound `lo` of the running value until a member lies far
/// enough below it, and the walk starts again with a wider shell, then none, if none does.
fn write_smooth(
    out: &mut String,
    name: &str,
    variants: &Variants,
    p: &str,
    l: &Layout,
    s: &Smooth,
) {
    let t = l.table;
    let (skip, k) = (literal(s.skip), literal(s.k));
    // The first shell's threshold, the second's, and the restart test's margin.
    let (near, first, second, restart_from) = match &s.restarts {
        Some(r) => {
            write_shell(out, name, p, l);
            (
                format!(
                    "    var descent: array<vec2<f32>, {}>;\n    let shell = {name}_shell(q, qm, &descent);\n    let near = shell.x;\n",
                    l.levels()
                ),
                format!("near + {}", literal(r.shell)),
                format!("near + {}", literal(r.wider)),
                format!(
                    "{skip} + {} * ({} + max(qm, {}))",
                    literal(r.drift),
                    literal(r.two_k),
                    literal(r.magnitude)
                ),
            )
        }
        None => (String::new(), HUGE.into(), HUGE.into(), HUGE.into()),
    };
    // The root's bound where the descent tested it, and the expansion of an inner node `a`,
    // `c`: children of a node the descent went through come with their bounds.
    let untested = |index: &str| format!("vec2<f32>({index}, {UNTESTED})");
    let (root, expand) = match &s.restarts {
        Some(_) => (
            "vec2<f32>(0.0, shell.y)".to_string(),
            format!(
                "if index == next && level < {levels}u {{
                    let known = descent[level];
                    stack[top] = vec2<f32>(c, known.y);
                    stack[top + 1u] = vec2<f32>(a, known.x);
                    next = u32(select(c, a, known.x <= known.y));
                    level += 1u;
                }} else {{
                    stack[top] = {c};
                    stack[top + 1u] = {a};
                }}",
                levels = l.levels(),
                c = untested("c"),
                a = untested("a"),
            ),
        ),
        None => (
            untested("0.0"),
            format!(
                "stack[top] = {};\n                stack[top + 1u] = {};",
                untested("c"),
                untested("a")
            ),
        ),
    };
    for v in &variants.0 {
        let (suffix, ty) = (v.suffix, &v.ty);
        let (acc_d, s_d, init) = ((v.distance)("acc"), (v.distance)("s"), (v.of)(ty, "0.0"));
        let link = format!("{name}_link{suffix}(acc, s)");
        writeln!(
            out,
            "fn {name}{suffix}(p: vec3<f32>, q: vec3<f32>) -> {ty} {{
    var acc = {init};
    let qm = max(abs(q.x), max(abs(q.y), abs(q.z)));
    // 0: nothing folded; 1: only the lower bound `lo` of the value known; 2: `acc` known.
    var state = 0u;
{near}    var threshold = {first};
    var walks = 0u;
    let restart_from = {restart_from};
    // Nodes to visit, each with its bound where the descent tested it ({UNTESTED} where not).
    var stack: array<vec2<f32>, {stack}>;
    loop {{
        var lo = 0.0;
        var least = {HUGE};
        stack[0] = {root};
        var top = 1u;
        // The next node of the descent's path, and its level.
        var next = 0u;
        var level = 0u;
        loop {{
            if top == 0u {{
                break;
            }}
            top -= 1u;
            let index = u32(stack[top].x);
            let n = {nodes}u + {NODE}u * index;
            var bound = stack[top].y;
            if bound == {UNTESTED} {{
                bound = -{HUGE};
                if state != 0u || threshold < {HUGE} {{
                    bound = {p}group_node_bound(n, q, qm);
                }}
            }}
            if state == 2u && bound - {acc_d} >= {skip} {{
                continue;
            }}
            if state == 1u && bound - lo >= {skip} {{
                continue;
            }}
            if state != 2u && bound >= threshold {{
                least = min(least, bound);
                lo = least - {k};
                state = 1u;
                continue;
            }}
            let r = {t}4(n + 2u);
            let a = r.y;
            let c = r.z;
            if c < 0.0 {{
                let first = u32(a);
                for (var i = 0u; i < u32(-c); i++) {{
                    let row = {record};
                    let s = {name}_member{suffix}(p, {t}4(row), row);
                    if state == 2u {{
                        acc = {link};
                    }} else if state == 0u || {s_d} <= lo - restart_from {{
                        acc = s;
                        state = 2u;
                    }} else {{
                        least = min(least, {s_d});
                        lo = max({name}_link_d(lo, {s_d}), least - {k});
                    }}
                }}
            }} else {{
                {expand}
                top += 2u;
            }}
        }}
        if state == 2u {{
            break;
        }}
        state = 0u;
        walks += 1u;
        threshold = select({HUGE}, {second}, walks == 1u);
    }}
    return acc;
}}
",
            nodes = l.nodes,
            record = l.record(l.order, "first + i"),
            stack = l.stack,
        )
        .unwrap();
    }
}

/// The inner levels below node `n` (0 for a leaf, or for a group without nodes).
fn depth(nodes: &[sdf_dsl::program::group::Node], n: u32) -> usize {
    match nodes.get(n as usize).map(|node| node.kind) {
        Some(NodeKind::Inner(a, b)) => 1 + depth(nodes, a).max(depth(nodes, b)),
        _ => 0,
    }
}
