// slithers-server: flags/env -> Server; SIGTERM/SIGINT -> graceful shutdown, exit 0; a fatal
// signal -> its name and a backtrace on stderr, then death by that signal.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>

#include "slithers/server/config.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/server.hpp"

int main(int argc, char** argv) {
  slithers::server::install_crash_handler();
  const auto parsed = slithers::server::parse_config(argc, argv);
  if (parsed.exit) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  // SIGTERM and SIGINT are blocked before gRPC starts its threads, which inherit the mask, and
  // this thread takes them with sigwait: no handler, nothing to make async-signal-safe. (A
  // handler writing a self-pipe ran on whichever thread the kernel picked; under ThreadSanitizer,
  // which runs a handler only when its thread next leaves an intercepted call, the signal stayed
  // unhandled: the SA_RESTART read of the pipe never returned and SIGTERM did not stop the server.)
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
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

  int sig = 0;
  sigwait(&stop_signals, &sig);
  spdlog::info("received {}, shutting down (grace {} s)", sig == SIGTERM ? "SIGTERM" : "SIGINT",
               parsed.config.grace_seconds);
  (*server)->shutdown();
  return 0;
}
