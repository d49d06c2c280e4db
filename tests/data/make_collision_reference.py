#!/usr/bin/python3
"""Independent reference outcomes of Walton's collision operator (docs/validation-cases.md section C).

Written from the operator's definition in docs/theory.md section 2, in exact rational
arithmetic (fractions), separately from the C++ implementation.  Run it to regenerate
collision_reference.json; it first checks itself against the 6-digit values printed in
docs/validation-cases.md (C1, C2).
"""
import json
from fractions import Fraction as F
from math import sqrt

def dot(a, b): return sum(x * y for x, y in zip(a, b))
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def add(a, b): return [x + y for x, y in zip(a, b)]
def sub(a, b): return [x - y for x, y in zip(a, b)]
def mul(s, a): return [s * x for x in a]

def tangential(gt, kt, jn_abs, mu, beta0):
    """Returns (J_t, beta_used, sliding). |g_t| may be irrational; we use floats there."""
    gt2 = dot(gt, gt)
    if gt2 == 0:
        return [F(0)] * 3, beta0, False
    gt_abs = sqrt(float(gt2))
    jstick = (1 + beta0) * gt_abs / float(kt)
    if jstick <= float(mu * jn_abs):
        return mul(-(1 + beta0) / kt, gt), beta0, False
    jt = float(mu * jn_abs)
    return [-jt / gt_abs * float(x) for x in gt], -1 + jt * float(kt) / gt_abs, True

def wall(e, mu, beta0, v, w, n, m=F(1), R=F(1, 2), q=F(2, 5)):
    I = q * m * R * R
    g = sub(v, mul(R, cross(w, n)))
    gn = dot(g, n)
    gt = sub(g, mul(gn, n))
    jn = -m * (1 + e) * gn
    kt = 1 / m + R * R / I
    Jt, beta, slide = tangential(gt, kt, abs(jn), mu, beta0)
    J = [float(jn * ni) + float(t) for ni, t in zip(n, Jt)]
    v2 = [float(x) + j / float(m) for x, j in zip(v, J)]
    w2 = [float(x) + float(R / I) * c for x, c in zip(w, cross(J, [float(x) for x in n]))]
    return v2, w2, beta, slide

def pair(e, mu, beta0, r1, r2, v1, v2, w1, w2, m=F(1), R=F(1, 2), q=F(2, 5)):
    I = q * m * R * R
    d = sub(r1, r2)
    dn = sqrt(float(dot(d, d)))
    n = [F(x) / F(dn) for x in d] if dn == 1 else [float(x) / dn for x in d]
    g = sub(sub(v1, v2), cross(mul(R, add(w1, w2)), n))
    gn = dot(g, n)
    gt = sub(g, mul(gn, n))
    inv = 2 / m
    jn = -(1 + e) * gn / inv
    kt = inv + 2 * R * R / I
    Jt, beta, slide = tangential(gt, kt, abs(jn), mu, beta0)
    J = [float(jn * ni) + float(t) for ni, t in zip(n, Jt)]
    nf = [float(x) for x in n]
    torque = cross(J, nf)
    v1n = [float(x) + j / float(m) for x, j in zip(v1, J)]
    v2n = [float(x) - j / float(m) for x, j in zip(v2, J)]
    w1n = [float(x) + float(R / I) * t for x, t in zip(w1, torque)]
    w2n = [float(x) + float(R / I) * t for x, t in zip(w2, torque)]
    return v1n, v2n, w1n, w2n, beta, slide

