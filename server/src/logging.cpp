#include "slithers/server/logging.hpp"

#include <execinfo.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <grpc/support/log.h>
#include <signal.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>

namespace slithers::server {
namespace {

/// Length of the valid UTF-8 sequence at s[i] and its code point, or 0 if it is not one
/// (overlong forms, surrogates and values above U+10FFFF are not).
std::size_t utf8_sequence(std::string_view s, std::size_t i, char32_t* cp) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  std::size_t len = 0;
  char32_t min = 0;
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    len = 2, min = 0x80, *cp = b0 & 0x1Fu;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    len = 3, min = 0x800, *cp = b0 & 0x0Fu;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    len = 4, min = 0x10000, *cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (s.size() - i < len) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xC0u) != 0x80u) return 0;
    *cp = (*cp << 6) | (b & 0x3Fu);
  }
  if (*cp < min || *cp > 0x10FFFF || (*cp >= 0xD800 && *cp <= 0xDFFF)) return 0;
  return len;
}

/// Code points that terminals or log viewers may treat as line breaks or that reorder text.
bool hidden_control(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 || (cp >= 0x202A && cp <= 0x202E) ||
         (cp >= 0x2066 && cp <= 0x2069) || cp == 0x200E || cp == 0x200F || cp == 0xFEFF;
}

void append_json_string(std::string_view s, spdlog::memory_buf_t& out) {
  out.push_back('"');
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    if (b == '"' || b == '\\') {
      out.push_back('\\');
      out.push_back(static_cast<char>(b));
      ++i;
    } else if (b < 0x20 || b == 0x7F) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}", b);
      ++i;
    } else if (b < 0x80) {
      out.push_back(static_cast<char>(b));
      ++i;
    } else {
      char32_t cp = 0;
      const std::size_t len = utf8_sequence(s, i, &cp);
      if (len == 0) {  // not UTF-8: shown as text, so that the line stays valid JSON
        fmt::format_to(std::back_inserter(out), "\\\\x{:02X}", b);
        ++i;
      } else {
        out.append(s.data() + i, s.data() + i + len);
        i += len;
      }
    }
  }
  out.push_back('"');
}

/// {"time":"2026-01-02T03:04:05.678Z","level":"info","thread":123,"msg":"..."}
class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(msg.time.time_since_epoch()).count() % 1000;
    fmt::format_to(std::back_inserter(dest), R"({{"time":"{:%Y-%m-%dT%H:%M:%S}.{:03d}Z","level":")",
                   fmt::gmtime(std::chrono::system_clock::to_time_t(msg.time)), static_cast<int>(ms));
    const auto level = spdlog::level::to_string_view(msg.level);
    dest.append(level.data(), level.data() + level.size());
    fmt::format_to(std::back_inserter(dest), R"(","thread":{},"msg":)", msg.thread_id);
    append_json_string(std::string_view(msg.payload.data(), msg.payload.size()), dest);
    dest.append(std::string_view("}\n"));
  }
  std::unique_ptr<spdlog::formatter> clone() const override { return std::make_unique<JsonFormatter>(); }
};

/// gRPC's own log lines (gpr_log; the severity threshold is gRPC's, GRPC_VERBOSITY, default
/// ERROR) through spdlog, so that they have the server's format and escaping. A failed TLS
/// handshake is a client's doing: a warning. gRPC 1.51 does not say which peer it was: none of
/// its lines about it (ssl_transport_security.cc "Handshake failed with fatal error",
/// security_handshaker.cc, chttp2_server.cc "Handshaking failed", the last two at DEBUG) carries
/// the address, and no public API runs between accept() and the end of the handshake.
extern "C" void on_grpc_log(gpr_log_func_args* args) {
  const std::string_view message = args->message != nullptr ? args->message : "";
  const std::string text = log_safe(message, 1024);
  const char* file = args->file != nullptr ? args->file : "?";
  if (message.find("andshake failed") != std::string_view::npos) {
    spdlog::warn("grpc: TLS handshake failed (gRPC 1.51 does not report the peer address): {} ({}:{})", text, file,
                 args->line);
    return;
  }
  switch (args->severity) {
    case GPR_LOG_SEVERITY_ERROR: spdlog::error("grpc: {} ({}:{})", text, file, args->line); break;
    case GPR_LOG_SEVERITY_INFO: spdlog::info("grpc: {} ({}:{})", text, file, args->line); break;
    default: spdlog::debug("grpc: {} ({}:{})", text, file, args->line); break;
  }
}

