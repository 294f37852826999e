#pragma once
/// @file context.hpp
/// What every subcommand of `slithers` shares: the global flags (server, deadlines, TLS, token)
/// with their one registration, the connection they describe, and the exit code of the run.

#include <functional>
#include <optional>
#include <string>

#include "slithers/client/client.hpp"
#include "slithers/core/result.hpp"

namespace CLI {
class App;
}

namespace slithers::cli {

/// Global flags, shared by every subcommand.
struct GlobalFlags {
  std::string server = "localhost:50051";
  std::string lb_policy;
  double timeout_s = 30.0;        ///< unary calls
  double plan_timeout_s = 0.0;    ///< each plan attempt; 0 = none
  int max_message_mb = 64;
  int retries = 3;                ///< retries of idempotent calls after UNAVAILABLE
  // Security (client/README.md, "Security").
  bool tls = false;               ///< --tls: TLS with the system's roots
  std::string tls_ca;             ///< --tls-ca, SLITHERS_TLS_CA (turns TLS on)
  std::string tls_cert;           ///< --tls-cert, SLITHERS_TLS_CLIENT_CERT (mutual TLS)
  std::string tls_key;            ///< --tls-key, SLITHERS_TLS_CLIENT_KEY
  std::string tls_server_name;    ///< --tls-server-name, SLITHERS_TLS_SERVER_NAME
  std::string token_file;         ///< --token-file, SLITHERS_TOKEN_FILE
  std::string env_token;          ///< SLITHERS_TOKEN (never a flag: it would show in `ps`)
};

/// Registers the global flags on the top-level app (with fallthrough they are accepted before or
/// after the subcommand) and reads SLITHERS_TOKEN.
void add_global_flags(CLI::App& app, GlobalFlags& flags);
/// Footer of every subcommand's --help: the global flags in brief, then the exit codes.
std::string global_flags_footer();

/// The bearer token: from --token-file (its first line that is neither blank nor a '#' comment,
/// first field, so a server token-file line "<token> write" works too), else SLITHERS_TOKEN, else
/// "". Errors name --token-file; the token itself never appears in a message.
Result<std::string> resolve_token(const GlobalFlags& flags);

/// Builds client options from the global flags; INVALID_ARGUMENT for a bad flag value.
Result<client::Options> client_options(const GlobalFlags& flags);

/// Shared state of one run: the global flags and the exit code of the subcommand that ran.
struct Context {
  GlobalFlags global;
  std::optional<int> exit_code;  ///< set by the callback of the subcommand that ran

  /// Connects (no network traffic yet); prints the error and sets `rc` on failure.
  std::optional<client::Client> connect(int& rc) const;
};

/// Sets `cmd`'s callback: run `body` once the command line is parsed and keep its exit code in
/// `ctx`.
void on_run(CLI::App& cmd, Context& ctx, std::function<int()> body);

}  // namespace slithers::cli
