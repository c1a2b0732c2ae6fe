#pragma once
// `voidwave import lammps DUMP... --scene SCENE --out RUN_DIR [--vertical y|z] [--discard S]`:
// the thin driver of dem/lammps_import.hpp (issue 21). LAMMPS/LIGGGHTS dump custom files into
// a run directory that `voidwave analyze` and `voidwave fit` read like a `voidwave dem` run.
#include <iosfwd>
#include <string>

#include "command.hpp"
#include "voidwave/dem/lammps_import.hpp"

namespace voidwave {

struct ImportCommand {
  CLI::App* app = nullptr;     // `import`
  CLI::App* lammps = nullptr;  // `import lammps`
  dem::LammpsImportRequest request;
  std::string scene;
  std::string out;
  std::string lammps_input;
  std::string vertical = "z";
  bool json = false;
};

void add_import_command(CLI::App& app, ImportCommand& c);
int run_import_command(const ImportCommand& c, std::ostream& out, std::ostream& err);

}  // namespace voidwave
