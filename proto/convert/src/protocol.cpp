#include "slithers/convert/protocol.hpp"

namespace slithers::convert {

std::size_t find_bad_token_char(std::string_view token) noexcept {
  for (std::size_t i = 0; i < token.size(); ++i) {
    if (!is_token_char(token[i])) return i;
  }
  return std::string_view::npos;
}

std::string authorization_value(std::string_view token) {
  std::string value(kBearerScheme);
  value += ' ';
  value += token;
  return value;
}

}  // namespace slithers::convert
