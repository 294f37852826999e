#include "slithers/server/config.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "slithers/server/logging.hpp"
#include "slithers/server/security.hpp"

namespace slithers::server {

ParsedConfig parse_config(int argc, const char* const* argv) {
  ParsedConfig out;
  ServerConfig& c = out.config;
  CLI::App app{"slithers-server: the SLITHERS planning service (gRPC slithers.v1.PlannerService)", "slithers-server"};
  app.add_option("--listen", c.listen, "Listen address host:port (port 0 = any free port)")
      ->envname("SLITHERS_LISTEN")
      ->capture_default_str();
  app.add_option("--model-dir", c.model_dir, "Model repository directory (one <name>.json per model; empty = memory only)")
      ->envname("SLITHERS_MODEL_DIR");
  app.add_option("--log-level", c.log_level, "trace, debug, info, warn, error, critical or off")
      ->envname("SLITHERS_LOG_LEVEL")
      ->capture_default_str();
  app.add_option("--log-format", c.log_format, "Log lines as text or json (one JSON object a line)")
      ->envname("SLITHERS_LOG_FORMAT")
      ->capture_default_str();
  app.add_option("--max-concurrent-plans", c.max_concurrent_plans, "Most Plan and Track calls in progress at once")
      ->envname("SLITHERS_MAX_CONCURRENT_PLANS")
      ->capture_default_str();
  app.add_option("--max-path-length", c.max_path_length, "Most poses in one path")
      ->envname("SLITHERS_MAX_PATH_LENGTH")
      ->capture_default_str();
  app.add_option("--max-message-bytes", c.max_message_bytes, "Largest gRPC message received or sent (bytes)")
      ->envname("SLITHERS_MAX_MESSAGE_BYTES")
      ->capture_default_str();
  app.add_option("--grace-seconds", c.grace_seconds,
                 "On SIGTERM/SIGINT: time in-flight calls get to finish before they are cancelled (s)")
      ->envname("SLITHERS_GRACE_SECONDS")
      ->capture_default_str();
  app.add_option("--replica-id", c.replica_id, "Replica id sent as x-slithers-replica metadata (default: host name)")
      ->envname("SLITHERS_REPLICA_ID");
  // Limits.
  const auto seconds = [&](const char* flag, double& value, const char* env, const char* help) {
    app.add_option(flag, value, help)->envname(env)->capture_default_str()->group("Limits");
  };
  seconds("--max-plan-seconds", c.max_plan_seconds, "SLITHERS_MAX_PLAN_SECONDS",
          "Deadline ceiling of a Plan call (s; 0 = the client's deadline only)");
  seconds("--max-track-seconds", c.max_track_seconds, "SLITHERS_MAX_TRACK_SECONDS",
          "Deadline ceiling of a Track session (s; 0 = the client's deadline only)");
  seconds("--keepalive-time-seconds", c.keepalive_time_seconds, "SLITHERS_KEEPALIVE_TIME_SECONDS",
          "Interval of server keepalive pings on a connection (s)");
  seconds("--keepalive-timeout-seconds", c.keepalive_timeout_seconds, "SLITHERS_KEEPALIVE_TIMEOUT_SECONDS",
          "Time a keepalive ping may go unanswered before the connection is closed (s)");
  seconds("--keepalive-min-client-interval-seconds", c.keepalive_min_client_interval_seconds,
          "SLITHERS_KEEPALIVE_MIN_CLIENT_INTERVAL_SECONDS",
          "Shortest interval between client keepalive pings that is tolerated (s)");
  seconds("--max-connection-idle-seconds", c.max_connection_idle_seconds, "SLITHERS_MAX_CONNECTION_IDLE_SECONDS",
          "Close connections without calls after this long (s; 0 = never)");
  seconds("--max-connection-age-seconds", c.max_connection_age_seconds, "SLITHERS_MAX_CONNECTION_AGE_SECONDS",
          "Ask clients to reconnect after this long, so they spread over new replicas (s; 0 = never)");
  seconds("--max-connection-age-grace-seconds", c.max_connection_age_grace_seconds,
          "SLITHERS_MAX_CONNECTION_AGE_GRACE_SECONDS",
          "Time calls on an aged connection get to finish (s; 0 = unlimited)");
  app.add_option("--max-streams-per-connection", c.max_streams_per_connection,
                 "Concurrent calls on one HTTP/2 connection")
      ->envname("SLITHERS_MAX_STREAMS_PER_CONNECTION")
      ->capture_default_str()
      ->group("Limits");
  seconds("--track-start-timeout-seconds", c.track_start_timeout_seconds, "SLITHERS_TRACK_START_TIMEOUT_SECONDS",
          "End a Track session that has not sent its TrackStart after this long (s)");
  seconds("--track-idle-timeout-seconds", c.track_idle_timeout_seconds, "SLITHERS_TRACK_IDLE_TIMEOUT_SECONDS",
          "End a started Track session without a goal for this long (s; 0 = --max-track-seconds only)");
  const auto limit = [&](const char* flag, auto& value, const char* env, const char* help) {
    app.add_option(flag, value, help)->envname(env)->capture_default_str()->group("Limits");
  };
  limit("--max-inflight-bytes", c.max_inflight_bytes, "SLITHERS_MAX_INFLIGHT_BYTES",
        "Memory budget of all Plan calls in progress: paths, requests, queued steps (bytes; 0 = none)");
  limit("--max-model-bytes", c.max_model_bytes, "SLITHERS_MAX_MODEL_BYTES", "Largest stored model (bytes)");
  limit("--max-models", c.max_models, "SLITHERS_MAX_MODELS", "Most hosted models (built-ins not counted)");
  limit("--max-repository-bytes", c.max_repository_bytes, "SLITHERS_MAX_REPOSITORY_BYTES",
        "Most bytes of all stored models together");
  // Security (security.hpp). No flag carries a token: SLITHERS_AUTH_TOKEN is read from the
  // environment only.
  app.add_option("--tls-cert", c.tls_cert, "PEM certificate chain; with --tls-key turns TLS on")
      ->envname("SLITHERS_TLS_CERT")
      ->group("Security");
  app.add_option("--tls-key", c.tls_key, "PEM private key of --tls-cert")->envname("SLITHERS_TLS_KEY")->group("Security");
  app.add_option("--tls-client-ca", c.tls_client_ca,
                 "PEM CA bundle: mutual TLS, client certificates required and verified against it")
      ->envname("SLITHERS_TLS_CLIENT_CA")
      ->group("Security");
  app.add_option("--auth-token-file", c.auth_token_file,
                 "Bearer tokens, one '<token> [read|write]' per line (also env SLITHERS_AUTH_TOKEN: one write token)")
      ->envname("SLITHERS_AUTH_TOKEN_FILE")
      ->group("Security");
  app.add_option("--auth-scope", c.auth_scope,
                 "writes: PutRobot/DeleteRobot need a write token; all: every slithers.v1 call needs a token")
      ->envname("SLITHERS_AUTH_SCOPE")
      ->capture_default_str()
      ->group("Security");
  if (const char* token = std::getenv("SLITHERS_AUTH_TOKEN")) c.auth_token = token;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::ostringstream o, err;
    out.exit = true;
    out.exit_code = app.exit(e, o, err);
    out.message = o.str() + err.str();
    return out;
  }
  if (c.replica_id.empty()) c.replica_id = host_name();
  if (auto s = validate(c); !s) {
    out.exit = true;
    out.exit_code = 2;
    out.message = s.error().message + "\n";
  }
  return out;
}

