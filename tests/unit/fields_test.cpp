// SPDX-License-Identifier: MIT
// The field accumulator on synthetic particle data with a known answer.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "core/error.hpp"
#include "core/h5.hpp"
#include "fields/accumulator.hpp"
#include "grains/kinetic_theory.hpp"
#include "test_util.hpp"

using namespace granshock;
using namespace granshock::fields;

TEST(Fields, KnownMomentsVolumeFractionAndPressure) {
  Grid2D g{-2.0, -1.0, 1.0, 1.0, 4, 2};
  Accumulator acc(g, 2);
  // Block 0: 10 samples; bin (ix=1, iy=0) holds 3 particles per sample with vx = 1, 2, 3.
  // Block 1: 10 samples; the same bin holds 3 particles with vx = 2, 3, 4.
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 10; ++k) {
      acc.add_sample(b);
      for (int p = 0; p < 3; ++p) acc.add_particle(b, -0.5, -0.5, {1.0 + p + b, 0.5, 0.0});
    }
    acc.add_time(b, 5.0);
    acc.add_collision(b, -0.5, -0.5, 6.0);
  }
  FinalizeParams fp;
  fp.gap = 16.0;           // deep bins: nu ~ 0.1
  fp.velocity_unit = 2.0;  // sigma/tau in m/s
  fp.pressure_unit = 10.0;
  const FieldSet fs = acc.finalize(fp);
  const std::size_t bin = 0 * 4 + 1;
  EXPECT_EQ(fs.count[bin], 60.0);
  EXPECT_TRUE(std::isnan(fs.find("ux")->value[0]));  // empty bin
  EXPECT_EQ(fs.count[0], 0.0);
  // mean vx = 2.5 (reduced) -> 5 m/s; variance of {1,2,3,2,3,4} = 11/12 -> x 4 (m/s)^2
  EXPECT_NEAR(fs.find("ux")->value[bin], 5.0, 1e-12);
  EXPECT_NEAR(fs.find("uy")->value[bin], 1.0, 1e-12);
  EXPECT_NEAR(fs.find("T_xx")->value[bin], 4.0 * 11.0 / 12.0, 1e-12);
  EXPECT_NEAR(fs.find("T_yy")->value[bin], 0.0, 1e-12);
  EXPECT_NEAR(fs.find("T")->value[bin], 4.0 * 11.0 / 36.0, 1e-12);
  EXPECT_NEAR(fs.find("T_inplane")->value[bin], 4.0 * 11.0 / 24.0, 1e-12);
  const double nu = 3.0 * std::numbers::pi / 6.0 / 16.0;
  EXPECT_NEAR(fs.find("volume_fraction")->value[bin], nu, 1e-12);
  EXPECT_NEAR(fs.find("area_fraction")->value[bin], 3.0 * std::numbers::pi / 4.0, 1e-12);
  // collisional pressure: sum r.J / (3 V T) = 12 / (3 * 1.6 * 10) reduced, x 10 Pa
  EXPECT_NEAR(fs.find("pressure_collisional")->value[bin], 10.0 * 12.0 / (3 * 16.0 * 10), 1e-12);
  // block standard error of ux: block means 2 and 3 (reduced) -> 4 and 6 m/s -> SE = 1
  EXPECT_NEAR(fs.find("ux")->stderr_[bin], 1.0, 1e-12);
  // ideal sound speed sqrt(5T/3) and Mach = |u| / dense c
  const double T3 = 11.0 / 36.0;
  EXPECT_NEAR(fs.find("sound_speed_ideal")->value[bin], 2.0 * std::sqrt(5.0 * T3 / 3.0), 1e-12);
  EXPECT_NEAR(fs.find("mach")->value[bin],
              std::hypot(2.5, 0.5) / (std::sqrt(T3) * grains::sound_speed_factor(nu, 1.0)), 1e-12);
}

// docs/theory.md section 4 table: c/sqrt(T/m) for e = 0.97 with Carnahan-Starling (and
// docs/validation-cases.md D6).
TEST(Fields, SoundSpeedFactorTable) {
  const double nu[] = {0.01, 0.018, 0.05, 0.10, 0.20, 0.30};
  const double c[] = {1.343, 1.386, 1.574, 1.923, 2.907, 4.517};
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(grains::sound_speed_factor(nu[k], 0.97), c[k], 6e-4) << nu[k];
  EXPECT_NEAR(grains::sound_speed_factor(1e-12, 1.0), std::sqrt(5.0 / 3.0),
              1e-9);                                                 // ideal gas limit
  EXPECT_NEAR(grains::sound_speed_factor(0.05, 1.0), 1.5778, 2e-4);  // D6, e = 1 with CS
}

