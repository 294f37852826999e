#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"

namespace slithers::cli {

int run(int argc, char** argv) {
  CLI::App app{"slithers: command-line client of the SLITHERS planning service (unified-state planning for "
               "mobile manipulators)",
               "slithers"};
  app.require_subcommand(1);
  app.fallthrough();
  app.footer(exit_code_help());
  app.set_version_flag("--version", "slithers 0.1.0");

  Context ctx;
  add_global_flags(app, ctx.global);
  add_robots_command(app, ctx);
  auto* robot = app.add_subcommand("robot", "Show, store, delete or import a robot model");
  robot->require_subcommand(1);
  add_robot_show_command(*robot, ctx);
  add_robot_put_command(*robot, ctx);
  add_robot_delete_command(*robot, ctx);
  add_robot_import_command(*robot, ctx);
  add_plan_command(app, ctx);
  add_plan_batch_command(app, ctx);
  add_report_command(app, ctx);
  add_health_command(app, ctx);

  // Every subcommand's --help names the global options and the exit codes.
  const std::string sub_footer = global_flags_footer();
  std::vector<CLI::App*> pending{&app};
  while (!pending.empty()) {
    CLI::App* a = pending.back();
    pending.pop_back();
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) {
      sub->footer(sub_footer);
      pending.push_back(sub);
    }
  }
  // The callback of the subcommand given runs at the end of parse() and sets ctx.exit_code.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (ctx.exit_code) return *ctx.exit_code;
  std::cerr << app.help();
  return kExitUsage;
}

}  // namespace slithers::cli
