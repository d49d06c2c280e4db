// SPDX-License-Identifier: MIT
/// @file The claims of Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002), and those
/// granshock adds, as one data table (paper_table.cpp): for each row what it states, the
/// paper's number or bound, the tolerance its verdict uses and the sentence of the paper it
/// tests. paper_claims.cpp measures each row against its entry; report.* renders the rows.
#pragma once
#include <string_view>
#include <vector>

namespace granshock::wedge {

/// One row of the paper's table.
struct ClaimSpec {
  /// What the paper column holds and what `paper_value` in report.json is.
  enum class Kind {
    number,    ///< a number the paper quotes: shown as measured values are, paper_value = value
    stated,    ///< a bound or a value the paper states in words: `paper`, paper_value = value
    yes_no,    ///< a qualitative claim: `paper`, paper_value = true
    measured,  ///< the reference is measured in the same reproduction (value NaN)
    none,      ///< beyond the paper, no number of its own: `paper`, paper_value null
  };
  std::string_view id;        ///< report.json's id
  std::string_view quantity;  ///< what is compared
  Kind kind;
  std::string_view paper;  ///< the paper column (empty for Kind::number: `value` is formatted)
  double value;            ///< the paper's number or bound in the unit of the row (NaN: none)
  /// what the verdict allows, in the unit the row states beside it: a fraction of the paper's
  /// value (number rows), the bound itself (bounds), standard errors, percentage points or a
  /// multiple of the noise floor (the row's tolerance text says which)
  double tolerance;
  std::string_view source;  ///< the sentence of the paper the row tests, quoted, or why it is new
};

/// Every row, in the report's order.
const std::vector<ClaimSpec>& claim_table();
/// The row `id`; std::out_of_range if there is none.
const ClaimSpec& claim_spec(std::string_view id);

}  // namespace granshock::wedge
