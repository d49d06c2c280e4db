// SPDX-License-Identifier: MIT
/// @file Predictive linking (see link.hpp).
#include "track/link.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include <fmt/format.h>

#include "core/error.hpp"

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

// The minimum-cost assignment of n rows to m >= n columns (cost[r * m + c]), every row assigned:
// Kuhn-Munkres with potentials, O(n^2 m) (the shortest-augmenting-path form). col_of[r] out.
void min_cost_assignment(const std::vector<double>& cost, int n, int m, std::vector<int>& col_of) {
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
  std::vector<int> row_of(m + 1, 0), way(m + 1, 0);  // 1-based rows; column 0 is the free root
  std::vector<char> used(m + 1);
  for (int r = 1; r <= n; ++r) {
    row_of[0] = r;
    int c0 = 0;
    std::fill(minv.begin(), minv.end(), INFINITY);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[c0] = 1;
      const int r0 = row_of[c0];
      double delta = INFINITY;
      int c1 = 0;
      for (int c = 1; c <= m; ++c) {
        if (used[c]) continue;
        const double cur = cost[static_cast<std::size_t>(r0 - 1) * m + (c - 1)] - u[r0] - v[c];
        if (cur < minv[c]) minv[c] = cur, way[c] = c0;
        if (minv[c] < delta) delta = minv[c], c1 = c;
      }
      for (int c = 0; c <= m; ++c)
        if (used[c])
          u[row_of[c]] += delta, v[c] -= delta;
        else
          minv[c] -= delta;
      c0 = c1;
    } while (row_of[c0] != 0);
    do {
      const int c1 = way[c0];
      row_of[c0] = row_of[c1];
      c0 = c1;
    } while (c0 != 0);
  }
  col_of.assign(n, -1);
  for (int c = 1; c <= m; ++c)
    if (row_of[c] > 0) col_of[row_of[c] - 1] = c - 1;
}

struct Candidate {
  double d2;
  int i, j;
  bool operator<(const Candidate& o) const { return std::tie(d2, i, j) < std::tie(o.d2, o.i, o.j); }
};

// One subnetwork (candidates `cand`, features a_rows of a and b_cols of b): the links that
// minimise the sum of squared distances, an unlinked feature i costing radius[i]^2. Each row
// has a dummy column of its own for "not linked"; a pair that is not a candidate costs more than
// leaving every feature unlinked, so it is never chosen.
void solve_subnet(const std::vector<Candidate>& cand, const std::vector<int>& a_rows,
                  const std::vector<int>& b_cols, const std::vector<double>& radius,
                  std::vector<int>& to) {
  const int n = static_cast<int>(a_rows.size()), nb = static_cast<int>(b_cols.size()), m = nb + n;
  std::unordered_map<int, int> row, col;
  double unlinked = 0;
  for (int r = 0; r < n; ++r) row[a_rows[r]] = r, unlinked += radius[a_rows[r]] * radius[a_rows[r]];
  for (int c = 0; c < nb; ++c) col[b_cols[c]] = c;
  const double never = 4 * unlinked + 1;
  std::vector<double> cost(static_cast<std::size_t>(n) * m, never);
  for (int r = 0; r < n; ++r)
    cost[static_cast<std::size_t>(r) * m + nb + r] = radius[a_rows[r]] * radius[a_rows[r]];
  for (const auto& c : cand) cost[static_cast<std::size_t>(row[c.i]) * m + col[c.j]] = c.d2;
  std::vector<int> col_of;
  min_cost_assignment(cost, n, m, col_of);
  for (int r = 0; r < n; ++r)
    if (col_of[r] < nb) to[a_rows[r]] = b_cols[col_of[r]];
}

