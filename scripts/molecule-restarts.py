#!/usr/bin/env python3
"""How much of a smooth-union chain's fold a certified restart could skip (a probe, in f64).

The chain `r = smin(r, d_i)` (quadratic smooth minimum of radius k, in source order) restarts
exactly at atom s where d_s <= r_{s-1} - k: then h = 0 and r_s = d_s, whatever came before.
A fold that knew such an s could start there. This probe samples points along rays of a
molecule written by `scripts/molecule` and counts, per point:

- the atoms the exact fold must evaluate ("active": d_i < r_{i-1} + k), which is what
  pruning by bounds can at best get down to;
- the active atoms after the last restart of the fold itself;
- an oracle that certifies a restart from what an evaluator could know: the exact values of
  the W atoms before s, and for all earlier atoms only their boxes' lower bounds L_i (a
  chain of values of at least m is at least m - k, and smin is monotone in both arguments,
  so r_{s-1} >= fold(min L - k, d_{s-W}, ..., d_{s-1})); it counts the window, s, and the
  active atoms after s. It is an oracle: it finds the latest certifiable s for free;
- and two folds that count what they cost (atom evaluations and bound tests, as
  `--stats` counts) over a tree of the atoms' boxes in source order with leaves of 4, as
  the mirror's: the fold the mirror runs (a node skipped where its bound is k above the
  running value), and a search for the restart: atoms in order of distance (best first over
  the tree), each atom nearer than all before it in source order read as a record; at each
  record, a restart is tried at the previous record and the W atoms after it (the atoms
  before the previous record all lie at least this record's distance away), latest first,
  and from a certified one the mirror's fold runs on; with none, the fold from the start.

  scripts/molecule 1000 3 > /tmp/molecule.sdf && scripts/molecule-restarts.py /tmp/molecule.sdf

Its points are not a render's: built in the mirror (branch `molecule-restarts`), the search
gained nothing over a render (docs/BENCHMARKS.md, "Big scenes").
"""
import heapq
import math
import random
import re
import sys

K = 0.3
WINDOWS = (1, 2, 4, 8)


def smin(a, b):
    h = max(K - abs(a - b), 0.0) / K
    return min(a, b) - h * h * K / 4


def norm(v):
    length = math.sqrt(sum(c * c for c in v))
    return [c / length for c in v]


class Tree:
    """Boxes of the atoms in source order, leaves of at most 4; costs counted per point."""

    def __init__(self, atoms):
        self.nodes = []  # (lo, hi, first, length, children)
        self.build(atoms, 0, len(atoms))
        self.cost = 0

    def build(self, atoms, first, length):
        lo = [min(atoms[i][1 + j] - atoms[i][0] for i in range(first, first + length)) for j in range(3)]
        hi = [max(atoms[i][1 + j] + atoms[i][0] for i in range(first, first + length)) for j in range(3)]
        index = len(self.nodes)
        self.nodes.append([lo, hi, first, length, None])
        if length > 4:
            half = length // 2
            a = self.build(atoms, first, half)
            b = self.build(atoms, first + half, length - half)
            self.nodes[index][4] = (a, b)
        return index

    def lower(self, node, p):
        self.cost += 1
        lo, hi = self.nodes[node][0], self.nodes[node][1]
        beyond = [max(lo[j] - p[j], p[j] - hi[j]) for j in range(3)]
        outside = math.sqrt(sum(max(c, 0.0) ** 2 for c in beyond))
        return outside if outside > 0 else max(beyond)

    def fold(self, p, values, start=None):
        """The mirror's fold, from atom `start`'s value if given."""
        acc = None if start is None else values[start]
        begin = 0 if start is None else start + 1
        stack = [0]
        while stack:
            node = stack.pop()
            _, _, first, length, children = self.nodes[node]
            if first + length <= begin:
                continue
            if acc is not None and self.lower(node, p) - acc >= K:
                continue
            if children is None:
                for i in range(max(first, begin), first + length):
                    self.cost += 1
                    acc = values[i] if acc is None else smin(acc, values[i])
            else:
                stack += [children[1], children[0]]
        return acc

    def records(self, p, values, window):
        """The fold from the latest restart the search of records certifies."""
        queue = [(self.lower(0, p), 0, 0)]  # (key, 0 for a node or 1 for an atom, index)
        known, record = set(), None

        def read(i):
            if i not in known:
                known.add(i)
                self.cost += 1

        while queue:
            key, is_atom, i = heapq.heappop(queue)
            if not is_atom:
                _, _, first, length, children = self.nodes[i]
                if children is None:
                    for j in range(first, first + length):
                        read(j)
                        heapq.heappush(queue, (values[j], 1, j))
                else:
                    for c in children:
                        heapq.heappush(queue, (self.lower(c, p), 0, c))
                continue
            if record is not None and i >= record:
                continue
            if record is not None:
                # Every atom before `record` is at least `key` away.
                for s in range(min(record + window, len(values) - 1), record - 1, -1):
                    r = key - K
                    for j in range(record, s):
                        read(j)
                        r = smin(r, values[j])
                    read(s)
                    if r >= values[s] + K * 1.0001:
                        return self.fold(p, values, s), True
            record = i
            if record == 0:
                break
        return self.fold(p, values), False


