// SPDX-License-Identifier: MIT
// libFuzzer target for the config parser and the MD config reader: any text, with or without a
// --set override, must either give a config or raise granshock::Error (ConfigError, IoError),
// never crash, hang, allocate without bound or throw anything else (an uncaught exception
// aborts and the fuzzer reports it). Built and run for a bounded time by tests/fuzz/run_fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "md/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  // the last line, if it looks like one, is also tried as an override
  std::vector<std::string> sets;
  const auto nl = all.rfind('\n');
  if (nl != std::string::npos && all.find('=', nl) != std::string::npos)
    sets.push_back(all.substr(nl + 1));
  for (const auto& overrides : {std::vector<std::string>{}, sets}) {
    try {
      granshock::Config cfg = granshock::Config::parse(all, "fuzz.toml", overrides);
      (void)granshock::md::parse_md_config(cfg);
    } catch (const granshock::Error&) {
    }
  }
  return 0;
}
