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
  active atoms after s. It is an oracle: it finds the latest certifiable s for free.

  scripts/molecule 1000 3 > /tmp/molecule.sdf && scripts/molecule-restarts.py /tmp/molecule.sdf
"""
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

    random.seed(1)
    points = active = after_restart = 0
    with_window = {w: 0 for w in WINDOWS}
    for _ in range(60):
        u, v = random.uniform(-0.5, 0.5), random.uniform(-0.4, 0.4)
        d = norm([forward[i] + u * right[i] + v * up[i] for i in range(3)])
        t = 0.0
        for _ in range(100):
            values, bounds = at([eye[i] + t * d[i] for i in range(3)])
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
            if r < 0.001 or t > 200:
                break
            t += r
    print(f"{len(atoms)} atoms, {points} points along 60 rays; atoms a point:")
    print(f"  active in the fold: {active / points:.1f}")
    print(f"  active after the fold's last restart: {after_restart / points:.1f}")
    for w in WINDOWS:
        print(f"  oracle restart, {w} exact before it and boxes before those: {with_window[w] / points:.1f}")


if __name__ == "__main__":
    main()
