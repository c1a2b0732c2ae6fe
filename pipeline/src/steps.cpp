#include "voidwave/pipeline/steps.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <list>
#include <sstream>
#include <streambuf>
#include <thread>

#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"

namespace voidwave::pipeline {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string& executable() {
  static std::string path;
  return path;
}

std::string last_line_with(const std::string& text, const std::string& what) {
  std::istringstream s(text);
  std::string line, last;
  while (std::getline(s, line))
    if (line.find(what) != std::string::npos) last = line;
  return last;
}

// A step's stderr: written to its step.log as it comes; every complete line (ended by \n,
// or by \r as a progress line drawn for a terminal is) is also handed to `line`, from which
// the console shows the step's own progress.
class LogTee final : public std::streambuf {
 public:
  LogTee(std::streambuf& file, std::function<void(const std::string&)> line)
      : file_(file), line_(std::move(line)) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    if (traits_type::eq_int_type(file_.sputc(ch), traits_type::eof())) return traits_type::eof();
    if (ch == '\n' || ch == '\r') {
      if (!pending_.empty()) line_(pending_);
      pending_.clear();
    } else {
      pending_ += ch;
    }
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    for (std::streamsize i = 0; i < n; ++i)
      if (traits_type::eq_int_type(overflow(traits_type::to_int_type(s[i])), traits_type::eof()))
        return i;
    return n;
  }
  int sync() override { return file_.pubsync(); }

 private:
  std::streambuf& file_;
  std::function<void(const std::string&)> line_;
  std::string pending_;
};

// The progress lines of a step's own log that the console shows: the DEM's settling,
// fluidizing and simulated time ("  t = 4.7 / 15.5 s (10 %), ETA ..."), twofluid's simulated
// time, the fits' Ceres iterations ("  iteration 3, cost ...").
bool is_progress_line(const std::string& line) {
  for (const char* p : {"  t = ", "  settling:", "  fluidizing:", "  iteration "})
    if (line.rfind(p, 0) == 0) return true;
  return false;
}

// The fraction of a step done, from a simulated-time progress line's "(NN %)"; NaN if none.
double progress_fraction(const std::string& line) {
  if (line.rfind("  t = ", 0) != 0) return std::nan("");
  const std::size_t close = line.find(" %)");
  const std::size_t open = line.rfind('(', close);
  if (close == std::string::npos || open == std::string::npos) return std::nan("");
  try {
    return std::stod(line.substr(open + 1, close - open - 1)) / 100.0;
  } catch (const std::exception&) {
    return std::nan("");
  }
}