def read(path):
    text = open(path).read()
    number = r"(-?[\d.]+)"
    atoms = [
        tuple(map(float, m))
        for m in re.findall(
            rf"sphere\({number}\).*?translate\(vec3\({number}, {number}, {number}\)\)", text
        )
    ]
    cam = re.search(rf"camera\(vec3\({number}, {number}, {number}\), vec3\({number}, {number}, {number}\)", text)
    values = list(map(float, cam.groups()))
    return atoms, values[:3], values[3:]


def main():
    atoms, eye, look_at = read(sys.argv[1])
    forward = norm([look_at[i] - eye[i] for i in range(3)])
    right = norm([forward[2], 0.0, -forward[0]])
    up = [
        right[1] * forward[2] - right[2] * forward[1],
        right[2] * forward[0] - right[0] * forward[2],
        right[0] * forward[1] - right[1] * forward[0],
    ]

    def at(p):
        values, bounds = [], []
        for r, x, y, z in atoms:
            q = [p[0] - x, p[1] - y, p[2] - z]
            values.append(math.sqrt(sum(c * c for c in q)) - r)
            beyond = [abs(c) - r for c in q]
            outside = math.sqrt(sum(max(c, 0.0) ** 2 for c in beyond))
            bounds.append(outside if outside > 0 else max(beyond))
        return values, bounds

    def oracle(values, bounds, window):
        n = len(values)
        prefix_min = [math.inf] * (n + 1)
        for i in range(n):
            prefix_min[i + 1] = min(prefix_min[i], bounds[i])
        start = 0
        for s in range(n - 1, 0, -1):
            a = max(0, s - window)
            r = prefix_min[a] - K if a > 0 else None
            for i in range(a, s):
                r = values[i] if r is None else smin(r, values[i])
            if r >= values[s] + K * 1.0001:
                start = s
                break
        r, count = values[start], 1 + min(window, start)
        for d in values[start + 1:]:
            count += d < r + K
            r = smin(r, d)
        return count

    tree = Tree(atoms)
    costs = {"mirror": 0, "records": 0}
    restarts = 0
    random.seed(1)
    points = active = after_restart = 0
    with_window = {w: 0 for w in WINDOWS}
    for _ in range(60):
        u, v = random.uniform(-0.5, 0.5), random.uniform(-0.4, 0.4)
        d = norm([forward[i] + u * right[i] + v * up[i] for i in range(3)])
        t = 0.0
        for _ in range(100):
            p = [eye[i] + t * d[i] for i in range(3)]
            values, bounds = at(p)
            r, flags, last = values[0], [True], 0
            for i, x in enumerate(values[1:], 1):
                flags.append(x < r + K)
                if x <= r - K:
                    last = i
                r = smin(r, x)
            points += 1
            active += sum(flags)
            after_restart += sum(flags[last:])
            for w in WINDOWS:
                with_window[w] += oracle(values, bounds, w)
            tree.cost = 0
            folded = tree.fold(p, values)
            costs["mirror"] += tree.cost
            tree.cost = 0
            restarted, found = tree.records(p, values, 4)
            costs["records"] += tree.cost
            restarts += found
            assert abs(folded - restarted) <= 1e-12 * (1 + abs(folded)), (folded, restarted)
            if r < 0.001 or t > 200:
                break
            t += r
    print(f"{len(atoms)} atoms, {points} points along 60 rays; atoms a point:")
    print(f"  active in the fold: {active / points:.1f}")
    print(f"  active after the fold's last restart: {after_restart / points:.1f}")
    for w in WINDOWS:
        print(f"  oracle restart, {w} exact before it and boxes before those: {with_window[w] / points:.1f}")
    print("atom evaluations and bound tests a point:")
    print(f"  the mirror's fold: {costs['mirror'] / points:.1f}")
    print(f"  the search of records (window of 4), then the fold: {costs['records'] / points:.1f}"
          f" (a restart found at {restarts} of the {points} points)")


if __name__ == "__main__":
    main()
