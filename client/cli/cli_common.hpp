#pragma once
/// @file cli_common.hpp
/// Shared pieces of the `slithers` command-line client: exit codes, error reporting, small
/// parsers for list-valued flags, file I/O with clear messages.

#include <Eigen/Core>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/result.hpp"

namespace slithers::cli {

/// Exit codes of every subcommand (also printed by `slithers --help`).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,       ///< the operation failed (e.g. a path of a batch, health NOT_SERVING)
  kExitUsage = 2,         ///< bad command line
  kExitUnreachable = 3,   ///< server unreachable (UNAVAILABLE)
  kExitNotFound = 4,      ///< unknown robot (NOT_FOUND)
  kExitRejected = 5,      ///< the server rejected the request (INVALID_ARGUMENT, FAILED_PRECONDITION,
                          ///< RESOURCE_EXHAUSTED, ...): its message names the field
  kExitBadFile = 6,       ///< a local input file is missing or invalid (message names the line)
  kExitServerError = 7,   ///< the server failed (INTERNAL, UNKNOWN, ...)
  kExitTimeout = 8,       ///< deadline exceeded
  kExitUnconverged = 9,   ///< plan-batch --fail-on-unconverged: steps not converged in a steady state
  kExitInterrupted = 130, ///< SIGINT/SIGTERM during plan or plan-batch: the plans in flight were cancelled
};

/// Text of the exit-code table for --help footers.
std::string exit_code_help();

/// Prints "slithers: error: <what>: <message>" to stderr (with a hint for UNAVAILABLE) and
/// returns the exit code for the error's code. `server` is named in connection errors.
int report_error(std::string_view what, const Error& error, std::string_view server);
/// For errors about a local file (always kExitBadFile unless the code says otherwise).
int report_file_error(const Error& error);
/// For a bad command line: prints "slithers: error: <message>" and returns kExitUsage.
int usage_error(const Error& error);
/// Exit code of a status code, per the table above.
int exit_code_for(Code code);

/// Reads a whole file (io::read_file, capped at io::kMaxTextFileBytes); NOT_FOUND /
/// INVALID_ARGUMENT with the path in the message.
Result<std::string> read_text_file(const std::string& path);
/// Writes a file atomically (io::write_file_atomic); INTERNAL with the path in the message.
Status write_text_file(const std::string& path, std::string_view text);

// List-valued flags: the one place that parses them. Only syntax and counts are checked here
// (numbers, LO <= HI, how many); what a value may be is checked where the options are used (core,
// the server), and cli_field_error() names the flag in those messages.

/// Parses "a,b,c" (also whitespace-separated) into finite doubles; `flag` names the flag.
Result<std::vector<double>> parse_list(std::string_view text, std::string_view flag);
/// parse_list with exactly `expected` values: "<flag>: expected <n> values <what>, got <k>", where
/// `what` says what they are for ("(one per variable of husky_ur5e)", "for a holonomic base").
Result<std::vector<double>> parse_list(std::string_view text, std::string_view flag, int expected,
                                       std::string_view what);
/// A list of either `expected` values or one value repeated; `what` names the values.
Result<Eigen::VectorXd> parse_weights(std::string_view text, std::string_view flag, int expected,
                                      std::string_view what);
/// Parses "LO:HI,LO:HI" (or "X" for [-X, X]) into intervals.
Result<std::vector<model::Interval>> parse_intervals(std::string_view text, std::string_view flag);
/// parse_intervals with exactly `expected` intervals, as parse_list(text, flag, expected, what).
Result<std::vector<model::Interval>> parse_intervals(std::string_view text, std::string_view flag, int expected,
                                                     std::string_view what);

/// True when stdout is a terminal (progress bar rather than plain lines).
bool stdout_is_tty();

/// Human-readable print of the Table I metrics.
void print_metrics(std::ostream& out, const metrics::Metrics& m, std::size_t steps);

}  // namespace slithers::cli
