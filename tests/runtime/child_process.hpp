#pragma once
// lz-pipeline as a child process of a test: its stdout and stderr on pipes the test holds, an
// environment of its own, and the lines it writes with their arrival times.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lz/core/time.hpp"
#include "pipeline/test_support.hpp"

namespace lz::test {

/// lz-pipeline as a child: stdout and stderr on pipes the test holds (stdout closed when
/// close_stdout), the child's own process.
struct Child {
  pid_t pid = -1;
  int out = -1, err = -1;
  std::string err_text;
  Child(const std::vector<std::string>& args, bool close_stdout = false,
        const std::vector<std::pair<std::string, std::string>>& env = {}) {
    int o[2], e[2];
    if (::pipe2(o, O_CLOEXEC) != 0 || ::pipe2(e, O_CLOEXEC) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      if (close_stdout) {
        ::close(1);
      } else {
        ::dup2(o[1], 1);
      }
      ::dup2(e[1], 2);
      ::closefrom(3);  // nothing of the test's own (ctest's log, its pipes) reaches the child
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      std::vector<std::string> all = {binary("lz-pipeline")};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(o[1]);
    ::close(e[1]);
    out = o[0];
    err = e[0];
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (out >= 0) ::close(out);
    if (err >= 0) ::close(err);
  }
  /// Drains stderr (non-blocking) into err_text.
  void pumpErr() {
    char buf[65536];
    for (;;) {
      pollfd p{err, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) return;
      const ssize_t n = ::read(err, buf, sizeof buf);
      if (n <= 0) return;
      err_text.append(buf, static_cast<size_t>(n));
    }
  }
  /// Waits for the exit (stderr drained meanwhile); the exit code, or -signal.
  int wait(int timeout_s = 120) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      pumpErr();
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        pumpErr();
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1000;
  }
};

/// Reads whole lines from fd as they come, each with its arrival time (steady clock).
struct LineReader {
  explicit LineReader(int f) : fd(f) {}
  int fd;
  std::string buf;
  std::vector<std::pair<std::string, int64_t>> lines;
  /// Reads for up to ms; false at EOF.
  bool pump(int ms) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return true;
    char tmp[65536];
    const ssize_t n = ::read(fd, tmp, sizeof tmp);
    const int64_t now = lz::steadyNowNs();
    if (n <= 0) return false;
    buf.append(tmp, static_cast<size_t>(n));
    for (size_t nl; (nl = buf.find('\n')) != std::string::npos;) {
      lines.emplace_back(buf.substr(0, nl), now);
      buf.erase(0, nl + 1);
    }
    return true;
  }
};

}  // namespace lz::test
