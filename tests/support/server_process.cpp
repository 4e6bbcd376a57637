#include "support/server_process.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

namespace unfold::testing_support {
namespace {

std::vector<std::string> with_defaults(const std::string& data_dir, std::vector<std::string> extra) {
  std::vector<std::string> args = {"--host", "127.0.0.1", "--port", "0", "--data-dir", data_dir};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

}  // namespace

ServerProcess::ServerProcess(const std::string& binary, std::vector<std::string> args, bool ignore_sigint) {
  int fds[2];
  if (pipe(fds) != 0) return;
  pid_ = fork();
  if (pid_ == 0) {
    if (ignore_sigint) std::signal(SIGINT, SIG_IGN);
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::string program = binary;
    std::vector<char*> argv = {program.data()};
    for (auto& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  out_ = fdopen(fds[0], "r");
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0 && exit_code_ < 0) stop();
  if (out_) fclose(out_);
}

std::string ServerProcess::read_line() {
  if (!out_) return "";
  char buffer[512];
  if (!fgets(buffer, sizeof buffer, out_)) return "";
  std::string line = buffer;
  if (!line.empty() && line.back() == '\n') line.pop_back();
  return line;
}

std::string ServerProcess::read_all() {
  std::string text;
  char buffer[512];
  while (out_) {
    const std::size_t n = fread(buffer, 1, sizeof buffer, out_);
    if (n == 0) break;
    text.append(buffer, n);
  }
  return text;
}

int ServerProcess::wait_for_port() {
  const std::string line = read_line();
  const std::string prefix = "listening on http://127.0.0.1:";
  if (line.rfind(prefix, 0) != 0) return -1;
  return std::stoi(line.substr(prefix.size()));
}

int ServerProcess::stop(int signal) {
  if (pid_ <= 0) return -1;
  kill(pid_, signal);
  return wait();
}

int ServerProcess::wait() {
  if (pid_ <= 0) return -1;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  pid_t done = 0;
  while ((done = waitpid(pid_, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (done == 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    exit_code_ = -1;
    return -1;
  }
  if (done != pid_) return -1;
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return exit_code_;
}

LocalServer::LocalServer(const std::string& binary, const std::string& data_dir, std::vector<std::string> extra)
    : process_(binary, with_defaults(data_dir, std::move(extra))), port_(process_.wait_for_port()) {}

}  // namespace unfold::testing_support