// Assignment of a -> b (the predictions pred with their radii): candidates within the radius,
// then per subnetwork the optimal links (or, greedy, pairs in order of distance).
std::vector<int> assign(const std::vector<std::array<double, 2>>& pred,
                        const std::vector<double>& radius, const std::vector<Feature>& b,
                        const Bucket& bb, const LinkParams& p, LinkStats& st) {
  std::vector<Candidate> cand;
  for (int i = 0; i < static_cast<int>(pred.size()); ++i) {
    const double r2 = radius[i] * radius[i];
    bb.near(pred[i][0], pred[i][1], [&](int j) {
      const double d2 = (b[j].x - pred[i][0]) * (b[j].x - pred[i][0]) +
                        (b[j].y - pred[i][1]) * (b[j].y - pred[i][1]);
      if (d2 <= r2) cand.push_back({d2, i, j});
    });
  }
  std::sort(cand.begin(), cand.end());
  std::vector<int> to(pred.size(), -1);
  auto greedy = [&](const std::vector<Candidate>& cs) {
    std::vector<char> used(b.size(), 0);
    for (const auto& c : cs)
      if (to[c.i] < 0 && !used[c.j]) to[c.i] = c.j, used[c.j] = 1;
  };
  if (p.strategy == LinkParams::Strategy::greedy) {
    greedy(cand);
    return to;
  }
  // subnetworks: connected components of the candidate graph (a-features 0..na-1, b after them)
  const int na = static_cast<int>(pred.size());
  std::vector<int> parent(na + b.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& c : cand) {
    const int x = find(c.i), y = find(na + c.j);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::unordered_map<int, std::vector<Candidate>> by_root;
  std::vector<int> roots;
  for (const auto& c : cand) {
    auto& v = by_root[find(c.i)];
    if (v.empty()) roots.push_back(find(c.i));
    v.push_back(c);
  }
  std::sort(roots.begin(), roots.end());
  for (int root : roots) {
    const auto& cs = by_root[root];
    std::vector<int> a_rows, b_cols;
    for (const auto& c : cs) a_rows.push_back(c.i), b_cols.push_back(c.j);
    for (auto* v : {&a_rows, &b_cols}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    if (cs.size() == 1) {
      to[cs[0].i] = cs[0].j;
      continue;
    }
    if (static_cast<int>(a_rows.size() + b_cols.size()) > p.max_subnet) {
      ++st.oversized_subnets;
      greedy(cs);
      continue;
    }
    ++st.subnets;
    solve_subnet(cs, a_rows, b_cols, radius, to);
  }
  return to;
}

// Without any flow knowledge yet (the first pair): nearest neighbours about the common
// displacement build the flow grid; then everything is linked again with the flow predictor.
void seed_flow(const std::vector<Feature>& a, const std::vector<Feature>& b, const Bucket& bb,
               double r_first, const LinkParams& p, FlowGrid& flow, LinkStats& st) {
  const double search_radius = p.search_radius;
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
  const auto to = assign(pred, rad, b, bb, p, st);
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
                   const LinkParams& p, double r_first, std::vector<int>& to, LinkStats& st) {
  const double search_radius = p.search_radius;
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
    const auto to2 = assign(p2, r2, free_b, fb, p, st);
    std::vector<char> taken(free_b.size(), 0);
    for (std::size_t q = 0; q < p2.size(); ++q)
      if (to2[q] >= 0 && to[owner[q]] < 0 && !taken[to2[q]]) {
        to[owner[q]] = free_idx[to2[q]];
        taken[to2[q]] = 1;
        ++st.second_chance;
      }
  }
}

// per feature, the mean squared error of its track's two predictors over the track's links so
// far (own last step, local mean flow) and their count
struct PredictorError {
  double track = 0, flow = 0;  ///< mean squared error [px^2]
  int n_track = 0, n_flow = 0;
  /// the mean flow once it has predicted this track better than the track's own step
  bool flow_proven() const { return n_track > 0 && n_flow > 0 && flow < track; }
};

// A track that lost its feature (memory): where and when it was last seen, with its step
struct LostTrack {
  Feature f;
  std::int64_t id = 0;
  std::size_t last_frame = 0;
  std::array<double, 2> disp{NAN, NAN};  ///< its last step per frame [px]
  PredictorError err;
};

// Gap closing into frame k: the lost tracks unseen for at most p.memory frames take features of
// b that are still free (ids[k][j] < 0), each near its position advanced over the gap by the local
// mean flow (or its own last step where there is none; not at all without a predictor); then the
// lost list is aged.
void close_gaps(std::vector<LostTrack>& lost, std::size_t k, const std::vector<Feature>& b,
                const FlowGrid& flow, const LinkParams& p, std::vector<std::int64_t>& ids_k,
                std::vector<std::array<double, 2>>& disp, std::vector<PredictorError>& err_b,
                LinkStats& st) {
  std::vector<Feature> free_b;
  std::vector<int> free_idx;
  for (std::size_t j = 0; j < b.size(); ++j)
    if (ids_k[j] < 0) free_b.push_back(b[j]), free_idx.push_back(static_cast<int>(j));
  std::vector<std::array<double, 2>> pred;
  std::vector<std::size_t> who;
  for (std::size_t q = 0; q < lost.size(); ++q) {
    const auto steps = static_cast<double>(k - lost[q].last_frame);
    // over a gap the local mean flow first: the track's own last step carries its position
    // noise, multiplied by the gap (a 0.3 px jitter put 1 of 36 tracks 7 px off after 4 frames)
    double dx = 0, dy = 0;
    if (p.predict && !flow.predict(lost[q].f.x, lost[q].f.y, dx, dy)) {
      dx = std::isfinite(lost[q].disp[0]) ? lost[q].disp[0] : 0.0;
      dy = std::isfinite(lost[q].disp[1]) ? lost[q].disp[1] : 0.0;
    }
    pred.push_back({lost[q].f.x + steps * dx, lost[q].f.y + steps * dy});
    who.push_back(q);
  }
  std::vector<char> linked(lost.size(), 0);
  if (!free_b.empty() && !pred.empty()) {
    const Bucket fb(free_b, p.search_radius + 1);
    const auto to =
        assign(pred, std::vector<double>(pred.size(), p.search_radius), free_b, fb, p, st);
    for (std::size_t q = 0; q < to.size(); ++q) {
      if (to[q] < 0) continue;
      const LostTrack& l = lost[who[q]];
      const auto j = static_cast<std::size_t>(free_idx[to[q]]);
      const auto steps = static_cast<double>(k - l.last_frame);
      ids_k[j] = l.id;
      disp[j] = {(b[j].x - l.f.x) / steps, (b[j].y - l.f.y) / steps};
      err_b[j] = l.err;
      linked[who[q]] = 1;
      ++st.gaps_closed;
      ++st.links;
    }
  }
  // keep the unlinked that may still be found in frame k + 1: unseen for at most p.memory frames
  std::vector<LostTrack> keep;
  for (std::size_t q = 0; q < lost.size(); ++q)
    if (!linked[q] && k + 1 - lost[q].last_frame - 1 <= static_cast<std::size_t>(p.memory))
      keep.push_back(lost[q]);
  lost = std::move(keep);
}

}  // namespace

