#pragma once
// The `voidwave` command (DESIGN.md "The command"): parses, calls the libraries, prints.
// In a library so that tests run it in-process with its exit code and messages.
#include <iosfwd>
#include <string>
#include <vector>

namespace voidwave {

// args excludes the program name. Returns the exit code: 0 success, 2 bad input
// (usage, scene, ill-posed model), 3 numerical failure.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace voidwave