// ----- fatal signals -----

constexpr std::array kFatalSignals{SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT};

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGILL: return "SIGILL";
    case SIGFPE: return "SIGFPE";
    case SIGABRT: return "SIGABRT";
    default: return "signal";
  }
}

void write_all(const char* s) {
  std::size_t n = std::strlen(s);
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

/// Decimal text of v into buf (async-signal-safe).
const char* decimal(long v, std::array<char, 24>& buf) {
  char* p = buf.data() + buf.size() - 1;
  *p = '\0';
  const bool negative = v < 0;
  unsigned long u = negative ? 0UL - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
  do {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (negative) *--p = '-';
  return p;
}

extern "C" void on_fatal_signal(int sig, siginfo_t* info, void*) {
  std::array<char, 24> num{};
  write_all("slithers-server: fatal signal ");
  write_all(signal_name(sig));
  write_all(" (");
  write_all(decimal(sig, num));
  write_all(") in thread ");
  write_all(decimal(static_cast<long>(::gettid()), num));
  if (info != nullptr && info->si_code <= 0) {
    write_all(", sent by pid ");
    write_all(decimal(static_cast<long>(info->si_pid), num));
  }
  write_all("; backtrace:\n");
  std::array<void*, 64> frames{};
  const int n = ::backtrace(frames.data(), static_cast<int>(frames.size()));
  ::backtrace_symbols_fd(frames.data(), n, STDERR_FILENO);
  write_all("slithers-server: end of backtrace; the process dies of the signal\n");
  // SA_RESETHAND restored the default action: raise it again now.
  ::raise(sig);
}

}  // namespace

std::string log_safe(std::string_view text, std::size_t max_bytes) {
  std::string out;
  const std::size_t shown = std::min(text.size(), max_bytes);
  out.reserve(shown + 32);
  std::size_t i = 0;
  while (i < shown) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b == '\\') {
      out += "\\\\";
      ++i;
    } else if (b >= 0x20 && b < 0x7F) {
      out.push_back(static_cast<char>(b));
      ++i;
    } else if (b < 0x80) {
      out += fmt::format("\\x{:02X}", b);
      ++i;
    } else {
      char32_t cp = 0;
      const std::size_t len = utf8_sequence(text, i, &cp);
      if (len == 0 || i + len > shown) {
        if (len != 0) break;  // a whole character only
        out += fmt::format("\\x{:02X}", b);
        ++i;
      } else if (hidden_control(cp)) {
        out += fmt::format("\\u{{{:04X}}}", static_cast<std::uint32_t>(cp));
        i += len;
      } else {
        out.append(text.substr(i, len));
        i += len;
      }
    }
  }
  if (i < text.size()) out += fmt::format("...(truncated, {} bytes)", text.size());
  return out;
}

Status validate_log_format(const std::string& format) {
  if (format == "text" || format == "json") return Status::Ok();
  return invalid_argument(fmt::format("--log-format: expected text or json, got '{}'", log_safe(format)));
}

Status configure_logging(const std::string& format) {
  if (auto s = validate_log_format(format); !s) return s;
  if (format == "json") {
    spdlog::set_formatter(std::make_unique<JsonFormatter>());
  } else {
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e%z %^%l%$ [%t] %v");
  }
  gpr_set_log_function(on_grpc_log);
  return Status::Ok();
}

void install_crash_handler() {
  // backtrace() loads libgcc on its first call, which allocates: done here, not in the handler.
  std::array<void*, 4> warm{};
  (void)::backtrace(warm.data(), static_cast<int>(warm.size()));
  static std::array<char, 64 * 1024> alt_stack{};
  stack_t ss{};
  ss.ss_sp = alt_stack.data();
  ss.ss_size = alt_stack.size();
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_sigaction = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = static_cast<int>(SA_SIGINFO | SA_ONSTACK | SA_RESETHAND);
  for (const int sig : kFatalSignals) ::sigaction(sig, &sa, nullptr);
}

}  // namespace slithers::server
