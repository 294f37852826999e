#pragma once
/// @file logging.hpp
/// What reaches the log: client-supplied text made safe for one log line, the log line format
/// (text or JSON lines), and a report of fatal signals before the process dies.

#include <cstddef>
#include <string>
#include <string_view>

#include "slithers/core/result.hpp"

namespace slithers::server {

/// Bytes of one client-supplied string shown in a log line (names, request ids, messages that
/// quote them); the rest is cut and marked.
inline constexpr std::size_t kLogFieldMaxBytes = 200;

/// `text` for a log line: printable ASCII and valid UTF-8 are kept; a backslash becomes `\\`;
/// control characters (newlines included), DEL and every byte of invalid UTF-8 become `\xNN`; C1
/// controls, line/paragraph separators and bidirectional overrides become `\u{XXXX}`. At most
/// `max_bytes` of `text` are shown, then `...(truncated, N bytes)` with N the full size.
std::string log_safe(std::string_view text, std::size_t max_bytes = kLogFieldMaxBytes);

/// The default logger's line format: "text" (time, level, thread, message) or "json" (one JSON
/// object a line: time, level, thread, msg). INVALID_ARGUMENT naming --log-format otherwise.
/// gRPC's own log lines (failed TLS handshakes among them) then go through the same logger.
Status configure_logging(const std::string& format);
Status validate_log_format(const std::string& format);

/// On SIGSEGV, SIGBUS, SIGILL, SIGFPE and SIGABRT: writes "fatal signal <NAME>" and a backtrace to
/// stderr with async-signal-safe calls only (write(2), backtrace_symbols_fd), then dies of the same
/// signal (exit status and core dump as without the handler). The handler runs on an alternate
/// signal stack on the calling thread, so a stack overflow of that thread is reported too; on
/// other threads (gRPC's) an overflow still kills the process without the report.
void install_crash_handler();

}  // namespace slithers::server
