// `voidwave dem` end to end (apps/dem_command.cpp -> voidwave::dem::run_scene): a short
// dry-bed run writes every output, a restart continues bitwise identically, a blow-up
// stops with step, particle and cause and keeps the last checkpoint.
#include "dem_command.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/system.hpp"

namespace fs = std::filesystem;
namespace vd = voidwave::dem;
using voidwave::Scene;

namespace {

// 64 beads (8 columns, 8 rows) in a 1 cm channel, settled on the base, then shaken at
// Gamma = A (2 pi f)^2 / g = 1.5e-3 (2 pi 15)^2 / 9.81 = 1.36 for 0.04 s: dt = t_c/20 =
// 4.0e-6 s, 10000 production steps.
const std::string kBed = R"(
[particles]
count = 64
[channel]
width = 0.01
[base]
amplitude = 1.5e-3
frequency = 15.0
[dem]
container_height = 0.03
settle_max_time = 0.3
settle_check_interval = 0.05
settle_kinetic_energy = 1e-9
duration = 0.04
snapshot_interval = 0.01
statistics_interval = 0.002
png_interval = 0.02
checkpoint_interval = 0.01
threads = 1
)";

Scene bed(const std::vector<std::string>& overrides = {}) {
  return Scene::from_string(kBed, "bed.toml", overrides);
}

