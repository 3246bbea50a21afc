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
use crate::program::group::{
    Combine, Group, NEAR_CAPACITY, NEAR_RADIUS, NearWidening, Node, NodeKind, Outside, SHELL_WIDTH,
    SMOOTH_SLACK,
};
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
    /// Whether the smooth union's walk may restart ([`Group::restarts`]).
    restarts: bool,
    /// The widening of the walk that collects a near set, where the union keeps them
    /// ([`Group::near`]).
    near: Option<NearWidening>,
}

/// Scratch space of a pruned evaluation, reused from point to point.
pub(super) struct Scratch<T: Lane> {
    slots: Vec<Lanes<T>>,
    bools: Vec<T::Bool>,
    stack: Vec<(u32, f64)>,
    /// The smooth union's descent: the root's bound, then at each level the bounds of the two
    /// children of the node it went through ([`GroupTape::shell`]).
    descent: Descent,
    /// What the unions' walks do with their near sets, and the sets, a group each.
    pub(super) near: Near,
    near_sets: Vec<NearSet>,
}

/// What the unions that keep near sets ([`Group::near`]) do at the next points evaluated: the
/// group module's comment says why a near set gives the walk's distance bit for bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Near {
    /// Walk.
    #[default]
    Off,
    /// Walk, opening every node that a member near the point could lie under, and keep those
    /// members.
    Collect,
    /// Within [`NEAR_RADIUS`] of where the set was collected, evaluate only its members (and
    /// the unbounded ones); elsewhere, walk.
    Use,
}

/// A union's members that may be the nearest within [`NEAR_RADIUS`] of `at`: those of `members`
/// whose value there is at most `limit` (none if more than [`NEAR_CAPACITY`] were kept).
#[derive(Clone, Debug, Default)]
struct NearSet {
    at: DVec3,
    limit: f64,
    members: Vec<(u32, f64)>,
    overflow: bool,
}

/// What a smooth union's shell walk learnt on its descent, so that its folds test no node
/// twice: the root's bound and, level by level, both children's.
#[derive(Default)]
struct Descent {
    root: f64,
    levels: Vec<(f64, f64)>,
}

/// A node on a fold's stack whose bound is not yet known.
const UNTESTED: f64 = f64::NAN;

