//! Groups: the unions of many members that an evaluator may prune.
//!
//! The Program stays one straight line that evaluates every primitive at every point; that is
//! what the analyses, the interval and error-bound evaluators and an unpruned render run. A
//! [`Group`] records, beside it, one union of many members (an n-ary `union`, or a chain of
//! `smooth_union`s of one constant radius, as `smooth_union_all` builds) with each member cut
//! out as a small Program of its own and a tree of bounds over the members. An evaluator that
//! prunes computes the group's distance and colour from the members the tree cannot rule out,
//! and skips the chain of `min`s (or smooth minima) the Program spells out.
//!
//! **The rule for skipping.** [`Bound::lower`] is a lower bound of a member's field value, as
//! f32 or f64 arithmetic computes it, at a point of the group's frame. Outside the member's
//! box it is `growth` times the distance to the box (analysis.rs: a field is at least that
//! there, for every parameter value in range); inside the box it is the signed distance to the
//! box for an `Exact` member (an exact field of a shape inside a box never reads below the
//! box's own signed distance) and nothing (minus infinity) for any other, since a `Bound` field
//! such as the ellipsoid's can read far below its box distance. A node's bound is that of the
//! hull of its members' boxes with their least growth, exact only if all are. From the real
//! bound, [`MARGIN`] of the magnitudes involved is taken off, for the rounding of the member's
//! own evaluation, and [`TRIG_MARGIN`] more for each `sin` or `cos` the member computes, for
//! the error WGSL allows them.
//!
//! - A union member (or node) is skipped where its lower bound exceeds the running minimum:
//!   its value then exceeds it too, so neither the minimum nor the nearest member changes.
//!   Ties go to the earlier member in source order whatever the traversal order, as the
//!   Program's chain does (`select(d < dist, ..)` keeps the earlier), so the distance and the
//!   colour are the chain's bit for bit.
//! - A smooth-union member is skipped where its lower bound minus the running value is at
//!   least `k` and a little more ([`SMOOTH_SLACK`]): then the f32 difference is at least `k`,
//!   `h` comes out exactly 0 and the colour's blend weight exactly 0, so the link returns the
//!   running distance and colour unchanged, bit for bit. The fold runs in source order (the
//!   smooth minimum is not associative) and a node is skipped only when all its members are.
//! - **Near sets, for the normal.** A normal samples the field at points within a hair of
//!   one point. Where every member of a union moves by at most the distance its point moves,
//!   one walk at that point, which opens every node and keeps every member whose bound or
//!   value lies within [`Bound::near_widening`] of the least value, finds every member that
//!   can be the nearest anywhere within [`NEAR_RADIUS`] (a member left out lies farther, at
//!   every such point, than the nearest at the centre does there). The samples evaluate only
//!   those ([`NEAR_CAPACITY`] at most, else they walk), so the distance is the walk's bit for
//!   bit at each. The normal's six walks become one.
//! - **Restarts: the shell walk.** The chain forgets everything before a member that lies `k`
//!   (and the slack) below the running value: `h` and the blend weight come out exactly 0 and
//!   1, and the link returns that member's distance and colour exactly (the blend is `select(m
//!   < 1, ca + (cb − ca)·m, cb)` so that it does). Where every member is exact and has a box, a
//!   walk finds such a member without knowing the running value. The fold is at least `least −
//!   k`, `least` the smallest of its operands so far (a link is at least its smaller operand
//!   less `k/4`, and the deficit never passes `k`), and it is monotone in every operand. So
//!   until it knows the value, the walk *folds* each node whose bound reaches a threshold into
//!   a lower bound `lo = least − k` of it instead of opening it, and passes over a node whose
//!   bound lies `k` above `lo` (it leaves the value at least `lo`); an evaluated member `d`
//!   makes `lo` the larger of `smin(lo, d)` and `least − k`, or, where `d` lies below `lo` by
//!   `k`, the slack and [`Bound::chain_drift`] (the f32 chain's rounding), restarts the fold at
//!   `d` exactly. From there the rule above applies. The threshold is the bound of the leaf one
//!   descent to the least bound reaches, plus [`SHELL_WIDTH`] times `k`; a walk that finds no
//!   restart runs again with twice that, then opening everything the rule above opens. The
//!   walks take the bounds that descent tested (the root's and both children's of each node
//!   it went through) from it instead of testing those nodes again.

use glam::DVec3;

use super::analysis::{Aabb, Exactness, ShapeInfo};
use super::{Id, Inst, Program, Unary};

