#pragma once
// `voidwave fit RUN_DIR... [--method stress|response|waveform] --out closures.toml`: the thin
// driver of fitting/ (issue 7). Prints the estimates, warnings and physical sanity; writes
// closures.toml only after a converged fit (a failed fit throws before anything is written).
#include <iosfwd>
#include <string>
#include <vector>

#include "command.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave {

struct FitCommand {
  CLI::App* app = nullptr;
  std::vector<std::string> runs;
  std::string out = "closures.toml";
  bool print = false;
  std::string method = "stress", packing = "measured";  // parsed into options by run_fit_command
  fitting::RunFitOptions options;
};

void add_fit_command(CLI::App& app, FitCommand& c);
int run_fit_command(const FitCommand& c, std::ostream& out, std::ostream& err);

}  // namespace voidwave
