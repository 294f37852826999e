/// @file fuzz_urdf.cpp
/// Fuzz target: model::load_urdf on URDF text (what PutRobot's urdf source runs on the server).
/// Bytes 0-2 choose the import options, the rest is the text:
///   byte 0: bits 0-1 base kind (fixed, differential drive, holonomic; 3 = fixed), bit 2 custom
///           base velocity bounds, bit 3 of the wrong count, bit 4 acceleration bounds, bit 5 a
///           model name;
///   byte 1, byte 2: base_link, tip_link: 0 = empty (the defaults), k = the (k-1)-th
///           `<link name="...">` found in the text (modulo their number), so that the fuzzer
///           reaches real chains.
/// load_urdf reads no file, whatever the text. An accepted model must pass make_shared_model.

#include <string>
#include <string_view>
#include <vector>

#include "fuzz_target.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/model/urdf.hpp"

namespace {

/// Values of name="..." in <link ...> elements, in order (a rough scan, not an XML parser).
std::vector<std::string> link_names(std::string_view text) {
  std::vector<std::string> names;
  std::size_t pos = 0;
  while ((pos = text.find("<link", pos)) != std::string_view::npos) {
    pos += 5;
    const std::size_t end = text.find('>', pos);
    const std::size_t attr = text.find("name=\"", pos);
    if (attr == std::string_view::npos || (end != std::string_view::npos && attr > end)) continue;
    const std::size_t first = attr + 6;
    const std::size_t last = text.find('"', first);
    if (last == std::string_view::npos) break;
    names.emplace_back(text.substr(first, last - first));
  }
  return names;
}

std::string pick(const std::vector<std::string>& names, std::uint8_t choice) {
  if (choice == 0 || names.empty()) return {};
  return names[static_cast<std::size_t>(choice - 1) % names.size()];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace slithers;
  if (size < 3) return 0;
  const std::string_view text = fuzz::as_text(data + 3, size - 3);

  const std::uint8_t flags = data[0];
  model::UrdfImportOptions options;
  const int kind = flags & 3;
  options.base_kind = kind == 1   ? model::BaseKind::kDifferentialDrive
                      : kind == 2 ? model::BaseKind::kHolonomic
                                  : model::BaseKind::kFixed;
  const std::size_t n_base = kind == 1 ? 2 : kind == 2 ? 3 : 0;
  const std::size_t n_bounds = (flags & 8) != 0 ? n_base + 1 : n_base;
  if ((flags & 4) != 0) options.base_velocity.assign(n_bounds, model::Interval{-0.5, 0.5});
  if ((flags & 16) != 0) options.base_max_acceleration.assign(n_bounds, 2.0);
  if ((flags & 32) != 0) options.name = "fuzz_robot";
  const auto names = link_names(text);
  options.base_link = pick(names, data[1]);
  options.tip_link = pick(names, data[2]);

  auto m = model::load_urdf(text, options);
  if (!m) {
    SLITHERS_FUZZ_CHECK(!m.error().message.empty(), "an error without a message");
    SLITHERS_FUZZ_CHECK(m.error().code != Code::kNotFound, "URDF text was read as a file path: " + m.error().message);
    return 0;
  }
  SLITHERS_FUZZ_CHECK(m->num_base() == static_cast<int>(n_base), "wrong number of base variables");
  auto shared = model::make_shared_model(std::move(m).value());
  SLITHERS_FUZZ_CHECK(shared.ok(), "load_urdf returned a model that make_shared_model rejects: " +
                                       shared.error().message);
  return 0;
}
