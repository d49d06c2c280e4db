// SPDX-License-Identifier: MIT
/// @file The wall-coefficient meter (see wall_flux.hpp).
#include "setups/wedge/wall_flux.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/spheres.hpp"

namespace granshock::wedge {

namespace {
constexpr int kHead = WallFluxMeter::kHead, kLayer = WallFluxMeter::kLayer;
}

WallFluxMeter::WallFluxMeter(const md::Prism2D& prism, std::vector<WallFace> faces,
                             const WallFluxSpec& spec)
    : spec_(spec), faces_(std::move(faces)) {
  const std::size_t nv = prism.vertices.size();
  if (faces_.size() != nv)
    throw ConfigError(fmt::format("wall meter: '{}' has {} faces, {} names given", prism.name, nv,
                                  faces_.size()));
  if (!(spec_.segment > 0) || !(spec_.layer > 0) || spec_.sublayers < 1 || spec_.blocks < 1 ||
      !(spec_.depth > 0))
    throw ConfigError(fmt::format(
        "wall meter: segment {} and layer {} must be > 0, sublayers {} and blocks {} >= 1",
        spec_.segment, spec_.layer, spec_.sublayers, spec_.blocks));
  for (std::size_t k = 0; k < nv; ++k) {
    const md::Vec2 a = prism.vertices[k], b = prism.vertices[(k + 1) % nv];
    const double dx = b.x - a.x, dy = b.y - a.y, L = std::hypot(dx, dy);
    Edge e;
    e.a = a;
    e.t = {dx / L, dy / L};
    e.n = {e.t.y, -e.t.x};  // outward for a counter-clockwise polygon
    e.length = L;
    e.segments = std::max(1, static_cast<int>(std::lround(L / spec_.segment)));
    e.offset = nseg_;
    nseg_ += e.segments;
    edges_.push_back(e);
  }
  sums_.assign(static_cast<std::size_t>(spec_.blocks) * nseg_ * per_segment(), 0.0);
  samples_.assign(spec_.blocks, 0.0);
  times_.assign(spec_.blocks, 0.0);
  vertex_sums_.assign(nv * kVertex, 0.0);
}

int WallFluxMeter::vertex_at(double x, double y) const {
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    const double tol = 1e-9 * (1.0 + std::abs(e.a.x) + std::abs(e.a.y) + e.length);
    if (std::abs(x - e.a.x) <= tol && std::abs(y - e.a.y) <= tol) return static_cast<int>(k);
  }
  return -1;
}

bool WallFluxMeter::locate(double x, double y, int& face, int& segment, double& dist) const {
  double best = HUGE_VAL;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const Edge& e = edges_[k];
    const double rx = x - e.a.x, ry = y - e.a.y;
    // a contact point lies on the surface and a vertex contact on two edges' ends: both are
    // accepted within round-off of the polygon's coordinates
    const double tol = 1e-9 * (1.0 + std::abs(e.a.x) + std::abs(e.a.y) + e.length);
    const double t = rx * e.t.x + ry * e.t.y, d = rx * e.n.x + ry * e.n.y;
    if (d < -tol || t < -tol || t > e.length + tol || d >= best) continue;
    best = d;
    face = static_cast<int>(k);
    segment = e.offset + std::clamp(static_cast<int>(t / e.length * e.segments), 0, e.segments - 1);
  }
  dist = best;
  return best < HUGE_VAL;
}

void WallFluxMeter::add_collision(int block, double x, double y, double energy,
                                  double translational, const Vec3& impulse) {
  if (const int v = vertex_at(x, y); v >= 0) {
    double* p = vertex_sums_.data() + static_cast<std::size_t>(v) * kVertex;
    p[0] += energy;
    p[1] += 1;
    p[2] += translational;
    return;
  }
  int f = 0, s = 0;
  double d = 0;
  if (!locate(x, y, f, s, d)) return;
  const Edge& e = edges_[f];
  const double sign = faces_[f].from_end ? -1.0 : 1.0;  // downstream tangent
  double* p = at(clamp_block(block), s);
  p[0] += energy;
  p[1] += 1;
  p[2] += translational;
  p[3] += sign * (impulse.x * e.t.x + impulse.y * e.t.y);
}

