// SPDX-License-Identifier: MIT
// Field analysis on synthetic fields with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "fields/analysis.hpp"
#include "fields/shock.hpp"
#include "core/error.hpp"
#include "test_util.hpp"

using namespace granshock;
using namespace granshock::fields;

namespace {
// A FieldSet on a grid with the given fields f(x, y) and count 1 everywhere.
FieldSet synthetic(
    Grid2D g,
    const std::vector<std::pair<std::string, std::function<double(double, double)>>>& fs) {
  FieldSet out;
  out.grid = g;
  out.count.assign(g.size(), 1.0);
  for (const auto& [name, f] : fs) {
    Field fl{name, "1", std::vector<double>(g.size()), std::vector<double>(g.size(), 0.0)};
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        fl.value[static_cast<std::size_t>(j) * g.nx + i] = f(g.xc(i), g.yc(j));
    out.fields.push_back(fl);
  }
  return out;
}
}  // namespace

TEST(Analysis, ProfileOfBilinearFieldIsExactAfterRoundTrip) {
  const Grid2D g{-10, -8, 0.5, 0.5, 40, 32};
  auto fs =
      synthetic(g, {{"ux", [](double x, double y) { return 1.0 + 2 * x - 3 * y + 0.5 * x * y; }},
                    {"volume_fraction", [](double x, double) { return 0.01 * x + 0.2; }}});
  const auto dir = test::scratch("analysis-profile");
  std::filesystem::create_directories(dir);
  write_fields((dir / "f.h5").string(), fs, "", "synthetic", 1, 1);
  const FieldSet back = read_fields((dir / "f.h5").string());
  std::istringstream csv(profile_csv(back, -7.3, -5.1, 8.2, 6.6, 57));
  std::string line;
  int n = 0;
  while (std::getline(csv, line)) {
    if (line[0] == '#' || line[0] == 's') continue;
    double s, x, y, vf, vf_se, ux;
    char c;
    std::istringstream ls(line);
    ls >> s >> c >> x >> c >> y >> c >> vf >> c >> vf_se >> c >> ux;
    EXPECT_NEAR(ux, 1.0 + 2 * x - 3 * y + 0.5 * x * y, 1e-8) << line;  // bilinear: exact
    EXPECT_NEAR(vf, 0.01 * x + 0.2, 1e-10);
    ++n;
  }
  EXPECT_EQ(n, 57);
}

TEST(Analysis, CompareSelfIsZeroAndScaledIsOnePercent) {
  const Grid2D g{0, 0, 1, 1, 30, 20};
  auto a =
      synthetic(g, {{"ux", [](double x, double y) { return std::sin(0.3 * x) + 0.1 * y - 1.0; }},
                    {"T", [](double x, double y) { return 1.0 + 0.01 * x * y; }}});
  const auto self = compare(a, a, nullptr);
  for (const auto& f : self.fields) {
    EXPECT_EQ(f.rms_relative, 0.0);
    EXPECT_EQ(f.max_relative, 0.0);
    EXPECT_EQ(f.bins, g.size());
  }
  auto b = a;
  for (auto& f : b.fields)
    for (auto& v : f.value) v *= 1.01;
  const auto scaled = compare(a, b, nullptr);
  for (const auto& f : scaled.fields) {
    EXPECT_NEAR(f.rms_relative, 0.01, 1e-12) << f.name;
    EXPECT_NEAR(f.max_relative, 0.01, 1e-12) << f.name;
  }
  // a region excludes bins; a finer second grid is coarse-grained onto the coarser one
  const auto half = compare(a, b, [](double x, double) { return x < 15; });
  EXPECT_EQ(half.fields[0].bins, g.size() / 2);
  const Grid2D fine{0, 0, 0.5, 0.5, 60, 40};
  auto c = synthetic(fine, {{"T", [](double x, double y) { return 1.01 * (1.0 + 0.01 * x * y); }}});
  const auto cross =
      compare(a, c, [](double x, double y) { return x > 1 && x < 29 && y > 1 && y < 19; });
  ASSERT_EQ(cross.fields.size(), 1u);
  // the mean of a bilinear field over a coarse bin is its centre value: exact to round-off
  EXPECT_NEAR(cross.fields[0].rms_relative, 0.01, 1e-12);
  EXPECT_EQ(cross.coarse_grained, "b");
}

