// The input's checks and the trajectory as columns: what a section may rely on before it draws.

#include "page.hpp"

#include <algorithm>
#include <string>

namespace slithers::report::detail {

Status check_input(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                   const ReportSettings& settings) {
  if (steps.empty()) return invalid_argument("steps: no solved steps to report (expected at least 1, got 0)");
  if (model.num_variables() < model.num_base())
    return invalid_argument("model.variables: expected at least " + std::to_string(model.num_base()) +
                            " base variables, got " + std::to_string(model.num_variables()));
  if (model.num_variables() < model.num_base() + model.num_joints())
    return invalid_argument("model.variables: expected " + std::to_string(model.num_base() + model.num_joints()) +
                            " (base + joints), got " + std::to_string(model.num_variables()));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].u.size() != model.num_variables())
      return invalid_argument("steps[" + std::to_string(i) + "].u: expected " +
                              std::to_string(model.num_variables()) + " values, got " +
                              std::to_string(steps[i].u.size()));
  }
  const auto names = section_names();
  for (std::size_t i = 0; i < settings.sections.size(); ++i) {
    if (std::find(names.begin(), names.end(), settings.sections[i]) == names.end()) {
      std::string expected;
      for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
      return invalid_argument("settings.sections[" + std::to_string(i) + "]: unknown section '" +
                              settings.sections[i] + "' (expected one of " + expected + ")");
    }
  }
  return Status::Ok();
}

Columns columns_of(const model::RobotModel& model, const std::vector<optim::StepResult>& steps) {
  Columns c;
  c.n = steps.size();
  const auto nv = static_cast<std::size_t>(model.num_variables());
  c.u.assign(nv, {});
  for (auto& v : c.u) v.reserve(c.n);
  for (const auto& s : steps) {
    c.t.push_back(s.t);
    const lie::Vec3& g = s.world_T_goal.translation();
    const lie::Vec3& e = s.world_T_ee.translation();
    const lie::Vec3& b = s.world_T_base.translation();
    c.goal_x.push_back(g.x());
    c.goal_y.push_back(g.y());
    c.goal_z.push_back(g.z());
    c.ee_x.push_back(e.x());
    c.ee_y.push_back(e.y());
    c.ee_z.push_back(e.z());
    c.base_x.push_back(b.x());
    c.base_y.push_back(b.y());
    c.base_z.push_back(b.z());
    c.pos_err.push_back(s.position_error);
    c.rot_err.push_back(s.rotation_error);
    c.solve_us.push_back(s.solve_time_us);
    c.iterations.push_back(static_cast<double>(s.iterations));
    for (std::size_t j = 0; j < nv; ++j) c.u[j].push_back(s.u[static_cast<Eigen::Index>(j)]);
  }
  return c;
}

}  // namespace slithers::report::detail
