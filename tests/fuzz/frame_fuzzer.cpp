// SPDX-License-Identifier: MIT
// libFuzzer target for the frame readers (PNG and TIFF from memory): any input must either decode
// into consistent images or raise granshock::IoError, never crash, hang or read out of bounds.
// Built and run for a bounded time by tests/fuzz/run_fuzz.sh (clang, -fsanitize=fuzzer,address).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "core/error.hpp"
#include "track/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto pages = granshock::track::decode_image(data, size, "fuzz");
    for (const auto& p : pages)
      if (p.pixels.size() != static_cast<std::size_t>(p.width) * p.height ||
          (p.bits != 8 && p.bits != 16))
        std::abort();
  } catch (const granshock::IoError&) {
  }
  return 0;
}