void WallFluxMeter::add_particle(int block, double x, double y, const Vec3& v) {
  int f = 0, s = 0;
  double d = 0;
  if (!locate(x, y, f, s, d)) return;
  const int layer = std::max(0, static_cast<int>(std::floor((d - spec_.radius) / spec_.layer)));
  if (layer >= spec_.sublayers) return;
  const Edge& e = edges_[f];
  const double sign = faces_[f].from_end ? -1.0 : 1.0;  // downstream tangent
  const double vt = sign * (v.x * e.t.x + v.y * e.t.y), vn = v.x * e.n.x + v.y * e.n.y;
  double* p = at(clamp_block(block), s) + kHead + kLayer * layer;
  p[0] += 1;
  p[1] += vt;
  p[2] += vn;
  p[3] += v.z;
  p[4] += dot(v, v);
}

void WallFluxMeter::add_sample(int block) { samples_[clamp_block(block)] += 1; }
void WallFluxMeter::add_time(int block, double dt) { times_[clamp_block(block)] += dt; }

namespace {

// Per-segment values from sums S (one segment's numbers) over `time` and `samples`.
struct SegmentValues {
  double q_mech = NAN, q_tr = NAN, tau = NAN, q_heat = NAN, n = NAN, theta = NAN, slip = NAN,
         u_n = NAN, ratio = NAN, collisions = 0, count0 = 0;
  bool has_gas() const { return count0 > 1 && std::isfinite(theta); }
};

SegmentValues evaluate(const double* S, int sublayers, double time, double samples, double L,
                       double layer, double depth) {
  SegmentValues v;
  v.collisions = S[1];
  if (time > 0) {
    const double a = time * L * depth;
    v.q_mech = S[0] / a;
    v.q_tr = S[2] / a;
    v.tau = -S[3] / a;  // the gas's tangential stress on the wall, along the downstream tangent
  }
  const double* l0 = S + kHead;
  v.count0 = l0[0];
  if (l0[0] > 1 && samples > 0) {
    v.n = l0[0] / (samples * L * layer * depth);
    const double mt = l0[1] / l0[0], mn = l0[2] / l0[0], mz = l0[3] / l0[0];
    // the variance about the layer's own mean velocity, with Bessel's correction (a segment's layer
    // holds few particles per block: without it T^{3/2}, and so C_w, is biased by ~1.5/N)
    const double bessel = l0[0] / (l0[0] - 1);
    v.theta = std::max(0.0, bessel * (l0[4] / l0[0] - mt * mt - mn * mn - mz * mz) / 3.0);
    v.slip = mt;
    v.u_n = mn;
    v.q_heat = v.q_tr - v.tau * v.slip;  // what the wall takes beyond the work of its friction
  }
  // least-squares slopes of u_t(d) and u_n(d) through the layers' means
  double sw = 0, sd = 0, sdd = 0, st = 0, sdt = 0, sn = 0, sdn = 0;
  for (int k = 0; k < sublayers; ++k) {
    const double* lk = S + kHead + kLayer * k;
    if (!(lk[0] > 0)) continue;
    const double d = (k + 0.5) * layer, ut = lk[1] / lk[0], un = lk[2] / lk[0];
    sw += 1;
    sd += d;
    sdd += d * d;
    st += ut;
    sdt += d * ut;
    sn += un;
    sdn += d * un;
  }
  if (sw >= 2) {
    v.ratio = (sw * sdt - sd * st) / (sw * sdn - sd * sn);  // the ratio of the two slopes
  }
  return v;
}

// Sums over segments (each weighted by its length) of one block, or of a face.
struct Pooled {
  double heat = 0, tr = 0, mech = 0, den = 0;  // q L and m n theta^{3/2} L
  double slip_n = 0, slip_sum = 0;
  void add(const SegmentValues& v, double L, double mass) {
    if (std::isfinite(v.q_tr)) tr += v.q_tr * L, mech += v.q_mech * L;
    if (!v.has_gas()) return;
    heat += v.q_heat * L;
    den += mass * v.n * std::pow(v.theta, 1.5) * L;
    slip_sum += v.slip * v.count0;
    slip_n += v.count0;
  }
};

// sum_b t_b num_b / sum_b t_b den_b: the ratio of the time averages of q and of n T^{3/2}, each
// block's n T^{3/2} from its own means. In a steady state the same as the ratio of the totals; in a
// gas that cools during the run it avoids the bias of (mean T)^{3/2} < mean(T^{3/2}).
double time_weighted(const std::vector<Pooled>& pb, const std::vector<double>& times,
                     double Pooled::*num) {
  double a = 0, d = 0;
  for (std::size_t b = 0; b < pb.size(); ++b)
    a += times[b] * (pb[b].*num), d += times[b] * pb[b].den;
  return d > 0 ? a / d : NAN;
}

void mean_and_stderr(const std::vector<double>& xs, double& mean, double& err) {
  double s = 0, c = 0;
  for (double x : xs)
    if (std::isfinite(x)) s += x, c += 1;
  mean = c > 0 ? s / c : NAN;
  double v = 0;
  for (double x : xs)
    if (std::isfinite(x)) v += (x - mean) * (x - mean);
  err = c > 1 ? std::sqrt(v / (c - 1) / c) : NAN;
}

double stderr_of(const std::vector<double>& xs) {
  double m = 0, e = 0;
  mean_and_stderr(xs, m, e);
  return e;
}

std::vector<double> block_ratios(const std::vector<Pooled>& pb) {
  std::vector<double> r(pb.size());
  for (std::size_t b = 0; b < pb.size(); ++b) r[b] = pb[b].den > 0 ? pb[b].heat / pb[b].den : NAN;
  return r;
}

}  // namespace