TEST(Fields, SmoothKernelsConserveMass) {
  for (Kernel k : {Kernel::gaussian, Kernel::lucy}) {
    Grid2D g{0.0, 0.0, 0.5, 0.5, 40, 40};
    Accumulator acc(g, 1, k, 1.2);
    acc.add_sample(0);
    for (int p = 0; p < 50; ++p) acc.add_particle(0, 5.0 + 0.13 * p, 7.0 + 0.07 * p, {1, 0, 0});
    FinalizeParams fp;
    const FieldSet fs = acc.finalize(fp);
    double total = 0;
    for (double c : fs.count) total += c;
    EXPECT_NEAR(total, 50.0, 1e-9);
    EXPECT_NEAR(fs.find("ux")->value[static_cast<std::size_t>(16) * 40 + 12], 1.0, 1e-12);
  }
}

TEST(Fields, WriterRoundTripWithSolidMask) {
  Grid2D g{-1.0, -1.0, 1.0, 1.0, 2, 2};
  Accumulator acc(g, 1);
  acc.add_sample(0);
  for (double x : {-0.5, 0.5})
    for (double y : {-0.5, 0.5}) acc.add_particle(0, x, y, {x, y, 0});
  FinalizeParams fp;
  fp.solid = [](double x, double y) { return x > 0 && y > 0; };
  const FieldSet fs = acc.finalize(fp);
  const auto dir = test::scratch("fields-writer");
  std::filesystem::create_directories(dir);
  write_fields((dir / "fields.h5").string(), fs, "[x]\n", "test", 1.0, 1.0);
  h5::File f((dir / "fields.h5").string(), h5::File::Mode::read);
  const auto ux = f.read_double("ux", 2);
  ASSERT_EQ(ux.size(), 4u);
  EXPECT_NEAR(ux[0], -0.5, 1e-15);  // [iy=0, ix=0]
  EXPECT_NEAR(ux[1], 0.5, 1e-15);   // [iy=0, ix=1]
  EXPECT_TRUE(std::isnan(ux[3]));   // solid bin
  EXPECT_EQ(f.read_double("count", 2)[3], 0.0);
  EXPECT_EQ(f.read_attr_string("ux", "units"), "m/s");
  EXPECT_EQ(f.read_double("x").size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(dir / "fields.xdmf"));
}

// An attribute over HDF5's 64 KB compact limit (a continuum checkpoint's residual history after a
// thousand pseudo steps failed to write: "cannot write attribute 'residuals'") is written and read
// back whole, in a checkpoint (digest, user block) and in a plain file.
TEST(Fields, LargeAttributesAreWrittenAndReadBack) {
  std::string big;
  for (int k = 0; big.size() < 300000; ++k) big += fmt::format("{},{:.6e}\n", k, 1.0 / (k + 1));
  for (auto mode : {h5::File::Mode::truncate, h5::File::Mode::truncate_digest}) {
    const auto path = (test::scratch("big-attr") += ".h5").string();
    {
      h5::File f(path, mode);
      f.attr("/", "residuals", big);
      f.close();
    }
    h5::File r(path, h5::File::Mode::read);
    EXPECT_EQ(r.read_attr_string("/", "residuals"), big);
  }
}

// The whole-file digest of checkpoints: a file written now opens; one changed byte past the user
// block is refused; a file carrying the earlier byte-wise FNV-1a 64 digest (its own tag, computed
// here independently) still opens, and is refused once changed.
TEST(Fields, CheckpointDigestCurrentAndEarlierFormat) {
  const auto path = (test::scratch("digest") += ".h5").string();
  {
    h5::File f(path, h5::File::Mode::truncate_digest);
    f.write("x", std::vector<double>(5000, 0.25));
    f.close();
  }
  EXPECT_NO_THROW(h5::File(path, h5::File::Mode::read));
  auto bytes = [&] {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  auto put = [&](const std::string& b) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
  };
  const std::string good = bytes();
  ASSERT_EQ(good.compare(0, 20, "granshock-fnv1a64x4:"), 0) << good.substr(0, 40);
  std::string bad = good;
  bad[good.size() / 2] ^= 0x10;
  put(bad);
  EXPECT_THROW(h5::File(path, h5::File::Mode::read), IoError);
  // the earlier format: FNV-1a 64 over every byte after the 512-byte user block
  auto old_format = [](std::string b) {
    std::uint64_t h = 14695981039346656037ULL;
    for (std::size_t i = 512; i < b.size(); ++i)
      h = (h ^ static_cast<unsigned char>(b[i])) * 1099511628211ULL;
    const std::string head = fmt::format("granshock-fnv1a64:{:016x}\n", h);
    std::fill(b.begin(), b.begin() + 64, '\0');
    std::copy(head.begin(), head.end(), b.begin());
    return b;
  };
  put(old_format(good));
  EXPECT_NO_THROW(h5::File(path, h5::File::Mode::read));
  std::string old_bad = old_format(good);
  old_bad[good.size() / 2] ^= 0x10;
  put(old_bad);
  EXPECT_THROW(h5::File(path, h5::File::Mode::read), IoError);
}
