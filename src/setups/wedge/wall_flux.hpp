// SPDX-License-Identifier: MIT
/// @file The wedge's wall coefficients measured from the MD, as the paper measured its C_w = 0.2
/// (docs/theory.md 5.3): the energy flux into each face of a prism, the state of the gas next to
/// it, and the slip of that gas.
///
/// Each face (polygon edge) is cut into segments of about `segment` sigma along it; next to it,
/// `sublayers` layers of thickness `layer` hold the particle centres at surface distances
/// [k layer, (k+1) layer) beyond contact (a centre touches the face at distance R = sigma/2).
/// Per block of the averaging window the meter sums, for every segment:
/// - what the wall collisions there take: mechanical energy (rotation included), translational
///   kinetic energy, and tangential momentum J_t;
/// - per layer: the particle count over the samples, the sums of v_t, v_n, v_z and |v|^2.
/// From these, per segment and pooled over faces (h the cell depth, the gap; t the time):
/// - the gas's tangential stress on the wall tau = -J_t / (t L h), and the energy fluxes per unit
///   area q_tr = E_tr / (t L h) and q = q_tr - tau u_t: the heat, what the wall takes beyond the
///   work of its friction on the slipping gas (the continuum books that work separately, through
///   its slip law, so its C_w n T^{3/2} is this q);
/// - n = N / (S L layer h) and T = m (<|v|^2> - |<v>|^2) / 3 in the first layer (the adjacent
///   gas, 3-D number density and temperature as the continuum's; Bessel-corrected);
/// - C_w = q sqrt(m) / (n T^{3/2}), the coefficient of the continuum's wall law (pooled: the time
///   average of the sum of q L over that of n T^{3/2} L, n T^{3/2} per block); also the same ratio
///   for the translational and the mechanical loss,
/// - the slip velocity u_t of the first layer along the downstream tangent, and the strain-rate
///   ratio (du_t/dd) / (du_n/dd) from a least-squares line through the layers' means.
/// Standard errors come from the spread of the block values (blocks of the window).
///
/// REFERENCES
/// - Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002): the wall law q = C_w n T^{3/2}
///   with C_w = 0.2 "by measuring the average heat flux from the molecular dynamics".
/// - docs/theory.md 5.3: the collisionless (Knudsen-layer) value of C_w for a smooth wall,
///   2 e_w (1 - e_w) (3 / (2 + e_w))^{3/2} / sqrt(2 pi), the test's reference.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "md/prism.hpp"

namespace granshock::wedge {

struct WallFluxSpec {
  double segment = 5.0;  ///< target segment length along a face [sigma]
  double layer = 1.0;    ///< thickness of each layer of centres next to the face [sigma]
  int sublayers = 3;     ///< layers for the strain rates (the first is the adjacent gas)
  double depth = 1.6;    ///< cell depth (the gap) [sigma]: areas and volumes are L h, L layer h
  double radius = 0.5;   ///< particle radius [sigma]: contact distance from the surface
  double mass = 1.0;     ///< particle mass [m]
  int blocks = 10;
};

/// One face of the polygon: vertices[k] -> vertices[k + 1].
struct WallFace {
  std::string name;
  bool from_end = false;  ///< arc length and the downstream tangent run from the edge's end
  bool pooled = true;     ///< included in the pooled coefficient
};

struct WallSegmentResult {
  double s = 0;  ///< distance of the segment centre from the face's origin vertex [sigma]
  /// Energy fluxes into the wall per unit area [m/tau^3]: q the heat (translational loss less the
  /// work tau u_t of the wall friction on the slipping gas: the continuum's C_w n T^{3/2}), the
  /// translational loss, and the mechanical loss (rotation included).
  double q = 0, q_stderr = 0, q_translational = 0, q_mechanical = 0;
  double tau = 0;       ///< tangential stress of the gas on the wall, downstream [m/(sigma tau^2)]
  double n = 0, T = 0;  ///< adjacent gas: number density [sigma^-3], temperature [m sigma^2/tau^2]
  double C_w = 0, C_w_stderr = 0;
  double slip = 0, slip_stderr = 0;  ///< u_t of the first layer [sigma/tau]
  double u_n = 0;                    ///< normal velocity of the first layer [sigma/tau]
  double strain_ratio = 0;           ///< (du_t/dd)/(du_n/dd) through the layers
  double collisions = 0;             ///< wall collisions counted
};

struct WallFaceResult {
  std::string name;
  double length = 0;
  bool pooled = true;
  double C_w = 0, C_w_stderr = 0, C_w_translational = 0, C_w_mechanical = 0;
  double q = 0, q_translational = 0, tau = 0, slip = 0, slip_stderr = 0, strain_ratio = 0,
         collisions = 0;
  std::vector<WallSegmentResult> segments;
};

/// What the polygon's vertices (the prism's edges through the gap) took: contacts whose contact
/// point is a vertex. Their impulse lies along the vertex-to-centre line, not a face normal, so
/// its projection on a face tangent is no wall friction: they are booked here, not on a face.
struct WallVertexResult {
  std::string name;  ///< "tip" for the face pair's first vertex, else "vertex_K"
  double collisions = 0;
  double power = 0,
         power_translational = 0;  ///< energy taken per time and cell depth [m sigma/tau^3]
  double share_translational = 0;  ///< its share of the whole polygon's translational loss
};

struct WallFluxResult {
  /// pooled over the faces marked `pooled`: heat (the continuum's C_w), translational, mechanical
  double C_w = 0, C_w_stderr = 0, C_w_translational = 0, C_w_mechanical = 0;
  std::vector<WallFaceResult> faces;
  std::vector<WallVertexResult> vertices;  ///< one per polygon vertex, in vertex order
};

class WallFluxMeter {
 public:
  /// The sums per segment: mechanical loss, collisions, translational loss, tangential impulse,
  /// then per layer: count, v_t, v_n, v_z, |v|^2.
  static constexpr int kHead = 4, kLayer = 5;
  WallFluxMeter(const md::Prism2D& prism, std::vector<WallFace> faces, const WallFluxSpec& spec);
  /// A wall collision at in-plane contact point (x, y) that dissipated `energy` of mechanical
  /// energy, `translational` of it translational kinetic energy [m sigma^2/tau^2], with `impulse`
  /// on the particle [m sigma/tau]. A contact point on a vertex (within round-off) is booked as
  /// that vertex's, never as a face's.
  void add_collision(int block, double x, double y, double energy, double translational,
                     const Vec3& impulse);
  /// A particle centre at (x, y) with velocity v, seen in a sample of `block`.
  void add_particle(int block, double x, double y, const Vec3& v);
  void add_sample(int block);
  void add_time(int block, double dt);
  WallFluxResult result() const;

