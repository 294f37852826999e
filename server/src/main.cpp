// slithers-server: flags/env -> Server; SIGTERM/SIGINT -> graceful shutdown, exit 0; a fatal
// signal -> its name and a backtrace on stderr, then death by that signal.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>

#include "slithers/server/config.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/server.hpp"

namespace {

// Self-pipe: the handler may run on any thread (gRPC starts threads before main), and writing a
// byte is async-signal-safe; main blocks on the read end.
int g_signal_pipe[2] = {-1, -1};

extern "C" void on_stop_signal(int sig) {
  const unsigned char b = static_cast<unsigned char>(sig);
  const int saved = errno;
  (void)!::write(g_signal_pipe[1], &b, 1);
  errno = saved;
}

}  // namespace

int main(int argc, char** argv) {
  slithers::server::install_crash_handler();
  const auto parsed = slithers::server::parse_config(argc, argv);
  if (parsed.exit) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  if (::pipe(g_signal_pipe) != 0) {
    std::perror("pipe");
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  if (auto s = slithers::server::configure_logging(parsed.config.log_format); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return 2;
  }
  auto server = slithers::server::Server::start(parsed.config);
  if (!server) {
    spdlog::critical("cannot start: {}", server.error().message);
    return 1;
  }
  // The bound port on stdout too, for scripts that start the server on port 0.
  std::printf("listening on port %d\n", (*server)->port());
  std::fflush(stdout);

  unsigned char sig = 0;
  while (::read(g_signal_pipe[0], &sig, 1) < 0 && errno == EINTR) {
  }
  spdlog::info("received {}, shutting down (grace {} s)", sig == SIGTERM ? "SIGTERM" : "SIGINT",
               parsed.config.grace_seconds);
  (*server)->shutdown();
  return 0;
}
