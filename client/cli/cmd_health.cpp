// slithers health [--service NAME]: the server's health; exit 0 when SERVING.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"

namespace slithers::cli {
namespace {

int health(const Context& ctx, const std::string& service) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto h = c->health(service);
  if (!h) return report_error("health", h.error(), ctx.global.server);
  std::cout << fmt::format("{}{}{}\n", client::to_string(h->status),
                           service.empty() ? "" : fmt::format(" (service {})", service),
                           h->replica.empty() ? "" : fmt::format(" replica {}", h->replica));
  return h->status == client::ServingStatus::kServing ? kExitOk : kExitFailure;
}

}  // namespace

void add_health_command(CLI::App& app, Context& ctx) {
  auto service = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("health", "Check the server's health (exit 0 when SERVING)");
  cmd->add_option("--service", *service, "Service name (default: the whole server)");
  on_run(*cmd, ctx, [&ctx, service] { return health(ctx, *service); });
}

}  // namespace slithers::cli
