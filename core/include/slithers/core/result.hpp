#pragma once
/// @file result.hpp
/// Result<T>: the core library's error channel. A small std::variant-based expected type; switch to
/// std::expected on C++23. Codes are a subset of the canonical (absl/gRPC) status codes, so that the
/// service maps them 1:1 (see STYLE.md §4).

#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace slithers {

enum class Code {
  kOk = 0,
  kCancelled = 1,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kInternal = 13,
  kUnavailable = 14,
  kUnauthenticated = 16,
};

/// Name of a code, e.g. "INVALID_ARGUMENT".
const char* code_name(Code code) noexcept;

struct Error {
  Error() = default;
  Error(Code c, std::string m, std::string f = {})
      : code(c), message(std::move(m)), field(std::move(f)) {}

  Code code = Code::kInternal;
  std::string message;  ///< the whole text: names the field and says expected vs got
  /// The field the error is about, as a path relative to what the reporting function was given
  /// ("lambda_v[3]", "variables[2].position"); `message` then starts with "<field>: ". Empty:
  /// the error is not about one field. A caller that passed that input as one of its own fields
  /// places the error inside it with within().
  std::string field;
};

inline Error invalid_argument(std::string message) {
  return Error{Code::kInvalidArgument, std::move(message)};
}

/// INVALID_ARGUMENT about `field`: message "<field>: <what>".
Error invalid_field(std::string field, std::string_view what);

/// `error` as seen by a caller that passed the reporting function's input as its field
/// `parent`: the field path becomes parent.field (parent[i] for an index path "[i]..."), and the
/// message changes accordingly; an error about no field becomes one about `parent`.
/// within(invalid_field("lambda_v", "expected 8 values"), "options") is the error of
/// invalid_field("options.lambda_v", "expected 8 values"). An empty parent changes nothing.
Error within(Error error, std::string_view parent);

/// Either a value or an Error. Invariant: exactly one of the two is held.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}      // NOLINT(google-explicit-constructor)

  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const& { return std::get<1>(v_); }
  Error&& error() && { return std::get<1>(std::move(v_)); }

 private:
  std::variant<T, Error> v_;
};

/// Result without a value.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  static Status Ok() { return {}; }
  bool ok() const noexcept { return ok_; }
  explicit operator bool() const noexcept { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_{Code::kOk, {}};
  bool ok_ = true;
};

}  // namespace slithers

/// Debug-build precondition check (MANIF_ASSERT / SOPHUS_ENSURE style).
#ifdef NDEBUG
#define SLITHERS_ASSERT(cond, msg) ((void)0)
#else
#include <cstdio>
#include <cstdlib>
#define SLITHERS_ASSERT(cond, msg)                                                   \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "%s:%d: assertion '%s' failed: %s\n", __FILE__, __LINE__, \
                   #cond, msg);                                                      \
      std::abort();                                                                  \
    }                                                                                \
  } while (false)
#endif