std::string seconds_text(double s) { return std::to_string(std::lround(s)) + " s"; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// DIR/step.lock, held (flock, exclusive) while DIR is written: by this process, and by a
// child step that inherits the descriptor, until it exits. Waits, saying so, for a process
// still holding it (a child of a killed pipeline writing its checkpoint).
class DirLock {
 public:
  DirLock(const fs::path& dir, std::ostream& err, const std::string& prefix) {
    fs::create_directories(dir);
    fd_ = ::open((dir / "step.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error((dir / "step.lock").string() +
                               ": cannot open: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    err << prefix << "waiting for another process still writing " << dir.string()
        << " (step.lock)\n"
        << std::flush;
    while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  DirLock(DirLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  DirLock& operator=(DirLock&&) = delete;
  DirLock(const DirLock&) = delete;
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// `EXE ARGS` as a child process: stdin /dev/null, stdout to OUT (truncated), stderr
// appended to LOG; it gets SIGTERM if this process dies. LOCK_FD is inherited (it holds
// the directory's lock until the child exits); the other steps' locks are close-on-exec.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& out,
            const fs::path& log, int lock_fd) {
  std::vector<std::string> words{exe};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int in_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (in_fd < 0 || out_fd < 0 || log_fd < 0) {
    for (int fd : {in_fd, out_fd, log_fd})
      if (fd >= 0) ::close(fd);
    throw std::runtime_error(out.parent_path().string() +
                             ": cannot open the step's output files: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(kExitInterrupted);
    ::dup2(in_fd, 0), ::dup2(out_fd, 1), ::dup2(log_fd, 2);
    ::fcntl(lock_fd, F_SETFD, 0);  // this step's lock only (the others are close-on-exec)
    ::execv(exe.c_str(), argv.data());
    static const char message[] = "error: the pipeline could not execute voidwave for this step\n";
    [[maybe_unused]] const ssize_t n = ::write(2, message, sizeof message - 1);
    ::_exit(127);
  }
  const int error = errno;
  for (int fd : {in_fd, out_fd, log_fd}) ::close(fd);
  if (pid < 0)
    throw std::runtime_error(std::string("cannot start a child process (fork): ") +
                             std::strerror(error));
  return pid;
}

}  // namespace

void set_voidwave_executable(std::string path) { executable() = std::move(path); }
const std::string& voidwave_executable() { return executable(); }

void require_done(const StepOutcome& o, const std::string& label, const fs::path& dir) {
  if (o.code == kExitInterrupted)
    throw PipelineStop{kExitInterrupted, label + " was stopped (its checkpoint is in " +
                                             dir.string() +
                                             "); run the same command again to continue"};
  if (o.code != 0)
    throw PipelineStop{
        o.code, label + " failed: " + o.last_error + " (log " + (dir / "step.log").string() + ")"};
}

Steps::Steps(CommandRunner runner, std::ostream& err, int rank)
    : runner_(std::move(runner)),
      err_(err),
      rank_(rank),
      tty_(rank == 0 && &err == &std::cerr && ::isatty(2) != 0),
      start_(Clock::now()) {}

namespace {
// STEP's marker DIR/step.json, or null when it is missing or unreadable.
json step_marker(const StepSpec& step) {
  std::ifstream in(step.dir / "step.json");
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return nullptr;
  }
}
}  // namespace

bool Steps::done(const StepSpec& step) {
  const json j = step_marker(step);
  return j.is_object() && j.value("key", "") == step.key && j.value("exit", 0) == 0;
}

bool Steps::read_back(const StepSpec& step, bool keep_failure, StepOutcome& o) {
  const fs::path marker = step.dir / "step.json";
  if (!fs::exists(marker)) return false;
  const json j = step_marker(step);  // null if unreadable: run the step again
  if (j.is_object() && j.value("key", "") == step.key &&
      (keep_failure || j.value("exit", 0) == 0)) {
    o.cached = true, o.code = j.value("exit", 0), o.seconds = j.value("seconds", 0.0);
    o.output = j.value("output", json());
    o.last_error = j.value("error", "");
    err_ << prefix() << step.label << (o.code == 0 ? ": done earlier (" : ": failed earlier (")
         << step.dir.string() << ")\n";
    record(step.label, o);
    return true;
  }
  fs::remove(marker);
  return false;
}

void Steps::starting(const StepSpec& step) {
  err_ << prefix() << step.label << ": running (log " << (step.dir / "step.log").string() << ")\n"
       << std::flush;
  active_.push_back({step.label, Clock::now(), std::nan("")});
  if (tty_) draw_bar("starting");
}

// The step's outputs are in DIR (step.log, step.out); its marker is written unless it was
// interrupted (a failure is a result too: the same inputs fail the same way, except for
// the steps run with keep_failure false).
StepOutcome Steps::conclude(const StepSpec& step, int code, double seconds, bool keep_failure) {
  StepOutcome o;
  o.code = code, o.seconds = seconds;
  active_.erase(std::remove_if(active_.begin(), active_.end(),
                               [&](const Active& a) { return a.label == step.label; }),
                active_.end());
  if (tty_) err_ << "\r\x1b[K";
  try {
    o.output = json::parse(read_text(step.dir / "step.out"));
  } catch (const json::exception&) {
    o.output = json();
  }
  if (o.code != 0) {
    o.last_error = last_line_with(read_text(step.dir / "step.log"), "error");
    if (o.last_error.empty())
      o.last_error = o.code > 128 ? "killed by signal " + std::to_string(o.code - 128)
                                  : "exit code " + std::to_string(o.code);
  }
  if (o.code != kExitInterrupted && (keep_failure || o.code == 0)) {
    const json m{{"key", step.key},    {"command", step.args}, {"seconds", o.seconds},
                 {"output", o.output}, {"exit", o.code},       {"error", o.last_error}};
    write_file_atomically(step.dir / "step.json", m.dump(2) + "\n");
  }
  if (o.code == 0)
    err_ << prefix() << step.label << ": done in " << fmt(o.seconds, 3) << " s\n";
  else
    err_ << prefix() << step.label << ": failed (exit " << o.code << "): " << o.last_error << "\n";
  record(step.label, o);
  return o;
}

StepOutcome Steps::run(const StepSpec& step, bool keep_failure) {
  StepOutcome o;
  if (stop_on_interrupt_ && interrupted())
    throw PipelineStop{kExitInterrupted,
                       "stopped by " + std::string(interrupt_signal_name()) + " before " +
                           step.label +
                           "; the finished steps are kept: run the same command again to continue"};
  if (read_back(step, keep_failure, o)) return o;
  const DirLock lock(step.dir, err_, prefix());
  starting(step);
  const auto t0 = Clock::now();
  int code = 0;
  {
    // The log is written as the step goes (a DEM run's progress and ETA are in it); its
    // progress lines are shown on the console too.
    std::ostringstream out;
    {
      std::ofstream file(step.dir / "step.log");
      LogTee tee(*file.rdbuf(),
                 [&](const std::string& line) { show_progress(active_.size() - 1, line); });
      std::ostream log(&tee);
      log << "# voidwave " << join(step.args, " ") << "\n" << std::flush;
      code = runner_(step.args, out, log);
      log.flush();
    }
    write_file_atomically(step.dir / "step.out", out.str());
  }
  return conclude(step, code, std::chrono::duration<double>(Clock::now() - t0).count(),
                  keep_failure);
}

std::vector<StepOutcome> Steps::run_side_by_side(const std::vector<StepSpec>& steps, int jobs,
                                                 bool keep_failure) {
  std::vector<StepOutcome> outcomes(steps.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!read_back(steps[i], keep_failure, outcomes[i])) todo.push_back(i);
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));
  bool stop = false;  // no more start: a step failed or a signal came
  auto skip_rest = [&](std::size_t from) {
    for (std::size_t k = from; k < todo.size(); ++k) outcomes[todo[k]].skipped = true;
  };
  if (jobs == 1 || voidwave_executable().empty()) {
    for (std::size_t k = 0; k < todo.size(); ++k) {
      if (stop) {
        skip_rest(k);
        break;
      }
      outcomes[todo[k]] = run(steps[todo[k]], keep_failure);
      stop = outcomes[todo[k]].code != 0 || interrupted();
    }
    return outcomes;
  }
  for (const StepSpec& s : steps) kinds_[s.label.substr(0, s.label.find(' '))].side_by_side = jobs;
  struct Child {
    std::size_t index;
    pid_t pid;
    DirLock lock;
    Clock::time_point start;
    std::ifstream log;
    std::string pending;  // the log's last, unfinished line
  };
  std::list<Child> children;
  std::size_t next = 0;
  bool forwarded = false;
  while (!children.empty() || (next < todo.size() && !stop)) {
    while (!stop && next < todo.size() && static_cast<int>(children.size()) < jobs) {
      const StepSpec& s = steps[todo[next]];
      DirLock lock(s.dir, err_, prefix());
      {
        std::ofstream log(s.dir / "step.log");
        log << "# voidwave " << join(s.args, " ") << "\n";
      }
      const pid_t pid =
          spawn(voidwave_executable(), s.args, s.dir / "step.out", s.dir / "step.log", lock.fd());
      starting(s);
      children.push_back({todo[next++], pid, std::move(lock), Clock::now(),
                          std::ifstream(s.dir / "step.log"), ""});
    }
    // A signal: the children checkpoint and stop. SIGTERM whatever came: a terminal's ^C
    // reached them already, and a second SIGINT would stop them at once, without a checkpoint.
    if (interrupted() && !forwarded) {
      for (const Child& c : children) ::kill(c.pid, SIGTERM);
      forwarded = stop = true;
    }
    bool reaped = false;
    for (auto it = children.begin(); it != children.end(); ++it) {
      Child& c = *it;
      // The child's new log lines: its progress on the console.
      std::string chunk(std::istreambuf_iterator<char>(c.log), {});
      c.log.clear();
      for (char ch : chunk) {
        if (ch != '\n' && ch != '\r') {
          c.pending += ch;
          continue;
        }
        const auto a = std::find_if(active_.begin(), active_.end(), [&](const Active& x) {
          return x.label == steps[c.index].label;
        });
        if (!c.pending.empty() && a != active_.end())
          show_progress(static_cast<std::size_t>(a - active_.begin()), c.pending);
        c.pending.clear();
      }
      int status = 0;
      const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) continue;
      const int code = r < 0               ? 127
                       : WIFEXITED(status) ? WEXITSTATUS(status)
                                           : 128 + WTERMSIG(status);
      const double seconds = std::chrono::duration<double>(Clock::now() - c.start).count();
      outcomes[c.index] = conclude(steps[c.index], code, seconds, keep_failure);
      stop = stop || code != 0;
      children.erase(it);
      reaped = true;
      break;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  skip_rest(next);
  return outcomes;
}

void Steps::finish() {
  int done = 0, computed = 0;
  for (const auto& [name, k] : kinds_) done += k.done, computed += k.computed;
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  err_ << prefix() << "study: finished: " << done << " steps (" << computed << " computed, "
       << done - computed << " read back) in " << seconds_text(elapsed) << "\n";
}

std::string Steps::prefix() const {
  return rank_ == 0 ? "pipeline: " : "pipeline[rank " + std::to_string(rank_) + "]: ";
}

void Steps::record(const std::string& label, const StepOutcome& o) {
  timings_.push_back(
      {{"step", label}, {"seconds", o.seconds}, {"cached", o.cached}, {"exit", o.code}});
  if (!o.cached) computed_ += o.seconds;
  Kind& k = kinds_[label.substr(0, label.find(' '))];
  ++k.done;
  if (!o.cached) ++k.computed, k.seconds += o.seconds;
  if (!tty_) err_ << prefix() << "study: " << study_progress() << "\n" << std::flush;
}

// "7/23 steps (30 %), elapsed 41 s, ETA 95 s". The ETA prices every remaining step at the
// mean wall time of its kind's steps computed in this invocation (divided by how many of
// them run side by side), a running one from its own progress; "ETA > X" while a kind
// still to come has no computed step yet.
std::string Steps::study_progress() const {
  int done = 0, planned = 0;
  double eta = 0.0, running_eta = 0.0, fraction = 0.0;
  bool lower_bound = false;
  std::map<std::string, int> running;
  for (const Active& a : active_) ++running[a.label.substr(0, a.label.find(' '))];
  for (const auto& [name, k] : kinds_) {
    const int now = running.count(name) ? running.at(name) : 0;
    done += k.done, planned += std::max(k.planned, k.done + now);
    const int remaining = std::max(0, k.planned - k.done - now);
    if (remaining == 0) continue;
    if (k.computed > 0)
      eta += remaining * k.seconds / k.computed / k.side_by_side;
    else
      lower_bound = true;
  }
  for (const Active& a : active_) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - a.start).count();
    const auto k = kinds_.find(a.label.substr(0, a.label.find(' ')));
    if (a.fraction > 0.0) {
      const double f = std::min(a.fraction, 1.0);
      fraction += f;
      running_eta = std::max(running_eta, elapsed * (1.0 - f) / f);
    } else if (k != kinds_.end() && k->second.computed > 0) {
      running_eta = std::max(running_eta, k->second.seconds / k->second.computed - elapsed);
    } else {
      lower_bound = true;
    }
  }
  eta += running_eta;
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const int percent = planned > 0 ? static_cast<int>(100.0 * (done + fraction) / planned) : 0;
  std::string s = std::to_string(done) + "/" + std::to_string(planned) + " steps (" +
                  std::to_string(percent) + " %), elapsed " + seconds_text(elapsed) + ", ETA ";
  if (lower_bound && eta < 0.5) return s + "unknown";
  return s + (lower_bound ? "> " : "") + seconds_text(eta);
}

void Steps::show_progress(std::size_t active, const std::string& line) {
  if (!is_progress_line(line) || active >= active_.size()) return;
  Active& a = active_[active];
  const double f = progress_fraction(line);
  if (std::isfinite(f)) a.fraction = f;
  const std::string what = line.substr(line.find_first_not_of(' '));
  if (!tty_) {
    err_ << prefix() << a.label << ": " << what << "\n" << std::flush;
    return;
  }
  // A terminal: redraw at most every 0.2 s (twofluid reports every internal step).
  const auto now = Clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(200) && !(f >= 1.0)) return;
  last_draw_ = now;
  draw_bar(
      a.label + ": " + what +
      (active_.size() > 1 ? " (+" + std::to_string(active_.size() - 1) + " side by side)" : ""));
}

void Steps::draw_bar(const std::string& what) {
  const std::string progress = study_progress();
  int done = 0, planned = 0;
  for (const auto& [name, k] : kinds_) done += k.done, planned += std::max(k.planned, k.done);
  double running = 0.0;
  for (const Active& a : active_)
    running += std::isfinite(a.fraction) ? std::max(0.0, a.fraction) : 0.0;
  const double fraction = planned > 0 ? std::min(1.0, (done + running) / planned) : 0.0;
  constexpr int kWidth = 20;
  const int filled = static_cast<int>(kWidth * fraction);
  std::string line(1, '[');
  line.append(static_cast<std::size_t>(filled), '#')
      .append(static_cast<std::size_t>(kWidth - filled), '-');
  line.append("] ").append(progress).append(" | ").append(what);
  winsize ws{};
  const std::size_t columns = ::ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 80;
  if (line.size() >= columns) line.resize(columns - 1);  // one line, or \r cannot redraw it
  err_ << "\r\x1b[K" << line << std::flush;
}

}  // namespace voidwave::pipeline
