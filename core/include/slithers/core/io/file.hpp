#pragma once
/// @file file.hpp
/// Whole-file reads and atomic writes, with one error policy for every reader and writer of the
/// project. Messages name the path and give the reason (the system's, strerror, where there is
/// one); callers put their own context in front (a flag name, "urdf:", ...).

#include <sys/types.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "slithers/core/result.hpp"

namespace slithers::io {

/// The size cap of a read that has none of its own (a URDF, a path or trajectory CSV, a model
/// file): 1 GiB, far above any such file, below what would exhaust a machine's memory.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{1} << 30;

/// Reads the whole of the regular file `path`, of at most `max_bytes` bytes.
/// NOT_FOUND: no such file ("cannot read '<path>': No such file or directory").
/// INVALID_ARGUMENT: a directory, another file that is not a regular one (a FIFO, a device), a
/// file larger than max_bytes, or one that cannot be opened or read (the reason from strerror).
Result<std::string> read_file(const std::string& path, std::size_t max_bytes);

struct WriteOptions {
  /// Permission bits of the written file, exactly (the umask is not applied). Unset: 0666 less
  /// the umask, as for a file created by open() or std::ofstream.
  std::optional<mode_t> mode;
};

/// Replaces `path` with `contents` atomically: readers see the old file or the new one whole,
/// and after a crash the file is one of the two. The contents go to a temporary file
/// ".<file name>.tmp.XXXXXX" (X: letters and digits) in the same directory, which is written
/// whole, fsync'd and renamed over `path`; then the directory is fsync'd, so that the rename is
/// durable too. On every failure the temporary file is removed.
/// INVALID_ARGUMENT: `path` names no file (empty, or ends in '/').
/// INTERNAL otherwise: "cannot write '<path>': <step>: <strerror>". On failure errno holds the
/// failing call's error number, for a caller with a code policy of its own (ENOSPC, EACCES, ...).
Status write_file_atomic(const std::string& path, std::string_view contents, const WriteOptions& options = {});

}  // namespace slithers::io
