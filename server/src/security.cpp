#include "slithers/server/security.hpp"

#include <fmt/format.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>

#include "slithers/core/io/file.hpp"

#include "slithers/convert/protocol.hpp"

namespace slithers::server {
namespace {

// ----- files -----

/// Reads a whole regular file of at most kMaxSecurityFileBytes; messages name `flag` and the path.
/// Every failure, a missing file too, is INVALID_ARGUMENT: a bad flag value.
Result<std::string> read_file(const std::string& path, std::string_view flag) {
  auto text = io::read_file(path, kMaxSecurityFileBytes);
  if (!text) return invalid_argument(fmt::format("{}: {}", flag, text.error().message));
  return text;
}

// ----- PEM checks (OpenSSL, which gRPC links anyway) -----

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct PkeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;
using X509Ptr = std::unique_ptr<X509, X509Free>;
using PkeyPtr = std::unique_ptr<EVP_PKEY, PkeyFree>;

/// Password callback that never prompts: an encrypted key fails instead of blocking on a tty.
extern "C" int no_password(char*, int, int, void*) { return -1; }

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  std::array<char, 256> buf{};
  ERR_error_string_n(e, buf.data(), buf.size());
  return buf.data();
}

BioPtr memory_bio(const std::string& text) {
  return BioPtr(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

std::size_t count_of(std::string_view text, std::string_view what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string_view::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

/// Every certificate of a PEM bundle; at least one, and every BEGIN CERTIFICATE block must parse.
Result<std::vector<X509Ptr>> parse_certificates(const std::string& pem, std::string_view flag,
                                                const std::string& path) {
  std::vector<X509Ptr> certs;
  auto bio = memory_bio(pem);
  if (!bio) return Error{Code::kInternal, fmt::format("{}: out of memory", flag)};
  while (X509* x = PEM_read_bio_X509(bio.get(), nullptr, no_password, nullptr)) certs.emplace_back(x);
  ERR_clear_error();
  const std::size_t blocks = count_of(pem, "-----BEGIN CERTIFICATE-----");
  if (certs.empty()) {
    return invalid_argument(fmt::format(
        "{}: '{}' contains no valid PEM certificate (expected -----BEGIN CERTIFICATE----- blocks)", flag, path));
  }
  if (certs.size() != blocks) {
    return invalid_argument(fmt::format("{}: '{}': certificate {} of {} is not valid PEM", flag, path,
                                        certs.size() + 1, blocks));
  }
  return certs;
}

Result<PkeyPtr> parse_private_key(const std::string& pem, const std::string& path) {
  auto bio = memory_bio(pem);
  if (!bio) return Error{Code::kInternal, "--tls-key: out of memory"};
  PkeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, no_password, nullptr));
  if (!key) {
    return invalid_argument(fmt::format(
        "--tls-key: '{}' is not an unencrypted PEM private key (expected -----BEGIN PRIVATE KEY-----): {}", path,
        openssl_error()));
  }
  return key;
}

void warn_if_expired(const X509* cert, std::string_view flag, const std::string& path) {
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) {
    spdlog::warn("{}: the certificate in '{}' has expired; clients will refuse it", flag, path);
  } else if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) {
    spdlog::warn("{}: the certificate in '{}' is not valid yet", flag, path);
  }
}

// ----- tokens -----

/// Checks one token's length and characters (convert::find_bad_token_char); `where` prefixes the
/// message (never the token).
Status check_token(std::string_view token, std::string_view where) {
  if (token.size() < kMinTokenLength) {
    return invalid_argument(
        fmt::format("{}: token is {} characters, at least {} required", where, token.size(), kMinTokenLength));
  }
  if (const std::size_t i = convert::find_bad_token_char(token); i != std::string_view::npos) {
    return invalid_argument(fmt::format(
        "{}: token character {} is not printable ASCII (0x21..0x7e expected, got 0x{:02x})", where, i + 1,
        static_cast<unsigned>(static_cast<unsigned char>(token[i]))));
  }
  return Status::Ok();
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

const char* scope_name(AuthScope s) { return s == AuthScope::kAll ? "all" : "writes"; }

}  // namespace

// ----- configuration -----

Result<AuthScope> parse_auth_scope(std::string_view text) {
  if (text == "writes") return AuthScope::kWrites;
  if (text == "all") return AuthScope::kAll;
  return invalid_argument(fmt::format("--auth-scope: expected 'writes' or 'all', got '{}'", text));
}

