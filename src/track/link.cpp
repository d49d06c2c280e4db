// SPDX-License-Identifier: MIT
/// @file Predictive linking (see link.hpp).
#include "track/link.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <unordered_map>

namespace granshock::track {

namespace {

struct Bucket {
  double cell;
  std::unordered_map<std::int64_t, std::vector<int>> map;
  static std::int64_t key(int i, int j) {
    return (static_cast<std::int64_t>(i) << 32) ^ static_cast<std::uint32_t>(j);
  }
  Bucket(const std::vector<Feature>& f, double c) : cell(c) {
    for (int k = 0; k < static_cast<int>(f.size()); ++k)
      map[key(static_cast<int>(std::floor(f[k].x / cell)),
              static_cast<int>(std::floor(f[k].y / cell)))]
          .push_back(k);
  }
  template <class F>
  void near(double x, double y, F&& fn) const {
    const int i = static_cast<int>(std::floor(x / cell)),
              j = static_cast<int>(std::floor(y / cell));
    for (int a = i - 1; a <= i + 1; ++a)
      for (int b = j - 1; b <= j + 1; ++b) {
        const auto it = map.find(key(a, b));
        if (it != map.end())
          for (int k : it->second) fn(k);
      }
  }
};

struct FlowGrid {
  double cell;
  std::unordered_map<std::int64_t, std::array<double, 3>> sum;  // dx, dy, n
  void add(double x, double y, double dx, double dy) {
    auto& s = sum[Bucket::key(static_cast<int>(std::floor(x / cell)),
                              static_cast<int>(std::floor(y / cell)))];
    s[0] += dx;
    s[1] += dy;
    s[2] += 1;
    total[0] += dx;
    total[1] += dy;
    total[2] += 1;
  }
  bool predict(double x, double y, double& dx, double& dy) const {
    const int i = static_cast<int>(std::floor(x / cell)),
              j = static_cast<int>(std::floor(y / cell));
    double sx = 0, sy = 0, n = 0;
    for (int a = i - 1; a <= i + 1; ++a)
      for (int b = j - 1; b <= j + 1; ++b) {
        const auto it = sum.find(Bucket::key(a, b));
        if (it == sum.end()) continue;
        const double wgt = (a == i && b == j) ? 2.0 : 1.0;
        sx += wgt * it->second[0];
        sy += wgt * it->second[1];
        n += wgt * it->second[2];
      }
    if (n >= 3) {
      dx = sx / n;
      dy = sy / n;
      return true;
    }
    if (total[2] >=
        3) {  // too few links nearby (an edge, a dilute region): the mean flow of the frame
      dx = total[0] / total[2];
      dy = total[1] / total[2];
      return true;
    }
    return false;
  }
  std::array<double, 3> total{0, 0, 0};
  /// Older links count half as much at each frame: a few frames of memory.
  void decay() {
    for (auto& [k, v] : sum)
      for (auto& c : v) c *= 0.5;
    for (auto& c : total) c *= 0.5;
  }
};

// Greedy assignment of a -> b by increasing distance between prediction and candidate.
std::vector<int> assign(const std::vector<std::array<double, 2>>& pred,
                        const std::vector<double>& radius, const std::vector<Feature>& b,
                        const Bucket& bb) {
  std::vector<std::tuple<double, int, int>> cand;
  for (int i = 0; i < static_cast<int>(pred.size()); ++i) {
    const double r2 = radius[i] * radius[i];
    bb.near(pred[i][0], pred[i][1], [&](int j) {
      const double d2 = (b[j].x - pred[i][0]) * (b[j].x - pred[i][0]) +
                        (b[j].y - pred[i][1]) * (b[j].y - pred[i][1]);
      if (d2 <= r2) cand.emplace_back(d2, i, j);
    });
  }
  std::sort(cand.begin(), cand.end());
  std::vector<int> to(pred.size(), -1);
  std::vector<char> used(b.size(), 0);
  for (const auto& [d2, i, j] : cand)
    if (to[i] < 0 && !used[j]) to[i] = j, used[j] = 1;
  return to;
}

// Without any flow knowledge yet (the first pair): nearest neighbours about the common
// displacement build the flow grid; then everything is linked again with the flow predictor.
void seed_flow(const std::vector<Feature>& a, const std::vector<Feature>& b, const Bucket& bb,
               double r_first, double search_radius, FlowGrid& flow) {
  // The common displacement first, as in PIV: the peak of the histogram of all displacement
  // vectors shorter than r_first (1 px bins, 3 x 3 smoothed). Random pairs spread out; the
  // true motion piles up.
  const int R = static_cast<int>(std::ceil(r_first));
  const int nb = 2 * R + 1;
  std::vector<double> hist(static_cast<std::size_t>(nb) * nb, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    bb.near(a[i].x, a[i].y, [&](int j) {
      const double dx = b[j].x - a[i].x, dy = b[j].y - a[i].y;
      if (dx * dx + dy * dy > r_first * r_first) return;
      const int ix = static_cast<int>(std::lround(dx)) + R,
                iy = static_cast<int>(std::lround(dy)) + R;
      for (int u = -1; u <= 1; ++u)
        for (int v = -1; v <= 1; ++v)
          if (ix + u >= 0 && ix + u < nb && iy + v >= 0 && iy + v < nb)
            hist[static_cast<std::size_t>(iy + v) * nb + ix + u] += (u == 0 && v == 0) ? 2.0 : 1.0;
    });
  const auto peak = static_cast<int>(std::max_element(hist.begin(), hist.end()) - hist.begin());
  const double gx = peak % nb - R, gy = peak / nb - R;
  std::vector<std::array<double, 2>> pred(a.size());
  std::vector<double> rad(a.size(), search_radius + 1.5);
  for (std::size_t i = 0; i < a.size(); ++i) pred[i] = {a[i].x + gx, a[i].y + gy};
  const auto to = assign(pred, rad, b, bb);
  for (std::size_t i = 0; i < a.size(); ++i)
    if (to[i] >= 0) flow.add(a[i].x, a[i].y, b[to[i]].x - a[i].x, b[to[i]].y - a[i].y);
}

// A second chance for the unlinked (a collision changed the course): twice the radius around both
// the track and the flow prediction, among the features still free; a feature without a track of
// its own moving against the local flow (thrown off the wedge) may take any free feature within
// r_first of where it is.
void second_chance(const std::vector<Feature>& a, const std::vector<Feature>& b,
                   const std::vector<std::array<double, 2>>& pred,
                   const std::vector<std::array<double, 2>>& last_disp, const FlowGrid& flow,
                   double search_radius, double r_first, std::vector<int>& to, LinkStats& st) {
  // around both the track and the flow prediction, among the features still free
  std::vector<char> used(b.size(), 0);
  for (int j : to)
    if (j >= 0) used[j] = 1;
  std::vector<std::array<double, 2>> p2;
  std::vector<int> owner;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (to[i] >= 0) continue;
    p2.push_back(pred[i]);
    owner.push_back(static_cast<int>(i));
    double dx, dy;
    if (flow.predict(a[i].x, a[i].y, dx, dy)) {
      p2.push_back({a[i].x + dx, a[i].y + dy});
      owner.push_back(static_cast<int>(i));
    }
  }
  if (!p2.empty()) {
    std::vector<Feature> free_b;
    std::vector<int> free_idx;
    for (std::size_t j = 0; j < b.size(); ++j)
      if (!used[j]) free_b.push_back(b[j]), free_idx.push_back(static_cast<int>(j));
    const Bucket fb(free_b, std::max(r_first, 2 * search_radius) + 1);
    std::vector<double> r2(p2.size(), 2 * search_radius);
    // a feature without a track of its own moving against the local flow (thrown off the
    // wedge): any free feature within r_first of where it is
    const std::size_t n2 = p2.size();
    for (std::size_t q = 0; q < n2; ++q)
      if (!std::isfinite(last_disp[owner[q]][0]) && (q == 0 || owner[q - 1] != owner[q])) {
        p2.push_back({a[owner[q]].x, a[owner[q]].y});
        owner.push_back(owner[q]);
        r2.push_back(r_first);
      }
    const auto to2 = assign(p2, r2, free_b, fb);
    std::vector<char> taken(free_b.size(), 0);
    for (std::size_t q = 0; q < p2.size(); ++q)
      if (to2[q] >= 0 && to[owner[q]] < 0 && !taken[to2[q]]) {
        to[owner[q]] = free_idx[to2[q]];
        taken[to2[q]] = 1;
        ++st.second_chance;
      }
  }
}

}  // namespace

std::vector<std::vector<std::int64_t>> link(const std::vector<std::vector<Feature>>& frames,
                                            const LinkParams& p, LinkStats* stats) {
  LinkStats st;
  std::vector<std::vector<std::int64_t>> ids(frames.size());
  if (frames.empty()) return ids;
  const double r_first = p.first_radius > 0 ? p.first_radius : 3 * p.search_radius;
  std::int64_t next = 0;
  ids[0].resize(frames[0].size());
  for (auto& v : ids[0]) v = next++;
  std::vector<std::array<double, 2>> last_disp(frames[0].size(), {NAN, NAN});
  FlowGrid flow{p.flow_cell, {}, {0, 0, 0}};
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const auto& a = frames[k - 1];
    const auto& b = frames[k];
    const Bucket bb(b, std::max(r_first, p.search_radius) + 1);
    // Without any flow knowledge yet (first pair): nearest neighbours within r_first build the
    // flow grid, then everything is linked again with the flow predictor.
    if (flow.total[2] < 3) seed_flow(a, b, bb, r_first, p.search_radius, flow);
    std::vector<std::array<double, 2>> pred(a.size());
    std::vector<double> rad(a.size(), p.search_radius);
    for (std::size_t i = 0; i < a.size(); ++i) {
      double dx = 0, dy = 0;
      if (std::isfinite(last_disp[i][0])) {
        dx = last_disp[i][0];
        dy = last_disp[i][1];
        ++st.predicted_by_track;
      } else if (flow.predict(a[i].x, a[i].y, dx, dy)) {
        ++st.predicted_by_flow;
      } else {
        rad[i] = r_first;
      }
      pred[i] = {a[i].x + dx, a[i].y + dy};
    }
    auto to = assign(pred, rad, b, bb);
    second_chance(a, b, pred, last_disp, flow, p.search_radius, r_first, to, st);
    ids[k].assign(b.size(), -1);
    std::vector<std::array<double, 2>> disp(b.size(), {NAN, NAN});
    flow.decay();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (to[i] < 0) continue;
      ids[k][to[i]] = ids[k - 1][i];
      disp[to[i]] = {b[to[i]].x - a[i].x, b[to[i]].y - a[i].y};
      flow.add(a[i].x, a[i].y, disp[to[i]][0], disp[to[i]][1]);
      ++st.links;
    }
    for (auto& v : ids[k])
      if (v < 0) v = next++;
    last_disp = std::move(disp);
  }
  st.tracks = static_cast<std::uint64_t>(next);
  if (stats) *stats = st;
  return ids;
}

}  // namespace granshock::track
