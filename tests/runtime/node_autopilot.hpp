#pragma once
// The tests' MAVLink autopilot: tests/mavlink/node/autopilot.js (node-mavlink, a third-party
// MAVLink v2 implementation) as a child process on loopback, and whether it can run here.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace lz::test {

inline const std::string kNodeDir = std::string(LZ_SOURCE_DIR) + "/tests/mavlink/node";

/// Why the peer cannot run here ("" = it can).
inline std::string peerMissing() {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "node is not installed: run scripts/install-deps.sh";
  if (::access((kNodeDir + "/node_modules/node-mavlink/package.json").c_str(), R_OK) != 0) {
    return "node-mavlink is not installed in " + kNodeDir + ": run scripts/install-deps.sh";
  }
  return "";
}

/// node autopilot.js ..., killed (SIGTERM, then its report is read) by stop() or the destructor.
class NodeAutopilot {
 public:
  NodeAutopilot(const std::vector<std::string>& args, const std::string& report) : report_(report) {
    int out[2];
    if (::pipe(out) != 0) return;
    std::vector<std::string> a{"node", kNodeDir + "/autopilot.js", "--report", report};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives the test
      if (::getppid() != parent) ::_exit(127);
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::execvp("node", argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    // "port N" on its stdout once it is bound.
    std::string line;
    char c;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    ::fcntl(out[0], F_SETFL, O_NONBLOCK);
    while (std::chrono::steady_clock::now() < end && line.find('\n') == std::string::npos) {
      const ssize_t n = ::read(out[0], &c, 1);
      if (n == 1) {
        line.push_back(c);
      } else if (n == 0) {
        break;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    ::close(out[0]);
    if (line.rfind("port ", 0) == 0) port_ = std::stoi(line.substr(5));
  }
  ~NodeAutopilot() { stop(); }
  int port() const { return port_; }
  /// The report it writes every 100 ms, once pred(report) holds (at most timeout_s): so that the
  /// last datagrams are read before it is stopped.
  template <class P>
  void waitForReport(P pred, double timeout_s = 3) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      std::ifstream in(report_);
      try {
        if (in && pred(nlohmann::json::parse(in))) return;
      } catch (const std::exception&) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  /// SIGTERM (it writes its report), then the report.
  nlohmann::json stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      pid_ = -1;
    }
    std::ifstream in(report_);
    if (!in) return nlohmann::json::object();
    try {
      return nlohmann::json::parse(in);
    } catch (const std::exception&) {
      return nlohmann::json::object();
    }
  }

 private:
  std::string report_;
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace lz::test
