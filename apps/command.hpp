#pragma once
// What a subcommand's header declares its CLI11 options with: CLI::App, forward (the
// commands' sources include CLI/CLI.hpp).
namespace CLI {
class App;
}
