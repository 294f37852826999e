#pragma once
/// @file config.hpp
/// Server configuration from flags and environment variables (flags win over the environment).

#include <cstddef>
#include <string>
#include <vector>

#include "slithers/core/result.hpp"

namespace slithers::server {

struct ServerConfig {
  /// host:port to listen on; port 0 picks a free port (Server::port() tells which).
  std::string listen = "0.0.0.0:50051";            ///< --listen, SLITHERS_LISTEN
  /// Directory of the model repository (one <name>.json per model). Empty: hosted models live in
  /// memory only and are lost on restart.
  std::string model_dir;                            ///< --model-dir, SLITHERS_MODEL_DIR
  std::string log_level = "info";                   ///< --log-level, SLITHERS_LOG_LEVEL
  /// "text" (time level [thread] message) or "json" (one JSON object a line, for log collectors).
  std::string log_format = "text";                  ///< --log-format, SLITHERS_LOG_FORMAT
  int max_concurrent_plans = 64;                    ///< --max-concurrent-plans (Plan + Track calls)
  std::size_t max_path_length = 100'000;            ///< --max-path-length (poses per path)
  int max_message_bytes = 16 * 1024 * 1024;         ///< --max-message-bytes (receive and send)
  double grace_seconds = 25.0;                      ///< --grace-seconds: drain time on SIGTERM
  std::string replica_id;                           ///< --replica-id; empty = the host name

  // ----- Limits (defaults for a real deployment; deploy/README.md "Limits" explains them) -----
  /// Deadline ceiling of a Plan call: it ends DEADLINE_EXCEEDED at the client's deadline or this
  /// long after it started, whichever is first. 0 = the client's deadline only.
  double max_plan_seconds = 300.0;                  ///< --max-plan-seconds
  /// Deadline ceiling of a Track session (robots keep sessions open; this bounds abandoned ones).
  /// 0 = the client's deadline only.
  double max_track_seconds = 3600.0;                ///< --max-track-seconds
  /// Server keepalive pings on idle connections, and how long to wait for the answer.
  double keepalive_time_seconds = 60.0;             ///< --keepalive-time-seconds
  double keepalive_timeout_seconds = 20.0;          ///< --keepalive-timeout-seconds
  /// Shortest interval between client pings the server tolerates (more often: GOAWAY).
  double keepalive_min_client_interval_seconds = 10.0;  ///< --keepalive-min-client-interval-seconds
  /// Connections without calls for this long are closed (GOAWAY). 0 = never.
  double max_connection_idle_seconds = 600.0;       ///< --max-connection-idle-seconds
  /// Connections older than this get GOAWAY so clients reconnect and reach new replicas (HPA);
  /// calls in progress then get max_connection_age_grace_seconds to finish. 0 = never.
  double max_connection_age_seconds = 1800.0;       ///< --max-connection-age-seconds
  double max_connection_age_grace_seconds = 3600.0; ///< --max-connection-age-grace-seconds
  /// Concurrent streams on one HTTP/2 connection.
  int max_streams_per_connection = 128;             ///< --max-streams-per-connection
  /// A Track session that has not sent its TrackStart this long after it opened is ended
  /// (cancelled: the client sees CANCELLED; the log says why), freeing its admission slot.
  double track_start_timeout_seconds = 5.0;         ///< --track-start-timeout-seconds
  /// A started Track session with no goal for this long is ended (CANCELLED, as above). 0 = only
  /// the --max-track-seconds ceiling.
  double track_idle_timeout_seconds = 60.0;         ///< --track-idle-timeout-seconds
  /// Memory all Plan calls in progress may hold for their paths, requests and queued steps
  /// (estimated); a Plan beyond it is refused with RESOURCE_EXHAUSTED. 0 = no budget.
  std::size_t max_inflight_bytes = 512ull << 20;    ///< --max-inflight-bytes
  /// Largest stored model (its repository file, bytes); larger: RESOURCE_EXHAUSTED.
  std::size_t max_model_bytes = 1ull << 20;         ///< --max-model-bytes
  /// Most hosted models (built-ins not counted); one more: RESOURCE_EXHAUSTED.
  int max_models = 256;                             ///< --max-models
  /// Most bytes of all stored model files together; beyond: RESOURCE_EXHAUSTED.
  std::size_t max_repository_bytes = 64ull << 20;   ///< --max-repository-bytes

