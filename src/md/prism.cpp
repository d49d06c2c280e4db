// SPDX-License-Identifier: MIT
#include "md/prism.hpp"

#include <limits>

namespace granshock::md {

namespace {

double horner(const double* c, int deg, double t) {
  double p = c[deg];
  for (int k = deg - 1; k >= 0; --k) p = p * t + c[k];
  return p;
}

// Bisection for a sign change of f on [a, b] (f(a), f(b) of opposite sign or zero at b).
template <class F>
double bisect(F f, double a, double b) {
  double fa = f(a);
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    const double fm = f(m);
    if ((fm > 0) == (fa > 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return b;  // the side where the sign has changed: f(b) <= 0 for a downward crossing
}

// Real roots in (0, T) of the polynomial of degree `deg` <= 4 (coefficients c), sorted, found by
// recursion on the derivative: between consecutive critical points the polynomial is monotone.
// Fixed-size storage (at most deg - 1 critical points): this runs for every prediction near the
// wedge's edges, where heap vectors cost as much as the arithmetic.
int roots_in(const double* c, int deg, double T, double* out) {
  while (deg > 0 && c[deg] == 0.0) --deg;
  if (deg <= 0) return 0;
  if (deg == 1) {
    const double t = -c[0] / c[1];
    if (t > 0 && t < T) {
      out[0] = t;
      return 1;
    }
    return 0;
  }
  double d[4];
  for (int k = 1; k <= deg; ++k) d[k - 1] = k * c[k];
  double pts[6];
  pts[0] = 0.0;
  const int ncrit = roots_in(d, deg - 1, T, pts + 1);
  pts[ncrit + 1] = T;
  auto f = [&](double t) { return horner(c, deg, t); };
  int n = 0;
  for (int k = 0; k <= ncrit; ++k) {
    const double a = pts[k], b = pts[k + 1];
    const double fa = f(a), fb = f(b);
    if (fa == 0.0 && a > 0)
      out[n++] = a;
    else if ((fa < 0) != (fb < 0) && fb != 0.0)
      out[n++] = bisect(f, a, b);
  }
  return n;
}

}  // namespace

double first_downward_root(const std::array<double, 5>& c_in) {
  std::array<double, 5> c = c_in;
  int deg = 4;
  while (deg > 0 && c[deg] == 0.0) --deg;
  if (deg <= 2) return downward_root(c[0], c[1], 2.0 * c[2]);
  if (c[0] <= 0.0 && c[1] < 0.0) return 0.0;
  // separating from a (round-off) overlap at an edge: as downward_root, the next contact is when
  // p comes back to where it is now (p(0) taken as 0), else a slow grain sinks in unseen
  if (c[0] < 0.0) c[0] = 0.0;
  // Cauchy bound: every real root lies below 1 + max |c_k / c_deg|.
  double bound = 0;
  for (int k = 0; k < deg; ++k) bound = std::max(bound, std::abs(c[k] / c[deg]));
  const double T = 1.0 + bound;
  // Monotone pieces of p: split [0, T] at the roots of p'.
  double d[4];
  for (int k = 1; k <= deg; ++k) d[k - 1] = k * c[k];
  double pts[6];
  pts[0] = 0.0;
  const int ncrit = roots_in(d, deg - 1, T, pts + 1);
  pts[ncrit + 1] = T;
  auto p = [&](double t) { return horner(c.data(), deg, t); };
  for (int k = 0; k <= ncrit; ++k) {
    const double a = pts[k], b = pts[k + 1];
    if (p(a) > 0.0 && p(b) <= 0.0) return bisect(p, a, b);
  }
  return kNever;
}

double Prism2D::signed_distance(double x, double y) const {
  double best = std::numeric_limits<double>::infinity();
  bool inside = true;
  const std::size_t n = vertices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 P = vertices[k], Q = vertices[(k + 1) % n];
    const double ex = Q.x - P.x, ey = Q.y - P.y, len2 = ex * ex + ey * ey;
    const double lam = std::clamp(((x - P.x) * ex + (y - P.y) * ey) / len2, 0.0, 1.0);
    const double dx = x - (P.x + lam * ex), dy = y - (P.y + lam * ey);
    best = std::min(best, std::sqrt(dx * dx + dy * dy));
    if (ex * (y - P.y) - ey * (x - P.x) < 0) inside = false;  // right of a CCW edge: outside
  }
  return inside ? -best : best;
}

double Prism2D::gap(const Vec3& r, double R, double /*t*/) const {
  return signed_distance(r.x, r.y) - R;
}

Vec3 Prism2D::contact_normal(const Vec3& r) const {
  double best = std::numeric_limits<double>::infinity();
  Vec3 n{};
  const std::size_t m = vertices.size();
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 P = vertices[k], Q = vertices[(k + 1) % m];
    const double ex = Q.x - P.x, ey = Q.y - P.y, len2 = ex * ex + ey * ey;
    const double lam = std::clamp(((r.x - P.x) * ex + (r.y - P.y) * ey) / len2, 0.0, 1.0);
    const double dx = r.x - (P.x + lam * ex), dy = r.y - (P.y + lam * ey);
    const double d = std::sqrt(dx * dx + dy * dy);
    if (d < best) {
      best = d;
      if (lam > 0.0 && lam < 1.0) {  // on the face: its outward normal, exactly
        const double len = std::sqrt(len2);
        n = {ey / len, -ex / len, 0.0};
      } else {
        n = {dx / d, dy / d, 0.0};
      }
    }
  }
  return n;
}

double Prism2D::time_to_contact(const Vec3& r, const Vec3& v, const Vec3& g, double R, double /*t*/,
                                double horizon) const {
  double best = kNever;
  const std::size_t m = vertices.size();
  // the farthest the centre can get from where it is within the horizon, in the plane:
  // |v| h + |g| h^2 / 2 (triangle inequality); infinite without a horizon
  const double reach = horizon < kNever
                           ? R + std::sqrt(v.x * v.x + v.y * v.y) * horizon +
                                 0.5 * std::sqrt(g.x * g.x + g.y * g.y) * horizon * horizon
                           : kNever;
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 P = vertices[k], Q = vertices[(k + 1) % m];
    const double ex = Q.x - P.x, ey = Q.y - P.y, len = std::hypot(ex, ey);
    const double nx = ey / len, ny = -ex / len;
    // Face: n.(p(t) - P) - R, quadratic in t; valid if the contact point lies on the segment.
    // A centre on the outer side of the face's line within R, beside the segment, overlaps the
    // face: by round-off, resolved at once, or leaving it slowly, to come back (downward_root).
    // Anywhere else (on the inner side, outside the polygon, e.g. beside the other face; or
    // within R of the line beyond the segment's ends, where the edge is what it touches) only a
    // genuine later crossing of the line at R counts: it can still fly round the apex and land
    // on this face.
    const double sd = nx * (r.x - P.x) + ny * (r.y - P.y);
    // the convex polygon lies on the inner side of every face's line: a centre farther than the
    // reach outside one line is farther than that from the whole polygon, so no contact within
    // the horizon (only a later one, which the caller does not need)
    if (sd > reach) return kNever;
    const double lam0 = ((r.x - P.x) * ex + (r.y - P.y) * ey) / (len * len);
    const double b = nx * v.x + ny * v.y, a = nx * g.x + ny * g.y;
    const bool beside_face = sd > 0.0 && lam0 >= 0.0 && lam0 <= 1.0;
    const double tf = beside_face ? downward_root(sd - R, b, a) : downward_crossing(sd - R, b, a);
    if (tf < best) {
      const double px = r.x + v.x * tf + 0.5 * g.x * tf * tf,
                   py = r.y + v.y * tf + 0.5 * g.y * tf * tf;
      const double lam = ((px - P.x) * ex + (py - P.y) * ey) / (len * len);
      if (lam >= 0.0 && lam <= 1.0) best = tf;
    }
    // Edge of the prism (vertex P in the plane): |d0 + u t + a t^2|^2 - R^2, a quartic.
    const double cx = r.x - P.x, cy = r.y - P.y;
    if (reach < kNever && cx * cx + cy * cy > reach * reach) continue;  // out of reach
    const double ax = 0.5 * g.x, ay = 0.5 * g.y;
    const std::array<double, 5> c{cx * cx + cy * cy - R * R, 2.0 * (cx * v.x + cy * v.y),
                                  v.x * v.x + v.y * v.y + 2.0 * (cx * ax + cy * ay),
                                  2.0 * (v.x * ax + v.y * ay), ax * ax + ay * ay};
    if (c[0] > 0.0 && c[1] >= 0.0 && c[2] >= 0.0 && c[3] >= 0.0) continue;  // only receding
    best = std::min(best, first_downward_root(c));
  }
  return best;
}

std::pair<Vec2, Vec2> Prism2D::bounds() const {
  Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
  for (const auto& p : vertices) {
    lo.x = std::min(lo.x, p.x);
    lo.y = std::min(lo.y, p.y);
    hi.x = std::max(hi.x, p.x);
    hi.y = std::max(hi.y, p.y);
  }
  return {lo, hi};
}

Prism2D make_wedge(Vec2 tip, double height, double half_angle, const grains::ContactLaw& law,
                   std::string name) {
  const double w = height * std::tan(half_angle);
  Prism2D p;
  p.name = std::move(name);
  p.vertices = {tip, {tip.x - w, tip.y - height}, {tip.x + w, tip.y - height}};
  p.law = law;
  return p;
}

}  // namespace granshock::md
