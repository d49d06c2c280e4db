// SPDX-License-Identifier: MIT
/// @file Joint Gaussian fits of overlapping spots (see gaussian_fit.hpp).
#include "track/gaussian_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace granshock::track {

namespace {

struct Spot {
  double A, x, y, s;
};

// Levenberg-Marquardt fit of sum_k A_k exp(-r_k^2 / 2 s_k^2) + B to the window `data` of ww x wh
// pixels (the other groups' spots already subtracted), positions in window pixels; parameters in
// the order A, x, y, s of each spot, then B. Returns false when the normal equations are singular
// (the caller keeps the previous fit). For one spot this is the plain five-parameter fit.
// exp(-(x - x0)^2 / 2 s^2) for x = 0 .. n-1 into t: a spot's Gaussian is the product of its
// column and row factors, so a window of ww x wh pixels costs ww + wh exponentials, not ww wh
void gaussian_factors(double x0, double s, int n, double* t) {
  const double inv = 1.0 / (2 * s * s);
  for (int x = 0; x < n; ++x) {
    const double d = x - x0;
    t[x] = std::exp(-d * d * inv);
  }
}

// The factors of every spot of `q`: ex[k ww + x], ey[k wh + y].
void spot_factors(const std::vector<Spot>& q, int ww, int wh, std::vector<double>& ex,
                  std::vector<double>& ey) {
  ex.resize(q.size() * static_cast<std::size_t>(ww));
  ey.resize(q.size() * static_cast<std::size_t>(wh));
  for (std::size_t k = 0; k < q.size(); ++k) {
    gaussian_factors(q[k].x, q[k].s, ww, ex.data() + k * ww);
    gaussian_factors(q[k].y, q[k].s, wh, ey.data() + k * wh);
  }
}

// The Gauss-Newton normal equations of fit_spots: H (lower triangle) = sum J J^T and g = sum J r
// over the window, J the model's derivatives by A, x, y, s of each spot and by B, r the residual.
void normal_equations(const std::vector<float>& data, int ww, int wh, const std::vector<Spot>& sp,
                      double B, const std::vector<double>& ex, const std::vector<double>& ey,
                      std::vector<double>& H, std::vector<double>& g) {
  const int K = static_cast<int>(sp.size()), P = 4 * K + 1;
  constexpr int kP = 4 * kMaxGroup + 1;
  // sums on the stack: no aliasing with the factors for the compiler to fear
  double J[kP], as2[kMaxGroup], as3[kMaxGroup], gl[kP] = {}, Hl[kP * kP] = {};
  for (int k = 0; k < K; ++k)  // A / s^2 and A / s^3 of each spot
    as2[k] = sp[k].A / (sp[k].s * sp[k].s), as3[k] = as2[k] / sp[k].s;
  for (int y = 0; y < wh; ++y)
    for (int x = 0; x < ww; ++x) {
      double m = B;
      for (int k = 0; k < K; ++k) {
        const Spot& s = sp[k];
        const double dx = x - s.x, dy = y - s.y, r2 = dx * dx + dy * dy;
        const double e =
            ex[static_cast<std::size_t>(k) * ww + x] * ey[static_cast<std::size_t>(k) * wh + y];
        m += s.A * e;
        J[4 * k] = e;
        J[4 * k + 1] = as2[k] * e * dx;
        J[4 * k + 2] = as2[k] * e * dy;
        J[4 * k + 3] = as3[k] * e * r2;
      }
      J[P - 1] = 1.0;
      const double res = data[static_cast<std::size_t>(y) * ww + x] - m;
      for (int a = 0; a < P; ++a) {
        gl[a] += J[a] * res;
        for (int b = 0; b <= a; ++b) Hl[a * P + b] += J[a] * J[b];
      }
    }
  for (int a = 0; a < P; ++a) {
    g[a] = gl[a];
    for (int b = 0; b <= a; ++b) H[static_cast<std::size_t>(a) * P + b] = Hl[a * P + b];
  }
}

// normal_equations for one spot, its 15 sums and 5 gradient terms in named scalars (the compiler
// keeps them in registers; the array form spilled them to the stack at every pixel).
void normal_equations_one(const std::vector<float>& data, int ww, int wh, const Spot& s, double B,
                          const double* ex, const double* ey, std::vector<double>& H,
                          std::vector<double>& g) {
  const double as2 = s.A / (s.s * s.s), as3 = as2 / s.s;
  double h00 = 0, h10 = 0, h11 = 0, h20 = 0, h21 = 0, h22 = 0, h30 = 0, h31 = 0, h32 = 0, h33 = 0;
  double h40 = 0, h41 = 0, h42 = 0, h43 = 0, h44 = 0, g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0;
  for (int y = 0; y < wh; ++y) {
    const double dy = y - s.y, ry = ey[y];
    for (int x = 0; x < ww; ++x) {
      const double dx = x - s.x, e = ex[x] * ry;
      const double j0 = e, j1 = as2 * e * dx, j2 = as2 * e * dy, j3 = as3 * e * (dx * dx + dy * dy);
      const double res = data[static_cast<std::size_t>(y) * ww + x] - (B + s.A * e);
      h00 += j0 * j0, h10 += j1 * j0, h11 += j1 * j1, h20 += j2 * j0, h21 += j2 * j1;
      h22 += j2 * j2, h30 += j3 * j0, h31 += j3 * j1, h32 += j3 * j2, h33 += j3 * j3;
      h40 += j0, h41 += j1, h42 += j2, h43 += j3, h44 += 1.0;  // J_B = 1
      g0 += j0 * res, g1 += j1 * res, g2 += j2 * res, g3 += j3 * res, g4 += res;
    }
  }
  const double lower[5][5] = {
      {h00}, {h10, h11}, {h20, h21, h22}, {h30, h31, h32, h33}, {h40, h41, h42, h43, h44}};
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b <= a; ++b) H[static_cast<std::size_t>(a) * 5 + b] = lower[a][b];
  g[0] = g0, g[1] = g1, g[2] = g2, g[3] = g3, g[4] = g4;
}

