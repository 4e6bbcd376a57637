#pragma once
//! unfold-server as a child process for integration tests: its stdout is a pipe that yields the
//! "listening on http://HOST:PORT" line; stop() sends a signal and returns the exit code.

#include <sys/types.h>

#include <cstdio>
#include <string>
#include <vector>

namespace unfold::testing_support {

class ServerProcess {
 public:
  //! Starts `binary args...`. `ignore_sigint`: with SIGINT ignored, as a shell starts background commands.
  ServerProcess(const std::string& binary, std::vector<std::string> args, bool ignore_sigint = false);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  //! One line of stdout without the newline, or "" at end of file.
  std::string read_line();
  //! Everything on stdout until the process closes it.
  std::string read_all();
  //! Reads the "listening on http://HOST:PORT" line; the port, or -1.
  int wait_for_port();
  //! Sends `signal` (SIGTERM by default), then the exit code (see wait()).
  int stop(int signal = 15);
  //! Waits up to 20 s for the exit; the exit code, 128 + signal when killed by one, or -1 when it had to be
  //! killed.
  int wait();

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  int exit_code_ = -1;
};

//! The usual way to start one: `--host 127.0.0.1 --port 0 --data-dir DIR extra...`; port() once listening.
class LocalServer {
 public:
  LocalServer(const std::string& binary, const std::string& data_dir, std::vector<std::string> extra = {});
  bool started() const { return port_ > 0; }
  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  ServerProcess& process() { return process_; }

 private:
  ServerProcess process_;
  int port_ = -1;
};

}  // namespace unfold::testing_support
