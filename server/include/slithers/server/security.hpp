#pragma once
/// @file security.hpp
/// Transport security and authorisation of slithers-server.
///
/// TLS: --tls-cert + --tls-key (PEM) turn TLS on; --tls-client-ca (PEM CA bundle) adds mutual TLS
/// (client certificates required and verified against the bundle). The files are read and checked
/// (certificate parses, key parses and matches it) once, at start: there is no hot reload; restart
/// the server to rotate certificates. No TLS flag: insecure, with a start-up warning.
///
/// Authorisation: bearer tokens from --auth-token-file (one per line, `<token> [read|write]`,
/// blank lines and `#` comments ignored) and/or the SLITHERS_AUTH_TOKEN environment variable (one
/// write token). Never from a flag (it would show in `ps`). Tokens arrive as gRPC metadata
/// `authorization: Bearer <token>` and are compared in constant time. --auth-scope `writes` (the
/// default) guards PutRobot and DeleteRobot only; `all` guards every slithers.v1 call. The health
/// service and reflection are never guarded (probes). Every slithers.v1 handler calls
/// Authorizer::check first, so there is one code path for every method: gRPC 1.51's server
/// interceptors cannot finish a call with a status of their own, and an AuthMetadataProcessor only
/// runs on secure ports.

#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_context.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/result.hpp"
#include "slithers/server/config.hpp"

namespace slithers::server {

/// Fewest characters of a token the server accepts (the characters: convert::is_token_char).
inline constexpr std::size_t kMinTokenLength = 16;
/// Largest token file, certificate, key or CA file read (bytes).
inline constexpr std::size_t kMaxSecurityFileBytes = 1 << 20;

enum class Role { kRead, kWrite };
enum class AuthScope { kWrites, kAll };

/// One accepted token. The token text never appears in a message or a log line.
struct Token {
  std::string token;
  Role role = Role::kWrite;
};

/// Static checks of the security flags (combinations and names; no file access). Messages name the
/// flag. Called by validate(config).
Status validate_security(const ServerConfig& config);

/// "writes" or "all"; INVALID_ARGUMENT naming --auth-scope otherwise.
Result<AuthScope> parse_auth_scope(std::string_view text);

/// Server credentials for config.listen: TLS or mutual TLS from the PEM files (read and checked
/// now), else insecure (logged as a warning). Errors name the flag and the file.
Result<std::shared_ptr<grpc::ServerCredentials>> make_server_credentials(const ServerConfig& config);

/// "mutual TLS", "TLS" or "insecure (no TLS)", for the start-up line.
std::string transport_description(const ServerConfig& config);

/// Parses token-file text. `source` (the file name) prefixes messages as `source:line: ...`.
/// Rejects tokens shorter than kMinTokenLength, non-printable or non-ASCII characters, unknown
/// roles, extra fields and duplicates; an empty list is allowed here (the caller decides).
Result<std::vector<Token>> parse_token_file(std::string_view text, std::string_view source);

/// Equality of a and b in time that depends on their lengths only, not on where they differ.
bool constant_time_equal(std::string_view a, std::string_view b) noexcept;

/// Decides whether a call may proceed. Copyable; immutable after create().
class Authorizer {
 public:
  /// No tokens: every call is allowed.
  Authorizer() = default;
  /// Loads --auth-token-file and SLITHERS_AUTH_TOKEN (config.auth_token); warns when the file is
  /// world-readable and when no token is configured (writes open). Errors name the flag.
  static Result<Authorizer> create(const ServerConfig& config);
  /// From tokens already loaded (tests).
  Authorizer(std::vector<Token> tokens, AuthScope scope);

  /// True when at least one token is configured.
  bool enabled() const { return tokens_ && !tokens_->empty(); }
  AuthScope scope() const { return scope_; }
  std::size_t token_count() const { return tokens_ ? tokens_->size() : 0; }

  /// Checks the call's `authorization` metadata for `method` (the slithers.v1 method name, e.g.
  /// "PutRobot"). OK; UNAUTHENTICATED for a missing or malformed header or an unknown token;
  /// PERMISSION_DENIED for a read token on PutRobot/DeleteRobot. Refusals are logged (method, peer,
  /// reason; never the token).
  Status check(const grpc::ServerContextBase& ctx, std::string_view method) const;
  /// The same decision from the header values already extracted (every `authorization` value of the
  /// call, in order).
  Status check(const std::vector<std::string_view>& authorization, std::string_view method,
               std::string_view peer) const;

  /// True for the methods that change hosted models (PutRobot, DeleteRobot).
  static bool is_write_method(std::string_view method);

 private:
  std::shared_ptr<const std::vector<Token>> tokens_;
  AuthScope scope_ = AuthScope::kWrites;
};

}  // namespace slithers::server