cases = []
# C1 sphere-wall, n = +z, v = (1, 0, -1), omega = 0.
c1_printed = [  # e, mu, beta0 -> v_x', a omega_y', KE after (docs/validation-cases.md C1)
    (F(9, 10), F(1, 2), F(35, 100), 0.614286, 0.964286, 0.779643),
    (F(9, 10), F(1, 5), F(35, 100), 0.620000, 0.950000, 0.777700),
    (F(9, 10), F(1, 10), F(35, 100), 0.810000, 0.475000, 0.778175),
]
for e, mu, b0, vx, awy, ke in c1_printed:
    v2, w2, beta, slide = wall(e, mu, b0, [F(1), F(0), F(-1)], [F(0)] * 3, [F(0), F(0), F(1)])
    ke_after = 0.5 * sum(x * x for x in v2) + 0.5 * 0.4 * (0.5 * w2[1]) ** 2
    assert abs(v2[0] - vx) < 1e-6 and abs(0.5 * w2[1] - awy) < 1e-6 and abs(ke_after - ke) < 1e-6, (e, mu)
    assert abs(v2[2] - float(e)) < 1e-12
    cases.append({"kind": "wall", "e": float(e), "mu": float(mu), "beta0": float(b0),
                  "normal": [0, 0, 1], "v": [1, 0, -1], "w": [0, 0, 0],
                  "v_after": v2, "w_after": w2, "beta_used": float(beta), "sliding": slide})
# C2 sphere-sphere.
c2_printed = [  # e, mu, beta0, v1'y, omega1'z, omega2'z (docs/validation-cases.md C2)
    (F(9, 10), F(1, 2), F(35, 100), 0.210714, 0.553571, -1.446429),
    (F(9, 10), F(1, 20), F(35, 100), 0.405, 1.525, -0.475),
    (F(1), F(10), F(1), 0.071429, -0.142857, -2.142857),
    (F(1), F(0), F(35, 100), 0.5, 2.0, 0.0),
]
for e, mu, b0, v1y, w1z, w2z in c2_printed:
    r1, r2 = [F(0)] * 3, [F(1), F(0), F(0)]
    v1, v2 = [F(1), F(1, 2), F(0)], [F(-1), F(0), F(0)]
    w1, w2 = [F(0), F(0), F(2)], [F(0)] * 3
    a, b, c, d, beta, slide = pair(e, mu, b0, r1, r2, v1, v2, w1, w2)
    assert abs(a[1] - v1y) < 1e-6 and abs(c[2] - w1z) < 1e-6 and abs(d[2] - w2z) < 1e-6, (e, mu)
    cases.append({"kind": "pair", "e": float(e), "mu": float(mu), "beta0": float(b0),
                  "r1": [0, 0, 0], "r2": [1, 0, 0], "v1": [1, 0.5, 0], "v2": [-1, 0, 0],
                  "w1": [0, 0, 2], "w2": [0, 0, 0],
                  "v1_after": a, "v2_after": b, "w1_after": c, "w2_after": d,
                  "beta_used": float(beta), "sliding": slide})
# An oblique, fully 3-D pair case (not in docs/validation-cases.md), to exercise all components.
r1, r2 = [F(0)] * 3, [F(3, 5), F(0), F(4, 5)]
v1, v2 = [F(1, 3), F(-1, 4), F(1, 2)], [F(-1, 2), F(1, 5), F(-1, 3)]
w1, w2 = [F(1, 2), F(-1), F(1, 4)], [F(-1, 3), F(1, 2), F(2)]
for e, mu, b0 in [(F(97, 100), F(15, 100), F(35, 100)), (F(97, 100), F(3), F(35, 100)), (F(7, 10), F(1, 100), F(-1, 2))]:
    a, b, c, d, beta, slide = pair(e, mu, b0, r1, r2, v1, v2, w1, w2)
    cases.append({"kind": "pair", "e": float(e), "mu": float(mu), "beta0": float(b0),
                  "r1": [0, 0, 0], "r2": [0.6, 0, 0.8], "v1": [float(x) for x in v1],
                  "v2": [float(x) for x in v2], "w1": [float(x) for x in w1], "w2": [float(x) for x in w2],
                  "v1_after": a, "v2_after": b, "w1_after": c, "w2_after": d,
                  "beta_used": float(beta), "sliding": slide})

with open("collision_reference.json", "w") as f:
    json.dump({"source": "tests/data/make_collision_reference.py (independent of src/); "
               "docs/validation-cases.md section C for the first 7 cases",
               "conventions": "m = 1, radius 0.5, I = 0.4 m R^2; normal from j to i (pair), "
               "from wall to sphere (wall)", "cases": cases}, f, indent=1)
print(f"wrote {len(cases)} cases")
