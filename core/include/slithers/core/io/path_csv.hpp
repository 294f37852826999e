#pragma once
/// @file path_csv.hpp
/// The path CSV: one goal pose a row, header row `t,x,y,z,qw,qx,qy,qz` (t in s; position in m,
/// world frame; quaternion Hamilton, w first). Blank lines and lines starting with '#' are
/// skipped. The input of `slithers plan --path-file` and of plan-batch.

#include <iosfwd>
#include <string>
#include <string_view>

#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"

namespace slithers::io {

/// Reads a path CSV. Errors name the source and the line: non-finite values, wrong column count,
/// non-increasing t, a quaternion whose norm is off by more than 1e-3 (near-unit ones are
/// normalised), an empty file.
Result<path::Path> read_path(std::istream& in, std::string_view source_name = "<input>");
/// read_path on the file `file_path` (io::read_file: NOT_FOUND for a missing file).
Result<path::Path> read_path_file(const std::string& file_path);
/// Writes the same format (17 significant digits; quaternions with w >= 0).
void write_path(std::ostream& out, const path::Path& path);

}  // namespace slithers::io