// Conservative coarse-graining: onto a coarser grid that is neither aligned nor an
// integer multiple, the integral of volume fraction over the covered area and the momentum
// (integral of volume fraction x u) are kept to round-off; counts are summed.
TEST(Analysis, CoarseGrainKeepsIntegralsExactly) {
  const Grid2D fine{-3.0, -2.0, 0.5, 0.25, 36, 48};  // [-3, 15] x [-2, 10]
  auto f = synthetic(
      fine, {{"volume_fraction",
              [](double x, double y) { return 0.02 + 0.01 * std::sin(x) * std::cos(0.5 * y); }},
             {"ux", [](double x, double y) { return std::exp(-0.1 * x) + y * y; }}});
  for (std::size_t k = 0; k < f.count.size(); ++k) f.count[k] = 1.0 + static_cast<double>(k % 7);
  const Grid2D coarse{-3.0, -2.0, 1.5,
                      1.2,  12,   10};  // [-3, 15] x [-2, 10], bins straddle fine bins
  const auto c = coarse_grain(f, coarse);
  auto integral = [](const FieldSet& s, bool momentum) {
    const Field* nu = s.find("volume_fraction");
    const Field* u = s.find("ux");
    double m = 0;
    for (std::size_t k = 0; k < s.grid.size(); ++k)
      m += nu->value[k] * (momentum ? u->value[k] : 1.0) * s.grid.dx * s.grid.dy;
    return m;
  };
  EXPECT_NEAR(integral(c, false), integral(f, false), 1e-13 * integral(f, false));
  EXPECT_NEAR(integral(c, true), integral(f, true), 1e-13 * std::abs(integral(f, true)));
  double cf = 0, cc = 0;
  for (double v : f.count) cf += v;
  for (double v : c.count) cc += v;
  EXPECT_NEAR(cc, cf, 1e-12 * cf);
  // a solid (NaN) fine bin contributes nothing: the coarse bin is the mean of the rest
  auto g = f;
  g.fields[0].value[0] = std::nan("");
  const auto cs = coarse_grain(g, coarse);
  EXPECT_TRUE(std::isfinite(cs.fields[0].value[0]));
}

// The MD state at a plane: a field linear in y is recovered exactly at the plane from the rows
// below it; a plane inside a bin is refused.
TEST(Analysis, ValuesAtPlaneExtrapolateLinearFieldsExactly) {
  const Grid2D g{0, 0, 1, 1, 4, 10};
  auto f = synthetic(g, {{"uy", [](double x, double y) { return -1.0 - 0.05 * y + 0.01 * x; }}});
  const auto pv = values_at_plane(f, f.fields[0], 10.0, 4);
  for (int i = 0; i < g.nx; ++i) EXPECT_NEAR(pv.value[i], -1.0 - 0.5 + 0.01 * g.xc(i), 1e-12);
  EXPECT_NEAR(pv.stderr_[0], 0.0, 1e-15);  // the synthetic errors are 0
  EXPECT_THROW(values_at_plane(f, f.fields[0], 9.5, 4), IoError);
  EXPECT_THROW(values_at_plane(f, f.fields[0], 3.0, 4),
               IoError);  // rows 2, 1, 0, -1: too few below
}