/// The fraction of the magnitudes at a bound test (the point's, the box's, and 1) taken off a
/// lower bound for the rounding of a member's f32 evaluation: 2^-12, thousands of times the
/// error of the few dozen f32 operations a member performs.
pub const MARGIN: f64 = 1.0 / 4096.0;

/// What a lower bound gives up, as a fraction of the same magnitudes, for each `sin` or `cos` a
/// member computes at run time (a twist, a bend, a rotation by a parameter, a displacement):
/// WGSL allows those an absolute error of 2^-11, and a rotation by a sine and cosine that far
/// off moves a point of magnitude m by up to 2^-10.5 m, almost three times the 2^-12 m that
/// [`MARGIN`] covers. So each one takes 2^-10 off, twice the sine's own error, on the premise
/// that the field's value moves no more than twice as far as its point (or its amplitude). The CPU's `sin` is far closer; this is
/// for the GPU, where pruned and unpruned pictures must agree too.
pub const TRIG_MARGIN: f64 = 1.0 / 1024.0;

/// What a smooth-union skip test asks beyond `k`, relative to `k`: enough that the f32
/// difference, divided by `k` as the Program rounds it, reaches 1 for sure.
pub const SMOOTH_SLACK: f64 = 1.0 / 65536.0;

/// How far past the bound of the leaf that one descent to the least bound reaches a smooth
/// union's shell walk folds nodes into a bound instead of opening them, in multiples of `k`
/// (measured on the 1,000-atom molecule at 64 x 48: 5 and 7 do as well, 4 and 8 worse).
pub const SHELL_WIDTH: f64 = 6.0;

/// How far from the point where a union collected its near set that set holds, in the group's
/// frame: twice the normal's step, since its samples lie within √3 of a step of the point it
/// differentiates at (`sdf_march::shade::gradient_estimate`).
pub const NEAR_RADIUS: f64 = 0.002;

/// The most members a near set holds; a union with more near a point walks at each sample.
pub const NEAR_CAPACITY: usize = 8;

/// A union's near-set widening ([`Bound::near_widening`]) at a point whose largest coordinate
/// magnitude is `qm`: `base + slope (1 + max(qm, magnitude))`, `magnitude` the largest of its
/// box's corners (the kernel prints the three terms).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearWidening {
    pub base: f64,
    pub slope: f64,
    pub magnitude: f64,
}

impl NearWidening {
    pub fn at(&self, qm: f64) -> f64 {
        self.base + self.slope * (1.0 + qm.max(self.magnitude))
    }
}

/// How a group's members combine.
#[derive(Clone, Debug)]
pub enum Combine {
    /// The minimum, with the colour of the nearest member (the earlier on ties).
    Union,
    /// A left fold of the quadratic smooth minimum of radius `k`. `link` is one link as the
    /// Program computes it: parameters 0 and 1 are the running and the member's distance, 2 to
    /// 4 and 5 to 7 their colours; its outputs are the new distance and colour.
    SmoothUnion { k: f32, link: Program },
}

/// A lower bound of a field, from a box and how fast the field grows outside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// `None`: no bound (an unbounded member, or one with an empty box).
    aabb: Option<Aabb>,
    growth: f64,
    exact: bool,
    /// Whether the field moves by at most the distance its point moves (exact, or a bound).
    lipschitz_one: bool,
    margin: f64,
}

impl Bound {
    /// The bound of a field `info` describes, computed by `program`.
    pub(crate) fn of(info: &ShapeInfo, program: &Program) -> Bound {
        let trig = program
            .insts
            .iter()
            .filter(|i| matches!(i, Inst::Unary(Unary::Sin | Unary::Cos, _)))
            .count();
        Bound {
            aabb: info.aabb.filter(|b| !b.is_empty() && info.growth > 0.0),
            growth: info.growth,
            exact: info.exactness == Exactness::Exact,
            lipschitz_one: info.exactness != Exactness::NotBound,
            margin: MARGIN + TRIG_MARGIN * trig as f64,
        }
    }

    fn hull(a: Bound, b: Bound) -> Bound {
        Bound {
            aabb: a.aabb.zip(b.aabb).map(|(x, y)| x.hull(y)),
            growth: a.growth.min(b.growth),
            exact: a.exact && b.exact,
            lipschitz_one: a.lipschitz_one && b.lipschitz_one,
            margin: a.margin.max(b.margin),
        }
    }

