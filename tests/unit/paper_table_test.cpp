// SPDX-License-Identifier: MIT
// The paper's claims table (src/paper/paper_table.cpp) against the numbers of the paper typed
// independently into tests/data/paper_values.json, and the table's own consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "test_util.hpp"
#include "paper/paper_claims.hpp"
#include "paper/paper_table.hpp"

using granshock::wedge::claim_spec;
using granshock::wedge::claim_table;
using K = granshock::wedge::ClaimSpec::Kind;

TEST(PaperTable, ValuesAreThePapers) {
  const auto ref = granshock::test::data("paper_values.json")["values"];
  ASSERT_GE(ref.size(), 9u);
  for (const auto& [id, r] : ref.items()) {
    const auto& c = claim_spec(id);
    // the same decimal literal: equal to the last bit
    EXPECT_EQ(c.value, r["value"].get<double>()) << id;
    // the row quotes the sentence that carries the number
    EXPECT_NE(std::string(c.source).find(r["words"].get<std::string>()), std::string::npos)
        << id << ": " << c.source;
  }
}

TEST(PaperTable, EveryRowIsComplete) {
  std::set<std::string> ids;
  for (const auto& c : claim_table()) {
    EXPECT_TRUE(ids.insert(std::string(c.id)).second) << "duplicate row " << c.id;
    EXPECT_FALSE(c.quantity.empty()) << c.id;
    EXPECT_FALSE(c.source.empty()) << c.id;
    switch (c.kind) {
      case K::number:  // the paper column is the value, formatted; a relative tolerance
        EXPECT_TRUE(c.paper.empty()) << c.id;
        EXPECT_TRUE(std::isfinite(c.value) && c.value != 0) << c.id;
        EXPECT_TRUE(c.tolerance > 0 && c.tolerance < 1) << c.id;
        break;
      case K::stated:  // words and the number they state
        EXPECT_FALSE(c.paper.empty()) << c.id;
        EXPECT_TRUE(std::isfinite(c.value)) << c.id;
        EXPECT_GT(c.tolerance, 0) << c.id;
        break;
      case K::measured:  // the reference is measured: no value of the paper's
        EXPECT_TRUE(std::isnan(c.value)) << c.id;
        EXPECT_GT(c.tolerance, 0) << c.id;
        break;
      case K::yes_no:
      case K::none:
        EXPECT_FALSE(c.paper.empty()) << c.id;
        EXPECT_TRUE(std::isnan(c.value)) << c.id;
        break;
    }
  }
  EXPECT_EQ(ids.size(), 28u);
  EXPECT_THROW(claim_spec("no_such_claim"), std::out_of_range);
}

// A claim reads a summary's number by name: a stage that did not run (no summary) and a value that
// was not measured (null) read NaN, "not measured"; a summary without the name is a renamed or
// misspelt quantity and throws, naming it, instead of reading "not measured".
TEST(PaperTable, AMissingSummaryKeyThrowsNamingIt) {
  using granshock::wedge::num;
  const nlohmann::ordered_json ran = {{"mach_tip", 11.8}, {"mach_inlet", nullptr}};
  EXPECT_EQ(num(ran, "mach_tip"), 11.8);
  EXPECT_TRUE(std::isnan(num(ran, "mach_inlet")));
  EXPECT_TRUE(std::isnan(num(nlohmann::ordered_json(), "mach_tip")));
  try {
    num(ran, "mach_tipp");
    ADD_FAILURE() << "a misspelt key read as not measured";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'mach_tipp'"), std::string::npos) << e.what();
  }
}
