#include "process.hpp"
#include "subprocess.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace slithers::testing {

namespace {

using slithers::testing::subprocess::decode_status;
using slithers::testing::subprocess::slurp;
using slithers::testing::subprocess::spawn;

}  // namespace

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "slithers-client-test-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

ProcessResult run_process(const std::vector<std::string>& argv) {
  TempDir dir;
  const std::string out = dir.file("stdout"), err = dir.file("stderr");
  const pid_t pid = spawn(argv, out, err);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return ProcessResult{decode_status(status), slurp(out), slurp(err)};
}

ProcessResult run_cli(const std::vector<std::string>& args) {
  std::vector<std::string> argv{SLITHERS_CLI_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv);
}

Child::~Child() {
  if (pid_ > 0) wait(SIGKILL);
}

Child::Child(Child&& o) noexcept : pid_(o.pid_), out_(std::move(o.out_)), err_(std::move(o.err_)) { o.pid_ = -1; }

Child Child::start(const std::vector<std::string>& argv, const std::string& dir) {
  static int counter = 0;
  Child c;
  const std::string stem = dir + "/child" + std::to_string(counter++);
  c.out_ = stem + ".out";
  c.err_ = stem + ".err";
  c.pid_ = spawn(argv, c.out_, c.err_);
  return c;
}

std::string Child::out() const { return slurp(out_); }
std::string Child::err() const { return slurp(err_); }

int Child::wait(int sig) {
  if (pid_ <= 0) return -1;
  if (sig != 0) ::kill(pid_, sig);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return decode_status(status);
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) stop(SIGKILL);
}

ServerProcess::ServerProcess(ServerProcess&& o) noexcept
    : pid_(o.pid_), port_(o.port_), replica_(std::move(o.replica_)), log_file_(std::move(o.log_file_)) {
  o.pid_ = -1;
}

ServerProcess& ServerProcess::operator=(ServerProcess&& o) noexcept {
  if (this != &o) {
    if (pid_ > 0) stop(SIGKILL);
    pid_ = o.pid_;
    port_ = o.port_;
    replica_ = std::move(o.replica_);
    log_file_ = std::move(o.log_file_);
    o.pid_ = -1;
  }
  return *this;
}

ServerProcess ServerProcess::start(const std::string& replica_id, const std::string& log_dir,
                                   const std::vector<std::string>& extra_flags) {
  ServerProcess p;
  p.replica_ = replica_id;
  p.log_file_ = log_dir + "/" + replica_id + ".log";
  std::vector<std::string> argv{SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--replica-id", replica_id,
                                "--log-level", "warn", "--grace-seconds", "1"};
  argv.insert(argv.end(), extra_flags.begin(), extra_flags.end());
  p.pid_ = spawn(argv, p.log_file_, p.log_file_ + ".err");
  // Wait for "listening on port N" (the server prints it once bound).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < give_up) {
    const std::string text = slurp(p.log_file_);
    const auto at = text.find("listening on port ");
    if (at != std::string::npos) {
      const auto eol = text.find('\n', at);
      if (eol != std::string::npos) {
        p.port_ = std::atoi(text.c_str() + at + std::strlen("listening on port "));
        return p;
      }
    }
    int status = 0;
    if (::waitpid(p.pid_, &status, WNOHANG) == p.pid_) {
      p.pid_ = -1;
      throw std::runtime_error("slithers-server exited at start: " + slurp(p.log_file_ + ".err"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("slithers-server did not report its port within 60 s");
}

int ServerProcess::stop(int sig) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, sig);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return decode_status(status);
}

std::string ServerProcess::log() const { return slurp(log_file_) + slurp(log_file_ + ".err"); }

}  // namespace slithers::testing
