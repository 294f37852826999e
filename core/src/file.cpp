/// @file file.cpp
/// read_file and write_file_atomic (file.hpp), on POSIX calls so that every failure has its errno.

#include "slithers/core/io/file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <random>

namespace slithers::io {
namespace {

/// Closes a descriptor on every path out of a function (errno is kept).
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) {
      const int saved = errno;
      ::close(fd_);
      errno = saved;
    }
  }
  int get() const { return fd_; }
  /// close(2) with its result (a write error of NFS, say, can first show here).
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

/// Six letters or digits for a temporary file's name (mkstemp's alphabet, without its 0600 mode).
std::string random_suffix() {
  static constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  thread_local std::mt19937_64 rng{std::random_device{}() ^ static_cast<std::uint64_t>(::getpid())};
  std::uniform_int_distribution<std::size_t> pick(0, kAlphabet.size() - 1);
  std::string s(6, 'X');
  for (char& c : s) c = kAlphabet[pick(rng)];
  return s;
}

/// The directory fsync needs: "." for a bare file name, "/" for a file at the root.
std::string directory_of(const std::string& path, std::size_t slash) {
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

Result<std::string> read_file(const std::string& path, std::size_t max_bytes) {
  const auto cannot_read = [&](int err) {
    const Code code = err == ENOENT || err == ENOTDIR ? Code::kNotFound : Code::kInvalidArgument;
    return Error{code, fmt::format("cannot read '{}': {}", path, std::strerror(err))};
  };
  // O_NONBLOCK: opening a FIFO does not wait for a writer; fstat then rejects it.
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) return cannot_read(errno);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return cannot_read(errno);
  if (S_ISDIR(st.st_mode)) return invalid_argument(fmt::format("'{}' is a directory, not a regular file", path));
  if (!S_ISREG(st.st_mode)) return invalid_argument(fmt::format("'{}' is not a regular file", path));
  const auto too_large = [&](std::size_t size) {
    return invalid_argument(fmt::format("'{}' is {} bytes, at most {} expected", path, size, max_bytes));
  };
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > max_bytes) return too_large(size);
  std::string out;
  out.reserve(size);
  std::array<char, 64 * 1024> buf{};
  while (true) {
    const ssize_t n = ::read(fd.get(), buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return cannot_read(errno);
    }
    if (n == 0) break;
    // A file that grows while it is read is held to the same cap.
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) return too_large(out.size() + static_cast<std::size_t>(n));
    out.append(buf.data(), static_cast<std::size_t>(n));
  }
  return out;
}

Status write_file_atomic(const std::string& path, std::string_view contents, const WriteOptions& options) {
  const std::size_t slash = path.rfind('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.empty()) {
    errno = EINVAL;
    return invalid_argument(fmt::format("cannot write '{}': expected a file name", path));
  }
  const std::string dir = directory_of(path, slash);
  const std::string prefix = (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + "." + name + ".tmp.";
  const auto fail = [&](int err, const std::string& step) {
    Error e{Code::kInternal, fmt::format("cannot write '{}': {}: {}", path, step, std::strerror(err))};
    errno = err;
    return e;
  };

  // The temporary file: created exclusively under a fresh name (mkstemp's scheme), with the
  // mode requested or, like any created file, 0666 less the umask.
  std::string tmp;
  int raw = -1;
  constexpr int kAttempts = 100;
  for (int i = 0; i < kAttempts && raw < 0; ++i) {
    tmp = prefix + random_suffix();
    raw = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, options.mode.value_or(0666));
    if (raw < 0 && errno != EEXIST) break;
  }
  if (raw < 0) return fail(errno, fmt::format("create a temporary file in '{}'", dir));
  Fd fd(raw);
  const auto fail_and_remove = [&](int err, const std::string& step) {
    ::unlink(tmp.c_str());
    return fail(err, step);
  };
  if (options.mode && ::fchmod(fd.get(), *options.mode) != 0) return fail_and_remove(errno, fmt::format("chmod '{}'", tmp));
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd.get(), contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail_and_remove(errno, fmt::format("write '{}'", tmp));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd.get()) != 0) return fail_and_remove(errno, fmt::format("fsync '{}'", tmp));
  if (fd.close() != 0) return fail_and_remove(errno, fmt::format("close '{}'", tmp));
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail_and_remove(errno, fmt::format("rename '{}' into place", tmp));

  // The rename is durable once the directory is.
  Fd dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir_fd.get() < 0) return fail(errno, fmt::format("open the directory '{}'", dir));
  if (::fsync(dir_fd.get()) != 0) return fail(errno, fmt::format("fsync the directory '{}'", dir));
  return Status::Ok();
}

}  // namespace slithers::io