WallFluxResult WallFluxMeter::result() const {
  const int ps = per_segment(), B = spec_.blocks;
  std::vector<double> total(static_cast<std::size_t>(nseg_) * ps, 0.0);
  double time = 0, samples = 0;
  for (int b = 0; b < B; ++b) {
    for (int s = 0; s < nseg_; ++s)
      for (int k = 0; k < ps; ++k) total[static_cast<std::size_t>(s) * ps + k] += at(b, s)[k];
    time += times_[b];
    samples += samples_[b];
  }
  WallFluxResult r;
  std::vector<Pooled> all_b(B);  // the pooled faces, per block
  for (std::size_t f = 0; f < edges_.size(); ++f) {
    const Edge& e = edges_[f];
    const double L = e.length / e.segments;
    WallFaceResult fr;
    fr.name = faces_[f].name;
    fr.length = e.length;
    fr.pooled = faces_[f].pooled;
    std::vector<Pooled> face_b(B);
    std::vector<double> face_sum(ps, 0.0);
    for (int s = 0; s < e.segments; ++s) {
      const int gs = e.offset + s;
      const double* S = &total[static_cast<std::size_t>(gs) * ps];
      for (int k = 0; k < ps; ++k) face_sum[k] += S[k];
      const SegmentValues v =
          evaluate(S, spec_.sublayers, time, samples, L, spec_.layer, spec_.depth);
      WallSegmentResult sr;
      const double t_along = (s + 0.5) * L;
      sr.s = faces_[f].from_end ? e.length - t_along : t_along;
      sr.q = v.q_heat;
      sr.q_translational = v.q_tr;
      sr.q_mechanical = v.q_mech;
      sr.tau = v.tau;
      sr.n = v.n;
      sr.T = spec_.mass * v.theta;
      sr.slip = v.slip;
      sr.u_n = v.u_n;
      sr.strain_ratio = v.ratio;
      sr.collisions = v.collisions;
      // the blocks: C_w time-weighted (see time_weighted) and the standard errors from their spread
      std::vector<Pooled> seg_b(B);
      std::vector<double> slips(B), qs(B);
      for (int b = 0; b < B; ++b) {
        const SegmentValues vb = evaluate(at(b, gs), spec_.sublayers, times_[b], samples_[b], L,
                                          spec_.layer, spec_.depth);
        seg_b[b].add(vb, 1.0, spec_.mass);
        face_b[b].add(vb, L, spec_.mass);
        slips[b] = vb.slip;
        qs[b] = vb.q_heat;
      }
      sr.C_w = time_weighted(seg_b, times_, &Pooled::heat);
      sr.C_w_stderr = stderr_of(block_ratios(seg_b));
      sr.slip_stderr = stderr_of(slips);
      sr.q_stderr = stderr_of(qs);
      fr.segments.push_back(sr);
    }
    const SegmentValues fv = evaluate(face_sum.data(), spec_.sublayers, time, samples, e.length,
                                      spec_.layer, spec_.depth);
    fr.collisions = fv.collisions;
    fr.strain_ratio = fv.ratio;
    double heat_t = 0;
    for (int b = 0; b < B; ++b) heat_t += times_[b] * face_b[b].heat;
    fr.q = time > 0 ? heat_t / (time * e.length) : NAN;  // the time-averaged heat flux
    fr.q_translational = fv.q_tr;
    fr.tau = fv.tau;
    fr.C_w = time_weighted(face_b, times_, &Pooled::heat);
    fr.C_w_translational = time_weighted(face_b, times_, &Pooled::tr);
    fr.C_w_mechanical = time_weighted(face_b, times_, &Pooled::mech);
    fr.C_w_stderr = stderr_of(block_ratios(face_b));
    std::vector<double> slips(B);
    for (int b = 0; b < B; ++b)
      slips[b] = face_b[b].slip_n > 0 ? face_b[b].slip_sum / face_b[b].slip_n : NAN;
    fr.slip = fv.slip;
    fr.slip_stderr = stderr_of(slips);
    if (fr.pooled)
      for (int b = 0; b < B; ++b) {
        all_b[b].heat += face_b[b].heat, all_b[b].tr += face_b[b].tr,
            all_b[b].mech += face_b[b].mech;
        all_b[b].den += face_b[b].den;
      }
    r.faces.push_back(std::move(fr));
  }
  double faces_tr = 0, vertices_tr = 0;
  for (int s = 0; s < nseg_; ++s) faces_tr += total[static_cast<std::size_t>(s) * ps + 2];
  for (std::size_t k = 0; k < edges_.size(); ++k) vertices_tr += vertex_sums_[k * kVertex + 2];
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const double* p = vertex_sums_.data() + k * kVertex;
    WallVertexResult vr;
    vr.name = k == 0 ? "tip" : fmt::format("vertex_{}", k);
    vr.collisions = p[1];
    vr.power = time > 0 ? p[0] / (time * spec_.depth) : NAN;
    vr.power_translational = time > 0 ? p[2] / (time * spec_.depth) : NAN;
    vr.share_translational = faces_tr + vertices_tr != 0 ? p[2] / (faces_tr + vertices_tr) : NAN;
    r.vertices.push_back(vr);
  }
  r.C_w = time_weighted(all_b, times_, &Pooled::heat);
  r.C_w_translational = time_weighted(all_b, times_, &Pooled::tr);
  r.C_w_mechanical = time_weighted(all_b, times_, &Pooled::mech);
  r.C_w_stderr = stderr_of(block_ratios(all_b));
  return r;
}