fs::path temp_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() /
                 ("voidwave_dem_command_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `voidwave dem` of SCENE into DIR from RESTART must refuse with an InputError whose message
// holds FRAGMENT.
void expect_refused(const Scene& scene, const fs::path& dir, const fs::path& restart,
                    const std::string& fragment) {
  std::ostringstream out, err;
  try {
    voidwave::dem_command(scene, dir.string(), restart.string(), true, out, err);
    ADD_FAILURE() << "no InputError (expected: " << fragment << ")";
  } catch (const voidwave::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

struct Csv {
  std::vector<std::string> comments;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

Csv read_csv(const fs::path& f) {
  Csv c;
  std::ifstream in(f);
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("#")) {
      c.comments.push_back(line);
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (c.columns.empty()) {
      c.columns = cells;
      continue;
    }
    std::vector<double> row;
    for (const auto& cell : cells) row.push_back(std::stod(cell));
    c.rows.push_back(row);
  }
  return c;
}

nlohmann::json run(const Scene& scene, const fs::path& dir, const std::string& restart = "") {
  std::ostringstream out, err;
  const int code = voidwave::dem_command(scene, dir.string(), restart, true, out, err);
  EXPECT_EQ(code, 0) << err.str();
  return nlohmann::json::parse(out.str());
}

}  // namespace

TEST(DemCommand, DryBedRunWritesEveryOutput) {
  const fs::path dir = temp_dir("outputs");
  const Scene scene = bed();
  std::ostringstream out, err;
  ASSERT_EQ(voidwave::dem_command(scene, dir.string(), "", true, out, err), 0) << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  const std::string log = err.str();

  // Derived constants on stderr and in the JSON: k_n = 1000 N/m (default), t_c = 8.04e-5 s.
  EXPECT_NE(log.find("k_n = 1000 N/m"), std::string::npos) << log;
  EXPECT_NE(log.find("t_c = 8.04"), std::string::npos) << log;
  EXPECT_NE(log.find("dt = 4.0208"), std::string::npos) << log;
  EXPECT_EQ(j["derived"]["normal_stiffness"], 1000.0);
  const double dt = j["derived"]["time_step"];
  EXPECT_NEAR(dt * 20.0, j["derived"]["collision_time_particle"].get<double>(), 1e-18);
  // Non-TTY progress: a line per 10 %, ending at 100 %.
  EXPECT_NE(log.find("(100 %), ETA"), std::string::npos) << log;
  EXPECT_NE(log.find("(50 %), ETA"), std::string::npos) << log;

  // The bed settled (64 beads come to rest in < 0.3 s) and the piston ran 0.04 s.
  EXPECT_TRUE(j["settle"]["settled"].get<bool>());
  const std::int64_t start = j["production_start_step"], end = j["end_step"];
  EXPECT_EQ(start, j["settle"]["steps"].get<std::int64_t>());
  EXPECT_EQ(end - start, std::llround(0.04 / dt));
  EXPECT_EQ(j["particles"], 64);

  // energies.csv / contacts.csv: commented header with the scene hash and units, a row every
  // 0.002 s from the piston start: 0.04 / 0.002 + 1 = 21 rows.
  for (const char* name : {"energies.csv", "contacts.csv"}) {
    const Csv c = read_csv(dir / name);
    ASSERT_FALSE(c.comments.empty()) << name;
    EXPECT_NE(c.comments[0].find("hash " + scene.hash()), std::string::npos) << c.comments[0];
    bool units = false;
    for (const auto& l : c.comments) units = units || l.starts_with("# units:");
    EXPECT_TRUE(units) << name;
    EXPECT_EQ(c.columns.at(0), "step");
    EXPECT_EQ(c.columns.at(2), "piston_time");
    ASSERT_EQ(c.rows.size(), 21u) << name;
    for (const auto& r : c.rows) EXPECT_EQ(r.size(), c.columns.size());
    EXPECT_EQ(c.rows.front()[0], static_cast<double>(start));
    EXPECT_EQ(c.rows.back()[0], static_cast<double>(end));
    EXPECT_NEAR(c.rows.back()[2], 0.04, 0.5 * dt);  // the duration rounded to whole steps
  }
  const Csv e = read_csv(dir / "energies.csv");
  EXPECT_EQ(e.columns.size(), 11u);
  // The piston starts at phase 0: z_b = A sin(2 pi f t), dz_b/dt = A 2 pi f cos(2 pi f t),
  // t the piston time (to the 12 digits printed).
  EXPECT_EQ(e.rows.front()[9], 0.0);
  const double omega = 2.0 * vd::kPi * 15.0;
  for (const auto& r : e.rows) {
    EXPECT_NEAR(r[9], 1.5e-3 * std::sin(omega * r[2]), 1e-12);
    EXPECT_NEAR(r[10], 1.5e-3 * omega * std::cos(omega * r[2]), 1e-11);
    // total = the sum of the five energies
    EXPECT_NEAR(r[8], r[3] + r[4] + r[5] + r[6] + r[7], 1e-11 * std::abs(r[8]));
  }
  const Csv c = read_csv(dir / "contacts.csv");
  EXPECT_EQ(c.columns.size(), 13u);
  // A settled bed at the piston start: coordination above 2.5 (a jammed 2D packing with
  // friction has 3 to 4, walls apart), the bottom row on the base, overlaps far below 1 % of d
  // (weight of 8 rows / k_n = 8 m g / k_n = 1e-7 m).
  EXPECT_GT(c.rows.front()[7], 2.5);
  EXPECT_GE(c.rows.front()[6], 5.0);
  EXPECT_LT(c.rows.front()[9], 1e-2 * 1e-3);

  // VTK: 5 snapshots (0, 0.01, ..., 0.04 s), all listed in the .pvd and present.
  const std::string pvd = slurp(dir / "particles.pvd");
  const std::regex entry("file=\"([^\"]+)\"");
  int listed = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator();
       ++it) {
    ++listed;
    const fs::path vtp = dir / (*it)[1].str();
    ASSERT_TRUE(fs::exists(vtp)) << vtp;
    EXPECT_NE(slurp(vtp).find("NumberOfPoints=\"64\""), std::string::npos);
  }
  EXPECT_EQ(listed, 5);
  EXPECT_EQ(j["outputs"]["snapshots"], 5);

  // PNG through gnuplot when it is on PATH (0, 0.02, 0.04 s), none otherwise.
  const int pngs = vd::on_path("gnuplot") ? 3 : 0;
  EXPECT_EQ(j["outputs"]["pngs"], pngs);
  int found = 0;
  if (fs::exists(dir / "png"))
    for (const auto& f : fs::directory_iterator(dir / "png"))
      found += f.path().extension() == ".png";
  EXPECT_EQ(found, pngs);

  // Resolved scene, summary, checkpoint with its run file; no temporary files left.
  const std::string toml = slurp(dir / "scene.toml");
  EXPECT_NE(toml.find("hash " + scene.hash()), std::string::npos);
  EXPECT_NE(toml.find("# k_n = 1000 N/m"), std::string::npos);
  EXPECT_EQ(Scene::from_file(dir / "scene.toml").hash(), scene.hash());
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "summary.json"))["end_step"], end);
  EXPECT_EQ(vd::DemSystem::load_checkpoint(dir / "dem.ckpt").step(), end);
  EXPECT_EQ(j["outputs"]["checkpoints"], 5);  // 0, 0.01, ..., 0.04 s
  for (const auto& f : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();
  fs::remove_all(dir);
}