bool fit_spots(const std::vector<float>& data, int ww, int wh, std::vector<Spot>& sp, double& B) {
  const int K = static_cast<int>(sp.size()), P = 4 * K + 1;
  if (K < 1 || K > kMaxGroup) return false;  // fitting_units splits bigger groups
  std::vector<double> ex, ey;
  auto chi2 = [&](const std::vector<Spot>& q, double b) {
    spot_factors(q, ww, wh, ex, ey);
    double c = 0;
    for (int y = 0; y < wh; ++y)
      for (int x = 0; x < ww; ++x) {
        double m = b;
        for (int k = 0; k < K; ++k)
          m += q[k].A * (ex[static_cast<std::size_t>(k) * ww + x] *
                         ey[static_cast<std::size_t>(k) * wh + y]);
        const double d = data[static_cast<std::size_t>(y) * ww + x] - m;
        c += d * d;
      }
    return c;
  };
  std::vector<double> H(static_cast<std::size_t>(P) * P), g(P), d(P);
  std::vector<double> M(static_cast<std::size_t>(P) * (P + 1));
  std::vector<Spot> q(sp.size());
  double lambda = 1e-3;
  double c0 = chi2(sp, B);
  for (int it = 0; it < 30; ++it) {
    spot_factors(sp, ww, wh, ex, ey);
    if (K == 1)  // the common case
      normal_equations_one(data, ww, wh, sp[0], B, ex.data(), ey.data(), H, g);
    else
      normal_equations(data, ww, wh, sp, B, ex, ey, H, g);
    for (int a = 0; a < P; ++a)
      for (int b = a + 1; b < P; ++b)
        H[static_cast<std::size_t>(a) * P + b] = H[static_cast<std::size_t>(b) * P + a];
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      // solve (H + lambda diag H) d = g by Gaussian elimination with partial pivoting
      const int C = P + 1;
      for (int a = 0; a < P; ++a) {
        for (int b = 0; b < P; ++b)
          M[static_cast<std::size_t>(a) * C + b] =
              H[static_cast<std::size_t>(a) * P + b] +
              (a == b ? lambda * H[static_cast<std::size_t>(a) * P + a] + 1e-12 : 0.0);
        M[static_cast<std::size_t>(a) * C + P] = g[a];
      }
      auto at = [&](int r, int c) -> double& { return M[static_cast<std::size_t>(r) * C + c]; };
      for (int c = 0; c < P; ++c) {
        int piv = c;
        for (int r = c + 1; r < P; ++r)
          if (std::abs(at(r, c)) > std::abs(at(piv, c))) piv = r;
        if (std::abs(at(piv, c)) < 1e-300) return false;
        if (piv != c)
          for (int k = 0; k < C; ++k) std::swap(at(c, k), at(piv, k));
        for (int r = c + 1; r < P; ++r) {
          const double f = at(r, c) / at(c, c);
          for (int k = c; k < C; ++k) at(r, k) -= f * at(c, k);
        }
      }
      for (int r = P - 1; r >= 0; --r) {
        double s = at(r, P);
        for (int k = r + 1; k < P; ++k) s -= at(r, k) * d[k];
        d[r] = s / at(r, r);
      }
      bool valid = true;
      double step = 0;
      for (int k = 0; k < K; ++k) {
        q[k] = {sp[k].A + d[4 * k], sp[k].x + d[4 * k + 1], sp[k].y + d[4 * k + 2],
                sp[k].s + d[4 * k + 3]};
        valid = valid && q[k].s > 0.3 && q[k].A > 0;
        step = std::max(step, std::hypot(d[4 * k + 1], d[4 * k + 2]));
      }
      const double Bq = B + d[P - 1];
      const double c1 = valid ? chi2(q, Bq) : INFINITY;
      if (c1 < c0) {
        sp = q;
        B = Bq;
        improved = true;
        lambda = std::max(lambda * 0.3, 1e-7);
        const bool done = c0 - c1 < 1e-10 * c0 || step < 1e-5;
        c0 = c1;
        if (done) return true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) return true;  // at a minimum to numerical precision
  }
  return true;
}