    /// The box, if the field has one.
    pub fn aabb(&self) -> Option<Aabb> {
        self.aabb
    }

    /// Outside the box, the field is at least `growth` times the distance to it.
    pub fn growth(&self) -> f64 {
        self.growth
    }

    /// Whether the field is exact, so that inside the box it reads no lower than the box's
    /// signed distance.
    pub fn exact(&self) -> bool {
        self.exact
    }

    /// The fraction of the magnitudes at a test taken off the real bound: [`MARGIN`], and
    /// [`TRIG_MARGIN`] for each `sin` or `cos` of the member (the most of any member of a node).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// How far past the least value at a point a member's value or bound may lie and the
    /// member still be the nearest at some point within [`NEAR_RADIUS`] of it, for the
    /// members under this bound ([`Group::near`]); `None` without a box.
    pub fn near_widening(&self) -> Option<NearWidening> {
        let b = self.aabb?;
        Some(NearWidening {
            // The radius twice: once for the member, once for the nearest, each moving at
            // most that far, and the bound's own margin moving it by 2^-10 of that.
            base: 2.0 * NEAR_RADIUS * (1.0 + 1.0 / 1024.0),
            // Four times the rounding the margin allows.
            slope: 4.0 * self.margin,
            magnitude: b.min.abs().max(b.max.abs()).max_element(),
        })
    }

    /// The box, where a smooth union of the members under this bound may restart its fold:
    /// where every member is exact, so that its values are bounded by the box's extent.
    pub fn restarts(&self) -> Option<Aabb> {
        self.aabb.filter(|_| self.exact)
    }

    /// How far an f32 chain of `links` smooth minima of radius `k` of members under this bound
    /// may drift at `q` from the exact fold of the same members' f32 values, twice over (once
    /// for the chain, once for a walk's own f32 bound of it).
    ///
    /// Only a link that blends rounds (one whose operands lie within `k`, else it returns the
    /// smaller exactly), by at most 2^-24 (6k + |r|) for its result r (its difference is below
    /// k, its h off by a few ulps of 1, WGSL's division by 2.5); |r| is at most 2√3 m for
    /// exact members within a box, m the largest magnitude of `q` and the box's corners. The
    /// smooth minimum moves no more than the larger move of its operands, so the drifts add.
    pub fn chain_drift(&self, q: DVec3, links: usize, k: f64) -> f64 {
        let Some(b) = self.aabb else {
            return f64::INFINITY;
        };
        let magnitude = q.abs().max(b.min.abs()).max(b.max.abs()).max_element();
        links as f64 * (2.0 * k + magnitude) / f64::from(1u32 << 21)
    }

    /// A lower bound of the field as f32 or f64 arithmetic evaluates it at `q`, or minus
    /// infinity (the module comment derives it).
    pub fn lower(&self, q: DVec3) -> f64 {
        let Some(b) = self.aabb else {
            return f64::NEG_INFINITY;
        };
        let beyond = (b.min - q).max(q - b.max);
        let outside = beyond.max(DVec3::ZERO).length();
        let real = if outside > 0.0 {
            self.growth * outside
        } else if self.exact {
            beyond.max_element()
        } else {
            return f64::NEG_INFINITY;
        };
        let magnitude = q.abs().max(b.min.abs()).max(b.max.abs()).max_element();
        real - self.margin * (1.0 + magnitude)
    }
}

/// One member of a group: its own small Program.
#[derive(Clone, Debug)]
pub struct Member {
    /// The member's distance and colour at the scene's point (lowering folds reads of the
    /// group's point into reads of the scene's, so a member starts from the scene's point and
    /// computes the group's own transform again).
    pub program: Program,
    /// In the group's frame, at the group's point.
    pub bound: Bound,
    /// The primitives the member evaluates.
    pub primitives: u32,
}

/// A node of a group's tree of bounds.
#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub bound: Bound,
    pub kind: NodeKind,
}

#[derive(Clone, Copy, Debug)]
pub enum NodeKind {
    /// The members `order[first..first + len]`, evaluated without a test of their own: a
    /// member of one primitive costs what its bound test would.
    Leaf { first: u32, len: u32 },
    /// Two nodes; for a smooth union the first holds the earlier members.
    Inner(u32, u32),
}

