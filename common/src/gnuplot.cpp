#include "voidwave/common/gnuplot.hpp"

#include <cstdlib>
#include <ostream>

#include "voidwave/common/io.hpp"

namespace voidwave {
namespace {

// A gnuplot string literal: single quotes, a quote inside doubled (no escapes).
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

// The shell's single-quoted word for s.
std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

template <class T, class Item>
void array_line(std::ostream& out, const std::string& variable, const std::vector<T>& values,
                Item item) {
  out << "array " << variable << '[' << values.size() << "] = [";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out << (i ? ", " : "");
    item(values[i]);
  }
  out << "]\n";
}

}  // namespace

GnuplotScript::GnuplotScript(std::string name, std::string_view body, const std::string& folder,
                             const std::string& heading)
    : name_(std::move(name)), body_(body) {
  head_ << "# " << heading << "\n# This run's values; the body below them is " << folder << '/'
        << name_ << ".gp.\n";
}

GnuplotScript& GnuplotScript::number(const std::string& variable, double value, int digits) {
  const std::streamsize kept = head_.precision(digits);
  head_ << variable << " = " << value << '\n';
  head_.precision(kept);
  return *this;
}

GnuplotScript& GnuplotScript::text(const std::string& variable, const std::string& value) {
  head_ << variable << " = " << quoted(value) << '\n';
  return *this;
}

GnuplotScript& GnuplotScript::numbers(const std::string& variable,
                                      const std::vector<double>& values) {
  array_line(head_, variable, values, [this](double v) { head_ << v; });
  return *this;
}

GnuplotScript& GnuplotScript::texts(const std::string& variable,
                                    const std::vector<std::string>& values) {
  array_line(head_, variable, values, [this](const std::string& v) { head_ << quoted(v); });
  return *this;
}

std::string GnuplotScript::script() const { return head_.str() + "\n" + std::string(body_); }

bool GnuplotScript::write(const std::filesystem::path& dir, bool run, std::ostream& err,
                          const std::string& prefix) const {
  write_file_atomically(dir / (name_ + ".gp"), script());
  if (!run) return false;
  const std::string log = name_ + "-gnuplot.log";
  const std::string cmd = "cd " + shell_quoted(dir.string()) + " && gnuplot " +
                          shell_quoted(name_ + ".gp") + " > " + shell_quoted(log) + " 2>&1";
  if (std::system(cmd.c_str()) == 0) return true;
  err << prefix << "warning: gnuplot failed on " << (dir / (name_ + ".gp")).string() << " (see "
      << (dir / log).string() << ")\n";
  return false;
}

}  // namespace voidwave