Status validate(const ServerConfig& c) {
  if (c.listen.empty()) return invalid_argument("--listen: must not be empty");
  if (c.listen.find(':') == std::string::npos && c.listen.rfind("unix:", 0) != 0) {
    return invalid_argument(fmt::format("--listen: expected host:port, got '{}'", c.listen));
  }
  static constexpr std::array kLevels{"trace", "debug", "info", "warn", "warning", "error", "err", "critical", "off"};
  bool level_ok = false;
  for (const char* l : kLevels) level_ok = level_ok || c.log_level == l;
  if (!level_ok) {
    return invalid_argument(
        fmt::format("--log-level: expected trace, debug, info, warn, error, critical or off, got '{}'", c.log_level));
  }
  if (auto s = validate_log_format(c.log_format); !s) return s;
  if (c.max_concurrent_plans < 1) {
    return invalid_argument(fmt::format("--max-concurrent-plans: must be >= 1, got {}", c.max_concurrent_plans));
  }
  if (c.max_path_length < 1) return invalid_argument("--max-path-length: must be >= 1, got 0");
  if (c.max_message_bytes < 4096) {
    return invalid_argument(fmt::format("--max-message-bytes: must be >= 4096, got {}", c.max_message_bytes));
  }
  if (!std::isfinite(c.grace_seconds) || c.grace_seconds < 0.0) {
    return invalid_argument(fmt::format("--grace-seconds: must be finite and >= 0, got {}", c.grace_seconds));
  }
  // Durations become milliseconds in int channel arguments: at most ~24 days.
  static constexpr double kMaxSeconds = 2'000'000.0;
  const struct {
    const char* flag;
    double value;
    double min;
  } durations[] = {
      {"--max-plan-seconds", c.max_plan_seconds, 0.0},
      {"--max-track-seconds", c.max_track_seconds, 0.0},
      {"--keepalive-time-seconds", c.keepalive_time_seconds, 1.0},
      {"--keepalive-timeout-seconds", c.keepalive_timeout_seconds, 1.0},
      {"--keepalive-min-client-interval-seconds", c.keepalive_min_client_interval_seconds, 1.0},
      {"--max-connection-idle-seconds", c.max_connection_idle_seconds, 0.0},
      {"--max-connection-age-seconds", c.max_connection_age_seconds, 0.0},
      {"--max-connection-age-grace-seconds", c.max_connection_age_grace_seconds, 0.0},
      {"--track-start-timeout-seconds", c.track_start_timeout_seconds, 1.0},
      {"--track-idle-timeout-seconds", c.track_idle_timeout_seconds, 0.0},
  };
  for (const auto& d : durations) {
    if (!std::isfinite(d.value) || d.value < d.min || d.value > kMaxSeconds) {
      return invalid_argument(fmt::format("{}: must be between {} and {} (s), got {}", d.flag, d.min, kMaxSeconds, d.value));
    }
  }
  if (c.max_streams_per_connection < 1) {
    return invalid_argument(
        fmt::format("--max-streams-per-connection: must be >= 1, got {}", c.max_streams_per_connection));
  }
  if (c.max_model_bytes < 1024) {
    return invalid_argument(fmt::format("--max-model-bytes: must be >= 1024, got {}", c.max_model_bytes));
  }
  if (c.max_models < 0) return invalid_argument(fmt::format("--max-models: must be >= 0, got {}", c.max_models));
  if (c.max_repository_bytes < c.max_model_bytes) {
    return invalid_argument(fmt::format("--max-repository-bytes: must be >= --max-model-bytes ({}), got {}",
                                        c.max_model_bytes, c.max_repository_bytes));
  }
  if (c.replica_id.size() > 253) return invalid_argument("--replica-id: at most 253 characters");
  for (const char ch : c.replica_id) {
    if (ch < 0x21 || ch > 0x7e) return invalid_argument("--replica-id: only printable ASCII without spaces");
  }
  if (auto s = validate_security(c); !s) return s;
  return Status::Ok();
}

std::string host_name() {
  std::array<char, 256> buf{};
  if (gethostname(buf.data(), buf.size() - 1) != 0 || buf[0] == '\0') return "unknown";
  return std::string(buf.data());
}

}  // namespace slithers::server