/// A union of many members that an evaluator may prune (see the module comment).
#[derive(Clone, Debug)]
pub struct Group {
    /// The point in the group's frame, where the bounds hold.
    pub point: Id,
    /// The union's distance and colour in the Program (the colour is gone from a Program
    /// sliced to its distance).
    pub distance: Id,
    pub color: Option<Id>,
    pub combine: Combine,
    /// In source order.
    pub members: Vec<Member>,
    /// Members with no bound, evaluated first (unions only: their order does not matter
    /// there, and an unbounded floor gives the tree a close running minimum early).
    pub unbounded: Vec<u32>,
    /// The tree over the other members; the root is node 0 (none if there are none).
    pub nodes: Vec<Node>,
    /// The members in the order of the tree's leaves (source order for a smooth union).
    pub order: Vec<u32>,
}

/// Groups need at least this many members; a smaller union gains nothing from a tree.
pub const MIN_MEMBERS: usize = 4;

/// The most members of a leaf of a union's tree.
pub const LEAF_MEMBERS: usize = 4;

/// The most members of a leaf of a smooth union's tree, whose leaves hold runs of the chain:
/// wider than a union's, since a run's box is looser than that of members split in space, so
/// a test below the leaf saves less (on the 1,000-atom molecule at 480 x 270, 298 primitive
/// evaluations a pixel with 8, 297 with 10, 315 with 4, 305 with 12).
pub const SMOOTH_LEAF_MEMBERS: usize = 8;

impl Group {
    /// Builds the tree: for a union, over the bounded members split at the median of their
    /// boxes' centres along the longest axis (so that nearby members share nodes); for a
    /// smooth union, over all members in source order, each run split where its two halves'
    /// boxes are smallest ([`Group::run_split`]).
    pub(crate) fn new(
        point: Id,
        distance: Id,
        color: Option<Id>,
        combine: Combine,
        members: Vec<Member>,
    ) -> Group {
        let mut group = Group {
            point,
            distance,
            color,
            combine,
            members,
            unbounded: Vec::new(),
            nodes: Vec::new(),
            order: Vec::new(),
        };
        let mut order: Vec<u32> = (0..group.members.len() as u32).collect();
        if matches!(group.combine, Combine::Union) {
            let bounded = |m: &u32| group.members[*m as usize].bound.aabb.is_some();
            group.unbounded = order.iter().copied().filter(|m| !bounded(m)).collect();
            order.retain(bounded);
        }
        if !order.is_empty() {
            let spatial = matches!(group.combine, Combine::Union);
            group.build(&mut order, 0, spatial);
        }
        group.order = order;
        group
    }

    /// Appends the subtree over `members` (which start at `first` in the leaves' order) and
    /// returns its node, parents before children.
    fn build(&mut self, members: &mut [u32], first: u32, spatial: bool) -> u32 {
        let index = self.nodes.len() as u32;
        let bound = members
            .iter()
            .map(|&m| self.members[m as usize].bound)
            .reduce(Bound::hull)
            .expect("a node has members");
        let len = members.len() as u32;
        self.nodes.push(Node {
            bound,
            kind: NodeKind::Leaf { first, len },
        });
        let leaf = if spatial {
            LEAF_MEMBERS
        } else {
            SMOOTH_LEAF_MEMBERS
        };
        if members.len() > leaf {
            let half = if spatial {
                self.sort_for_split(members);
                members.len() / 2
            } else {
                self.run_split(members)
            };
            let (a, b) = members.split_at_mut(half);
            let a = self.build(a, first, spatial);
            let b = self.build(b, first + half as u32, spatial);
            self.nodes[index as usize].kind = NodeKind::Inner(a, b);
        }
        index
    }

    /// Where to split a run of a smooth union's chain, which cannot be reordered: where the
    /// surface areas of the two parts' boxes, each times its members, sum least (the surface
    /// area heuristic: a box's area stands for the chance that a walk opens it), within the
    /// middle half so that the tree's depth stays logarithmic. A random walk of atoms turns
    /// back on itself, and a cut at the middle puts both ends of a turn in each half: on the
    /// 1,000-atom molecule at 480 x 270 this takes 315 primitive evaluations a pixel to 298
    /// with leaves of 8. The middle where a member has no box.
    fn run_split(&self, members: &[u32]) -> usize {
        let n = members.len();
        let boxes: Option<Vec<Aabb>> = members
            .iter()
            .map(|&m| self.members[m as usize].bound.aabb)
            .collect();
        let Some(boxes) = boxes else {
            return n / 2;
        };
        let area = |b: Aabb| {
            let e = b.max - b.min;
            e.x * e.y + e.y * e.z + e.z * e.x
        };
        let mut before = vec![Aabb::EMPTY; n + 1];
        for (i, b) in boxes.iter().enumerate() {
            before[i + 1] = before[i].hull(*b);
        }
        let mut after = vec![Aabb::EMPTY; n + 1];
        for (i, b) in boxes.iter().enumerate().rev() {
            after[i] = after[i + 1].hull(*b);
        }
        let cost = |s: usize| area(before[s]) * s as f64 + area(after[s]) * (n - s) as f64;
        (n / 4..=n - n / 4)
            .filter(|&s| s > 0 && s < n)
            .min_by(|&a, &b| cost(a).total_cmp(&cost(b)))
            .unwrap_or(n / 2)
    }

