#pragma once
/// @file fuzz_target.hpp
/// What every fuzz target shares: the libFuzzer entry point (also called by replay_main.cpp
/// without libFuzzer, so the targets compile with any compiler) and a check that stays on in
/// release builds.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// A property the target checks on an accepted input (e.g. write-then-read gives it back).
/// Aborts, so that libFuzzer saves the input as a crash and the replay test fails.
#define SLITHERS_FUZZ_CHECK(cond, msg)                                                            \
  do {                                                                                            \
    if (!(cond)) {                                                                                \
      std::fprintf(stderr, "%s:%d: fuzz check '%s' failed: %s\n", __FILE__, __LINE__, #cond,      \
                   std::string(msg).c_str());                                                     \
      std::abort();                                                                               \
    }                                                                                             \
  } while (false)

namespace slithers::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace slithers::fuzz
