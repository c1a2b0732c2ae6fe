#include "import_command.hpp"

#include <CLI/CLI.hpp>
#include <ostream>

#include "voidwave/common/format.hpp"

namespace voidwave {

void add_import_command(CLI::App& app, ImportCommand& command) {
  ImportCommand* c = &command;
  c->app = app.add_subcommand(
      "import", "other codes' particle data into a run directory that analyze and fit read");
  c->app->require_subcommand(1);
  c->lammps = c->app->add_subcommand("lammps",
                                     "LAMMPS/LIGGGHTS dump custom files (units si): the slab "
                                     "fields of voidwave dem (fields.csv, probes.csv, "
                                     "scene.toml, summary.json)");
  CLI::App* l = c->lammps;
  l->add_option(
       "dumps", c->request.dumps,
       "dump files (text or .gz); a quoted '*' pattern as LAMMPS writes a series (\"dump.*.txt\"); "
       "ordered by timestep")
      ->required();
  l->add_option(
       "--scene", c->scene,
       "scene (TOML) with [particles] diameter and density, [channel] width (and depth), [dem] "
       "field_slab / probe_heights, [base] motion, [fluid] if any")
      ->required();
  l->add_option("--set", c->request.overrides, "override a scene key: --set channel.depth=0.006")
      ->take_all()
      ->allow_extra_args(false);
  l->add_option("--out", c->out, "run directory to create (an earlier import there is replaced)")
      ->required();
  l->add_option("--vertical", c->vertical,
                "the LAMMPS axis that points up (y for 2D runs; default z)")
      ->check(CLI::IsMember({"y", "z"}));
  l->add_option("--discard", c->request.discard,
                "LAMMPS time at which the base starts to move [s] (default 0): earlier frames are "
                "left out, the "
                "last of them is the settled bed, and the fields' time counts from here");
  l->add_option(
      "--origin", c->request.origin,
      "LAMMPS coordinate of the mean base position along the vertical axis [m] (default 0)");
  l->add_option("--units", c->request.units,
                "the run's LAMMPS units (only si is read); or --lammps-input");
  l->add_option("--lammps-input", c->lammps_input,
                "the run's LAMMPS input script or log.lammps: units, timestep and compute "
                "stress/atom are read "
                "from it");
  l->add_option("--time-step", c->request.time_step,
                "LAMMPS timestep [s] for dumps without ITEM: TIME (default: from --lammps-input)");
  l->add_option("--stress-compute", c->request.stress_compute,
                "ID of the compute stress/atom whose c_ID[1..6] columns hold the per-atom stress "
                "(default: the "
                "only such compute in the dump)");
  l->add_flag("--json", c->json, "print summary.json on stdout");
}

int run_import_command(const ImportCommand& c, std::ostream& out, std::ostream& err) {
  dem::LammpsImportRequest r = c.request;
  r.scene = c.scene;
  r.out = c.out;
  r.lammps_input = c.lammps_input;
  r.vertical = c.vertical.front();
  err << "import lammps: " << r.dumps.size() << " dump argument(s), scene " << c.scene << "\n";
  const dem::LammpsImportReport rep = dem::import_lammps(r, err);
  if (c.json) {
    out << rep.summary_json;
    return 0;
  }
  out << "voidwave import lammps: " << rep.particles << " beads (d = " << fmt(rep.diameter)
      << " m, rho_p = " << fmt(rep.density) << " kg/m^3), " << rep.frames << " frames from "
      << rep.files.size() << " file(s) to t = " << fmt(rep.end_time) << " s after --discard ("
      << rep.frames_discarded << " frames before it left out)\n"
      << "  settled packing (interior solid fraction) " << fmt(rep.settled_solid_fraction, 4)
      << ", contact stress " << (rep.contact_stress ? "from compute stress/atom" : "none (NaN)")
      << "\n";
  for (const std::string& w : rep.warnings) out << "  warning: " << w << "\n";
  out << "wrote " << rep.out.string() << "/ (fields.csv, probes.csv, scene.toml, summary.json)\n";
  return 0;
}

}  // namespace voidwave
