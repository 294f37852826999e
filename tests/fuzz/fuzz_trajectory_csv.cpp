/// @file fuzz_trajectory_csv.cpp
/// Fuzz target: io::read_trajectory (the trajectory CSV the tools write and read back).
/// Byte 0 picks the built-in model (index into builtin_model_names()), the rest is the CSV.
/// On an accepted file also checks that writing the steps again and reading them back gives the
/// same steps (numbers bit for bit, the status, the iteration count).

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/model/robot_model.hpp"

namespace {

const std::vector<slithers::model::RobotModel>& models() {
  static const auto* m = [] {
    auto* v = new std::vector<slithers::model::RobotModel>;
    for (const auto& name : slithers::model::builtin_model_names()) v->push_back(slithers::model::builtin_model(name).value());
    return v;
  }();
  return *m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace slithers;
  if (size < 1) return 0;
  const model::RobotModel& model = models()[data[0] % models().size()];
  std::istringstream in{std::string(fuzz::as_text(data + 1, size - 1))};
  auto steps = io::read_trajectory(in, model, "fuzz.csv");
  if (!steps) {
    SLITHERS_FUZZ_CHECK(!steps.error().message.empty(), "an error without a message");
    return 0;
  }

  std::ostringstream out;
  io::write_trajectory_header(out, model);
  for (const auto& s : *steps) io::write_trajectory_row(out, s, model);
  std::istringstream again(out.str());
  auto back = io::read_trajectory(again, model, "rewritten.csv");
  SLITHERS_FUZZ_CHECK(back.ok(), "write_trajectory_row output not readable: " + back.error().message);
  SLITHERS_FUZZ_CHECK(back->size() == steps->size(), "write/read changed the number of steps");
  for (std::size_t i = 0; i < steps->size(); ++i) {
    const auto& a = (*steps)[i];
    const auto& b = (*back)[i];
    const std::string at = " at row " + std::to_string(i);
    SLITHERS_FUZZ_CHECK(a.step == b.step && a.t == b.t && a.iterations == b.iterations && a.status == b.status,
                        "step/t/iterations/status changed by write/read" + at);
    SLITHERS_FUZZ_CHECK(a.u.size() == model.num_variables() && a.u == b.u, "u changed by write/read" + at);
    SLITHERS_FUZZ_CHECK(a.world_T_base.translation() == b.world_T_base.translation() &&
                            a.world_T_ee.translation() == b.world_T_ee.translation() &&
                            a.world_T_goal.translation() == b.world_T_goal.translation(),
                        "a position changed by write/read" + at);
    SLITHERS_FUZZ_CHECK(a.position_error == b.position_error && a.rotation_error == b.rotation_error &&
                            a.solve_time_us == b.solve_time_us,
                        "an error figure changed by write/read" + at);
  }
  return 0;
}
