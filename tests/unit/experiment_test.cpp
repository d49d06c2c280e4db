// SPDX-License-Identifier: MIT
// The experiment's keys (setups/wedge/experiment.hpp) have one default and one meaning for every
// method: the MD wedge, the DSMC (the MD's parser) and the continuum read the same [cell],
// [wedge] and [inflow] from one text and agree on every quantity; the 3-D and in-plane
// temperatures are the same state whichever is given; the old two-meaning keys are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/config.hpp"
#include "core/error.hpp"
#include "drivers/continuum_config.hpp"
#include "drivers/run_kind.hpp"
#include "grains/kinetic_theory.hpp"
#include "setups/wedge/wedge.hpp"

using namespace granshock;

namespace {

// every key the two parsers share at its default, and nothing else
const std::string kMinimalWedge = "[cell]\n";
const std::string kMinimalContinuum = "[continuum]\ncell = 2.0\n[cell]\n";

wedge::WedgeConfig md_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  Config cfg = Config::parse(text, "md.toml", sets);
  return wedge::parse_wedge_config(cfg);
}
wedge::ContinuumConfig continuum_of(const std::string& text,
                                    const std::vector<std::string>& sets = {}) {
  Config cfg = Config::parse(text, "continuum.toml", sets);
  return wedge::parse_continuum_config(cfg);
}
std::string error_of(const std::string& text, const std::vector<std::string>& sets) {
  try {
    continuum_of(text, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// equal to round-off: a few ulps of the value (the derivations multiply and divide once each)
void expect_roundoff(double a, double b) {
  EXPECT_NEAR(a, b, 4e-16 * std::abs(b)) << a << " " << b;
}

}  // namespace

TEST(Experiment, MdAndContinuumReadTheSameDefaults) {
  const auto m = md_of(kMinimalWedge);
  const auto c = continuum_of(kMinimalContinuum);
  // the MD's default outlet was 10 sigma and the continuum's 30 before they shared one parse
  EXPECT_EQ(m.outlet_depth, c.outlet);
  EXPECT_EQ(m.outlet_depth, 30.0);
  EXPECT_EQ(m.width, c.width);
  EXPECT_EQ(m.gap, c.gap);
  EXPECT_EQ(m.inlet_height, c.inlet);
  EXPECT_EQ(m.wedge_height, c.height);
  EXPECT_EQ(m.half_angle_deg, c.half_angle_deg);
  EXPECT_EQ(m.apex_x, c.apex_x);
  EXPECT_EQ(m.inflow_volume_fraction, c.nu_in);
  EXPECT_EQ(m.inflow_speed_ms, c.U_ms);
  EXPECT_EQ(m.alpha, c.plates.alpha);
  // the MD injects the in-plane T, the continuum carries T = (2 + alpha)/3 of it: 0.0045 and
  // 0.0042 at alpha = 0.8 (to round-off: (2.8/3) 0.0045 is not the literal 0.0042)
  EXPECT_EQ(m.inflow_temperature_m2s2, 0.0045);
  expect_roundoff(c.T_m2s2, (2.0 + m.alpha) / 3.0 * m.inflow_temperature_m2s2);
  expect_roundoff(c.T_m2s2, 0.0042);
}

TEST(Experiment, EitherTemperatureGivesTheSameState) {
  const auto m3 = md_of(kMinimalWedge, {"inflow.temperature_3d=0.0042", "inflow.alpha=0.5"});
  expect_roundoff(m3.inflow_temperature_m2s2, 3.0 * 0.0042 / 2.5);
  const auto c =
      continuum_of(kMinimalContinuum, {"inflow.temperature_inplane=0.006", "inflow.alpha=0.5"});
  expect_roundoff(c.T_m2s2, 2.5 / 3.0 * 0.006);
  EXPECT_EQ(c.plates.alpha, 0.5);
  // mach replaces the temperature in both, at the config's speed, with the same sound speed
  const auto mm = md_of(kMinimalWedge, {"inflow.mach=4"});
  const auto cm = continuum_of(kMinimalContinuum, {"inflow.mach=4"});
  EXPECT_EQ(mm.inflow_speed_ms, cm.U_ms);
  expect_roundoff(cm.T_m2s2, (2.0 + mm.alpha) / 3.0 * mm.inflow_temperature_m2s2);
  const double f = grains::sound_speed_factor(0.018, 0.97);
  EXPECT_NEAR(cm.U_ms / (std::sqrt(cm.T_m2s2) * f), 4.0, 1e-12);
}

TEST(Experiment, TwoMeaningKeysAreRefusedNamingTheirSuccessors) {
  std::string msg = error_of(kMinimalContinuum, {"inflow.temperature=0.0042"});
  EXPECT_NE(msg.find("inflow.temperature_inplane"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inflow.temperature_3d"), std::string::npos) << msg;
  msg = error_of(kMinimalContinuum, {"plates.alpha=0.8"});
  EXPECT_NE(msg.find("inflow.alpha"), std::string::npos) << msg;
  msg = error_of(kMinimalContinuum,
                 {"inflow.temperature_inplane=0.0045", "inflow.temperature_3d=0.0042"});
  EXPECT_NE(msg.find("one of inflow.temperature_inplane and inflow.temperature_3d"),
            std::string::npos)
      << msg;
  EXPECT_THROW(md_of(kMinimalWedge, {"cell.sides=outflow"}), ConfigError);
}

// One rule for what a config runs (drivers/run_kind.hpp), whatever the order of its tables.
TEST(RunKind, OneRuleForEveryConfig) {
  using wedge::RunKind;
  auto kind = [](const std::string& text) {
    Config cfg = Config::parse(text, "k.toml");
    return wedge::classify(cfg);
  };
  EXPECT_EQ(kind("[box]\n"), RunKind::box_md);
  EXPECT_EQ(kind("[cell]\n[wedge]\n"), RunKind::wedge_md);
  EXPECT_EQ(kind("[dsmc]\n[cell]\n"), RunKind::dsmc);
  EXPECT_EQ(kind("[cell]\n[dsmc]\n"), RunKind::dsmc);
  EXPECT_EQ(kind("[cell]\n[continuum]\n"), RunKind::continuum);
  EXPECT_EQ(kind("[continuum]\n[dsmc]\n[cell]\n"), RunKind::continuum);
  EXPECT_THROW(kind("[dsmc]\n[box]\n"), ConfigError);  // the DSMC runs only the wedge
  Config cfg = Config::parse("[dsmc]\n[cell]\n", "d.toml");
  try {
    wedge::require_kind(cfg, {RunKind::box_md, RunKind::wedge_md}, "d.toml", false, " --resume");
    ADD_FAILURE() << "a DSMC config passed as an MD config";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("run it with granshock dsmc --resume"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(wedge::require_kind(cfg, {RunKind::dsmc}, "d.toml"));
}