    /// Puts the members whose boxes' centres lie lower on the longest axis of those centres'
    /// spread in the first half.
    fn sort_for_split(&self, members: &mut [u32]) {
        let centre = |m: u32| {
            let b = self.members[m as usize].bound.aabb.expect("bounded");
            (b.min + b.max) * 0.5
        };
        let spread = members.iter().fold(Aabb::EMPTY, |acc, &m| {
            let c = centre(m);
            acc.hull(Aabb::new(c, c))
        });
        let extent = spread.max - spread.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = members.len() / 2;
        members.select_nth_unstable_by(mid, |&a, &b| {
            centre(a)[axis].total_cmp(&centre(b)[axis]).then(a.cmp(&b))
        });
    }

    /// The root's box, where the group is a smooth union whose walk may restart (the module
    /// comment's shell walk): every member exact, with a box.
    pub fn restarts(&self) -> Option<Aabb> {
        match self.combine {
            Combine::SmoothUnion { .. } => self.nodes.first()?.bound.restarts(),
            Combine::Union => None,
        }
    }

    /// Whether the group keeps a near set for the normal (the module comment): a union with
    /// a tree whose members each move by at most the distance their point moves.
    pub fn near(&self) -> bool {
        matches!(self.combine, Combine::Union)
            && self.nodes.first().is_some_and(|n| n.bound.lipschitz_one)
    }

    /// The primitives of all members.
    pub fn primitives(&self) -> u64 {
        self.members.iter().map(|m| m.primitives as u64).sum()
    }

    /// The outputs the group computes, distance and colour: those after its point. A union's
    /// colour can fold to a value made before it (every member white, and a translation by
    /// (1, 1, 1) made that white first), and the group must run after its point; a union
    /// whose distance came before its point computes nothing.
    pub fn own_outputs(&self) -> [Option<Id>; 2] {
        let own = |id: &Id| *id > self.point;
        match Some(self.distance).filter(own) {
            None => [None, None],
            distance => [distance, self.color.filter(own)],
        }
    }
}

/// What a pruned evaluation computes outside the groups: the instructions that the roots need
/// with each group's own outputs computed from its point alone.
pub struct Outside {
    /// Per instruction: needed outside the groups, or a group's own output.
    pub live: Vec<bool>,
    group_of: Vec<u32>,
}

impl Outside {
    pub fn new(program: &Program, roots: &[Id]) -> Outside {
        let n = program.len();
        let mut group_of = vec![u32::MAX; n];
        for (g, group) in program.groups().iter().enumerate() {
            for out in group.own_outputs().into_iter().flatten() {
                group_of[out.index()] = g as u32;
            }
        }
        let mut live = vec![false; n];
        for r in roots {
            live[r.index()] = true;
        }
        for i in (0..n).rev() {
            if !live[i] {
                continue;
            }
            match group_of[i] {
                u32::MAX => {
                    for a in program.insts()[i].args() {
                        live[a.index()] = true;
                    }
                }
                g => live[program.groups()[g as usize].point.index()] = true,
            }
        }
        Outside { live, group_of }
    }

    /// The primitives evaluated outside the groups at every point: those of `program` less
    /// those of the groups whose outputs are needed (each of which counts its own work).
    pub fn primitives(&self, program: &Program) -> u64 {
        let grouped: u64 = program
            .groups()
            .iter()
            .filter(|g| {
                g.own_outputs()
                    .iter()
                    .flatten()
                    .any(|o| self.live[o.index()])
            })
            .map(Group::primitives)
            .sum();
        program.primitives().saturating_sub(grouped)
    }

    /// The group whose own output `id` is.
    pub fn group_of(&self, id: Id) -> Option<usize> {
        match self.group_of[id.index()] {
            u32::MAX => None,
            g => Some(g as usize),
        }
    }
}
