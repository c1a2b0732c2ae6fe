#pragma once
// A gnuplot script whose body is a file of the repository, FOLDER/NAME.gp, built into its
// module (cmake/voidwave_gnuplot.cmake: the module's gnuplot_body(NAME)): the script is the
// values this run gives the body's variables, then the body. Written beside its data it
// reruns by hand (`cd DIR && gnuplot NAME.gp`); or sent to gnuplot with inline data.
#include <filesystem>
#include <iosfwd>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace voidwave {

class GnuplotScript {
 public:
  // `body`: the text of FOLDER/NAME.gp (e.g. "pipeline/gnuplot"); `heading`: the script's
  // first comment line, what it draws.
  GnuplotScript(std::string name, std::string_view body, const std::string& folder,
                const std::string& heading);

  // The body's variables: numbers with `digits` significant digits (6: a figure's ranges
  // and positions), strings quoted for gnuplot, arrays of either.
  GnuplotScript& number(const std::string& variable, double value, int digits = 6);
  GnuplotScript& text(const std::string& variable, const std::string& value);
  GnuplotScript& numbers(const std::string& variable, const std::vector<double>& values);
  GnuplotScript& texts(const std::string& variable, const std::vector<std::string>& values);

  std::string script() const;

  // Writes DIR/NAME.gp and, when `run`, runs gnuplot in DIR (its messages in
  // DIR/NAME-gnuplot.log). True if gnuplot ran and succeeded; a failure is a warning on
  // `err`, starting with `prefix`, that names the log.
  bool write(const std::filesystem::path& dir, bool run, std::ostream& err,
             const std::string& prefix) const;

 private:
  std::string name_;
  std::string_view body_;
  std::ostringstream head_;
};

}  // namespace voidwave
