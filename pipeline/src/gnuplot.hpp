#pragma once
// The figures' gnuplot scripts (common/gnuplot.hpp): each body is a file,
// pipeline/gnuplot/NAME.gp, built into the executable (pipeline/CMakeLists.txt); a figure
// writes DIR/NAME.gp, the values this run gives the body's variables and then the body, so
// the script beside the data reruns by hand: `cd DIR && gnuplot NAME.gp`.
#include <string>
#include <string_view>

#include "voidwave/common/gnuplot.hpp"

namespace voidwave::pipeline {

// The body of pipeline/gnuplot/NAME.gp; std::logic_error for a name not built in.
std::string_view gnuplot_body(std::string_view name);

// A figure's script: the body pipeline/gnuplot/NAME.gp (a name without one fails here, not
// when the figure is drawn).
class GnuplotScript : public voidwave::GnuplotScript {
 public:
  // `heading`: the script's first comment line, what it draws.
  GnuplotScript(std::string name, const std::string& heading);
};

// Whether gnuplot is on PATH (the figures are drawn only then; their data are written
// either way).
bool gnuplot_found();

}  // namespace voidwave::pipeline
