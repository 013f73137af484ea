#pragma once
// Real GigE Vision cameras for tests: Aravis's fake camera, as a process of its own
// (arv-fake-gv-camera-0.8) or in-process (ArvGvFakeCamera), on loopback. Two cameras need two
// addresses: the test moves itself into a private network namespace (root) with 127.0.0.2 on lo.
#include <arv.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace lz::test {

/// Moves the calling thread (and every thread and process it starts from now on) into a fresh
/// network namespace with lo up and 127.0.0.1 + 127.0.0.2. Returns "" or why it could not.
inline std::string enterPrivateNetwork() {
  if (::geteuid() != 0) return "needs root for unshare(CLONE_NEWNET) (two fake cameras need two loopback addresses)";
  if (::unshare(CLONE_NEWNET) != 0) return std::string("unshare(CLONE_NEWNET) failed: ") + std::strerror(errno);
  const int rc = std::system("ip link set lo up && ip addr add 127.0.0.2/8 dev lo");
  if (rc != 0) return "could not configure lo in the private namespace (ip link/addr failed)";
  return "";
}

inline bool haveFakeCameraBinary() { return ::access("/usr/bin/arv-fake-gv-camera-0.8", X_OK) == 0; }

/// arv-fake-gv-camera-0.8 -i <address> -s <serial>, killed by the destructor.
class FakeCameraProcess {
 public:
  FakeCameraProcess(std::string address, std::string serial) : address_(std::move(address)), serial_(std::move(serial)) {}
  ~FakeCameraProcess() { kill(); }
  std::string id() const { return "Aravis-Fake-" + serial_; }

  bool start() {
    if (pid_ > 0) return true;
    std::vector<std::string> args{"arv-fake-gv-camera-0.8", "-i", address_, "-s", serial_};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) {
      pid_ = -1;
      return false;
    }
    if (pid_ == 0) {
      // The camera dies with the test even when the test cannot run its destructor (a crash, a
      // sanitizer abort, a ctest timeout): no fake camera is left running for the next test.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      // A real camera does not share the host's cores: raise the fake one above the graph (as root),
      // so that a loaded machine delays the pipeline, not the camera's frames.
      ::setpriority(PRIO_PROCESS, 0, -10);
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) {
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
      }
      ::execv("/usr/bin/arv-fake-gv-camera-0.8", argv.data());
      ::_exit(127);
    }
    return true;
  }
  /// Waits until the camera answers GVCP (an open succeeds), at most timeout_s.
  bool waitReady(double timeout_s = 5) const {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // let it bind its GVCP port
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      GError* err = nullptr;
      ArvCamera* cam = arv_camera_new(address_.c_str(), &err);
      g_clear_error(&err);
      if (cam) {
        g_object_unref(cam);
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  /// SIGKILL: the camera vanishes mid-stream, as a cable pull or power loss would look.
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  bool running() const { return pid_ > 0; }

 private:
  std::string address_, serial_;
  pid_t pid_ = -1;
};

}  // namespace lz::test
