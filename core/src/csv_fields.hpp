#pragma once
// Private: splitting a CSV line into trimmed fields, shared by the path and trajectory readers,
// and the number format of their writers.

#include <array>
#include <charconv>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace slithers::detail {

inline std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits on ',' into trimmed fields (an empty line gives one empty field).
inline std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return out;
    }
    out.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

/// Reads the next record of a CSV stream: counts lines, strips a UTF-8 byte-order mark from the
/// first, skips blank lines and '#' comments, and splits the record into trimmed fields.
/// `record` and `fields` view `line`. Returns false at the end of the input.
inline bool next_record(std::istream& in, std::string& line, std::size_t& line_no, std::string_view& record,
                        std::vector<std::string_view>& fields) {
  while (std::getline(in, line)) {
    ++line_no;
    record = line;
    if (line_no == 1 && record.substr(0, 3) == "\xEF\xBB\xBF") record.remove_prefix(3);
    record = trim(record);
    if (record.empty() || record.front() == '#') continue;
    fields = split(record);
    return true;
  }
  return false;
}

/// 17 significant digits: enough to read back the same double.
inline void put_number(std::ostream& out, double x) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::general, 17);
  out.write(buf.data(), res.ptr - buf.data());
}

}  // namespace slithers::detail
