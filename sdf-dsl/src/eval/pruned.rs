//! Pruned evaluation: a Tape's groups ([`crate::program::group`]) computed from the members
//! their bounds cannot rule out, instead of the whole chain the Program spells out.
//!
//! Lanes that [`Lane::PRUNES`] prune: f32, f64 and dual numbers, whose result is the
//! unpruned chain's bit for bit (the group module's comment says why, and the tests hold
//! renders to it), and error bounds ([`Bounded`](super::Bounded)), whose bound still covers
//! the f32 chain:
//!
//! - A union member is skipped where its lower bound exceeds the running value `v` (f64).
//!   Its f64 value then exceeds `v`, so the f64 minimum is unchanged, and so does its f32
//!   value, while the f32 minimum of the members evaluated lies within their largest error of
//!   `v`: the f32 minimum of all members is one of the two, so it lies within that error too,
//!   which is the error the union keeps ([`Lane::with_error_of`]).
//! - A smooth-union member is skipped where its lower bound minus `v` *and its error* is at
//!   least `k` (and the slack): the f32 running value is at most `v` plus that error, so the
//!   f32 link leaves it unchanged as the f64 link does.
//!
//! Both rest on what pruned f32 rests on: an f32 evaluation of a member reads no lower than
//! its bound (the group module's [`MARGIN`](crate::program::group::MARGIN) and
//! [`TRIG_MARGIN`](crate::program::group::TRIG_MARGIN)).

use glam::DVec3;

use super::{Lane, Lanes, Tape, Value, Wanted, apply};
use crate::program::group::{Combine, Group, Node, NodeKind, Outside, SMOOTH_SLACK};
use crate::program::{Id, Program};

/// What a pruned evaluation of a Tape runs: its instructions outside the groups, in order,
/// with each group in the place of its outputs.
#[derive(Clone, Debug)]
pub(super) struct Pruning {
    steps: Vec<Step>,
    groups: Vec<GroupTape>,
    /// Primitives evaluated outside every group, at every point.
    outside: u64,
    /// The longest member or link, for the scratch space.
    longest: usize,
}

#[derive(Clone, Copy, Debug)]
enum Step {
    Inst(u32),
    Group(u32),
}

#[derive(Clone, Debug)]
struct GroupTape {
    point: Id,
    distance: Id,
    color: Option<Id>,
    members: Vec<Tape>,
    primitives: Vec<u32>,
    unbounded: Vec<u32>,
    nodes: Vec<Node>,
    order: Vec<u32>,
    /// The smooth radius and one link of the chain, for a smooth union.
    smooth: Option<(f64, Tape)>,
}

/// Scratch space of a pruned evaluation, reused from point to point.
pub(super) struct Scratch<T: Lane> {
    slots: Vec<Lanes<T>>,
    bools: Vec<T::Bool>,
    stack: Vec<(u32, f64)>,
}

impl<T: Lane> Scratch<T> {
    pub(super) fn new(pruning: Option<&Pruning>) -> Scratch<T> {
        let n = pruning.map_or(0, |p| p.longest);
        Scratch {
            slots: vec![[T::from_f32(0.0); 3]; n],
            bools: vec![T::truth(false); n],
            stack: Vec::new(),
        }
    }
}

impl Pruning {
    /// The pruned schedule of `program` (already sliced to `roots`), if it has groups.
    pub(super) fn new(program: &Program, roots: &[Id]) -> Option<Pruning> {
        let groups = program.groups();
        if groups.is_empty() {
            return None;
        }
        let outside = Outside::new(program, roots);
        let mut steps = Vec::new();
        let mut placed = vec![false; groups.len()];
        let mut tapes = Vec::new();
        for i in (0..program.len()).filter(|&i| outside.live[i]) {
            match outside.group_of(Id::new(i)) {
                None => steps.push(Step::Inst(i as u32)),
                Some(g) if !placed[g] => {
                    placed[g] = true;
                    steps.push(Step::Group(tapes.len() as u32));
                    let group = &groups[g];
                    tapes.push(GroupTape::new(group, group.own_outputs()[1]));
                }
                Some(_) => {}
            }
        }
        let longest = tapes
            .iter()
            .flat_map(|t| t.members.iter().chain(t.smooth.as_ref().map(|s| &s.1)))
            .map(Tape::len)
            .max()
            .unwrap_or(0);
        Some(Pruning {
            steps,
            groups: tapes,
            outside: outside.primitives(program),
            longest,
        })
    }

