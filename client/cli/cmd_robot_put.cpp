// slithers robot put FILE.json: create or replace a hosted model from a model file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "robot_models.hpp"

namespace slithers::cli {
namespace {

int robot_put(const Context& ctx, const std::string& file) {
  auto m = read_model_file(file);
  if (!m) return report_file_error(m.error());
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto r = c->put_robot(*m);
  if (!r) return report_error(fmt::format("robot put {}", file), r.error(), ctx.global.server);
  std::cout << fmt::format("{} robot '{}' ({} variables, {} joints)\n", r->created ? "created" : "replaced",
                           r->model.name, r->model.num_variables(), r->model.num_joints());
  return kExitOk;
}

}  // namespace

void add_robot_put_command(CLI::App& robot, Context& ctx) {
  auto file = std::make_shared<std::string>();
  auto* cmd = robot.add_subcommand("put", "Create or replace a hosted model from a model file (Protobuf JSON)");
  cmd->add_option("FILE", *file, "Model file (.json)")->required();
  on_run(*cmd, ctx, [&ctx, file] { return robot_put(ctx, *file); });
}

}  // namespace slithers::cli
