// SPDX-License-Identifier: MIT
/// @file What a config runs: the one rule, used by every command, the replicas and sweeps and the
/// Python module (it replaces four copies that sniffed tables in different orders).
///
///   [continuum]            -> continuum (its geometry is the wedge's [cell] too)
///   [dsmc] and [cell]      -> dsmc (a wedge config plus the DSMC's numerics)
///   [cell]                 -> wedge_md
///   none of these          -> box_md (a homogeneous MD system: [box], [particles], ...)
///
/// A [dsmc] table without [cell] is refused: the DSMC runs only the wedge.
#pragma once
#include <initializer_list>
#include <string>
#include <string_view>

#include "core/config.hpp"

namespace granshock::wedge {

enum class RunKind { box_md, wedge_md, dsmc, continuum };

/// The kind of `cfg` by the rule above. ConfigError for [dsmc] without [cell].
RunKind classify(const Config& cfg);
/// "a homogeneous MD config", "a wedge MD config ([cell])", "a DSMC config ([dsmc])", ...
std::string describe(RunKind k);
/// What runs a kind: the CLI command ("granshock continuum") or, with `python`, the function
/// ("granshock.continuum.solve").
std::string runner_of(RunKind k, bool python);
/// `cfg`'s kind if it is one of `accepted`; else a ConfigError naming `source` (the config's
/// path), its kind and what runs it (followed by `runner_suffix`, e.g. " --resume").
RunKind require_kind(const Config& cfg, std::initializer_list<RunKind> accepted,
                     std::string_view source, bool python = false,
                     std::string_view runner_suffix = "");

}  // namespace granshock::wedge
