#!/usr/bin/python3
"""Reference values for the continuum's exact Riemann solver and the detachment angle, computed
independently of granshock's C++ (scipy's Brent root finder instead of its Newton iteration):

- Sod's shock tube (left rho, u, p = 1, 0, 1; right 0.125, 0, 0.1) for gamma = 1.4 and 5/3: the
  star pressure and velocity, the roots of Toro's pressure function f_L(p) + f_R(p) + (u_R - u_L)
  (E. F. Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics, 3rd ed., Springer 2009,
  ch. 4; gamma = 1.4 gives Toro's tabulated 0.30313 and 0.92745), and the left star density
  rho_L (p*/p_L)^(1/gamma) behind the rarefaction.
- The detachment angle of an oblique shock: the largest deflection theta over the shock angle beta
  of tan(theta) = 2 cot(beta) (M^2 sin^2 beta - 1) / (M^2 (gamma + cos 2 beta) + 2) (NACA 1135),
  maximised by scipy's bounded scalar minimiser.

Run it to regenerate riemann_reference.json.
"""
import json
import math
import os

from scipy.optimize import brentq, minimize_scalar


def star(g, rl=1.0, ul=0.0, pl=1.0, rr=0.125, ur=0.0, pr=0.1):
    def f(p, rho, pk):
        if p > pk:
            a, b = 2 / ((g + 1) * rho), (g - 1) / (g + 1) * pk
            return (p - pk) * math.sqrt(a / (p + b))
        c = math.sqrt(g * pk / rho)
        return 2 * c / (g - 1) * ((p / pk) ** ((g - 1) / (2 * g)) - 1)
    p = brentq(lambda q: f(q, rl, pl) + f(q, rr, pr) + (ur - ul), 1e-9, 10, xtol=1e-15, rtol=1e-15)
    u = 0.5 * (ul + ur) + 0.5 * (f(p, rr, pr) - f(p, rl, pl))
    return {"gamma": g, "p_star": p, "u_star": u, "rho_star_left": rl * (p / pl) ** (1 / g)}


def detachment_deg(mach, g):
    def theta(b):
        return math.atan(2 / math.tan(b) * (mach ** 2 * math.sin(b) ** 2 - 1) /
                         (mach ** 2 * (g + math.cos(2 * b)) + 2))
    lo = math.asin(1 / mach)
    r = minimize_scalar(lambda b: -theta(b), bounds=(lo, math.pi / 2), method="bounded",
                        options={"xatol": 1e-13})
    return math.degrees(theta(r.x))


out = {"sod": [star(1.4), star(5 / 3)],
       "detachment": [{"mach": m, "gamma": 5 / 3, "theta_deg": detachment_deg(m, 5 / 3)} for m in (3.0, 8.0)]}
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "riemann_reference.json")
json.dump(out, open(path, "w"), indent=1)
print(json.dumps(out, indent=1))