LinkParams::Strategy parse_strategy(const std::string& text, const std::string& key) {
  if (text == "optimal") return LinkParams::Strategy::optimal;
  if (text == "greedy") return LinkParams::Strategy::greedy;
  throw ConfigError(fmt::format("{}: expected \"optimal\" or \"greedy\", found \"{}\"", key, text));
}

const char* strategy_name(LinkParams::Strategy s) {
  return s == LinkParams::Strategy::greedy ? "greedy" : "optimal";
}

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
  // per feature, the mean squared error of its track's two predictors: a track follows the one
  // that has predicted it better (ballistic grains their own step, diffusing particles the flow)
  std::vector<PredictorError> err(frames[0].size());
  std::vector<LostTrack> lost;  // memory: tracks unseen for up to p.memory frames
  FlowGrid flow{p.flow_cell, {}, {0, 0, 0}};
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const auto& a = frames[k - 1];
    const auto& b = frames[k];
    const Bucket bb(b, std::max(r_first, p.search_radius) + 1);
    // Without any flow knowledge yet (first pair): nearest neighbours within r_first build the
    // flow grid, then everything is linked again with the flow predictor.
    if (p.predict && flow.total[2] < 3) seed_flow(a, b, bb, r_first, p, flow, st);
    std::vector<std::array<double, 2>> pred(a.size()), flow_disp(a.size(), {NAN, NAN});
    std::vector<double> rad(a.size(), p.search_radius);
    for (std::size_t i = 0; i < a.size(); ++i) {
      double dx = 0, dy = 0;
      if (!p.predict) {  // where it was, within search_radius (trackpy's plain linking)
        pred[i] = {a[i].x, a[i].y};
        continue;
      }
      const bool has_flow = flow.predict(a[i].x, a[i].y, dx, dy);
      if (has_flow) flow_disp[i] = {dx, dy};
      if (std::isfinite(last_disp[i][0]) && !(has_flow && err[i].flow_proven())) {
        dx = last_disp[i][0];
        dy = last_disp[i][1];
        ++st.predicted_by_track;
      } else if (has_flow) {
        ++st.predicted_by_flow;
      } else {
        rad[i] = r_first;
      }
      pred[i] = {a[i].x + dx, a[i].y + dy};
    }
    auto to = assign(pred, rad, b, bb, p, st);
    if (p.predict) second_chance(a, b, pred, last_disp, flow, p, r_first, to, st);
    ids[k].assign(b.size(), -1);
    std::vector<std::array<double, 2>> disp(b.size(), {NAN, NAN});
    std::vector<PredictorError> err_b(b.size());
    flow.decay();
    // the mean over the links at which the predictor existed
    auto add = [](double& mean, int& n, const std::array<double, 2>& predicted,
                  const std::array<double, 2>& actual) {
      if (!std::isfinite(predicted[0])) return;
      const double e = (actual[0] - predicted[0]) * (actual[0] - predicted[0]) +
                       (actual[1] - predicted[1]) * (actual[1] - predicted[1]);
      mean = (n * mean + e) / (n + 1);
      ++n;
    };
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (to[i] < 0) continue;
      const auto j = static_cast<std::size_t>(to[i]);
      ids[k][j] = ids[k - 1][i];
      disp[j] = {b[j].x - a[i].x, b[j].y - a[i].y};
      err_b[j] = err[i];
      add(err_b[j].track, err_b[j].n_track, last_disp[i], disp[j]);
      add(err_b[j].flow, err_b[j].n_flow, flow_disp[i], disp[j]);
      flow.add(a[i].x, a[i].y, disp[j][0], disp[j][1]);
      ++st.links;
    }
    if (p.memory > 0) {
      close_gaps(lost, k, b, flow, p, ids[k], disp, err_b, st);
      for (std::size_t i = 0; i < a.size(); ++i)  // lost in frame k: may reappear later
        if (to[i] < 0) lost.push_back({a[i], ids[k - 1][i], k - 1, last_disp[i], err[i]});
    }
    for (auto& v : ids[k])
      if (v < 0) v = next++;
    last_disp = std::move(disp);
    err = std::move(err_b);
  }
  st.tracks = static_cast<std::uint64_t>(next);
  if (stats) *stats = st;
  return ids;
}

}  // namespace granshock::track