TEST(DemCommand, NoGnuplotIsAWarningNotAFailure) {
  const fs::path dir = temp_dir("nognuplot");
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);
  std::ostringstream out, err;
  const int code = voidwave::dem_command(bed({"dem.settle=false", "dem.duration=0.005"}),
                                         dir.string(), "", true, out, err);
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(code, 0);
  EXPECT_NE(err.str().find("warning: gnuplot is not on PATH: no PNG snapshots"), std::string::npos)
      << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["outputs"]["pngs"], 0);
  EXPECT_FALSE(j["settle"]["enabled"].get<bool>());
  EXPECT_EQ(j["production_start_step"], 0);
  EXPECT_FALSE(fs::exists(dir / "png"));
  fs::remove_all(dir);
}

TEST(DemCommand, RestartEqualsTheUninterruptedRunBitwise) {
  // Uninterrupted: 0.04 s. Interrupted: stopped after 0.02 s (its final checkpoint), then
  // continued with --restart to 0.04 s in the same directory, and on 2 threads (results do
  // not depend on the thread count).
  const fs::path a = temp_dir("whole"), b = temp_dir("split");
  const nlohmann::json whole = run(bed(), a);
  run(bed({"dem.duration=0.02"}), b);
  const nlohmann::json resumed = run(bed({"dem.threads=2"}), b, (b / "dem.ckpt").string());
  EXPECT_TRUE(resumed["restarted"].get<bool>());
  EXPECT_EQ(resumed["restart_step"].get<std::int64_t>() -
                resumed["production_start_step"].get<std::int64_t>(),
            std::llround(0.02 / resumed["derived"]["time_step"].get<double>()));
  EXPECT_EQ(resumed["end_step"], whole["end_step"]);
  const auto sa = vd::DemSystem::load_checkpoint(a / "dem.ckpt");
  const auto sb = vd::DemSystem::load_checkpoint(b / "dem.ckpt");
  EXPECT_GT(sa.neighbour_rebuilds(), 2);  // the shaken bed rearranged
  EXPECT_TRUE(sa.bitwise_equal(sb));
  // The outputs are the same files (the scene hash differs in dem.threads only: compare rows).
  for (const char* name : {"energies.csv", "contacts.csv"}) {
    const Csv ca = read_csv(a / name), cb = read_csv(b / name);
    EXPECT_EQ(ca.rows, cb.rows) << name;
  }
  EXPECT_EQ(slurp(a / "particles.pvd"), slurp(b / "particles.pvd"));
  EXPECT_EQ(slurp(a / "snapshots/snapshot_000004.vtp"), slurp(b / "snapshots/snapshot_000004.vtp"));
  EXPECT_EQ(whole["final"], resumed["final"]);

  // A restart with other physics is refused, naming the key.
  expect_refused(bed({"dem.restitution=0.8", "dem.duration=0.05"}), b, b / "dem.ckpt",
                 "the checkpoint has dem.restitution = 0.9");
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(DemCommand, BlowUpNamesStepParticleCauseAndKeepsTheLastCheckpoint) {
  // Gamma = 1.5e-3 (2 pi 60)^2 / 9.81 = 22: the piston throws the beads at ~0.57 m/s, up to
  // ~16 mm above the 8 mm bed, through the 12 mm top of the container (SimulationError).
  const fs::path dir = temp_dir("blowup");
  std::ostringstream out, err;
  try {
    voidwave::dem_command(
        bed({"base.frequency=60", "dem.container_height=0.012", "dem.settle=false",
             "dem.checkpoint_interval=0.002", "dem.duration=0.2"}),
        dir.string(), "", true, out, err);
    ADD_FAILURE() << "no NumericalError";
  } catch (const voidwave::NumericalError& e) {
    const std::string m = e.what();
    const std::regex head("the DEM run blew up at step ([0-9]+), particle ([0-9]+): ");
    std::smatch match;
    ASSERT_TRUE(std::regex_search(m, match, head)) << m;
    EXPECT_NE(m.find("left the container through the top"), std::string::npos) << m;
    EXPECT_NE(m.find("> dem.container_height = 0.012 m"), std::string::npos) << m;  // scene key
    EXPECT_NE(m.find("likely cause"), std::string::npos) << m;
    EXPECT_NE(m.find("A w^2/g = 21.7"), std::string::npos) << m;
    const std::regex kept("the last checkpoint (.+dem\\.ckpt) \\(step ([0-9]+)");
    ASSERT_TRUE(std::regex_search(m, match, kept)) << m;
    const auto last = vd::DemSystem::load_checkpoint(match[1].str());
    EXPECT_EQ(last.step(), std::stoll(match[2].str()));
    EXPECT_GT(last.step(), 0);
    // Outputs up to the blow-up were written, and a summary saying so.
    EXPECT_GT(read_csv(dir / "energies.csv").rows.size(), 1u);
    const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
    EXPECT_EQ(summary["status"], "blew up");
    EXPECT_EQ(summary["message"], m);
  }
  fs::remove_all(dir);
}

TEST(DemCommand, RestartOverOutputsOfAKilledRun) {
  // A killed run leaves rows and snapshots written after its last checkpoint: here the whole
  // 0.04 s run is in the directory and the restart is from its 0.02 s checkpoint (saved
  // aside). The restart keeps what lies up to 0.02 s and rewrites the rest: no duplicate rows,
  // the same files as the uninterrupted run, the same final state.
  const std::vector<std::string> fast{"dem.settle=false"};
  const fs::path a = temp_dir("reference"), b = temp_dir("killed");
  run(bed(fast), a);
  run(bed({"dem.settle=false", "dem.duration=0.02"}), b);
  fs::copy_file(b / "dem.ckpt", b / "mid.ckpt");
  fs::copy_file(b / "dem.ckpt.json", b / "mid.ckpt.json");
  run(bed(fast), b);
  const nlohmann::json resumed = run(bed(fast), b, (b / "mid.ckpt").string());
  EXPECT_GT(resumed["restart_step"].get<std::int64_t>(), 0);
  for (const char* name : {"energies.csv", "contacts.csv"}) {
    const Csv ca = read_csv(a / name), cb = read_csv(b / name);
    EXPECT_EQ(ca.rows.size(), 21u) << name;
    EXPECT_EQ(ca.rows, cb.rows) << name;
  }
  EXPECT_EQ(slurp(a / "particles.pvd"), slurp(b / "particles.pvd"));
  EXPECT_TRUE(vd::DemSystem::load_checkpoint(a / "dem.ckpt")
                  .bitwise_equal(vd::DemSystem::load_checkpoint(b / "dem.ckpt")));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(DemCommand, SettledBedStartsAnotherRunFromItsFile) {
  // settled.data (LAMMPS atom_style sphere) holds the bed after the settle phase; a run with
  // initial_condition = "file" and no settle phase starts from it. Positions are written to
  // 17 digits (exact); velocities and tangential history are not kept, so the states agree
  // in position (bed top, potential energy) at the piston start, not bitwise.
  const fs::path a = temp_dir("settle_once"), b = temp_dir("from_file");
  run(bed({"dem.duration=0.002"}), a);
  ASSERT_TRUE(fs::exists(a / "settled.data"));
  run(bed({"dem.duration=0.002", "dem.settle=false", "dem.initial_condition=file",
           "dem.initial_file=\"" + (a / "settled.data").string() + "\""}),
      b);
  const Csv ea = read_csv(a / "energies.csv"), eb = read_csv(b / "energies.csv");
  const Csv ca = read_csv(a / "contacts.csv"), cb = read_csv(b / "contacts.csv");
  EXPECT_EQ(eb.rows.front()[0], 0.0);                   // no settle phase: S = 0
  EXPECT_EQ(eb.rows.front()[5], ea.rows.front()[5]);    // m g z, to the 12 digits printed
  EXPECT_EQ(cb.rows.front()[12], ca.rows.front()[12]);  // bed top
  EXPECT_EQ(cb.rows.front()[3], ca.rows.front()[3]);    // the same particle contacts
  EXPECT_LT(eb.rows.front()[3], 1e-9);                  // the file bed starts at rest
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(DemCommand, RestartIntoAnotherDirectoryWarnsOfTheMissingRows) {
  const fs::path a = temp_dir("first_half"), b = temp_dir("second_half");
  run(bed({"dem.settle=false", "dem.duration=0.02"}), a);
  std::ostringstream out, err;
  ASSERT_EQ(voidwave::dem_command(bed({"dem.settle=false"}), b.string(), (a / "dem.ckpt").string(),
                                  true, out, err),
            0);
  // 0.02 s of 0.002 s rows before the checkpoint: 11 (0 included) are in a, not in b; b gets
  // the 10 after it.
  EXPECT_NE(err.str().find("holds 0 of the 11 energies/contacts rows before the checkpoint"),
            std::string::npos)
      << err.str();
  EXPECT_NE(err.str().find("holds 0 of the 3 snapshots"), std::string::npos) << err.str();
  EXPECT_EQ(read_csv(b / "energies.csv").rows.size(), 10u);
  EXPECT_TRUE(fs::exists(b / "dem.ckpt.json"));  // the run file travels with the checkpoint
  fs::remove_all(a);
  fs::remove_all(b);
}

// CFD-DEM (issue 5): the same 64 beads fluidized at U = 0.03 m/s and shaken at 2 Hz; the
// checkpoint holds the fluid state (coupling.hpp), so the restarted run is bitwise the
// uninterrupted one: DEM state, fluid profiles, particle forces. The checkpoint at 0.015 s
// falls inside a fluid step (dt_f = 5e-4 s, 0.015 s is 30 of them, but the fluidize phase of
// 0.0123 s is not a whole number), so the restart resumes mid sub-cycle.
TEST(DemCommand, CfdDemRestartEqualsTheUninterruptedRunBitwise) {
  const std::vector<std::string> fluid = {"base.frequency=2", "dem.fluidize_time=0.0123",
                                          "dem.field_interval=0.005",
                                          "dem.checkpoint_interval=0.015"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> o = fluid;
    o.insert(o.end(), extra.begin(), extra.end());
    return Scene::from_string(kBed + "[fluid]\nsuperficial_velocity = 0.03\n", "bed.toml", o);
  };
  const fs::path a = temp_dir("cfd_whole"), b = temp_dir("cfd_split");
  const nlohmann::json whole = run(with({}), a);
  ASSERT_TRUE(whole.contains("fluid")) << whole.dump();
  run(with({"dem.duration=0.015"}), b);
  const nlohmann::json resumed = run(with({}), b, (b / "dem.ckpt").string());
  EXPECT_TRUE(resumed["restarted"].get<bool>());
  EXPECT_EQ(resumed["end_step"], whole["end_step"]);
  std::string fa, fb;
  const auto sa = vd::DemSystem::load_checkpoint(a / "dem.ckpt", {}, &fa);
  const auto sb = vd::DemSystem::load_checkpoint(b / "dem.ckpt", {}, &fb);
  EXPECT_TRUE(sa.bitwise_equal(sb));
  EXPECT_FALSE(fa.empty());
  EXPECT_EQ(fa, fb);  // fluid state, forces, exchange balance: byte for byte
  for (const char* name : {"energies.csv", "fields.csv", "fluid.csv"}) {  // rows as text (NaN)
    auto rows = [](const fs::path& f) {
      std::string t = slurp(f);
      return t.substr(t.find("\nstep,"));
    };
    EXPECT_GT(rows(a / name).size(), 100u) << name;
    EXPECT_EQ(rows(a / name), rows(b / name)) << name;
  }
  EXPECT_EQ(slurp(a / "fluid.pvd"), slurp(b / "fluid.pvd"));
  // The exchange as the last step left it: equal and opposite to round-off.
  EXPECT_NEAR(whole["fluid"]["drag_on_particles_z"].get<double>(),
              whole["fluid"]["drag_reaction_on_fluid_z"].get<double>(),
              1e-13 * std::abs(whole["fluid"]["drag_on_particles_z"].get<double>()));
  // A dry scene cannot continue a CFD-DEM checkpoint, nor the other way round.
  expect_refused(bed({"base.frequency=2"}), b, b / "dem.ckpt",
                 "the checkpoint is of a CFD-DEM run, the scene has no [fluid] section");
  // A corrupt checkpoint is refused by its checksum, never half-read.
  {
    std::fstream f(b / "dem.ckpt", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  expect_refused(with({}), b, b / "dem.ckpt",
                 "checksum mismatch (the file is corrupt or truncated)");
  fs::remove_all(a);
  fs::remove_all(b);
}

// The fluidize phase is checkpointed too (issue 5): SIGTERM before the run (no settle
// phase here) stops it in its first fluidize piece with a checkpoint before the piston
// start; the restart finishes the fluidize phase, starts the piston and ends bitwise where
// the uninterrupted run ends, every output row included.
TEST(DemCommand, CfdDemStoppedWhileFluidizingContinuesBitwise) {
  const std::vector<std::string> o = {"base.frequency=2", "dem.fluidize_time=0.02",
                                      "dem.settle=false", "dem.field_interval=0.005",
                                      "dem.duration=0.01"};
  const Scene scene =
      Scene::from_string(kBed + "[fluid]\nsuperficial_velocity = 0.03\n", "bed.toml", o);
  const fs::path a = temp_dir("fl_whole"), b = temp_dir("fl_split");
  const nlohmann::json whole = run(scene, a);
  std::ostringstream out, err;
  voidwave::request_interrupt(SIGTERM);
  const int code = voidwave::dem_command(scene, b.string(), "", true, out, err);
  voidwave::clear_interrupt();
  ASSERT_EQ(code, voidwave::kExitInterrupted) << err.str();
  const nlohmann::json stopped = nlohmann::json::parse(out.str());
  const std::int64_t start = whole["production_start_step"].get<std::int64_t>();
  const std::int64_t fluidize = whole["fluid"]["fluidize_steps"].get<std::int64_t>();
  ASSERT_GT(fluidize, 0);
  // Stopped after the first piece of the phase (the smaller of its 50 chunks and the
  // stop-check piece), before the piston start.
  const std::int64_t piece = vd::stop_check_steps(stopped["particles"].get<std::size_t>());
  EXPECT_EQ(stopped["end_step"].get<std::int64_t>(),
            start - fluidize + std::min(fluidize / 50, piece));
  EXPECT_FALSE(fs::exists(b / "energies.csv"));
  const nlohmann::json resumed = run(scene, b, (b / "dem.ckpt").string());
  EXPECT_TRUE(resumed["restarted"].get<bool>());
  EXPECT_EQ(resumed["end_step"], whole["end_step"]);
  std::string fa, fb;
  EXPECT_TRUE(vd::DemSystem::load_checkpoint(a / "dem.ckpt", {}, &fa)
                  .bitwise_equal(vd::DemSystem::load_checkpoint(b / "dem.ckpt", {}, &fb)));
  EXPECT_EQ(fa, fb);
  for (const char* name : {"energies.csv", "fields.csv", "fluid.csv"}) {  // rows as text
    auto rows = [](const fs::path& f) {
      std::string t = slurp(f);
      return t.substr(t.find("\nstep,"));
    };
    EXPECT_GT(rows(a / name).size(), 100u) << name;
    EXPECT_EQ(rows(a / name), rows(b / name)) << name;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// dem.duration = 0 ends a run at the piston start with a checkpoint there; a --restart from
// it may change [base] (the piston has not moved) and then equals, bitwise and row for row,
// the run at that piston from scratch: the pipeline's runs of a member at several
// frequencies (and, in the linear study, amplitudes) share its settle and fluidize phases so
// (issue 18). Not an amplitude that moves the fluid grid's bottom (one cell below -A), and
// any other checkpoint keeps the piston fixed.
TEST(DemCommand, RunsAtOtherPistonsShareTheirSettleAndFluidizePhases) {
  auto scene = [](const std::string& f, const std::string& a, const std::string& duration) {
    return Scene::from_string(
        kBed + "[fluid]\nsuperficial_velocity = 0.03\n", "bed.toml",
        {"base.frequency=" + f, "base.amplitude=" + a, "dem.fluidize_time=0.0123",
         "dem.field_interval=0.005", "dem.duration=" + duration});
  };
  const fs::path start = temp_dir("start");
  const nlohmann::json ended = run(scene("2", "1.5e-3", "0"), start);
  EXPECT_EQ(ended["end_step"], ended["production_start_step"]);
  EXPECT_FALSE(fs::exists(start / "energies.csv"));
  // The cells are 2.5 mm (2.5 d): 1.5 and 1.0 mm put the grid's bottom one cell below -A.
  for (const std::string amplitude : {"1.5e-3", "1.0e-3"}) {
    const fs::path a = temp_dir("whole"), b = temp_dir("branch");
    const nlohmann::json whole = run(scene("20", amplitude, "0.02"), a);
    const nlohmann::json branch =
        run(scene("20", amplitude, "0.02"), b, (start / "dem.ckpt").string());
    EXPECT_TRUE(branch["restarted"].get<bool>());
    EXPECT_EQ(branch["restart_step"], whole["production_start_step"]);
    EXPECT_EQ(branch["end_step"], whole["end_step"]);
    std::string fa, fb;
    EXPECT_TRUE(vd::DemSystem::load_checkpoint(a / "dem.ckpt", {}, &fa)
                    .bitwise_equal(vd::DemSystem::load_checkpoint(b / "dem.ckpt", {}, &fb)))
        << amplitude;
    EXPECT_EQ(fa, fb);
    for (const char* name : {"energies.csv", "contacts.csv", "fields.csv", "probes.csv",
                             "fluid.csv", "particles.pvd", "dem.ckpt.json"})
      EXPECT_EQ(slurp(a / name), slurp(b / name)) << name << ", A = " << amplitude;
    EXPECT_EQ(whole["final"], branch["final"]);
    // The branch's own checkpoint (piston on) keeps its piston: another frequency is refused.
    expect_refused(scene("2", amplitude, "0.03"), b, b / "dem.ckpt",
                   "base.frequency = 20 Hz) differs from the scene's");
    fs::remove_all(a);
    fs::remove_all(b);
  }
  // 3 mm needs a second cell below the piston: another grid, refused.
  const fs::path c = temp_dir("deeper");
  expect_refused(scene("2", "3e-3", "0.02"), c, start / "dem.ckpt", "the checkpoint's fluid");
  fs::remove_all(c);
  fs::remove_all(start);
}

// SIGINT/SIGTERM (issue 9): the run stops at the next output event with a checkpoint, exit
// code 4 and the restart command; the restart continues bitwise to the uninterrupted end.
TEST(DemCommand, InterruptWritesACheckpointAndTheRestartIsBitwise) {
  const fs::path a = temp_dir("int_whole"), b = temp_dir("int_split");
  run(bed(), a);
  std::ostringstream out, err;
  voidwave::request_interrupt(SIGTERM);
  const int code = voidwave::dem_command(bed(), b.string(), "", true, out, err);
  voidwave::clear_interrupt();
  EXPECT_EQ(code, voidwave::kExitInterrupted);
  EXPECT_NE(err.str().find("dem: stopped by SIGTERM"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("--restart " + (b / "dem.ckpt").string()), std::string::npos)
      << err.str();
  const nlohmann::json stopped = nlohmann::json::parse(out.str());
  EXPECT_EQ(stopped["status"], "interrupted");
  const nlohmann::json whole = nlohmann::json::parse(slurp(a / "summary.json"));
  EXPECT_LT(stopped["end_step"].get<std::int64_t>(), whole["end_step"].get<std::int64_t>());
  // Issue 19: the signal is acted on inside the settle phase, after its first piece: the
  // smaller of stop_check_steps (a fifth of a second of one core) and the settle chunk
  // (dem.settle_check_interval = 0.05 s, 31088 steps: the 64 beads' piece is 46875).
  const std::int64_t piece = vd::stop_check_steps(whole["particles"].get<std::size_t>());
  const std::int64_t chunk = std::llround(0.05 / whole["derived"]["time_step"].get<double>());
  ASSERT_LT(chunk, whole["settle"]["steps"].get<std::int64_t>());
  EXPECT_EQ(stopped["end_step"].get<std::int64_t>(), std::min(piece, chunk));
  const nlohmann::json meta = nlohmann::json::parse(slurp(b / "dem.ckpt.json"));
  EXPECT_EQ(meta["phase"], "settle");
  EXPECT_EQ(meta["settle"]["steps"].get<std::int64_t>(), std::min(piece, chunk));
  const nlohmann::json resumed = run(bed(), b, (b / "dem.ckpt").string());
  EXPECT_EQ(resumed["settle"]["steps"], whole["settle"]["steps"]);
  EXPECT_EQ(resumed["settle"]["kinetic_energy"], whole["settle"]["kinetic_energy"]);
  EXPECT_EQ(slurp(b / "settled.data"), slurp(a / "settled.data"));
  EXPECT_TRUE(vd::DemSystem::load_checkpoint(a / "dem.ckpt")
                  .bitwise_equal(vd::DemSystem::load_checkpoint(b / "dem.ckpt")));
  fs::remove_all(a);
  fs::remove_all(b);
}
