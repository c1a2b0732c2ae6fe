#pragma once
// The progress line of a long run on stderr: "  t = 2.5 / 10 s (25 %), ETA 7.1 s". On a
// terminal it is rewritten in place once per percent; in a log it is one line per tenth.
// The ETA extrapolates the wall time since start() (or construction) linearly in the fraction.
#include <chrono>
#include <iosfwd>
#include <string>

namespace voidwave {

class ProgressLine {
 public:
  // A terminal when err is std::cerr and stderr is a tty.
  explicit ProgressLine(std::ostream& err);
  bool tty() const { return tty_; }
  // Restarts the clock and the counters (a new phase).
  void start();
  // The simulated time t of end [s], fraction = t / end done.
  void report(double time, double end_time, double fraction);
  // Ends a terminal line with a newline (nothing in a log).
  void end_line();

 private:
  std::ostream& err_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  int last_percent_ = -1;
  int last_decile_ = 0;
};

}  // namespace voidwave
