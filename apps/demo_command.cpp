#include "demo_command.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "voidwave/common/error.hpp"
#include "voidwave/pipeline/demo.hpp"

namespace voidwave {
namespace {

constexpr const char* kDemoNames[] = {"convective", "forced-bed"};

}  // namespace

void add_demo_command(CLI::App& app, DemoCommand& command) {
  DemoCommand* c = &command;
  c->app =
      app.add_subcommand("demo", "teaching demos (under a minute each): convective, forced-bed");
  c->app
      ->add_option("name", c->name,
                   "convective (impulse response, PHYSICS.md §6) or forced-bed (§5)")
      ->required();
  c->app->add_option("--out", c->out, "output directory (default demo-out)");
  c->app
      ->add_option("--set", c->overrides,
                   "override a seed scene key, e.g. --set closures.particle_viscosity.value=0.5")
      ->take_all()
      ->allow_extra_args(false);
}

int run_demo_command(const DemoCommand& c, std::ostream& out, std::ostream& err) {
  if (c.name == "convective") return demo::convective_demo(c.overrides, c.out, out, err);
  if (c.name == "forced-bed") return demo::forced_bed_demo(c.overrides, c.out, out, err);
  std::string names;
  for (const char* n : kDemoNames) names += std::string(names.empty() ? "" : ", ") + n;
  throw InputError("demo " + c.name + ": unknown demo; allowed: " + names);
}

}  // namespace voidwave