// Groups of spots whose seeds are closer than `reach` (union-find); label[k] = smallest member.
std::vector<int> group_labels(const std::vector<Feature>& f, double reach, int cell, int gx, int gy,
                              const std::vector<std::vector<int>>& grid) {
  std::vector<int> parent(f.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (std::size_t k = 0; k < f.size(); ++k) {
    const int cx = std::clamp(static_cast<int>(f[k].x) / cell, 0, gx - 1),
              cy = std::clamp(static_cast<int>(f[k].y) / cell, 0, gy - 1);
    for (int by = std::max(0, cy - 1); by <= std::min(gy - 1, cy + 1); ++by)
      for (int bx = std::max(0, cx - 1); bx <= std::min(gx - 1, cx + 1); ++bx)
        for (int j : grid[static_cast<std::size_t>(by) * gx + bx])
          if (j > static_cast<int>(k) && std::hypot(f[j].x - f[k].x, f[j].y - f[k].y) < reach) {
            const int a = find(static_cast<int>(k)), b = find(j);
            parent[std::max(a, b)] = std::min(a, b);
          }
  }
  std::vector<int> label(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) label[k] = find(static_cast<int>(k));
  return label;
}

// The fitting units: groups of overlapping masks (members[root] by union-find root), or the
// single spots of an oversized group; in the order of their smallest member (the spots' order
// for singles).
std::vector<std::vector<int>> fitting_units(const std::vector<std::vector<int>>& members,
                                            GaussianFitStats& st) {
  std::vector<std::vector<int>> units;
  for (const auto& m : members) {
    if (m.empty()) continue;
    if (static_cast<int>(m.size()) > kMaxGroup) {
      st.oversized += static_cast<int>(m.size());
      for (int j : m) units.push_back({j});
    } else {
      units.push_back(m);
      if (m.size() > 1) {
        ++st.groups;
        st.spots_in_groups += static_cast<int>(m.size());
      }
    }
  }
  std::sort(units.begin(), units.end());
  return units;
}

}  // namespace

