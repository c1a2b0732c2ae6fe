#pragma once
// `voidwave demo NAME [--out DIR] [--set k=v]...`: the teaching demos of
// voidwave/pipeline/demo.hpp (convective, forced-bed): parse and call.
#include <iosfwd>
#include <string>
#include <vector>

#include "command.hpp"

namespace voidwave {

struct DemoCommand {
  CLI::App* app = nullptr;
  std::string name;
  std::string out = "demo-out";
  std::vector<std::string> overrides;
};

void add_demo_command(CLI::App& app, DemoCommand& c);
// Throws InputError for an unknown name (the message lists the demos).
int run_demo_command(const DemoCommand& c, std::ostream& out, std::ostream& err);

}  // namespace voidwave
