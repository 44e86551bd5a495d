// An X display for offscreen rendering. Debian's VTK 9.1 renders through GLX, so even offscreen
// windows need an X server: without one (DISPLAY unset, or pointing at a local display whose
// socket does not exist) we start our own Xvfb on a free display number (Xvfb -displayfd,
// -noreset), check that it accepts a connection, and set DISPLAY for this process. The server
// never outlives us (PR_SET_PDEATHSIG). Needs the Debian package `xvfb`.
#pragma once
#include <memory>
#include <string>

namespace pellet::viz {

class VirtualDisplay {
 public:
  VirtualDisplay(int pid, std::string display) : pid_(pid), display_(std::move(display)) {}
  ~VirtualDisplay();  // stops the Xvfb we started, unless detached
  // Leave the server running until this process exits (it gets SIGTERM then, PR_SET_PDEATHSIG,
  // also when we crash). Use this when X clients (VTK) may still hold the display at exit.
  void detach() { pid_ = -1; }
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;
  const std::string& display() const { return display_; }

 private:
  int pid_;
  std::string display_;
};

// True when an Xvfb executable is on PATH.
bool xvfb_available();

// True when DISPLAY is set and (for a local ":N" display) its socket exists.
bool display_usable();

// Returns nullptr when display_usable(); otherwise starts Xvfb and returns its handle (keep it
// alive while rendering). Throws std::runtime_error naming the package to install when Xvfb is
// missing, or with Xvfb's failure when it does not start within `timeout_s`.
std::unique_ptr<VirtualDisplay> ensure_display(double timeout_s = 20);

}  // namespace pellet::viz
