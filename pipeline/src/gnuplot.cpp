#include "gnuplot.hpp"

#include "voidwave/dem/run.hpp"

namespace voidwave::pipeline {

GnuplotScript::GnuplotScript(std::string name, const std::string& heading)
    : voidwave::GnuplotScript(name, gnuplot_body(name), "pipeline/gnuplot", heading) {}

bool gnuplot_found() { return dem::on_path("gnuplot"); }

}  // namespace voidwave::pipeline
