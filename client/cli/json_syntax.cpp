#include "json_syntax.hpp"

#include <cctype>

namespace slithers::cli {
namespace {

class Checker {
 public:
  explicit Checker(std::string_view text) : s_(text) {}

  std::optional<JsonSyntaxError> run() {
    skip_ws();
    if (!value(0)) return error_;
    skip_ws();
    if (i_ < s_.size()) return fail("unexpected text after the end of the JSON value");
    return std::nullopt;
  }

 private:
  static constexpr int kMaxDepth = 512;

  bool fail_bool(const std::string& what) {
    (void)fail(what);
    return false;
  }
  std::optional<JsonSyntaxError> fail(const std::string& what) {
    if (!error_) {
      JsonSyntaxError e;
      for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
        if (s_[k] == '\n') {
          ++e.line;
          e.column = 1;
        } else {
          ++e.column;
        }
      }
      e.message = what;
      error_ = e;
    }
    return error_;
  }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  std::string here() const {
    if (i_ >= s_.size()) return "end of file";
    const char c = s_[i_];
    if (std::isprint(static_cast<unsigned char>(c))) return std::string("'") + c + "'";
    return "byte " + std::to_string(static_cast<unsigned char>(c));
  }

  bool value(int depth) {
    if (depth > kMaxDepth) return fail_bool("nesting too deep");
    if (i_ >= s_.size()) return fail_bool("expected a value, got end of file");
    switch (s_[i_]) {
      case '{': return object(depth);
      case '[': return array(depth);
      case '"': return string();
      case 't': return literal("true");
      case 'f': return literal("false");
      case 'n': return literal("null");
      default:
        if (s_[i_] == '-' || std::isdigit(static_cast<unsigned char>(s_[i_]))) return number();
        return fail_bool("expected a value, got " + here());
    }
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) return fail_bool("expected a value, got " + here());
    i_ += word.size();
    return true;
  }
  bool digits() {
    const std::size_t start = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    return i_ > start;
  }
  bool number() {
    if (s_[i_] == '-') ++i_;
    if (i_ < s_.size() && s_[i_] == '0') {
      ++i_;
    } else if (!digits()) {
      return fail_bool("bad number: expected a digit, got " + here());
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (!digits()) return fail_bool("bad number: expected a digit after '.', got " + here());
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (!digits()) return fail_bool("bad number: expected an exponent, got " + here());
    }
    return true;
  }
  bool string() {
    ++i_;  // opening quote
    while (i_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') {
        ++i_;
        return true;
      }
      if (c < 0x20) return fail_bool("unescaped control character in a string (a missing closing quote?)");
      if (c == '\\') {
        ++i_;
        if (i_ >= s_.size()) break;
        const char e = s_[i_];
        if (e == 'u') {
          for (int k = 1; k <= 4; ++k)
            if (i_ + static_cast<std::size_t>(k) >= s_.size() ||
                !std::isxdigit(static_cast<unsigned char>(s_[i_ + static_cast<std::size_t>(k)])))
              return fail_bool("bad \\u escape: expected 4 hex digits");
          i_ += 4;
        } else if (std::string_view("\"\\/bfnrt").find(e) == std::string_view::npos) {
          return fail_bool(std::string("bad escape '\\") + e + "' in a string");
        }
      }
      ++i_;
    }
    return fail_bool("unterminated string");
  }
  bool object(int depth) {
    return sequence('}', "an object", [&] {
      if (i_ >= s_.size() || s_[i_] != '"') return fail_bool("expected a field name in double quotes, got " + here());
      if (!string()) return false;
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != ':') return fail_bool("expected ':' after the field name, got " + here());
      ++i_;
      skip_ws();
      return value(depth + 1);
    });
  }
  bool array(int depth) { return sequence(']', "an array", [&] { return value(depth + 1); }); }
  /// The items of an object or array after its opening bracket: none, or `item`s separated by
  /// ',' up to `close`. `item` starts at a non-space character.
  template <typename Item>
  bool sequence(char close, const char* kind, Item&& item) {
    ++i_;
    skip_ws();
    if (i_ < s_.size() && s_[i_] == close) {
      ++i_;
      return true;
    }
    for (;;) {
      skip_ws();
      if (!item()) return false;
      skip_ws();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == close) {
        ++i_;
        return true;
      }
      return fail_bool(std::string("expected ',' or '") + close + "' in " + kind + ", got " + here());
    }
  }

  std::string_view s_;
  std::size_t i_ = 0;
  std::optional<JsonSyntaxError> error_;
};

}  // namespace

std::optional<JsonSyntaxError> json_syntax_error(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  return Checker(text).run();
}

}  // namespace slithers::cli
