#pragma once
/// Helpers of the fault tests: slithers-server (and other programs) as subprocesses that can be
/// started under a wrapper (unshare, setpriv) and killed with any signal, /proc memory readings,
/// raw TCP connections, and model variants for PutRobot.

#include <sys/types.h>

#include <chrono>
#include <thread>
#include <optional>
#include <string>
#include <vector>

#include "slithers/core/model/robot_model.hpp"

namespace slithers::fault {

/// A fresh directory under the system temp dir, removed (recursively) by the destructor.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// Runs argv to completion (stdin /dev/null); exit code (128 + signal) and the combined output.
struct RunResult {
  int exit_code = -1;
  std::string output;
};
RunResult run(const std::vector<std::string>& argv, std::chrono::seconds timeout = std::chrono::seconds(60));

/// A running subprocess; stdout and stderr go to files. SIGKILL + reap in the destructor.
class Process {
 public:
  Process() = default;
  ~Process();
  Process(Process&& o) noexcept;
  Process& operator=(Process&& o) noexcept;
  static Process start(const std::vector<std::string>& argv, const std::string& out_file, const std::string& err_file);
  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  /// True if the process has exited (and reaps it; exit_code() then tells how).
  bool exited();
  /// Sends `sig` (0: none) and waits up to `timeout`, then SIGKILL. Exit code, 128 + signal.
  int stop(int sig, std::chrono::seconds timeout = std::chrono::seconds(30));
  int exit_code() const { return exit_code_; }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

/// slithers-server on 127.0.0.1:0, optionally behind a wrapper command (`wrapper` + server argv).
class Server {
 public:
  Server() = default;
  Server(Server&&) noexcept = default;
  Server& operator=(Server&&) noexcept = default;
  /// Starts and waits (up to 60 s) for "listening on port N" on its stdout. Throws with the
  /// server's stderr if it exits first.
  /// `binary`: the server executable (default: the build's; a copy where another user must run it).
  static Server start(const std::string& log_dir, const std::vector<std::string>& flags = {},
                      const std::vector<std::string>& wrapper = {}, const std::string& binary = SLITHERS_SERVER_BIN);
  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  pid_t pid() const { return proc_.pid(); }
  bool exited() { return proc_.exited(); }
  int stop(int sig) { return proc_.stop(sig); }
  std::string log() const;
  /// A path as the server sees it (through /proc/PID/root: its own mount namespace).
  std::string seen_by_server(const std::string& path) const;

 private:
  Process proc_;
  int port_ = 0;
  std::string out_, err_;
};

/// VmRSS of a process in KiB (nullopt if it cannot be read).
std::optional<long> rss_kib(pid_t pid);

/// A TCP connection to 127.0.0.1:port (throws on failure); closed by the destructor.
class RawConnection {
 public:
  explicit RawConnection(int port);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  /// Writes all of `bytes`; false if the peer closed/reset the connection.
  bool send(const std::string& bytes);
  /// Reads until the peer closes or `timeout` passes; what arrived, and whether it closed.
  struct Drained {
    std::string bytes;
    bool closed = false;
  };
  Drained drain(std::chrono::milliseconds timeout);

 private:
  int fd_ = -1;
};

/// husky_ur5e renamed to `name`, with `version` in the description and in one velocity bound so
/// that two versions differ in data, not only in text.
model::RobotModel variant(const std::string& name, int version);

/// Names of the files in a directory (not recursive; empty if it cannot be listed).
std::vector<std::string> list_dir(const std::string& dir);

/// True for a leftover temporary file of the model repository (".<name>.json.tmp.XXXXXX").
bool is_repository_temp_file(const std::string& file_name);

/// Polls `pred` every 10 ms until it holds (true) or `timeout` has passed (false).
template <typename Pred, typename Rep, typename Period>
bool eventually(Pred pred, std::chrono::duration<Rep, Period> timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= give_up) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace slithers::fault