void refine_gaussian(const std::vector<float>& raw, int w, int h, int R, int diameter, double bg,
                     std::vector<Feature>& kept, GaussianFitStats* stats) {
  GaussianFitStats st;
  const int n = static_cast<int>(kept.size());
  std::vector<Spot> sp(n);
  std::vector<double> back(n, bg);
  for (int k = 0; k < n; ++k)
    sp[k] = {std::max(kept[k].signal, 1.0), kept[k].x, kept[k].y,
             std::max(kept[k].size / std::sqrt(2.0), 0.8)};
  // spots by a bucket grid of two mask diameters
  const int cell = 2 * diameter;
  const int gx = w / cell + 1, gy = h / cell + 1;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(gx) * gy);
  for (int k = 0; k < n; ++k)
    grid[static_cast<std::size_t>(std::clamp(static_cast<int>(kept[k].y) / cell, 0, gy - 1)) * gx +
         std::clamp(static_cast<int>(kept[k].x) / cell, 0, gx - 1)]
        .push_back(k);
  const std::vector<int> label = group_labels(kept, diameter, cell, gx, gy, grid);
  std::vector<std::vector<int>> members(n);
  for (int k = 0; k < n; ++k) members[label[k]].push_back(k);
  const std::vector<std::vector<int>> units = fitting_units(members, st);
  std::vector<float> win;
  std::vector<double> fx, fy;  // the column and row factors of a spot subtracted from the window
  std::vector<char> in_unit(n, 0);
  std::vector<Spot> fit;
  for (int sweep = 0; sweep < 2; ++sweep)
    for (const auto& u : units) {
      int x0 = w - 1, x1 = 0, y0 = h - 1, y1 = 0;
      double minx = INFINITY, maxx = -INFINITY, miny = INFINITY, maxy = -INFINITY;
      for (int k : u) {
        x0 = std::min(x0, std::max(0, static_cast<int>(std::lround(sp[k].x)) - R));
        x1 = std::max(x1, std::min(w - 1, static_cast<int>(std::lround(sp[k].x)) + R));
        y0 = std::min(y0, std::max(0, static_cast<int>(std::lround(sp[k].y)) - R));
        y1 = std::max(y1, std::min(h - 1, static_cast<int>(std::lround(sp[k].y)) + R));
        minx = std::min(minx, sp[k].x), maxx = std::max(maxx, sp[k].x);
        miny = std::min(miny, sp[k].y), maxy = std::max(maxy, sp[k].y);
        in_unit[k] = 1;
      }
      // a copy of the raw window (indexed from its corner) minus the other units' spots
      const int ww = x1 - x0 + 1, wh = y1 - y0 + 1;
      win.resize(static_cast<std::size_t>(ww) * wh);
      fx.resize(static_cast<std::size_t>(ww)), fy.resize(static_cast<std::size_t>(wh));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          win[static_cast<std::size_t>(y - y0) * ww + (x - x0)] =
              raw[static_cast<std::size_t>(y) * w + x];
      const int bx0 = std::clamp(static_cast<int>(minx) / cell, 0, gx - 1) - 1,
                bx1 = std::clamp(static_cast<int>(maxx) / cell, 0, gx - 1) + 1,
                by0 = std::clamp(static_cast<int>(miny) / cell, 0, gy - 1) - 1,
                by1 = std::clamp(static_cast<int>(maxy) / cell, 0, gy - 1) + 1;
      for (int by = std::max(0, by0); by <= std::min(gy - 1, by1); ++by)
        for (int bx = std::max(0, bx0); bx <= std::min(gx - 1, bx1); ++bx)
          for (int j : grid[static_cast<std::size_t>(by) * gx + bx]) {
            if (in_unit[j]) continue;
            const Spot& q = sp[j];
            const double reach = R + 4 * q.s;
            if (q.x - maxx > reach || minx - q.x > reach || q.y - maxy > reach ||
                miny - q.y > reach)
              continue;
            gaussian_factors(q.x - x0, q.s, ww, fx.data());
            gaussian_factors(q.y - y0, q.s, wh, fy.data());
            for (int y = y0; y <= y1; ++y)
              for (int x = x0; x <= x1; ++x)
                win[static_cast<std::size_t>(y - y0) * ww + (x - x0)] -=
                    static_cast<float>(q.A * (fx[x - x0] * fy[y - y0]));
          }
      fit.clear();
      double B = 0;
      for (int k : u) {
        fit.push_back({sp[k].A, sp[k].x - x0, sp[k].y - y0, sp[k].s});
        B += back[k] / static_cast<double>(u.size());
        in_unit[k] = 0;
      }
      bool take = fit_spots(win, ww, wh, fit, B);
      for (std::size_t m = 0; m < u.size() && take; ++m)
        take = std::hypot(fit[m].x + x0 - kept[u[m]].x, fit[m].y + y0 - kept[u[m]].y) < R;
      if (!take) {
        st.rejected += u.size() > 1 ? 1 : 0;
        continue;
      }
      for (std::size_t m = 0; m < u.size(); ++m) {
        sp[u[m]] = {fit[m].A, fit[m].x + x0, fit[m].y + y0, fit[m].s};
        back[u[m]] = B;
      }
    }
  // fits that converged onto the same spot (within 1 px; they can only be of one group): the
  // brighter stays
  std::vector<char> drop(n, 0);
  for (int k = 0; k < n; ++k)
    for (int j : members[label[k]])
      if (j > k && !drop[j] && !drop[k] && std::hypot(sp[j].x - sp[k].x, sp[j].y - sp[k].y) < 1) {
        drop[sp[j].A > sp[k].A ? k : j] = 1;
        ++st.merged;
      }
  std::vector<Feature> out;
  out.reserve(kept.size());
  for (int k = 0; k < n; ++k) {
    if (drop[k]) continue;
    Feature f = kept[k];
    f.x = sp[k].x;
    f.y = sp[k].y;
    f.width = sp[k].s;
    out.push_back(f);
  }
  kept = std::move(out);
  if (stats) *stats = st;
}

}  // namespace granshock::track
