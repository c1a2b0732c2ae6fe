#pragma once
// `voidwave analyze RUN_DIR... [--noise STILL_RUN] [--json]`: the thin driver of
// common/analysis.hpp (issues 6, 16): each run's spectra, phase-locked averages and forcing
// harmonic versus height, with several runs their ensemble; prints the summary.
#include <iosfwd>
#include <string>
#include <vector>

#include "command.hpp"
#include "voidwave/common/analysis.hpp"

namespace voidwave {

struct AnalyzeCommand {
  CLI::App* app = nullptr;
  std::vector<std::string> run_dirs;
  AnalysisOptions options;
  std::string noise_run, ensemble_out, frames;
  bool json = false;
};

void add_analyze_command(CLI::App& app, AnalyzeCommand& command);
int run_analyze_command(const AnalyzeCommand& c, std::ostream& out);

}  // namespace voidwave
