//! Outlining: shapes that repeat with different constants become one helper function.
//!
//! A scene of many similar objects (300 rotated boxes, say) would print the same dozen
//! instructions 300 times. Here every shape node's distance is a candidate: its *cone* (the
//! instructions between the point and that distance) is put in a canonical form, in which
//! constants and parameters become numbered slots. Cones with equal forms are instances of
//! one helper, `fn {prefix}sdf_hN(p: vec3<f32>, s0: f32, ...) -> f32`, whose body is the first
//! instance's instructions; each instance becomes one call passing its own constants. The
//! helper performs exactly the instruction sequence of every instance (commutative operands
//! may be swapped, which IEEE arithmetic does not see), so the GPU still runs the Program.
//! Slots that hold the same value in every instance stay literals in the helper.

use rustc_hash::FxHashMap as HashMap;

use sdf_dsl::program::{Id, Inst, Program, Ty};

/// Cones larger than this are not outlined (and not even collected: a union chain's cone is
/// the whole program, and collecting it for every link would be quadratic).
const MAX_CONE: usize = 160;
/// Cones smaller than this are cheaper written in place.
const MIN_CONE: usize = 3;

/// An operand in canonical form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Ref {
    Point,
    /// Slot n, of a type (scalar and vector constants must not share a form).
    Slot(u32, Ty),
    Internal(u32),
}

/// An instruction in canonical form: the instruction with its operands replaced.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct Canon {
    inst: Inst,
    refs: Vec<Ref>,
}

/// One outlined instance: the shape's distance, and the leaf behind each slot.
pub(crate) struct Instance {
    pub(crate) output: Id,
    pub(crate) slots: Vec<Id>,
}

/// One helper and its instances.
pub(crate) struct Helper {
    pub(crate) instances: Vec<Instance>,
    /// Where the first instance's slots occur: (instruction, operand position, slot).
    pub(crate) occurrences: Vec<Occurrence>,
    /// The slots that become parameters, in parameter order (one for every group of slots that
    /// hold equal leaves in every instance, and only for slots that differ between instances).
    pub(crate) params: Vec<usize>,
    /// For each slot, its parameter, or `None` where it holds the same leaf in every instance.
    pub(crate) param_of: Vec<Option<usize>>,
}

/// The cone of `output`: the instructions it depends on, down to the point, constants and
/// parameters; `None` if larger than [`MAX_CONE`].
fn cone(program: &Program, output: Id) -> Option<Vec<Id>> {
    let mut seen: Vec<Id> = vec![output];
    let mut stack = vec![output];
    while let Some(id) = stack.pop() {
        for a in program.inst(id).args() {
            if is_leaf(program, a) || seen.contains(&a) {
                continue;
            }
            if seen.len() >= MAX_CONE {
                return None;
            }
            seen.push(a);
            stack.push(a);
        }
    }
    seen.sort_unstable();
    Some(seen)
}

/// Leaves of a cone: the point, and values that do not depend on it but are shared between
/// instances by hash-consing (constants, constant vectors, parameters).
fn is_leaf(program: &Program, id: Id) -> bool {
    match program.inst(id) {
        Inst::Point | Inst::Const(_) | Inst::Param(_) | Inst::Bool(_) => true,
        Inst::Vec2(..) | Inst::Vec3(..) => program
            .inst(id)
            .args()
            .all(|a| program.const_value(a).is_some()),
        _ => false,
    }
}

/// Where a slot occurs: (instruction, operand position, slot).
type Occurrence = (Id, u8, u32);

/// The canonical form of a cone, the leaf of each slot (one per occurrence), and where each
/// slot occurs.
fn canonical(program: &Program, cone: &[Id]) -> (Vec<Canon>, Vec<Id>, Vec<Occurrence>) {
    let index: HashMap<Id, u32> = cone
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i as u32))
        .collect();
    let mut slots: Vec<Id> = Vec::new();
    let mut occurrences = Vec::new();
    let mut form = Vec::with_capacity(cone.len());
    for &id in cone {
        let inst = program.inst(id);
        let mut args: Vec<(u8, Id)> = inst
            .args()
            .enumerate()
            .map(|(pos, a)| (pos as u8, a))
            .collect();
        // Commutative operands in a fixed order (internal values by position, leaves first),
        // so that instances built with their operands either way round compare equal (not
        // `min` and `max`, whose first operand wins ties: `Binary::commutes`).
        if matches!(inst, Inst::Binary(op, ..) if op.commutes()) {
            let key = |a: &(u8, Id)| match index.get(&a.1) {
                Some(&i) => (2, i, 0),
                None if matches!(program.inst(a.1), Inst::Point) => (0, 0, 0),
                None => (1, 0, matches!(program.inst(a.1), Inst::Const(_)) as u32),
            };
            args.sort_by_key(key);
        }
        let refs = args
            .iter()
            .map(|&(pos, a)| match index.get(&a) {
                Some(&i) => Ref::Internal(i),
                None if matches!(program.inst(a), Inst::Point) => Ref::Point,
                None => {
                    slots.push(a);
                    let k = slots.len() as u32 - 1;
                    occurrences.push((id, pos, k));
                    Ref::Slot(k, program.ty(a))
                }
            })
            .collect();
        // The operation without its operand ids, which the refs replace.
        form.push(Canon {
            inst: normalize_ids(inst),
            refs,
        });
    }
    (form, slots, occurrences)
}