nlohmann::ordered_json wall_flux_summary(const WallFluxResult& r, double vu, double qu) {
  nlohmann::ordered_json j;
  j["definition"] =
      "C_w = q sqrt(m) / (n T^{3/2}): q the heat flux into the face per unit area (translational "
      "energy taken by the wall less the work tau u_t of its friction on the slipping gas), n and "
      "T "
      "of the gas within one layer of contact; pooled over the inclined faces; contacts on a "
      "vertex (the tip, the base corners) are the vertices' own, outside every face "
      "(docs/theory.md 5.3)";
  j["C_w"] = r.C_w;
  j["C_w_stderr"] = r.C_w_stderr;
  j["C_w_translational"] = r.C_w_translational;  // the whole translational loss over n T^{3/2}
  j["C_w_mechanical"] = r.C_w_mechanical;        // the whole mechanical loss (rotation included)
  nlohmann::ordered_json faces = nlohmann::ordered_json::object();
  const double stress_unit = qu / vu;  // m/(sigma tau^2) in Pa
  for (const auto& f : r.faces)
    faces[f.name] = {{"length_sigma", f.length},
                     {"pooled", f.pooled},
                     {"C_w", f.C_w},
                     {"C_w_stderr", f.C_w_stderr},
                     {"C_w_translational", f.C_w_translational},
                     {"C_w_mechanical", f.C_w_mechanical},
                     {"heat_flux_W_m2", f.q * qu},
                     {"translational_loss_W_m2", f.q_translational * qu},
                     {"shear_stress_Pa", f.tau * stress_unit},
                     {"slip_velocity_ms", f.slip * vu},
                     {"slip_velocity_stderr_ms", f.slip_stderr * vu},
                     {"strain_rate_ratio", f.strain_ratio},
                     {"collisions", f.collisions}};
  j["faces"] = faces;
  // the vertices' own contacts (kept out of the faces' heat and friction)
  nlohmann::ordered_json vertices = nlohmann::ordered_json::object();
  for (const auto& v : r.vertices)
    vertices[v.name] = {{"collisions", v.collisions},
                        {"mechanical_loss_per_depth_m_sigma_per_tau3", v.power},
                        {"translational_loss_per_depth_m_sigma_per_tau3", v.power_translational},
                        {"translational_loss_share", v.share_translational}};
  j["vertices"] = vertices;
  return j;
}