  // ----- Security (security.hpp; deploy/README.md "Security") -----
  /// PEM certificate chain and private key: both set = TLS; neither = insecure (a warning).
  std::string tls_cert;                             ///< --tls-cert, SLITHERS_TLS_CERT
  std::string tls_key;                              ///< --tls-key, SLITHERS_TLS_KEY
  /// PEM CA bundle: mutual TLS, client certificates required and verified against it.
  std::string tls_client_ca;                        ///< --tls-client-ca, SLITHERS_TLS_CLIENT_CA
  /// Bearer tokens, one `<token> [read|write]` per line.
  std::string auth_token_file;                      ///< --auth-token-file, SLITHERS_AUTH_TOKEN_FILE
  /// One write token from the environment SLITHERS_AUTH_TOKEN only (never a flag: `ps` shows flags).
  std::string auth_token;
  /// "writes": PutRobot/DeleteRobot need a write token; "all": every slithers.v1 call needs one.
  std::string auth_scope = "writes";                ///< --auth-scope, SLITHERS_AUTH_SCOPE
};

/// The outcome of parsing the command line: a config, or an exit code with text to print
/// (`--help`: code 0 on stdout; bad flag: code != 0 on stderr).
struct ParsedConfig {
  ServerConfig config;
  bool exit = false;
  int exit_code = 0;
  std::string message;
};

/// Parses flags (CLI11) with environment variables SLITHERS_LISTEN, SLITHERS_MODEL_DIR,
/// SLITHERS_LOG_LEVEL, SLITHERS_MAX_CONCURRENT_PLANS, SLITHERS_MAX_PATH_LENGTH,
/// SLITHERS_MAX_MESSAGE_BYTES, SLITHERS_GRACE_SECONDS, SLITHERS_REPLICA_ID, SLITHERS_MAX_PLAN_SECONDS,
/// SLITHERS_MAX_TRACK_SECONDS, SLITHERS_KEEPALIVE_TIME_SECONDS, SLITHERS_KEEPALIVE_TIMEOUT_SECONDS,
/// SLITHERS_KEEPALIVE_MIN_CLIENT_INTERVAL_SECONDS, SLITHERS_MAX_CONNECTION_IDLE_SECONDS,
/// SLITHERS_MAX_CONNECTION_AGE_SECONDS, SLITHERS_MAX_CONNECTION_AGE_GRACE_SECONDS,
/// SLITHERS_MAX_STREAMS_PER_CONNECTION, SLITHERS_LOG_FORMAT, SLITHERS_TRACK_START_TIMEOUT_SECONDS,
/// SLITHERS_TRACK_IDLE_TIMEOUT_SECONDS, SLITHERS_MAX_INFLIGHT_BYTES, SLITHERS_MAX_MODEL_BYTES,
/// SLITHERS_MAX_MODELS, SLITHERS_MAX_REPOSITORY_BYTES and the security ones named at their fields
/// (SLITHERS_TLS_CERT, SLITHERS_TLS_KEY, SLITHERS_TLS_CLIENT_CA, SLITHERS_AUTH_TOKEN_FILE,
/// SLITHERS_AUTH_SCOPE) as fallbacks; SLITHERS_AUTH_TOKEN is read from the environment only.
ParsedConfig parse_config(int argc, const char* const* argv);

/// Checks ranges; messages name the flag.
Status validate(const ServerConfig& config);

/// The host name (replica id default), or "unknown".
std::string host_name();

}  // namespace slithers::server
