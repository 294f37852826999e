/// @file fuzz_path_csv.cpp
/// Fuzz target: io::read_path on the raw bytes (the `slithers plan --path FILE` input).
/// On an accepted file also checks: the path passes path::validate, and write_path + read_path
/// gives it back (times and positions bit for bit, rotations within 1e-12).

#include <sstream>
#include <string>

#include "fuzz_target.hpp"
#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/path/path.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace slithers;
  std::istringstream in{std::string(fuzz::as_text(data, size))};
  auto path = io::read_path(in, "fuzz.csv");
  if (!path) {
    SLITHERS_FUZZ_CHECK(!path.error().message.empty(), "an error without a message");
    return 0;
  }
  const auto valid = path::validate(*path);
  SLITHERS_FUZZ_CHECK(valid.ok(), "read_path accepted a path that validate rejects: " + valid.error().message);

  std::ostringstream out;
  io::write_path(out, *path);
  std::istringstream again(out.str());
  auto back = io::read_path(again, "rewritten.csv");
  SLITHERS_FUZZ_CHECK(back.ok(), "write_path output not readable: " + back.error().message);
  SLITHERS_FUZZ_CHECK(back->size() == path->size(), "write/read changed the number of poses");
  for (std::size_t i = 0; i < path->size(); ++i) {
    const auto& a = (*path)[i];
    const auto& b = (*back)[i];
    SLITHERS_FUZZ_CHECK(a.t == b.t, "t changed by write/read at pose " + std::to_string(i));
    SLITHERS_FUZZ_CHECK(a.pose.translation() == b.pose.translation(),
                        "position changed by write/read at pose " + std::to_string(i));
    const double off = (a.pose.rotation() - b.pose.rotation()).cwiseAbs().maxCoeff();
    SLITHERS_FUZZ_CHECK(off <= 1e-12, "rotation changed by write/read at pose " + std::to_string(i) + " by " +
                                          std::to_string(off));
  }
  return 0;
}
