#pragma once
/// @file commands.hpp
/// The `slithers` command line. run() builds the app, registers the global flags and the nine
/// subcommands, parses argv and returns the exit code of the subcommand that ran (see
/// cli_common.hpp ExitCode). Each subcommand lives in its own cmd_<name>.cpp with one
/// registration function: it adds the subcommand to its parent with its own flags and sets its
/// callback (on_run).

#include "context.hpp"

namespace slithers::cli {

int run(int argc, char** argv);

void add_robots_command(CLI::App& app, Context& ctx);        ///< robots (cmd_robots.cpp)
void add_robot_show_command(CLI::App& robot, Context& ctx);    ///< robot show (cmd_robot_show.cpp)
void add_robot_put_command(CLI::App& robot, Context& ctx);     ///< robot put (cmd_robot_put.cpp)
void add_robot_delete_command(CLI::App& robot, Context& ctx);  ///< robot delete (cmd_robot_delete.cpp)
void add_robot_import_command(CLI::App& robot, Context& ctx);  ///< robot import (cmd_robot_import.cpp)
void add_plan_command(CLI::App& app, Context& ctx);            ///< plan (cmd_plan.cpp)
void add_plan_batch_command(CLI::App& app, Context& ctx);      ///< plan-batch (cmd_plan_batch.cpp)
void add_report_command(CLI::App& app, Context& ctx);          ///< report (cmd_report.cpp)
void add_health_command(CLI::App& app, Context& ctx);          ///< health (cmd_health.cpp)

}  // namespace slithers::cli
