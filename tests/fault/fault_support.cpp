#include "fault_support.hpp"
#include "subprocess.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace slithers::fault {
namespace {

using Clock = std::chrono::steady_clock;

using slithers::testing::subprocess::decode_status;
using slithers::testing::subprocess::slurp;
using slithers::testing::subprocess::spawn;

}  // namespace

ScratchDir::ScratchDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "slithers-fault-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

RunResult run(const std::vector<std::string>& argv, std::chrono::seconds timeout) {
  ScratchDir dir;
  auto p = Process::start(argv, dir.file("out"), dir.file("out"));
  const auto give_up = Clock::now() + timeout;
  while (!p.exited() && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  RunResult r;
  r.exit_code = p.running() ? p.stop(SIGKILL) : p.exit_code();
  r.output = slurp(dir.file("out"));
  return r;
}

Process::~Process() {
  if (pid_ > 0) stop(SIGKILL);
}

Process::Process(Process&& o) noexcept : pid_(o.pid_), exit_code_(o.exit_code_) { o.pid_ = -1; }

Process& Process::operator=(Process&& o) noexcept {
  if (this != &o) {
    if (pid_ > 0) stop(SIGKILL);
    pid_ = o.pid_;
    exit_code_ = o.exit_code_;
    o.pid_ = -1;
  }
  return *this;
}

Process Process::start(const std::vector<std::string>& argv, const std::string& out_file, const std::string& err_file) {
  Process p;
  p.pid_ = spawn(argv, out_file, err_file);
  return p;
}

bool Process::exited() {
  if (pid_ <= 0) return true;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exit_code_ = decode_status(status);
    pid_ = -1;
    return true;
  }
  return false;
}

int Process::stop(int sig, std::chrono::seconds timeout) {
  if (pid_ <= 0) return exit_code_;
  if (sig != 0) ::kill(pid_, sig);
  const auto give_up = Clock::now() + timeout;
  while (!exited()) {
    if (Clock::now() >= give_up) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      exit_code_ = decode_status(status);
      pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_code_;
}

Server Server::start(const std::string& log_dir, const std::vector<std::string>& flags,
                     const std::vector<std::string>& wrapper, const std::string& binary) {
  static int counter = 0;
  Server s;
  const std::string stem = log_dir + "/server" + std::to_string(counter++);
  s.out_ = stem + ".out";
  s.err_ = stem + ".err";
  std::vector<std::string> argv = wrapper;
  argv.push_back(binary);
  for (const char* a : {"--listen", "127.0.0.1:0", "--grace-seconds", "1", "--replica-id", "fault"}) {
    argv.emplace_back(a);
  }
  // Quiet unless the test chose a level (a flag may be given once).
  if (std::find(flags.begin(), flags.end(), "--log-level") == flags.end()) {
    argv.emplace_back("--log-level");
    argv.emplace_back("warn");
  }
  argv.insert(argv.end(), flags.begin(), flags.end());
  s.proc_ = Process::start(argv, s.out_, s.err_);
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < give_up) {
    const std::string text = slurp(s.out_);
    const auto at = text.find("listening on port ");
    if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
      s.port_ = std::atoi(text.c_str() + at + std::strlen("listening on port "));
      return s;
    }
    if (s.proc_.exited()) {
      throw std::runtime_error("slithers-server exited at start (code " + std::to_string(s.proc_.exit_code()) +
                               "): " + slurp(s.err_) + slurp(s.out_));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("slithers-server did not report its port within 60 s: " + slurp(s.err_));
}

std::string Server::log() const { return slurp(out_) + slurp(err_); }

std::string Server::seen_by_server(const std::string& path) const {
  return "/proc/" + std::to_string(proc_.pid()) + "/root" + path;
}

std::optional<long> rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      long kb = 0;
      if (std::istringstream(line.substr(6)) >> kb) return kb;
    }
  }
  return std::nullopt;
}

RawConnection::RawConnection(int port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("connect to 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
}

RawConnection::~RawConnection() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawConnection::send(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

RawConnection::Drained RawConnection::drain(std::chrono::milliseconds timeout) {
  Drained d;
  const auto give_up = Clock::now() + timeout;
  char buf[4096];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(give_up - Clock::now()).count();
    if (left <= 0) return d;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return d;
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      d.closed = true;
      return d;
    }
    d.bytes.append(buf, static_cast<std::size_t>(n));
  }
}

model::RobotModel variant(const std::string& name, int version) {
  model::RobotModel m = model::husky_ur5e();
  m.name = name;
  m.description = "fault-test variant " + std::to_string(version) + " of " + name;
  // Upper bound of base_v: 2 + (version mod 1024) / 1024 m/s (exact in binary, distinct per version).
  m.variables[1].velocity = {-5.0, 2.0 + static_cast<double>(version % 1024) / 1024.0};
  return m;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> out;
  DIR* dp = ::opendir(dir.c_str());
  if (dp == nullptr) return out;
  while (const dirent* e = ::readdir(dp)) {
    const std::string f = e->d_name;
    if (f != "." && f != "..") out.push_back(f);
  }
  ::closedir(dp);
  return out;
}

bool is_repository_temp_file(const std::string& f) {
  return !f.empty() && f.front() == '.' && f.find(".tmp.") != std::string::npos &&
         !(f.size() >= 5 && f.compare(f.size() - 5, 5, ".json") == 0);
}

}  // namespace slithers::fault
