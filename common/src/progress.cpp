#include "voidwave/common/progress.hpp"

#include <unistd.h>

#include <iostream>

#include "voidwave/common/format.hpp"

namespace voidwave {

ProgressLine::ProgressLine(std::ostream& err)
    : err_(err),
      tty_(&err == &std::cerr && ::isatty(2)),
      start_(std::chrono::steady_clock::now()) {}

void ProgressLine::start() {
  start_ = std::chrono::steady_clock::now();
  last_percent_ = -1;
  last_decile_ = 0;
}

void ProgressLine::report(double time, double end_time, double fraction) {
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = fraction > 0 ? wall * (1.0 - fraction) / fraction : 0.0;
  const std::string where = "  t = " + fmt(time, 4) + " / " + fmt(end_time, 4) + " s (";
  if (tty_) {
    const int percent = static_cast<int>(100 * fraction + 1e-9);  // one update per percent
    if (percent == last_percent_) return;
    last_percent_ = percent;
    err_ << "\r" << where << percent << " %), ETA " << fmt(eta, 2) << " s   " << std::flush;
  } else if (static_cast<int>(10 * fraction + 1e-9) > last_decile_) {
    last_decile_ = static_cast<int>(10 * fraction + 1e-9);
    err_ << where << 10 * last_decile_ << " %), ETA " << fmt(eta, 2) << " s\n";
  }
}

void ProgressLine::end_line() {
  if (tty_) err_ << "\n";
}

}  // namespace voidwave