std::string wall_flux_csv(const WallFluxResult& r, double vu, double qu) {
  std::string csv =
      "# the wedge's faces from the MD: heat flux into the wall, the adjacent gas, its slip "
      "(docs/theory.md 5.3)\n"
      "# s: distance along the face from its origin (the tip for the inclined faces) [sigma]; SI "
      "otherwise\n"
      "face,s_sigma,heat_flux_W_m2,heat_flux_stderr_W_m2,translational_loss_W_m2,mechanical_loss_W_"
      "m2,"
      "shear_stress_Pa,volume_fraction,T_m2s2,C_w,C_w_stderr,slip_ms,slip_stderr_ms,u_n_ms,strain_"
      "rate_ratio,"
      "collisions\n";
  const double stress_unit = qu / vu;
  for (const auto& f : r.faces)
    for (const auto& s : f.segments)
      csv += fmt::format(
          "{},{:.6g},{:.8g},{:.4g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.6g},{:.4g},{:.8g},{:.4g},{"
          ":.6g},"
          "{:.6g},{:.0f}\n",
          f.name, s.s, s.q * qu, s.q_stderr * qu, s.q_translational * qu, s.q_mechanical * qu,
          s.tau * stress_unit, volume_fraction(s.n), s.T * vu * vu, s.C_w, s.C_w_stderr,
          s.slip * vu, s.slip_stderr * vu, s.u_n * vu, s.strain_ratio, s.collisions);
  return csv;
}

}  // namespace granshock::wedge