Status validate_security(const ServerConfig& c) {
  if (!c.tls_cert.empty() && c.tls_key.empty()) {
    return invalid_argument("--tls-cert: needs --tls-key (the private key of the certificate) as well");
  }
  if (c.tls_cert.empty() && !c.tls_key.empty()) {
    return invalid_argument("--tls-key: needs --tls-cert (the certificate chain of the key) as well");
  }
  if (!c.tls_client_ca.empty() && c.tls_cert.empty()) {
    return invalid_argument("--tls-client-ca: mutual TLS needs TLS: set --tls-cert and --tls-key as well");
  }
  auto scope = parse_auth_scope(c.auth_scope);
  if (!scope) return std::move(scope).error();
  if (!c.auth_token.empty()) {
    if (auto s = check_token(c.auth_token, "SLITHERS_AUTH_TOKEN"); !s) return s;
  }
  if (*scope == AuthScope::kAll && c.auth_token_file.empty() && c.auth_token.empty()) {
    return invalid_argument("--auth-scope: 'all' needs tokens: set --auth-token-file or SLITHERS_AUTH_TOKEN");
  }
  return Status::Ok();
}

std::string transport_description(const ServerConfig& c) {
  if (c.tls_cert.empty()) return "insecure (no TLS)";
  return c.tls_client_ca.empty() ? "TLS" : "mutual TLS";
}

Result<std::shared_ptr<grpc::ServerCredentials>> make_server_credentials(const ServerConfig& c) {
  if (auto s = validate_security(c); !s) return s.error();
  if (c.tls_cert.empty()) {
    spdlog::warn("insecure: no TLS (--tls-cert/--tls-key not set): requests, models and tokens cross the network "
                 "in clear text; for loopback development only");
    return grpc::InsecureServerCredentials();
  }
  auto cert_pem = read_file(c.tls_cert, "--tls-cert");
  if (!cert_pem) return std::move(cert_pem).error();
  auto key_pem = read_file(c.tls_key, "--tls-key");
  if (!key_pem) return std::move(key_pem).error();
  auto chain = parse_certificates(*cert_pem, "--tls-cert", c.tls_cert);
  if (!chain) return std::move(chain).error();
  auto key = parse_private_key(*key_pem, c.tls_key);
  if (!key) return std::move(key).error();
  if (X509_check_private_key(chain->front().get(), key->get()) != 1) {
    ERR_clear_error();
    return invalid_argument(fmt::format("--tls-key: the key in '{}' does not match the certificate in '{}' (--tls-cert)",
                                        c.tls_key, c.tls_cert));
  }
  warn_if_expired(chain->front().get(), "--tls-cert", c.tls_cert);

  grpc::SslServerCredentialsOptions options(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  options.pem_key_cert_pairs.push_back({*key_pem, *cert_pem});
  if (!c.tls_client_ca.empty()) {
    auto ca_pem = read_file(c.tls_client_ca, "--tls-client-ca");
    if (!ca_pem) return std::move(ca_pem).error();
    auto cas = parse_certificates(*ca_pem, "--tls-client-ca", c.tls_client_ca);
    if (!cas) return std::move(cas).error();
    for (const auto& ca : *cas) warn_if_expired(ca.get(), "--tls-client-ca", c.tls_client_ca);
    options.pem_root_certs = *ca_pem;
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  // Certificates are read here only: rotating them needs a restart.
  spdlog::info("{}: certificate '{}' ({} in chain){}; certificate files are read at start only", 
               transport_description(c), c.tls_cert, chain->size(),
               c.tls_client_ca.empty() ? std::string()
                                       : fmt::format(", client certificates verified against '{}'", c.tls_client_ca));
  return grpc::SslServerCredentials(options);
}

// ----- tokens -----

Result<std::vector<Token>> parse_token_file(std::string_view text, std::string_view source) {
  std::vector<Token> out;
  std::vector<std::size_t> lines;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto fields = split_fields(line);
    if (fields.empty() || fields.front().front() == '#') continue;
    const std::string where = fmt::format("{}:{}", source, line_no);
    if (fields.size() > 2) {
      return invalid_argument(
          fmt::format("{}: expected '<token>' or '<token> read|write', got {} fields", where, fields.size()));
    }
    if (auto s = check_token(fields[0], where); !s) return s.error();
    Token t{std::string(fields[0]), Role::kWrite};
    if (fields.size() == 2) {
      if (fields[1] == "read") {
        t.role = Role::kRead;
      } else if (fields[1] != "write") {
        return invalid_argument(fmt::format("{}: role must be 'read' or 'write', got '{}'", where, fields[1]));
      }
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (constant_time_equal(out[k].token, t.token)) {
        return invalid_argument(fmt::format("{}: the same token as on line {}", where, lines[k]));
      }
    }
    out.push_back(std::move(t));
    lines.push_back(line_no);
  }
  return out;
}

bool constant_time_equal(std::string_view a, std::string_view b) noexcept {
  const std::size_t n = std::max(a.size(), b.size());
  volatile unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ca = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto cb = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff = diff | static_cast<unsigned>(ca ^ cb);
  }
  return diff == 0;
}