impl<T: Lane> Scratch<T> {
    pub(super) fn new(pruning: Option<&Pruning>) -> Scratch<T> {
        let n = pruning.map_or(0, |p| p.longest);
        Scratch {
            slots: vec![[T::from_f32(0.0); 3]; n],
            bools: vec![T::truth(false); n],
            stack: Vec::new(),
            descent: Descent::default(),
            near: Near::Off,
            near_sets: vec![NearSet::default(); pruning.map_or(0, |p| p.groups.len())],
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

    /// Whether some group keeps near sets ([`Group::near`]).
    pub(super) fn keeps_near_sets(&self) -> bool {
        self.groups.iter().any(|g| g.near.is_some())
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
                Step::Group(index) => {
                    let g = &self.groups[index as usize];
                    let q = slots[g.point.index()];
                    let (d, c) = g.eval(index as usize, point, q, params, scratch, &mut count);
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
            restarts: group.restarts().is_some(),
            near: group
                .nodes
                .first()
                .filter(|_| group.near())
                .and_then(|root| root.bound.near_widening()),
        }
    }

    /// The group's distance and colour at the scene's `point`, which is `q` in the group's
    /// frame, where the bounds are (the colour is zero where the tape has none); counts every
    /// member's primitives and every bound test in `count`.
    fn eval<T: Lane>(
        &self,
        index: usize,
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
        let result = match &self.smooth {
            None => {
                // The nearest member, the earlier on ties, nearer subtrees first.
                let mut best: Option<Nearest<T>> = None;
                for &m in &self.unbounded {
                    let (d, c) = self.member(m, point, params, scratch, count);
                    Nearest::offer(&mut best, m, d, c);
                }
                let near = self.near.map_or(Near::Off, |_| scratch.near);
                let mut set = std::mem::take(&mut scratch.near_sets[index]);
                if near == Near::Use && !set.overflow && (at - set.at).length() <= NEAR_RADIUS {
                    for &(m, _) in set.members.iter().filter(|&&(_, v)| v <= set.limit) {
                        let (d, c) = self.member(m, point, params, scratch, count);
                        Nearest::offer(&mut best, m, d, c);
                    }
                    scratch.near_sets[index] = set;
                    return best
                        .map(|b| (b.distance, b.color))
                        .expect("a group has members");
                }
                // Collecting, the walk opens what a member near the point may lie under.
                let widening = match (near, self.near) {
                    (Near::Collect, Some(widening)) => {
                        set.members.clear();
                        set.overflow = false;
                        widening.at(at.abs().max_element())
                    }
                    _ => 0.0,
                };
                let mut stack = std::mem::take(&mut scratch.stack);
                stack.clear();
                if !self.nodes.is_empty() {
                    stack.push((0, lower(0, count)));
                }
                while let Some((n, bound)) = stack.pop() {
                    if best.as_ref().is_some_and(|b| bound > b.value + widening) {
                        continue;
                    }
                    match self.nodes[n as usize].kind {
                        NodeKind::Leaf { first, len } => {
                            for &m in self.leaf(first, len) {
                                let (d, c) = self.member(m, point, params, scratch, count);
                                Nearest::offer(&mut best, m, d, c);
                                let value = d[0].value();
                                if widening > 0.0
                                    && best.as_ref().is_some_and(|b| value <= b.value + widening)
                                {
                                    if set.members.len() < NEAR_CAPACITY {
                                        set.members.push((m, value));
                                    } else {
                                        set.overflow = true;
                                    }
                                }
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
                scratch.stack = stack;
                if widening > 0.0 {
                    set.at = at;
                    set.limit = best.as_ref().map_or(f64::INFINITY, |b| b.value + widening);
                }
                scratch.near_sets[index] = set;
                best.map(|b| (b.distance, b.color))
            }
            Some((k, link)) => {
                // A walk without a restart knows only a bound of its value: walk again with
                // a shell twice as wide, then opening every node the value does not rule out.
                let shell = self.shell(at, &mut scratch.descent, count);
                shell
                    .into_iter()
                    .flat_map(|near| [1.0, 2.0].map(|w| near + w * SHELL_WIDTH * k))
                    .chain([f64::INFINITY])
                    .find_map(|threshold| {
                        self.fold(at, *k, link, threshold, point, params, scratch, count)
                    })
            }
        };
        result.expect("a group has members")
    }

    /// Where a smooth union's shell walk at `at` starts to fold nodes into a bound instead of
    /// opening them (the group module's comment): past the bound of the leaf that one descent
    /// to the least bound reaches, by [`SHELL_WIDTH`] times `k` and then twice that. The
    /// bounds it tests go into `descent`, for the folds. `None` where the group cannot
    /// restart (a member not exact, or without a box).
    fn shell(&self, at: DVec3, descent: &mut Descent, count: &mut u64) -> Option<f64> {
        descent.levels.clear();
        if !self.restarts {
            return None;
        }
        let lower = |n: u32, count: &mut u64| {
            *count += 1;
            self.nodes[n as usize].bound.lower(at)
        };
        let (mut n, mut bound) = (0, lower(0, count));
        descent.root = bound;
        while let NodeKind::Inner(a, b) = self.nodes[n as usize].kind {
            let (la, lb) = (lower(a, count), lower(b, count));
            descent.levels.push((la, lb));
            (n, bound) = if la <= lb { (a, la) } else { (b, lb) };
        }
        Some(bound)
    }

    /// The smooth union's fold in source order at `at`, skipping runs of members that leave
    /// it unchanged; nodes whose bound reaches `threshold` before the value is known are
    /// folded into a lower bound of it, until a member certifies a restart. `None` if none
    /// did (with an infinite threshold the value is always known).
    #[allow(clippy::too_many_arguments)]
    fn fold<T: Lane>(
        &self,
        at: DVec3,
        k: f64,
        link: &Tape,
        threshold: f64,
        point: &Lanes<T>,
        params: &[T],
        scratch: &mut Scratch<T>,
        count: &mut u64,
    ) -> Option<(Lanes<T>, Lanes<T>)> {
        let skip_from = k * (1.0 + SMOOTH_SLACK);
        let restart_from = skip_from + self.nodes[0].bound.chain_drift(at, self.members.len(), k);
        let mut running = Running::<T>::Unknown;
        // The least lower bound of any member so far: the fold is at least that less `k`.
        let mut least = f64::INFINITY;
        let mut stack = std::mem::take(&mut scratch.stack);
        stack.clear();
        // The descent's nodes come with their bounds: the root, and both children of each
        // node it went through, level by level (`next` is the next node of its path).
        let descent = std::mem::take(&mut scratch.descent);
        let known = |bound: f64| if self.restarts { bound } else { UNTESTED };
        stack.push((0, known(descent.root)));
        let (mut next, mut level) = (0, 0);
        while let Some((n, known)) = stack.pop() {
            let node = &self.nodes[n as usize];
            let bound = match running {
                _ if !known.is_nan() => known,
                Running::Unknown if threshold == f64::INFINITY => f64::NEG_INFINITY,
                _ => {
                    *count += 1;
                    node.bound.lower(at)
                }
            };
            match running {
                Running::Exact((d, _)) if bound - d[0].value() - d[0].error() >= skip_from => {
                    continue;
                }
                Running::Below(lo) if bound - lo >= skip_from => continue,
                Running::Unknown | Running::Below(_) if bound >= threshold => {
                    // The fold so far is at least `least - k`, and that is all it is known
                    // to be (`lo` itself is at most `least`).
                    least = least.min(bound);
                    running = Running::Below(least - k);
                    continue;
                }
                _ => {}
            }
            match node.kind {
                NodeKind::Leaf { first, len } => {
                    for &m in self.leaf(first, len) {
                        let (d, c) = self.member(m, point, params, scratch, count);
                        running = match running {
                            Running::Unknown => Running::Exact((d, c)),
                            Running::Exact((ad, ac)) => {
                                Running::Exact(Self::link(link, ad, ac, d, c, point, scratch))
                            }
                            Running::Below(lo) => {
                                let (v, e) = (d[0].value(), d[0].error());
                                if v + e <= lo - restart_from {
                                    Running::Exact((d, c))
                                } else {
                                    least = least.min(v - e);
                                    Running::Below(smooth_min(lo, v - e, k).max(least - k))
                                }
                            }
                        };
                    }
                }
                NodeKind::Inner(a, b) => match descent.levels.get(level) {
                    Some(&(la, lb)) if n == next => {
                        stack.extend([(b, lb), (a, la)]);
                        next = if la <= lb { a } else { b };
                        level += 1;
                    }
                    _ => stack.extend([(b, UNTESTED), (a, UNTESTED)]),
                },
            }
        }
        scratch.stack = stack;
        scratch.descent = descent;
        match running {
            Running::Exact(result) => Some(result),
            _ => None,
        }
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

/// What a smooth union's walk knows of its running value.
#[derive(Clone, Copy)]
enum Running<T: Lane> {
    /// No member folded yet.
    Unknown,
    /// Members folded, but only a lower bound of their value known.
    Below(f64),
    /// The value and colour, as the chain computes them.
    Exact((Lanes<T>, Lanes<T>)),
}

/// The quadratic smooth minimum of radius `k` in f64, as the link computes it: monotone in
/// both operands, so of lower bounds it is a lower bound.
fn smooth_min(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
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

    /// Numbers uniform in [0, 1), from `seed` (xorshift).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A shell walk, at any threshold, either certifies a restart and returns the chain's
    /// distance and colour bit for bit, or returns nothing. Its chains are built to trap an
    /// unsound bound: spheres ever nearer the points in source order, by steps of 0 (a
    /// near-coincident copy, where the fold dips below both) to 1.5k, so that members land in
    /// every band just below the bound of what came before.
    #[test]
    fn a_shell_walk_restarts_only_where_the_chain_forgets_what_came_before() {
        use crate::prelude::*;
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let k = 0.3;
        let (mut folds, mut restarted) = (0, 0);
        for _ in 0..40 {
            // Spheres ever nearer the points below them, by steps of 0 (a near-coincident
            // copy) to 1.5k.
            let mut spheres = Vec::new();
            let mut z = 2.0 + 4.0 * next();
            for _ in 0..16 + (next() * 24.0) as usize {
                z -= [0.0, 0.0, 0.1, 0.3, 0.7, 1.0, 1.5][(next() * 7.0) as usize] * k * next();
                let c = [0.01 * next(), 0.01 * next(), z].map(|x| x as f32);
                // Colours of every magnitude from 0.001 to 1, so that a blend which only
                // approximates one of its colours shows.
                let mut channel = || 0.001f64.powf(next()) as f32;
                let colour = vec3(channel(), channel(), channel());
                spheres.push(sphere(0.4).color(colour).translate(vec3(c[0], c[1], c[2])));
            }
            let program = lower(&smooth_union_all(k as f32, spheres)).expect("lowers");
            let tape = Tape::new(&program, Wanted::DistanceAndColor);
            let pruning = tape.pruning.as_ref().expect("a group");
            let group = &pruning.groups[0];
            let link = &group.smooth.as_ref().expect("a smooth union").1;
            let mut scratch = Scratch::<f32>::new(Some(pruning));
            for _ in 0..20 {
                let at = DVec3::new(0.2 * next() - 0.1, 0.2 * next() - 0.1, -2.0 * next());
                let point = at.as_vec3().to_array();
                let mut fold = |threshold: f64| {
                    let mut count = 0;
                    let folded = group.fold(
                        at,
                        k,
                        link,
                        threshold,
                        &point,
                        &[],
                        &mut scratch,
                        &mut count,
                    );
                    (folded, count)
                };
                let (chain, all) = fold(f64::INFINITY);
                let chain = chain.expect("an infinite threshold opens what it must");
                for step in 0..120 {
                    let (folded, count) = fold(step as f64 * 0.1 * k);
                    folds += 1;
                    let Some(folded) = folded else { continue };
                    restarted += (count < all) as usize;
                    let bits = |(d, c): ([f32; 3], [f32; 3])| (d[0].to_bits(), c.map(f32::to_bits));
                    assert_eq!(bits(folded), bits(chain), "at {at}, threshold {step}");
                }
            }
        }
        // The walk does restart, and saves evaluations by it, often enough to be tested
        // (1,851 of the 96,000).
        assert!(
            restarted * 100 > folds,
            "{restarted} restarts of {folds} folds"
        );
    }

    /// A link whose operands lie `k` and the slack apart returns the nearer one's distance
    /// and colour exactly, whatever the other's: what a skip and a restart rest on. Colours of
    /// every magnitude, where a blend that only approximates one colour would show.
    #[test]
    fn a_link_far_from_blending_returns_the_nearer_operand_exactly() {
        use crate::prelude::*;
        let k = 0.3f32;
        let shape = smooth_union_all(
            k,
            (0..4).map(|i| sphere(0.5).translate(vec3(i as f32, 0.0, 0.0))),
        );
        let program = lower(&shape).expect("lowers");
        let tape = Tape::new(&program, Wanted::DistanceAndColor);
        let pruning = tape.pruning.as_ref().expect("a group");
        let link = &pruning.groups[0].smooth.as_ref().expect("a smooth union").1;
        let mut scratch = Scratch::<f32>::new(Some(pruning));
        let mut next = uniform(7);
        let apart = (k as f64 * (1.0 + SMOOTH_SLACK)) as f32;
        for _ in 0..10_000 {
            let mut channel = || 0.001f64.powf(next()) as f32;
            let (ca, cb) = (
                [channel(), channel(), channel()],
                [channel(), channel(), channel()],
            );
            let near = (next() * 40.0 - 20.0) as f32;
            let far = (near + apart * (1.0 + next() as f32)).next_up();
            for (a, b, want) in [(far, near, (near, cb)), (near, far, (near, ca))] {
                let (d, c) = GroupTape::link(link, [a; 3], ca, [b; 3], cb, &[0.0; 3], &mut scratch);
                assert_eq!((d[0], c), want, "a {a}, b {b}, colours {ca:?} {cb:?}");
            }
        }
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
