#pragma once
// The `voidwave` command in-process for tests: exit code, stdout and stderr of run_cli.
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace voidwave::test_support {

struct CliRun {
  int code;
  std::string out, err;
};

inline CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace voidwave::test_support