// The noise floor of a comparison is sqrt(Sum se^2 / Sum A^2); the speed-normalised velocity
// difference divides by the flow speed; the regional shares of the squared difference add to 1.
TEST(Analysis, CompareNoiseFloorSpeedNormalisedAndShares) {
  const Grid2D g{0, 0, 1, 1, 10, 10};
  auto a = synthetic(g, {{"ux", [](double, double) { return 0.0 + 1e-3; }},
                         {"uy", [](double, double) { return -2.0; }}});
  for (auto& fl : a.fields) fl.stderr_.assign(g.size(), 0.01);
  auto b = a;
  for (auto& v : b.fields[0].value) v += 0.02;  // u_x off by 1 % of the speed
  const auto c = compare(a, b, nullptr);
  const auto& ux = c.fields[0];
  EXPECT_NEAR(ux.speed_normalised, 0.02 / std::hypot(1e-3, 2.0), 1e-12);
  EXPECT_NEAR(c.fields[1].noise_floor, std::sqrt(2.0) * 0.01 / 2.0,
              1e-12);  // se_A and se_B combined
  const auto shares = squared_difference_shares(
      ux, c.grid, {[](double x, double) { return x < 3; }, [](double x, double) { return x < 5; }});
  ASSERT_EQ(shares.size(), 3u);
  EXPECT_NEAR(shares[0], 0.3, 1e-12);
  EXPECT_NEAR(shares[1], 0.2, 1e-12);
  EXPECT_NEAR(shares[2], 0.5, 1e-12);
}

// A synthetic oblique shock: ux jumps from 0 to +/-U across |x| = tan(beta) |y| below the tip,
// volume fraction from 0.01 to 0.03, T from 1 to 5. Angle within 0.5 degrees, jumps within 1 %.
TEST(Analysis, ShockDetectionOnSyntheticFront) {
  const double beta = 23.0 * std::acos(-1.0) / 180.0;
  const Grid2D g{-80, -100, 1, 1, 160, 140};
  auto inside = [&](double x, double y) { return y < 0 && std::abs(x) < std::tan(beta) * -y; };
  auto fs = synthetic(
      g, {{"ux", [&](double x, double y) { return inside(x, y) ? (x > 0 ? 0.4 : -0.4) : 0.0; }},
          {"uy", [&](double x, double y) { return inside(x, y) ? -0.8 : -1.0; }},
          {"volume_fraction", [&](double x, double y) { return inside(x, y) ? 0.03 : 0.01; }},
          {"T", [&](double x, double y) { return inside(x, y) ? 5.0 : 1.0; }},
          {"mach_ideal", [&](double x, double y) { return inside(x, y) ? 2.0 : 10.0; }}});
  for (int side : {1, -1}) {
    const ShockFit f = locate_shock(fs, "mach_ideal", 0.0, -70, -20, side);
    EXPECT_NEAR(f.angle * 180 / std::acos(-1.0), 23.0, 0.5) << side;
    EXPECT_NEAR(f.density_ratio, 3.0, 0.03);
    EXPECT_NEAR(f.temperature_ratio, 5.0, 0.05);
    EXPECT_NEAR(f.speed_ratio, std::hypot(0.4, 0.8), 0.01 * std::hypot(0.4, 0.8));
    EXPECT_NEAR(f.mach_upstream, 10.0, 1e-12);
    EXPECT_NEAR(f.mach_ratio, 0.2, 0.002);
  }
}

TEST(Analysis, StreamlinesOfUniformAndRotatingFlows) {
  const Grid2D g{-10, -10, 0.5, 0.5, 40, 40};
  auto uni = synthetic(
      g, {{"ux", [](double, double) { return 0.6; }}, {"uy", [](double, double) { return -0.8; }}});
  const auto line = streamline(uni, -5, 5, 0.1, 80);
  ASSERT_GT(line.size(), 50u);
  for (const auto& [x, y] : line)
    EXPECT_NEAR(0.8 * (x + 5) + 0.6 * (y - 5), 0.0, 1e-12);  // straight
  auto rot = synthetic(
      g, {{"ux", [](double, double y) { return -y; }}, {"uy", [](double x, double) { return x; }}});
  const auto circle = streamline(rot, 4.0, 0.0, 0.05, 600);
  ASSERT_EQ(circle.size(), 601u);
  for (const auto& [x, y] : circle) EXPECT_NEAR(std::hypot(x, y), 4.0, 1e-6);
}

TEST(Analysis, BadFieldsFileIsAClearError) {
  const auto dir = test::scratch("analysis-bad");
  std::filesystem::create_directories(dir);
  write_text_atomic(dir / "x.h5", "not hdf5");
  try {
    read_fields((dir / "x.h5").string());
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos);
  }
}
