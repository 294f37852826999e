// slithers robot show NAME [--json]: a hosted model, as text or in the model file format.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "robot_models.hpp"

namespace slithers::cli {
namespace {

struct ShowFlags {
  std::string name;
  bool json = false;
};

std::string interval_text(const model::Interval& iv) {
  if (!iv.bounded()) return "unbounded";
  auto b = [](double v) { return std::isfinite(v) ? fmt::format("{:g}", v) : std::string(v < 0 ? "-inf" : "inf"); };
  return fmt::format("[{}, {}]", b(iv.lower), b(iv.upper));
}

int robot_show(const Context& ctx, const ShowFlags& f) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto entry = c->get_robot(f.name);
  if (!entry) return robot_error("robot show", entry.error(), f.name, ctx.global.server);
  const auto& m = entry->model;
  if (f.json) {
    std::cout << model_json(m);
    if (!model_json(m).ends_with('\n')) std::cout << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("name:        {}{}\n", m.name, entry->builtin ? " (built-in)" : "");
  std::cout << fmt::format("description: {}\n", m.description);
  std::cout << fmt::format("base kind:   {}\n", model::to_string(m.base_kind));
  std::cout << fmt::format("variables:   {} ({} base, {} joints)\n", m.num_variables(), m.num_base(), m.num_joints());
  std::cout << fmt::format("  {:<16} {:<10} {:<26} {:<26} {}\n", "name", "kind", "position", "velocity", "max acc");
  for (int i = 0; i < m.num_variables(); ++i) {
    const auto& v = m.variables[static_cast<std::size_t>(i)];
    std::string kind = "base";
    if (i >= m.num_base()) kind = std::string(model::to_string(m.joints[static_cast<std::size_t>(i - m.num_base())].type));
    std::cout << fmt::format("  {:<16} {:<10} {:<26} {:<26} {}\n", v.name, kind, interval_text(v.position),
                             interval_text(v.velocity),
                             std::isfinite(v.max_acceleration) ? fmt::format("{:g}", v.max_acceleration) : "none");
  }
  bool joint_limits_missing = false;
  for (int i = m.num_base(); i < m.num_variables(); ++i)
    joint_limits_missing = joint_limits_missing || !m.variables[static_cast<std::size_t>(i)].velocity.bounded();
  if (joint_limits_missing) {
    std::cout << "  note: some joints have no velocity limit: a plan may move them faster than the real arm can"
              << (entry->builtin && !m.name.ends_with("_limits")
                      ? fmt::format(" (the paper's bounds only; '{}_limits' has the manufacturers' limits)", m.name)
                      : std::string())
              << "\n";
  }
  std::cout << "joint screw axes (base frame, [omega; v]):\n";
  for (int j = 0; j < m.num_joints(); ++j) {
    const auto& s = m.joints[static_cast<std::size_t>(j)].screw;
    std::cout << fmt::format("  {:<16} [{:.6g}, {:.6g}, {:.6g}; {:.6g}, {:.6g}, {:.6g}]\n",
                             m.variables[static_cast<std::size_t>(m.num_base() + j)].name, s[0], s[1], s[2], s[3],
                             s[4], s[5]);
  }
  const auto q = m.home.quaternion();
  const auto& t = m.home.translation();
  std::cout << fmt::format("home pose M: position [{:.6g}, {:.6g}, {:.6g}] m, quaternion (w, x, y, z) "
                           "[{:.6g}, {:.6g}, {:.6g}, {:.6g}]\n",
                           t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z());
  return kExitOk;
}

}  // namespace

void add_robot_show_command(CLI::App& robot, Context& ctx) {
  auto f = std::make_shared<ShowFlags>();
  auto* cmd = robot.add_subcommand("show", "Print a hosted robot model");
  cmd->add_option("NAME", f->name, "Robot name")->required();
  cmd->add_flag("--json", f->json, "Print the model file format (Protobuf JSON), for `robot put`");
  on_run(*cmd, ctx, [&ctx, f] { return robot_show(ctx, *f); });
}

}  // namespace slithers::cli
