// slithers robot delete NAME: remove a hosted model.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "robot_models.hpp"

namespace slithers::cli {
namespace {

int robot_delete(const Context& ctx, const std::string& name) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  if (Status s = c->delete_robot(name); !s) return robot_error("robot delete", s.error(), name, ctx.global.server);
  std::cout << fmt::format("deleted robot '{}'\n", name);
  return kExitOk;
}

}  // namespace

void add_robot_delete_command(CLI::App& robot, Context& ctx) {
  auto name = std::make_shared<std::string>();
  auto* cmd = robot.add_subcommand("delete", "Remove a hosted model");
  cmd->add_option("NAME", *name, "Robot name")->required();
  on_run(*cmd, ctx, [&ctx, name] { return robot_delete(ctx, *name); });
}

}  // namespace slithers::cli