    /// Runs the schedule at `point`; returns the primitive evaluations it made.
    pub(super) fn run<T: Lane>(
        &self,
        tape: &Tape,
        point: &Lanes<T>,
        params: &[T],
        slots: &mut [Lanes<T>],
        bools: &mut [T::Bool],
        scratch: &mut Scratch<T>,
    ) -> u64 {
        let mut count = self.outside;
        for &step in &self.steps {
            match step {
                Step::Inst(i) => exec(tape, i as usize, point, params, slots, bools),
                Step::Group(g) => {
                    let g = &self.groups[g as usize];
                    let q = slots[g.point.index()];
                    let (d, c) = g.eval(point, q, params, scratch, &mut count);
                    slots[g.distance.index()] = d;
                    if let Some(color) = g.color {
                        slots[color.index()] = c;
                    }
                }
            }
        }
        count
    }
}

/// Applies instruction `i` of `tape`.
#[inline]
pub(super) fn exec<T: Lane>(
    tape: &Tape,
    i: usize,
    point: &Lanes<T>,
    params: &[T],
    slots: &mut [Lanes<T>],
    bools: &mut [T::Bool],
) {
    let (width, arg_width) = tape.widths[i];
    let value = apply(
        tape.program.insts()[i],
        width as usize,
        arg_width as usize,
        |a| slots[a.index()],
        |a| bools[a.index()],
        point,
        params,
    );
    match value {
        Value::Num(v) => slots[i] = v,
        Value::Bool(b) => bools[i] = b,
    }
}

impl GroupTape {
    /// The tape of `group`, computing its colour into `color` if given.
    fn new(group: &Group, color: Option<Id>) -> GroupTape {
        let wanted = match color {
            Some(_) => Wanted::DistanceAndColor,
            None => Wanted::Distance,
        };
        let smooth = match &group.combine {
            Combine::Union => None,
            Combine::SmoothUnion { k, link } => Some((*k as f64, Tape::unpruned(link, wanted))),
        };
        GroupTape {
            point: group.point,
            distance: group.distance,
            color,
            members: group
                .members
                .iter()
                .map(|m| Tape::unpruned(&m.program, wanted))
                .collect(),
            primitives: group.members.iter().map(|m| m.primitives).collect(),
            unbounded: group.unbounded.clone(),
            nodes: group.nodes.clone(),
            order: group.order.clone(),
            smooth,
        }
    }

    /// The group's distance and colour at the scene's `point`, which is `q` in the group's
    /// frame, where the bounds are (the colour is zero where the tape has none); counts every
    /// member's primitives and every bound test in `count`.
    fn eval<T: Lane>(
        &self,
        point: &Lanes<T>,
        q: Lanes<T>,
        params: &[T],
        scratch: &mut Scratch<T>,
        count: &mut u64,
    ) -> (Lanes<T>, Lanes<T>) {
        let at = DVec3::new(q[0].value(), q[1].value(), q[2].value());
        let lower = |n: u32, count: &mut u64| {
            *count += 1;
            self.nodes[n as usize].bound.lower(at)
        };
        let mut stack = std::mem::take(&mut scratch.stack);
        stack.clear();
        let result = match &self.smooth {
            None => {
                // The nearest member, the earlier on ties, nearer subtrees first.
                let mut best: Option<Nearest<T>> = None;
                for &m in &self.unbounded {
                    let (d, c) = self.member(m, point, params, scratch, count);
                    Nearest::offer(&mut best, m, d, c);
                }
                if !self.nodes.is_empty() {
                    stack.push((0, lower(0, count)));
                }
                while let Some((n, bound)) = stack.pop() {
                    if best.as_ref().is_some_and(|b| bound > b.value) {
                        continue;
                    }
                    match self.nodes[n as usize].kind {
                        NodeKind::Leaf { first, len } => {
                            for &m in self.leaf(first, len) {
                                let (d, c) = self.member(m, point, params, scratch, count);
                                Nearest::offer(&mut best, m, d, c);
                            }
                        }
                        NodeKind::Inner(a, b) => {
                            let (la, lb) = (lower(a, count), lower(b, count));
                            if la <= lb {
                                stack.extend([(b, lb), (a, la)]);
                            } else {
                                stack.extend([(a, la), (b, lb)]);
                            }
                        }
                    }
                }
                best.map(|b| (b.distance, b.color))
            }
            Some((k, link)) => {
                // The fold in source order, skipping whole runs of members that leave it
                // unchanged.
                let skip_from = k * (1.0 + SMOOTH_SLACK);
                let mut acc: Option<(Lanes<T>, Lanes<T>)> = None;
                stack.push((0, 0.0));
                while let Some((n, _)) = stack.pop() {
                    if let Some((d, _)) = acc
                        && lower(n, count) - d[0].value() - d[0].error() >= skip_from
                    {
                        continue;
                    }
                    match self.nodes[n as usize].kind {
                        NodeKind::Leaf { first, len } => {
                            for &m in self.leaf(first, len) {
                                let (d, c) = self.member(m, point, params, scratch, count);
                                acc = Some(match acc {
                                    None => (d, c),
                                    Some((ad, ac)) => {
                                        Self::link(link, ad, ac, d, c, point, scratch)
                                    }
                                });
                            }
                        }
                        NodeKind::Inner(a, b) => stack.extend([(b, 0.0), (a, 0.0)]),
                    }
                }
                acc
            }
        };
        scratch.stack = stack;
        result.expect("a group has members")
    }