/// Replaces every operand id of an instruction by a fixed one, keeping the operation.
fn normalize_ids(inst: Inst) -> Inst {
    let zero = sdf_dsl::program::Id::default();
    match inst {
        Inst::Unary(op, _) => Inst::Unary(op, zero),
        Inst::Binary(op, _, _) => Inst::Binary(op, zero, zero),
        Inst::Extract(_, i) => Inst::Extract(zero, i),
        Inst::Vec2(..) => Inst::Vec2(zero, zero),
        Inst::Vec3(..) => Inst::Vec3(zero, zero, zero),
        Inst::Select { .. } => Inst::Select {
            if_false: zero,
            if_true: zero,
            cond: zero,
        },
        other => other,
    }
}

/// A candidate instance: its cone, the instance, and where its slots occur.
struct Member {
    cone: Vec<Id>,
    instance: Instance,
    occurrences: Vec<Occurrence>,
}

/// Finds the helpers for the distance function: repeated cones of shape nodes, the largest
/// first, without overlaps.
pub(crate) fn find(program: &Program, live: &[bool]) -> Vec<Helper> {
    let mut groups: HashMap<Vec<Canon>, Vec<Member>> = HashMap::default();
    let mut order: Vec<Vec<Canon>> = Vec::new();
    let mut seen_outputs = rustc_hash::FxHashSet::default();
    for &(output, _) in program.shape_infos() {
        if !live[output.index()]
            || program.ty(output) != Ty::F32
            || is_leaf(program, output)
            || !seen_outputs.insert(output)
        {
            continue;
        }
        let Some(cone) = cone(program, output) else {
            continue;
        };
        if cone.len() < MIN_CONE {
            continue;
        }
        let (form, slots, occurrences) = canonical(program, &cone);
        let entry = groups.entry(form.clone()).or_default();
        if entry.is_empty() {
            order.push(form);
        }
        entry.push(Member {
            cone,
            instance: Instance { output, slots },
            occurrences,
        });
    }
    // Largest cones first; an instruction belongs to at most one outlined instance.
    order.sort_by_key(|f| std::cmp::Reverse(f.len()));
    let mut covered = vec![false; program.len()];
    let mut helpers = Vec::new();
    for form in order {
        let members = groups.remove(&form).expect("grouped");
        let accepted: Vec<_> = members
            .into_iter()
            .filter(|m| m.cone.iter().all(|id| !covered[id.index()]))
            .collect();
        if accepted.len() < 2 {
            continue;
        }
        for m in &accepted {
            for id in &m.cone {
                covered[id.index()] = true;
            }
        }
        let occurrences = accepted[0].occurrences.clone();
        let instances: Vec<Instance> = accepted.into_iter().map(|m| m.instance).collect();
        let slots = instances[0].slots.len();
        let same = |j: usize, k: usize| instances.iter().all(|i| i.slots[j] == i.slots[k]);
        let mut params: Vec<usize> = Vec::new();
        let mut param_of = vec![None; slots];
        for (k, param) in param_of.iter_mut().enumerate() {
            if same_everywhere(&instances, k) {
                continue;
            }
            match params.iter().position(|&j| same(j, k)) {
                Some(p) => *param = Some(p),
                None => {
                    *param = Some(params.len());
                    params.push(k);
                }
            }
        }
        helpers.push(Helper {
            instances,
            occurrences,
            params,
            param_of,
        });
    }
    helpers
}

/// Whether slot `k` holds the same leaf in every instance.
fn same_everywhere(instances: &[Instance], k: usize) -> bool {
    instances
        .iter()
        .all(|i| i.slots[k] == instances[0].slots[k])
}
