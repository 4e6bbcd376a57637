//! unfold-server: the HTTP service. Flags and UNFOLD_<FLAG> variables in config.h (--help); SIGINT/SIGTERM
//! stop it gracefully (exit 0): the listener first, then running jobs get --shutdown-grace-s to finish.

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <iostream>
#include <string_view>
#include <thread>
#include <vector>

#include "common/heap_tuning.h"
#include "config.h"
#include "pipeline/pipeline.h"
#include "server.h"

int main(int argc, char** argv) {
  // Reuse freed memory, but give back what lies free beyond 512 MiB after a big job (common/heap_tuning.h).
  unfold::keep_freed_memory_for_reuse(std::size_t{512} << 20);
  using namespace unfold::server;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  auto command_line = parse_command_line(args, process_environment());
  if (!command_line) {
    std::cerr << "unfold-server: " << command_line.error().message << "\n";
    return 2;
  }
  if (command_line->help) {
    std::cout << usage();
    return 0;
  }
  const ServerConfig& config = command_line->config;

  // Block the stop signals in every thread; the main thread waits for them with sigwait (no handler, no
  // global state). A shell starts background commands with SIGINT ignored, and POSIX leaves it unspecified
  // whether sigwait sees an ignored signal: restore the default disposition first.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  // hiredis writes to its socket with write(): a Redis that went away must be an EPIPE error (the client
  // reconnects), not the death of the process.
  std::signal(SIGPIPE, SIG_IGN);
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto server = Server::create(config, unfold::run_job);
  if (!server) {
    std::cerr << "unfold-server: " << server.error().message << "\n";
    return 1;
  }
  auto port = (*server)->bind();
  if (!port) {
    std::cerr << "unfold-server: " << port.error().message << "\n";
    return 1;
  }
  std::cout << "listening on " << ((*server)->tls() ? "https" : "http") << "://" << config.host << ":"
            << *port << std::endl;

  std::atomic<bool> listener_done{false};
  std::atomic<bool> listener_failed{false};
  std::thread listener([&] {
    if (!(*server)->run()) {
      std::cerr << "unfold-server: the listener stopped unexpectedly\n";
      listener_failed = true;
    }
    listener_done = true;
    kill(getpid(), SIGTERM);  // wake the main thread if the listener ended on its own
  });
  int received = 0;
  sigwait(&stop_signals, &received);
  (*server)->begin_shutdown();
  // stop() only takes effect once the listener runs; a signal right after startup must not be lost.
  while (!listener_done) {
    (*server)->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  listener.join();
  (*server)->shutdown();
  return listener_failed ? 1 : 0;
}
