// SPDX-License-Identifier: MIT
// Restart: a run resumed from its checkpoint, or started from a snapshot, continues exactly as
// if it had never stopped (bitwise equal particle states).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "md/config.hpp"
#include "md/run.hpp"
#include "test_util.hpp"

using namespace granshock;

namespace {
const char* kGas = R"(
[particles]
count = 500
packing_fraction = 0.1
[initial]
rotational_temperature = 1.0
[collision]
restitution = 0.9
friction = 0.5
tangential_restitution = 0.35
tc_time = 1e-4
[run]
seed = 77
end_time = 6.0
checkpoint_interval = 2.0
thermo_interval = 0.25
progress = false
)";

nlohmann::json run(const std::string& dir, const std::vector<std::string>& ov, bool resume,
                   const std::string& text = kGas) {
  Config cfg = Config::parse(text, "gas.toml", ov);
  const auto mc = md::parse_md_config(cfg);
  md::RunOptions ro;
  ro.out = dir;
  ro.resume = resume;
  ro.quiet = true;
  return md::run_md(mc, ro);
}

std::vector<double> positions(const std::string& dir) {
  h5::File f(dir + "/snapshot.h5", h5::File::Mode::read);
  auto r = f.read_double("particles/position", 3);
  auto v = f.read_double("particles/velocity", 3);
  auto w = f.read_double("particles/angular_velocity", 3);
  r.insert(r.end(), v.begin(), v.end());
  r.insert(r.end(), w.begin(), w.end());
  return r;
}
}  // namespace

TEST(Restart, ResumeEqualsUninterruptedRun) {
  const std::string a = test::scratch("restart-a").string(),
                    b = test::scratch("restart-b").string();
  const auto sa = run(a, {}, false);
  run(b, {"run.end_time=4.0"}, false);  // "killed" at t = 4, just after a checkpoint
  // --resume reads the effective config of the stopped run, with the end time extended
  const std::string eff = read_text(b + "/config.effective.toml");
  const auto sb = run(b, {"run.end_time=6.0"}, true, eff);
  EXPECT_EQ(sa["collisions_total"], sb["collisions_total"]);
  EXPECT_EQ(sa["events_total"], sb["events_total"]);
  const auto pa = positions(a), pb = positions(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) ASSERT_EQ(pa[k], pb[k]) << k;
  EXPECT_EQ(sa["energy_dissipated"], sb["energy_dissipated"]);
  // the thermo series is complete and has no duplicated rows
  const auto rows = md::read_thermo(b + "/thermo.csv");
  const auto rows_a = md::read_thermo(a + "/thermo.csv");
  ASSERT_EQ(rows.size(), rows_a.size());
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(rows[k].T_trans, rows_a[k].T_trans);
}

TEST(Restart, SnapshotStartContinuesTrajectory) {
  const std::string a = test::scratch("snap-a").string(), b = test::scratch("snap-b").string(),
                    c = test::scratch("snap-c").string();
  run(a, {}, false);
  run(b, {"run.end_time=4.0"}, false);
  // start a new run from b's final snapshot (t = 4) and run to t = 6; TC memory is not in a
  // snapshot, so use a config without the TC model for this comparison
  std::string text = kGas;
  text.replace(text.find("tc_time = 1e-4"), 14, "tc_time = 0.0");
  run(a + "-notc", {}, false, text);
  run(b + "-notc", {"run.end_time=4.0"}, false, text);
  run(c, {"initial.lattice=\"snapshot\"", "initial.snapshot=\"" + b + "-notc/snapshot.h5\""}, false,
      text);
  const auto pa = positions(a + "-notc"), pc = positions(c);
  ASSERT_EQ(pa.size(), pc.size());
  for (std::size_t k = 0; k < pa.size(); ++k) ASSERT_EQ(pa[k], pc[k]) << k;
}

TEST(Restart, ResumeWithoutCheckpointIsAClearError) {
  const std::string d = test::scratch("restart-none").string();
  try {
    run(d, {}, true);
    FAIL() << "expected an error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.h5' does not exist"), std::string::npos)
        << e.what();
  }
}

TEST(Restart, CorruptCheckpointIsAClearError) {
  const std::string d = test::scratch("restart-corrupt").string();
  std::filesystem::create_directories(d);
  write_text_atomic(d + "/checkpoint.h5", "this is not HDF5");
  try {
    run(d, {}, true);
    FAIL() << "expected an error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos) << e.what();
  }
}

// The thermo rows' overlap audit: every row reports the largest overlap seen at a contact since
// the previous row (each pair and wall collision checks its own distance) or in an all-pairs
// audit (the first row, every checkpoint, every 50 collisions per particle), so no row is NaN and
// every one is round-off; a run that is resumed writes the same table (the value seen since the
// last row is checkpointed).
TEST(Restart, OverlapAuditOnEveryRowAndTheSameAfterAResume) {
  const std::string a = test::scratch("audit-a").string(), b = test::scratch("audit-b").string();
  run(a, {"run.end_time=12.0"}, false);
  const auto rows = md::read_thermo(a + "/thermo.csv");
  ASSERT_GT(rows.size(), 20u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_GE(rows[k].overlap, 0.0) << "row " << k << " at " << rows[k].cpp;  // NaN fails too
    EXPECT_LT(rows[k].overlap, 1e-9) << "row " << k;
  }
  EXPECT_GT(rows.back().cpp, 4.0);      // the rows saw collisions
  run(b, {"run.end_time=4.0"}, false);  // stopped at t = 4 (a checkpoint), then resumed to t = 12
  run(b, {"run.end_time=12.0"}, true, read_text(b + "/config.effective.toml"));
  EXPECT_EQ(read_text(a + "/thermo.csv"), read_text(b + "/thermo.csv"));
}
