// SPDX-License-Identifier: MIT
// Config: unknown keys, wrong types and out-of-range values are errors naming the key; overrides
// apply; the effective config re-parses to the same values.
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/error.hpp"
#include "md/config.hpp"

using namespace granshock;

namespace {
const char* kBox = R"(
[particles]
count = 108
packing_fraction = 0.1
[collision]
restitution = 0.9
[run]
end_time = 1.0
)";

std::string error_of(const std::string& text, const std::vector<std::string>& ov = {}) {
  try {
    Config c = Config::parse(text, "test.toml", ov);
    md::parse_md_config(c);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, ParsesAndFillsDefaults) {
  Config c = Config::parse(kBox, "test.toml");
  const auto m = md::parse_md_config(c);
  EXPECT_EQ(m.count, 108);
  EXPECT_DOUBLE_EQ(m.spec.pair_law.e, 0.9);
  EXPECT_DOUBLE_EQ(m.spec.pair_law.beta0, -1.0);
  EXPECT_NE(m.effective_toml.find("tangential_restitution"), std::string::npos);
}

// An unknown key is named with where it came from (the file or --set) and the nearest known key
// (at most 3 edits away), else the keys its table takes; the message stays one short line.
TEST(Config, UnknownKeyIsNamed) {
  const auto msg = error_of(std::string(kBox) + "[gravity]\ng = [0,0,0]\ngg = 1\n");
  EXPECT_NE(msg.find("unknown config key 'gravity.gg' (in test.toml), did you mean 'gravity.g'?"),
            std::string::npos)
      << msg;
  const auto msg2 = error_of(kBox, {"colision.restitution=0.5"});
  EXPECT_NE(msg2.find("'colision' (from --set), did you mean 'collision'?"), std::string::npos)
      << msg2;
  const auto msg3 = error_of(kBox, {"run.qqqqqqqqq=1"});
  EXPECT_NE(msg3.find("[run] takes: "), std::string::npos) << msg3;
  EXPECT_NE(msg3.find("end_time"), std::string::npos) << msg3;
  EXPECT_LT(msg3.size(), 400u) << msg3;
}

TEST(Config, WrongTypeAndRangeAreNamed) {
  auto msg = error_of(kBox, {"collision.restitution=\"high\""});
  EXPECT_NE(msg.find("collision.restitution"), std::string::npos) << msg;
  EXPECT_NE(msg.find("found string \"high\""), std::string::npos) << msg;
  msg = error_of(kBox, {"collision.restitution=1.2"});
  EXPECT_NE(msg.find("expected a number in [0, 1]"), std::string::npos) << msg;
  msg = error_of(kBox, {"particles.count=-3"});
  EXPECT_NE(msg.find("particles.count"), std::string::npos) << msg;
  msg = error_of(kBox, {"gravity.g=[1,2]"});
  EXPECT_NE(msg.find("gravity.g': expected an array of 3 finite numbers"), std::string::npos)
      << msg;
  msg = error_of(kBox, {"collision.restitution_law=bizzon"});
  EXPECT_NE(msg.find("one of \"constant\" | \"bizon\""), std::string::npos) << msg;
  msg = error_of("[particles]\ncount = 10\n");
  EXPECT_NE(msg.find("run.end_time"), std::string::npos) << msg;
  msg = error_of("[particles\ncount = 10\n");
  EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
}

TEST(Config, OverridesAndEffectiveRoundTrip) {
  Config c = Config::parse(kBox, "test.toml",
                           {"collision.friction=0.15", "run.seed=99", "gravity.g=[0, -1, 0]"});
  const auto m = md::parse_md_config(c);
  EXPECT_DOUBLE_EQ(m.spec.pair_law.mu, 0.15);
  EXPECT_EQ(m.run.seed, 99u);
  EXPECT_DOUBLE_EQ(m.spec.gravity.y, -1.0);
  Config c2 = Config::parse(m.effective_toml, "effective.toml");
  const auto m2 = md::parse_md_config(c2);
  EXPECT_EQ(m2.effective_toml.substr(m2.effective_toml.find('\n', 80)),
            m.effective_toml.substr(m.effective_toml.find('\n', 80)));
  EXPECT_DOUBLE_EQ(m2.spec.box_hi.x, m.spec.box_hi.x);
}

TEST(Config, WallsArray) {
  Config c = Config::parse(
      std::string(kBox) +
          "[box]\nperiodic=[true,true,false]\n[[walls]]\nname='floor'\nnormal=[0,0,2]\n"
          "offset=0\nrestitution=0.5\n[[walls]]\nname='lid'\nnormal=[0,0,-1]\n"
          "offset=-5\nfriction=0.3\nvelocity=[0,0,-0.1]\n",
      "walls.toml");
  const auto m = md::parse_md_config(c);
  ASSERT_EQ(m.spec.obstacles.size(), 2u);
  const auto& floor = std::get<md::PlaneWall>(m.spec.obstacles[0]);
  EXPECT_DOUBLE_EQ(floor.normal.z, 1.0);  // normalised
  EXPECT_DOUBLE_EQ(floor.law.e, 0.5);
  const auto& lid = std::get<md::PlaneWall>(m.spec.obstacles[1]);
  EXPECT_DOUBLE_EQ(lid.law.e, 0.9);  // inherits the particle-particle value unless set
  EXPECT_DOUBLE_EQ(lid.law.mu, 0.3);
  auto msg = error_of(std::string(kBox) + "[[walls]]\nnormal=[0,0,0]\n");
  EXPECT_NE(msg.find("walls[0].normal"), std::string::npos) << msg;
}

// The resume check compares flattened keys: a changed value (also inside an array of tables),
// an added and a removed key are each found; numbers compare by value, not by spelling; a key
// on the safe list (exact or "section.*") passes, any other change is refused naming it.
TEST(Config, ResumeChangesAreFoundAndRefused) {
  const std::string a =
      "[run]\nseed = 1\nend_time = 2.0\n[[walls]]\nrestitution = 0.9\n[meta]\nnote = \"x\"\n";
  const std::string b =
      "[run]\nseed = 1\nend_time = 3.0\nextra = true\n[[walls]]\nrestitution = 0.8\n"
      "[meta]\nnote = \"y\"\n";
  const auto ch = config_changes(a, b);
  ASSERT_EQ(ch.size(), 4u);
  EXPECT_EQ(ch[0].key, "meta.note");
  EXPECT_EQ(ch[1].key, "run.end_time");
  EXPECT_EQ(ch[1].before, "2");
  EXPECT_EQ(ch[1].after, "3");
  EXPECT_EQ(ch[2].key, "run.extra");
  EXPECT_EQ(ch[2].before, "(absent)");
  EXPECT_EQ(ch[3].key, "walls.0.restitution");
  EXPECT_TRUE(
      config_changes(
          a,
          "[run]\nseed = 1\nend_time = 2.00\n[[walls]]\nrestitution = 9e-1\n[meta]\nnote = \"x\"\n")
          .empty());
  try {
    check_resume_config(a, b, {"meta.*", "run.end_time", "run.extra"}, "ck.h5");
    FAIL() << "a changed wall restitution was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("walls.0.restitution = 0.9 in the checkpoint, 0.8 now"), std::string::npos)
        << what;
    EXPECT_EQ(what.find("run.end_time ="), std::string::npos) << what;
  }
  EXPECT_EQ(check_resume_config(a, b, {"meta.*", "run.*", "walls.*"}, "ck.h5").size(), 4u);
}

// The effective config prints each float in its shortest exact form (gap =
// 1.6000000000000001): 1.6 stays 1.6, 0.1 + 0.2 keeps every digit it needs, a whole float keeps
// its decimal point (it must stay a TOML float), and strings are not touched; every value reads
// back to the identical double.
TEST(Config, EffectiveFloatsAreShortestAndExact) {
  Config c = Config::parse(
      "[a]\nx = 1.6\ny = 0.30000000000000004\nz = 2.0\nw = 1e-300\ns = \"1.50 and 2.0\"\n",
      "t.toml");
  Section a = c.section("a");
  const double x = a.get_double("x", 0, "-"), y = a.get_double("y", 0, "-"),
               z = a.get_double("z", 0, "-"), w = a.get_double("w", 0, "-");
  const std::string s = a.get_string("s", "");
  const std::string eff = c.effective_toml();
  EXPECT_NE(eff.find("x = 1.6\n"), std::string::npos) << eff;
  EXPECT_NE(eff.find("y = 0.30000000000000004\n"), std::string::npos) << eff;
  EXPECT_NE(eff.find("z = 2.0\n"), std::string::npos) << eff;
  EXPECT_NE(eff.find("1.50 and 2.0"), std::string::npos) << eff;
  Config back = Config::parse(eff, "eff.toml");
  Section b = back.section("a");
  EXPECT_EQ(b.get_double("x", 0, "-"), x);
  EXPECT_EQ(b.get_double("y", 0, "-"), y);
  EXPECT_EQ(b.get_double("z", 0, "-"), z);
  EXPECT_EQ(b.get_double("w", 0, "-"), w);
  EXPECT_EQ(b.get_string("s", ""), s);
}