    fn leaf(&self, first: u32, len: u32) -> &[u32] {
        &self.order[first as usize..(first + len) as usize]
    }

    /// Member `m`'s distance and colour at the scene's `point`.
    fn member<T: Lane>(
        &self,
        m: u32,
        point: &Lanes<T>,
        params: &[T],
        scratch: &mut Scratch<T>,
        count: &mut u64,
    ) -> (Lanes<T>, Lanes<T>) {
        *count += self.primitives[m as usize] as u64;
        let tape = &self.members[m as usize];
        outputs(tape, point, params, scratch)
    }

    /// One link of a smooth union's chain.
    fn link<T: Lane>(
        link: &Tape,
        ad: Lanes<T>,
        ac: Lanes<T>,
        d: Lanes<T>,
        c: Lanes<T>,
        point: &Lanes<T>,
        scratch: &mut Scratch<T>,
    ) -> (Lanes<T>, Lanes<T>) {
        let inputs = [ad[0], d[0], ac[0], ac[1], ac[2], c[0], c[1], c[2]];
        outputs(link, point, &inputs, scratch)
    }
}

/// The nearest member so far.
struct Nearest<T: Lane> {
    value: f64,
    member: u32,
    distance: Lanes<T>,
    color: Lanes<T>,
}

impl<T: Lane> Nearest<T> {
    /// Keeps member `m` if it is nearer, or as near and earlier in source order; the distance
    /// kept carries the error of both.
    fn offer(best: &mut Option<Nearest<T>>, m: u32, distance: Lanes<T>, color: Lanes<T>) {
        let value = distance[0].value();
        match best {
            Some(b) if !(value < b.value || (value == b.value && m < b.member)) => {
                b.distance[0] = b.distance[0].with_error_of(distance[0]);
            }
            _ => {
                let mut distance = distance;
                if let Some(b) = best {
                    distance[0] = distance[0].with_error_of(b.distance[0]);
                }
                *best = Some(Nearest {
                    value,
                    member: m,
                    distance,
                    color,
                });
            }
        }
    }
}

/// Runs a small unpruned tape in the scratch space; its distance and colour (zero if none).
fn outputs<T: Lane>(
    tape: &Tape,
    point: &Lanes<T>,
    params: &[T],
    scratch: &mut Scratch<T>,
) -> (Lanes<T>, Lanes<T>) {
    let (slots, bools) = (&mut scratch.slots[..], &mut scratch.bools[..]);
    for i in 0..tape.len() {
        exec(tape, i, point, params, slots, bools);
    }
    let d = slots[tape.roots[0].index()];
    let c = tape
        .roots
        .get(1)
        .map_or([T::from_f32(0.0); 3], |r| slots[r.index()]);
    (d, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{Bounded, CpuF32};

    fn lanes(v: f64, e: f64) -> Lanes<Bounded<CpuF32>> {
        [
            Bounded::new(v, e),
            Bounded::new(0.0, 0.0),
            Bounded::new(0.0, 0.0),
        ]
    }

    /// An evaluated member that loses by less than its error may still be the f32 minimum,
    /// so the union's bound covers it, whichever order the members come in.
    #[test]
    fn a_union_of_bounds_carries_the_largest_error_of_what_it_evaluated() {
        for order in [[0, 1], [1, 0]] {
            let members = [(0, lanes(1.0, 1e-9)), (1, lanes(1.0 + 1e-6, 1e-3))];
            let mut best = None;
            for i in order {
                let (m, d) = members[i];
                Nearest::offer(&mut best, m, d, d);
            }
            let best = best.expect("offered");
            assert_eq!((best.member, best.distance[0].v), (0, 1.0), "{order:?}");
            assert_eq!(best.distance[0].e, 1e-3, "{order:?}");
        }
    }
}
