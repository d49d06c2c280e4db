// SPDX-License-Identifier: MIT
// The wedge analysis behind `profile --cut` and `compare` (src/analysis/wedge_analysis.*), called
// directly on synthetic fields with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "test_util.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/dsmc_run.hpp"

using namespace granshock;

namespace {
// a 120 x 150 sigma grid (x in [-60, 60], y in [-140, 10]) with uniform fields, count 1
fields::FieldSet uniform(double ux) {
  fields::FieldSet f;
  f.grid = {-60, -140, 1, 1, 120, 150};
  f.count.assign(f.grid.size(), 1.0);
  const std::size_t n = f.grid.size();
  f.fields.push_back({"volume_fraction", "1", std::vector<double>(n, 0.1), std::vector<double>(n)});
  f.fields.push_back({"ux", "m/s", std::vector<double>(n, ux), std::vector<double>(n)});
  f.fields.push_back({"uy", "m/s", std::vector<double>(n, -1.0), std::vector<double>(n)});
  f.fields.push_back({"T", "m^2/s^2", std::vector<double>(n, 0.01), std::vector<double>(n)});
  f.fields.push_back({"mach", "1", std::vector<double>(n, 10.0), std::vector<double>(n)});
  return f;
}
md::Prism2D paper_wedge() {  // H = 100 sigma, 15 degrees, tip at the origin: base at y = -100
  return md::make_wedge({0.0, 0.0}, 100.0, 15.0 * std::numbers::pi / 180.0, {});
}
}  // namespace

TEST(NamedCut, BuiltInCutsSpanTheGrid) {
  const auto f = uniform(0.1);
  const auto w = paper_wedge();
  const wedge::Cut r = wedge::named_cut(f, &w, "row30");
  EXPECT_EQ(r.x0, -60);
  EXPECT_EQ(r.x1, 60);
  EXPECT_EQ(r.y0, -30);
  EXPECT_EQ(r.y1, -30);
  EXPECT_EQ(wedge::named_cut(f, &w, "fig4a").y0, -40);                      // the paper's Fig. 4
  EXPECT_NEAR(wedge::named_cut(f, &w, "fan").y0, w.vertices[1].y - 15, 0);  // below the base
  EXPECT_NEAR(w.vertices[1].y, -100, 1e-12);
}

TEST(NamedCut, UnknownCutNamesTheKnownOnes) {
  const auto f = uniform(0.1);
  try {
    wedge::named_cut(f, nullptr, "fan");  // no wedge: no fan cut
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'fan': no such cut"), std::string::npos) << m;
    EXPECT_NE(m.find("fig4a, row10, row100"), std::string::npos) << m;
  }
}

TEST(NamedCut, ConfigTableTakesPrecedence) {
  const auto dir = test::scratch("named-cut");
  std::filesystem::create_directories(dir);
  const auto p = (dir / "cuts.toml").string();
  write_text_atomic(p, "[cuts]\nrow30 = [[-5, -31, 0], [5, -29, 0]]\nbad = [[0, 0, 0]]\n");
  const auto f = uniform(0.1);
  const wedge::Cut c = wedge::named_cut(f, nullptr, "row30", p);
  EXPECT_EQ(c.x0, -5);
  EXPECT_EQ(c.y0, -31);
  EXPECT_EQ(c.x1, 5);
  EXPECT_EQ(c.y1, -29);
  EXPECT_THROW(wedge::named_cut(f, nullptr, "bad", p), ConfigError);  // one point, not two
}

TEST(CompareFiles, UniformOffsetGivesItsRelativeDifference) {
  const auto a = uniform(0.5), b = uniform(0.505);  // u_x 1 % higher everywhere
  const auto w = paper_wedge();
  const auto dir = test::scratch("compare-files");
  std::filesystem::create_directories(dir);
  const auto maps = (dir / "compare.h5").string();
  const auto r = wedge::compare_files({"a.h5", "b.h5", "bulk", 5.0, 5.0, 0.0, maps}, &w, a, b);
  const auto& ux = r.report["fields"]["ux"];
  // |B - A|_2 / |A|_2 = 0.005 / 0.5 on every bin, to round-off
  EXPECT_NEAR(ux["rms_relative"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(r.report["fields"]["T"]["rms_relative"].get<double>(), 0.0, 0.0);
  EXPECT_EQ(r.report["region"], "bulk");
  EXPECT_EQ(r.report["difference_maps"], maps);
  h5::File f(maps, h5::File::Mode::read);
  EXPECT_EQ(f.read_attr_string("/", "format"), "granshock-compare-1");
  EXPECT_EQ(f.read_double("x").size(), 120u);
  // the bins inside the wedge or within 5 sigma of it are outside the bulk: NaN in the map
  const auto d = f.read_double("ux_difference", 120);
  ASSERT_EQ(d.size(), a.grid.size());
  EXPECT_TRUE(std::isnan(d[static_cast<std::size_t>(100) * 120 + 60]));   // (0.5, -39.5): inside
  EXPECT_NEAR(d[static_cast<std::size_t>(149) * 120 + 0], 0.005, 1e-15);  // top-left corner
}

TEST(CompareFiles, RegionsNeedAWedgeAndKnudsenNeedsItsFields) {
  const auto a = uniform(0.5);
  EXPECT_THROW(wedge::compare_files({"a.h5", "a.h5", "tip", 5, 5, 0, ""}, nullptr, a, a),
               ConfigError);
  const auto w = paper_wedge();
  EXPECT_THROW(wedge::compare_files({"a.h5", "a.h5", "all", 5, 5, 0.1, ""}, &w, a, a), IoError);
}

TEST(DsmcResolution, WarnsAboveFivePercentOfTheMass) {
  nlohmann::json s;
  s["resolution"] = {{"mass_in_cells_coarser_than_mean_free_path", 0.04},
                     {"mass_where_dt_exceeds_half_the_collision_time", 0.05},
                     {"mean_free_path_min_sigma", 0.8},
                     {"collision_time_min_s", 2e-4}};
  EXPECT_EQ(wedge::dsmc_resolution_warning(s), "");  // 4 % and 5 %: not above 5 %
  s["resolution"]["mass_in_cells_coarser_than_mean_free_path"] = 0.12;
  const std::string w = wedge::dsmc_resolution_warning(s);
  EXPECT_NE(w.find("12 % of the mass sits in collision cells coarser"), std::string::npos) << w;
  EXPECT_NE(w.find("smallest 0.8 sigma"), std::string::npos) << w;
  s["resolution"]["mean_free_path_min_sigma"] = nullptr;  // not measured: shown as nan
  EXPECT_NE(wedge::dsmc_resolution_warning(s).find("smallest nan sigma"), std::string::npos);
}
