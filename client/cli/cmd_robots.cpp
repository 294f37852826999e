// slithers robots: the robots hosted by the server, one line each.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"

namespace slithers::cli {
namespace {

int robots(const Context& ctx) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto list = c->list_robots();
  if (!list) return report_error("robots", list.error(), ctx.global.server);
  std::cout << fmt::format("{:<24} {:<20} {:>9} {:>6} {:>7}  {}\n", "NAME", "BASE", "VARIABLES", "JOINTS",
                           "BUILTIN", "DESCRIPTION");
  for (const auto& r : *list)
    std::cout << fmt::format("{:<24} {:<20} {:>9} {:>6} {:>7}  {}\n", r.name, model::to_string(r.base_kind),
                             r.num_variables, r.num_joints, r.builtin ? "yes" : "no", r.description);
  return kExitOk;
}

}  // namespace

void add_robots_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("robots", "List the robots hosted by the server");
  on_run(*cmd, ctx, [&ctx] { return robots(ctx); });
}

}  // namespace slithers::cli