Authorizer::Authorizer(std::vector<Token> tokens, AuthScope scope)
    : tokens_(std::make_shared<const std::vector<Token>>(std::move(tokens))), scope_(scope) {}

Result<Authorizer> Authorizer::create(const ServerConfig& c) {
  if (auto s = validate_security(c); !s) return s.error();
  const AuthScope scope = *parse_auth_scope(c.auth_scope);
  std::vector<Token> tokens;
  if (!c.auth_token_file.empty()) {
    auto text = read_file(c.auth_token_file, "--auth-token-file");
    if (!text) return std::move(text).error();
    struct stat st {};
    if (::stat(c.auth_token_file.c_str(), &st) == 0 && (st.st_mode & S_IROTH) != 0) {
      spdlog::warn("--auth-token-file: '{}' is world-readable (mode {:03o}); restrict it, e.g. chmod 600",
                   c.auth_token_file, st.st_mode & 0777);
    }
    auto parsed = parse_token_file(*text, fmt::format("--auth-token-file '{}'", c.auth_token_file));
    if (!parsed) return std::move(parsed).error();
    if (parsed->empty()) {
      return invalid_argument(fmt::format("--auth-token-file: '{}' holds no token (one '<token> [read|write]' per line)",
                                          c.auth_token_file));
    }
    tokens = std::move(parsed).value();
  }
  if (!c.auth_token.empty()) {
    if (auto s = check_token(c.auth_token, "SLITHERS_AUTH_TOKEN"); !s) return s.error();
    tokens.push_back(Token{c.auth_token, Role::kWrite});
  }
  if (tokens.empty()) {
    spdlog::warn("no auth token configured (--auth-token-file, SLITHERS_AUTH_TOKEN): anyone who reaches the port "
                 "may PutRobot and DeleteRobot");
    return Authorizer{};
  }
  std::size_t writers = 0;
  for (const auto& t : tokens) writers += t.role == Role::kWrite ? 1 : 0;
  spdlog::info("auth: {} tokens ({} write, {} read), scope '{}' ({})", tokens.size(), writers,
               tokens.size() - writers, scope_name(scope),
               scope == AuthScope::kAll ? "every slithers.v1 call needs a token; health and reflection stay open"
                                        : "PutRobot and DeleteRobot need a write token; reads and planning are open");
  return Authorizer(std::move(tokens), scope);
}

bool Authorizer::is_write_method(std::string_view method) { return method == "PutRobot" || method == "DeleteRobot"; }

Status Authorizer::check(const grpc::ServerContextBase& ctx, std::string_view method) const {
  if (!enabled()) return Status::Ok();
  std::vector<std::string_view> values;
  const auto& md = ctx.client_metadata();
  const auto range = md.equal_range(grpc::string_ref(convert::kAuthorizationMetadataKey));
  for (auto it = range.first; it != range.second; ++it) values.emplace_back(it->second.data(), it->second.size());
  return check(values, method, ctx.peer());
}

Status Authorizer::check(const std::vector<std::string_view>& authorization, std::string_view method,
                         std::string_view peer) const {
  if (!enabled()) return Status::Ok();
  const bool write = is_write_method(method);
  if (!write && scope_ == AuthScope::kWrites) return Status::Ok();
  const auto refuse = [&](Code code, std::string_view reason) -> Status {
    spdlog::warn("auth: refused {} peer={} code={} reason={}", method, peer, code_name(code), reason);
    return Error{code, fmt::format("{}: {}", method, reason)};
  };
  if (authorization.empty()) {
    return refuse(Code::kUnauthenticated,
                  "missing credentials: this call needs the metadata 'authorization: Bearer <token>'");
  }
  if (authorization.size() > 1) {
    return refuse(Code::kUnauthenticated, "malformed credentials: more than one 'authorization' metadata entry");
  }
  const std::string_view value = authorization.front();
  const std::size_t space = value.find(' ');
  if (space == std::string_view::npos || !iequals(value.substr(0, space), convert::kBearerScheme)) {
    return refuse(Code::kUnauthenticated, "malformed credentials: expected 'authorization: Bearer <token>'");
  }
  std::string_view token = value.substr(space + 1);
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (token.empty()) return refuse(Code::kUnauthenticated, "malformed credentials: 'Bearer' without a token");
  // Every token is compared, in constant time each: no early exit tells how many matched first.
  bool known = false, may_write = false;
  for (const auto& t : *tokens_) {
    const bool eq = constant_time_equal(t.token, token);
    known = known || eq;
    may_write = may_write || (eq && t.role == Role::kWrite);
  }
  if (!known) return refuse(Code::kUnauthenticated, "invalid token: not accepted by this server");
  if (write && !may_write) {
    return refuse(Code::kPermissionDenied,
                  "permission denied: a read token may not change hosted models; use a write token");
  }
  return Status::Ok();
}

}  // namespace slithers::server
