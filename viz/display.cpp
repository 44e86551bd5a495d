#include "viz/display.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

namespace pellet::viz {
namespace {

// Stops the X server we started and reaps it.
void stop(pid_t pid) {
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
}

// The socket of local display ":number".
std::string socket_path(const std::string& number) { return "/tmp/.X11-unix/X" + number; }

}  // namespace

VirtualDisplay::~VirtualDisplay() {
  if (pid_ > 0) stop(pid_);
}

bool xvfb_available() { return std::system("command -v Xvfb >/dev/null 2>&1") == 0; }

bool display_usable() {
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d) return false;
  const std::string s(d);
  if (s[0] != ':') return true;  // remote / forwarded display: trust it
  const std::string number =
      s.substr(1, s.find('.') == std::string::npos ? std::string::npos : s.find('.') - 1);
  struct stat st;
  return stat(socket_path(number).c_str(), &st) == 0;
}

namespace {

// True once the X server `pid` on display `number` accepts a connection on its socket, within
// timeout_s; false if it exits or does not accept by then.
bool accepts_connections(pid_t pid, const std::string& number, double timeout_s) {
  const std::string path = socket_path(number);
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;  // it exited
    const int s = socket(AF_UNIX, SOCK_STREAM, 0);
    if (s >= 0) {
      sockaddr_un a{};
      a.sun_family = AF_UNIX;
      path.copy(a.sun_path, sizeof(a.sun_path) - 1);
      const bool ok = connect(s, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0;
      close(s);
      if (ok) return true;
    }
    usleep(20000);
  }
  return false;
}

// Starts Xvfb on a display it picks (-displayfd); returns its pid and display number, or throws.
std::pair<pid_t, std::string> start_xvfb(double timeout_s) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("cannot start Xvfb: pipe() failed");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start Xvfb: fork() failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the process that wanted the display
    if (getppid() != parent) _exit(0);
    close(fds[0]);
    const int devnull = open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      dup2(devnull, 0);
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    const std::string fd = std::to_string(fds[1]);
    // -noreset: an X server resets when its last client disconnects, and a client that
    // connects during the reset is refused; VTK (and our own check below) may connect twice.
    execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "2560x2048x24", "-nolisten",
           "tcp", "-noreset", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string number;
  const auto t0 = std::chrono::steady_clock::now();
  while (true) {
    const double left =
        timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (left <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left * 1000)) <= 0) break;
    char c;
    const ssize_t n = read(fds[0], &c, 1);
    if (n <= 0 || c == '\n') break;
    number += c;
  }
  close(fds[0]);
  if (number.empty()) {
    stop(pid);
    throw std::runtime_error("Xvfb did not start (no display number reported within " +
                             std::to_string(static_cast<int>(timeout_s)) + " s)");
  }
  return {pid, number};
}

}  // namespace

std::unique_ptr<VirtualDisplay> ensure_display(double timeout_s) {
  if (display_usable()) return nullptr;
  if (!xvfb_available())
    throw std::runtime_error(
        "no X display for rendering: DISPLAY is unset and Xvfb is not installed "
        "(Debian: apt-get install xvfb xauth), or run under an X server");
  // A server that reported its display may still die or lose its socket: check that it
  // accepts a connection, and start another if not.
  std::string last;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const auto [pid, number] = start_xvfb(timeout_s);
    if (accepts_connections(pid, number, 5.0)) {
      const std::string display = ":" + number;
      setenv("DISPLAY", display.c_str(), 1);
      return std::make_unique<VirtualDisplay>(pid, display);
    }
    stop(pid);
    last = number;
  }
  throw std::runtime_error("Xvfb started three times (last on display :" + last +
                           ") but accepted no connection");
}

}  // namespace pellet::viz