  /// Raw sums (block-major), samples and times per block, for checkpoints: exact to restore.
  std::vector<double>& raw() { return sums_; }
  const std::vector<double>& raw() const { return sums_; }
  std::vector<double>& samples() { return samples_; }
  std::vector<double>& times() { return times_; }
  const std::vector<double>& samples() const { return samples_; }
  const std::vector<double>& times() const { return times_; }
  /// The vertices' sums (per vertex: mechanical loss, collisions, translational loss), for
  /// checkpoints.
  static constexpr int kVertex = 3;
  std::vector<double>& vertex_raw() { return vertex_sums_; }
  const std::vector<double>& vertex_raw() const { return vertex_sums_; }

 private:
  struct Edge {
    md::Vec2 a, t, n;  ///< start, unit tangent along the edge, outward unit normal
    double length;
    int segments, offset;  ///< segment count, index of its first segment
  };
  int per_segment() const { return kHead + kLayer * spec_.sublayers; }
  double* at(int block, int segment) {
    return sums_.data() + (static_cast<std::size_t>(block) * nseg_ + segment) * per_segment();
  }
  const double* at(int block, int segment) const {
    return sums_.data() + (static_cast<std::size_t>(block) * nseg_ + segment) * per_segment();
  }
  /// The face and segment nearest to (x, y), and the distance from the surface; false outside
  /// every face's strip (the vertex regions).
  bool locate(double x, double y, int& face, int& segment, double& dist) const;
  /// The vertex at (x, y) within round-off of the polygon's coordinates, or -1.
  int vertex_at(double x, double y) const;
  int clamp_block(int b) const { return b < 0 ? 0 : (b >= spec_.blocks ? spec_.blocks - 1 : b); }

  WallFluxSpec spec_;
  std::vector<WallFace> faces_;
  std::vector<Edge> edges_;
  int nseg_ = 0;
  std::vector<double> sums_;
  std::vector<double> samples_, times_;  ///< per block
  std::vector<double> vertex_sums_;      ///< kVertex per vertex, over the whole window
};

/// The summary.json numbers (reduced and SI) and the per-segment profile as CSV text.
/// `energy_flux_unit` converts m/tau^3 to W/m^2, `velocity_unit` sigma/tau to m/s.
nlohmann::ordered_json wall_flux_summary(const WallFluxResult& r, double velocity_unit,
                                         double energy_flux_unit);
std::string wall_flux_csv(const WallFluxResult& r, double velocity_unit, double energy_flux_unit);

}  // namespace granshock::wedge
