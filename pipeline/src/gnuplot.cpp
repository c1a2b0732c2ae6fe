#include "gnuplot.hpp"

#include <cstdlib>
#include <ostream>

#include "voidwave/common/io.hpp"
#include "voidwave/dem/run.hpp"

namespace voidwave::pipeline {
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

GnuplotScript::GnuplotScript(std::string name, const std::string& heading)
    : name_(std::move(name)) {
  gnuplot_body(name_);  // a name without a body fails here, not when the figure is drawn
  head_ << "# " << heading << "\n# This run's values; the body below them is pipeline/gnuplot/"
        << name_ << ".gp.\n";
}

GnuplotScript& GnuplotScript::number(const std::string& variable, double value) {
  head_ << variable << " = " << value << '\n';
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

std::string GnuplotScript::script() const {
  return head_.str() + "\n" + std::string(gnuplot_body(name_));
}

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

bool gnuplot_found() { return dem::on_path("gnuplot"); }

}  // namespace voidwave::pipeline
