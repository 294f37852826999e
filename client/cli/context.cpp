#include "context.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string_view>
#include <utility>

#include "cli_common.hpp"

namespace slithers::cli {

void add_global_flags(CLI::App& app, GlobalFlags& g) {
  app.add_option("--server", g.server,
                 "gRPC target of the server: host:port, dns:///host:port or ipv4:addr:port,addr:port,...")
      ->capture_default_str()
      ->envname("SLITHERS_SERVER");
  app.add_option("--lb-policy", g.lb_policy, "gRPC load-balancing policy across the target's addresses")
      ->check(CLI::IsMember({"pick_first", "round_robin"}))
      ->envname("SLITHERS_LB_POLICY");
  app.add_option("--timeout", g.timeout_s, "Deadline of each unary call (s); 0 = none")->capture_default_str();
  app.add_option("--plan-timeout", g.plan_timeout_s, "Deadline of each plan attempt (s); 0 = none")
      ->capture_default_str();
  app.add_option("--max-message-mb", g.max_message_mb, "Largest gRPC message sent or received (MiB)")
      ->capture_default_str();
  app.add_option("--retries", g.retries, "Retries of a call or plan that failed with UNAVAILABLE")
      ->capture_default_str();
  // Security: TLS and the bearer token (never a flag with the token itself: it would show in `ps`).
  app.add_flag("--tls", g.tls, "Use TLS, verifying the server against the system's CA roots");
  app.add_option("--tls-ca", g.tls_ca, "PEM CA bundle to verify the server's certificate against (turns TLS on)")
      ->envname("SLITHERS_TLS_CA");
  app.add_option("--tls-cert", g.tls_cert, "PEM client certificate chain for mutual TLS (with --tls-key)")
      ->envname("SLITHERS_TLS_CLIENT_CERT");
  app.add_option("--tls-key", g.tls_key, "PEM private key of --tls-cert")->envname("SLITHERS_TLS_CLIENT_KEY");
  app.add_option("--tls-server-name", g.tls_server_name,
                 "Name to check in the server's certificate instead of the host of --server (e.g. for IP targets)")
      ->envname("SLITHERS_TLS_SERVER_NAME");
  app.add_option("--token-file", g.token_file,
                 "File holding the bearer token (first non-comment line); default: env SLITHERS_TOKEN")
      ->envname("SLITHERS_TOKEN_FILE");
  if (const char* t = std::getenv("SLITHERS_TOKEN")) g.env_token = t;
}

std::string global_flags_footer() {
  return "Global options (before or after the subcommand): --server ADDR (default localhost:50051, env\n"
         "SLITHERS_SERVER), --lb-policy pick_first|round_robin, --timeout S, --plan-timeout S,\n"
         "--max-message-mb N, --retries N; security: --tls, --tls-ca FILE, --tls-cert FILE, --tls-key FILE,\n"
         "--tls-server-name NAME, --token-file FILE (or env SLITHERS_TOKEN). See `slithers --help`.\n\n" +
         exit_code_help();
}

Result<client::Options> client_options(const GlobalFlags& flags) {
  client::Options o;
  o.target = flags.server;
  o.lb_policy = flags.lb_policy;
  if (!std::isfinite(flags.timeout_s) || flags.timeout_s < 0.0)
    return invalid_argument(fmt::format("--timeout: expected seconds >= 0, got {}", flags.timeout_s));
  if (!std::isfinite(flags.plan_timeout_s) || flags.plan_timeout_s < 0.0)
    return invalid_argument(fmt::format("--plan-timeout: expected seconds >= 0, got {}", flags.plan_timeout_s));
  if (flags.max_message_mb < 1 || flags.max_message_mb > 2047)
    return invalid_argument(fmt::format("--max-message-mb: expected 1..2047, got {}", flags.max_message_mb));
  if (flags.retries < 0 || flags.retries > 100)
    return invalid_argument(fmt::format("--retries: expected 0..100, got {}", flags.retries));
  o.call_timeout = std::chrono::milliseconds(std::llround(flags.timeout_s * 1000.0));
  o.plan_timeout = std::chrono::milliseconds(std::llround(flags.plan_timeout_s * 1000.0));
  o.max_message_bytes = flags.max_message_mb * 1024 * 1024;
  o.retry.max_attempts = flags.retries + 1;
  o.tls = flags.tls;
  o.tls_ca_file = flags.tls_ca;
  o.tls_cert_file = flags.tls_cert;
  o.tls_key_file = flags.tls_key;
  o.tls_server_name = flags.tls_server_name;
  if (flags.tls_cert.empty() != flags.tls_key.empty())
    return invalid_argument(flags.tls_cert.empty() ? "--tls-key: needs --tls-cert (the client certificate) too"
                                                   : "--tls-cert: needs --tls-key (its private key) too");
  if (!flags.tls_server_name.empty() && !o.uses_tls())
    return invalid_argument("--tls-server-name: only meaningful with TLS (set --tls-ca or --tls)");
  return o;
}

Result<std::string> resolve_token(const GlobalFlags& flags) {
  if (flags.token_file.empty()) return flags.env_token;
  auto text = read_text_file(flags.token_file);
  if (!text) return Error{text.error().code, "--token-file: " + text.error().message};
  std::string_view rest = *text;
  while (!rest.empty()) {
    const std::size_t eol = std::min(rest.find('\n'), rest.size());
    std::string_view line = rest.substr(0, eol);
    rest.remove_prefix(std::min(eol + 1, rest.size()));
    const std::size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string_view::npos || line[b] == '#') continue;
    line.remove_prefix(b);
    return std::string(line.substr(0, line.find_first_of(" \t\r")));
  }
  return invalid_argument(
      fmt::format("--token-file: {}: holds no token (expected the token on its first non-comment line)",
                  flags.token_file));
}

std::optional<client::Client> Context::connect(int& rc) const {
  // Exit codes by stage and status code, never by message text: a bad option value is a bad
  // command line (2), unusable security material a bad file (6).
  auto opts = client_options(global);
  if (!opts) {
    rc = usage_error(opts.error());
    return std::nullopt;
  }
  if (Status s = client::check_options(*opts); !s) {
    rc = usage_error(s.error());
    return std::nullopt;
  }
  // Local security files: a missing or unreadable one is a bad file (exit 6) naming the flag.
  for (const auto& [flag, file] : {std::pair{"--tls-ca", &global.tls_ca}, std::pair{"--tls-cert", &global.tls_cert},
                                   std::pair{"--tls-key", &global.tls_key}}) {
    if (file->empty()) continue;
    if (auto text = read_text_file(*file); !text) {
      rc = report_file_error(Error{text.error().code, std::string(flag) + ": " + text.error().message});
      return std::nullopt;
    }
  }
  auto token = resolve_token(global);
  if (!token) {
    rc = report_file_error(token.error());
    return std::nullopt;
  }
  opts->token = std::move(token).value();
  auto c = client::Client::connect(*opts);
  if (!c) {
    // The values passed check_options: INVALID_ARGUMENT is about the security material (a TLS
    // file that is not PEM, a character of the token); anything else, no channel.
    std::cerr << "slithers: error: " << c.error().message << "\n";
    rc = c.error().code == Code::kInvalidArgument ? kExitBadFile : kExitUsage;
    return std::nullopt;
  }
  return std::move(c).value();
}

void on_run(CLI::App& cmd, Context& ctx, std::function<int()> body) {
  cmd.callback([&ctx, body = std::move(body)] { ctx.exit_code = body(); });
}

}  // namespace slithers::cli
