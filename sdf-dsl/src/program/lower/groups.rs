//! Finding the groups ([`crate::program::group`]) as the unions are lowered: an n-ary union of
//! at least [`MIN_MEMBERS`] shapes, or a left-fold chain of that many smooth unions of one
//! constant radius. The members are cut out of the finished Program afterwards.

use rustc_hash::FxHashMap as HashMap;

pub(super) use super::super::group::MIN_MEMBERS;
use super::super::group::{Bound, Combine, Group, Member};
use super::super::{Id, Outputs, Program};
use super::Lowered;

/// A union seen during lowering, in the ids of the unsliced Program.
struct Pending {
    point: Id,
    distance: Id,
    color: Id,
    /// The radius of a chain of smooth unions.
    smooth: Option<f32>,
    members: Vec<Lowered>,
}

/// A chain of smooth unions being lowered link by link, keyed by its last link's distance.
struct Chain {
    point: Id,
    k: f32,
    color: Id,
    members: Vec<Lowered>,
}

#[derive(Default)]
pub(super) struct Groups {
    found: Vec<Pending>,
    chains: HashMap<Id, Chain>,
}

impl Groups {
    /// An n-ary union at `point`, lowered to `out`.
    pub(super) fn union(&mut self, point: Id, kids: &[Lowered], out: &Lowered) {
        if kids.len() >= MIN_MEMBERS {
            self.found.push(Pending {
                point,
                distance: out.dist,
                color: out.color,
                smooth: None,
                members: kids.to_vec(),
            });
        }
    }

    /// A smooth union of constant radius `k` lowered to `out`: the next link of the chain its
    /// first operand ends, or the first link of a new one.
    pub(super) fn smooth_link(&mut self, point: Id, k: f32, kids: &[Lowered], out: &Lowered) {
        let continues = |c: &Chain| c.point == point && c.k.to_bits() == k.to_bits();
        let mut members = match self.chains.remove(&kids[0].dist) {
            Some(c) if continues(&c) => c.members,
            Some(c) => {
                self.chains.insert(kids[0].dist, c);
                vec![kids[0].clone()]
            }
            None => vec![kids[0].clone()],
        };
        members.push(kids[1].clone());
        self.chains.insert(
            out.dist,
            Chain {
                point,
                k,
                color: out.color,
                members,
            },
        );
    }

    /// The groups of the finished (unsliced) `program`: each union's members cut out as
    /// Programs of their own, outer unions first, and none inside another's members.
    pub(super) fn finish(self, program: &Program) -> Vec<Group> {
        let mut pending = self.found;
        pending.extend(self.chains.into_iter().filter_map(|(distance, c)| {
            (c.members.len() >= MIN_MEMBERS).then_some(Pending {
                point: c.point,
                distance,
                color: c.color,
                smooth: Some(c.k),
                members: c.members,
            })
        }));
        // A union is lowered after everything inside it: the outer ones have the later ids.
        pending.sort_by_key(|p| std::cmp::Reverse(p.distance));
        let mut cut = Cutter::new(program);
        let mut groups = Vec::new();
        for p in pending {
            if cut.covered[p.distance.index()] {
                continue;
            }
            let members: Vec<Member> = p.members.iter().map(|m| cut.member(m)).collect();
            cut.cover_cones(&p.members);
            let combine = match p.smooth {
                None => Combine::Union,
                Some(k) => Combine::SmoothUnion {
                    k,
                    link: super::operations::smooth_link(k),
                },
            };
            groups.push(Group::new(
                p.point,
                p.distance,
                Some(p.color),
                combine,
                members,
            ));
        }
        groups.sort_by_key(|g| g.distance);
        groups
    }
}

/// Cuts members out of a Program, with scratch space reused from member to member.
struct Cutter<'p> {
    program: &'p Program,
    /// Instructions inside the members of a group taken already.
    covered: Vec<bool>,
    /// Which cone last visited each instruction, and its id there.
    stamp: Vec<u32>,
    remap: Vec<Id>,
    cones: u32,
}

impl<'p> Cutter<'p> {
    fn new(program: &'p Program) -> Cutter<'p> {
        Cutter {
            program,
            covered: vec![false; program.len()],
            stamp: vec![u32::MAX; program.len()],
            remap: vec![Id(0); program.len()],
            cones: 0,
        }
    }

    /// The instructions `m`'s distance and colour need, in order, down to the scene's point:
    /// lowering folds reads of the group's point into reads of the scene's (the `y` of a
    /// rotation about Y is the scene's `y`), so a member starts from the scene's point.
    fn cone(&mut self, m: &Lowered) -> Vec<Id> {
        self.cones += 1;
        let mark = self.cones;
        let mut cone = Vec::new();
        let mut stack = Vec::new();
        for root in [m.dist, m.color] {
            if self.stamp[root.index()] != mark {
                self.stamp[root.index()] = mark;
                cone.push(root);
                stack.push(root);
            }
        }
        while let Some(id) = stack.pop() {
            for a in self.program.inst(id).args() {
                if self.stamp[a.index()] != mark {
                    self.stamp[a.index()] = mark;
                    cone.push(a);
                    stack.push(a);
                }
            }
        }
        cone.sort_unstable();
        cone
    }

    fn member(&mut self, m: &Lowered) -> Member {
        let cone = self.cone(m);
        let mut insts = Vec::with_capacity(cone.len());
        let mut types = Vec::with_capacity(cone.len());
        for (new, &id) in cone.iter().enumerate() {
            self.remap[id.index()] = Id(new as u32);
            let inst = self.program.inst(id).map_args(|a| self.remap[a.index()]);
            insts.push(inst);
            types.push(self.program.ty(id));
        }
        let distance = self.remap[m.dist.index()];
        let program = Program {
            insts,
            types,
            params: self.program.params.clone(),
            outputs: Outputs {
                distance,
                color: self.remap[m.color.index()],
            },
            shapes: vec![(distance, m.info.clone())],
            groups: Vec::new(),
        };
        Member {
            bound: Bound::of(&m.info, &program),
            program,
            primitives: m.info.primitives,
        }
    }

    /// Marks what the members compute (the point's own cone with it: no union's distance is
    /// in there).
    fn cover_cones(&mut self, members: &[Lowered]) {
        for m in members {
            for id in self.cone(m) {
                self.covered[id.index()] = true;
            }
        }
    }
}
