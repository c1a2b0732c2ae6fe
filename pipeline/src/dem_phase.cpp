// Phase 1 of the study (study.cpp): the DEM ensemble, every (U, f, member) run planned with
// its scene, hash and directory, the runs of one member at several frequencies sharing one
// settle and fluidize run, and run side by side on the cores.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <ostream>
#include <set>
#include <tuple>

#include "study_state.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/scene.hpp"

namespace voidwave::pipeline {
namespace {

// The DEM step, explicit in every run's scene when the study's scene gives neither
// dem.steps_per_collision nor dem.time_step: a run's scene.toml and hash carry the N it ran
// at, so a study directory made at another default (N = 50 until 2026-12-25) is not read
// back as this one's runs (their hashes, and so their directories, differ).
std::vector<std::string> dem_step_sets(const Study& s) {
  if (s.scene.has("dem.steps_per_collision") || s.scene.has("dem.time_step")) return {};
  return {"dem.steps_per_collision=" + tag(dem::IntegrationParameters{}.steps_per_collision)};
}

// The lowest face of a run's fluid grid [m] (0 for a dry scene): the one thing the piston's
// amplitude changes before the piston starts (coupling.hpp, one cell below -A).
double grid_bottom(const Scene& scene) {
  const dem::DemScene ds = dem::dem_scene_from_scene(scene);
  if (!ds.fluid) return 0.0;
  return dem::coupling_parameters(
             ds.parameters, dem::derive_contact_constants(ds.parameters).time_step, ds.coupling)
      .grid_bottom;
}

// Runs of one U and member on one fluid grid (the frequencies of a study; in the linear
// study their amplitudes too, all below a cell) share their settle and fluidize phases,
// which the piston does not touch (it starts at S): one dem.duration = 0 run (the unit's
// start) ends at S with a checkpoint, and each run begins its production from it
// (--restart), bitwise the run it would be alone (tests/dem/dem_command_test.cpp,
// tests/pipeline/pipeline_test.sh). A run alone (one frequency) is its own unit. A unit
// runs on one rank (two would compute its start twice); with fewer such units than ranks
// (the smoke size under mpirun), a rank would idle, so every run is its own unit.
// GRID_BOTTOMS: each run's grid_bottom.
void share_starts(Study& s, const std::vector<double>& grid_bottoms) {
  std::map<std::tuple<double, double, int>, std::vector<std::size_t>> units;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const DemRun& r = s.runs[i];
    units[{r.velocity, grid_bottoms[i], r.member}].push_back(i);
  }
  if (static_cast<int>(units.size()) < s.ranks.size()) {
    for (std::size_t i = 0; i < s.runs.size(); ++i) s.runs[i].unit = static_cast<int>(i);
    return;
  }
  int unit = 0;
  for (const auto& [key, members] : units) {
    for (std::size_t i : members) s.runs[i].unit = unit;
    ++unit;
    if (members.size() < 2) continue;
    DemRun st = s.runs[members.front()];
    st.frequency = std::nan("");
    st.sets = {"fluid.superficial_velocity=" + tag(st.velocity),
               "dem.seed=" + std::to_string(s.seed0 + st.member), "dem.duration=0"};
    if (s.request.study == StudyKind::linear)
      st.sets.push_back("base.amplitude=" + tag(st.amplitude));
    for (const std::string& set : dem_step_sets(s)) st.sets.push_back(set);
    st.hash = Scene::from_file(s.scene_file, st.sets).hash();
    st.label = "dem U=" + tag(st.velocity) + " member " + std::to_string(st.member) +
               ": settle and fluidize";
    std::string name = "U";  // built up: GCC 12's -Wrestrict misfires on "U" + std::string
    name += tag(st.velocity) + "-m" + std::to_string(st.member) + "-start-" + st.hash;
    st.dir = s.root / "dem" / name;
    for (std::size_t i : members) s.runs[i].start = static_cast<int>(s.starts.size());
    s.starts.push_back(st);
  }
}

// Whether run R is this rank's (its unit dealt round robin).
bool mine_here(const Study& s, const DemRun& r) {
  return r.unit % s.ranks.size() == s.ranks.rank();
}

StepSpec dem_step(const DemRun& r, std::vector<std::string> args) {
  return {r.label, r.dir, r.hash, std::move(args)};
}

// Whether run R has yet to begin its production from its unit's start: not done, and
// no checkpoint of its own to continue from.
bool needs_start(const DemRun& r) {
  return r.start >= 0 && !Steps::done(dem_step(r, {})) && !fs::exists(r.dir / "dem.ckpt");
}

}  // namespace

void plan_dem_runs(Study& s, Steps& steps, std::ostream& err) {
  std::vector<double> grid_bottoms;
  const std::vector<std::string> step_sets = dem_step_sets(s);
  for (double u : s.velocities)
    for (double f : s.freqs)
      for (int m = 0; m < s.members; ++m) {
        DemRun r{u, f, case_amplitude(s, u, f), m, "", "", {}, {}, json()};
        r.sets = {"fluid.superficial_velocity=" + tag(u), "base.frequency=" + tag(f),
                  "dem.seed=" + std::to_string(s.seed0 + m)};
        if (s.request.study == StudyKind::linear)
          r.sets.push_back("base.amplitude=" + tag(r.amplitude));
        for (const std::string& set : step_sets) r.sets.push_back(set);
        const Scene scene = Scene::from_file(s.scene_file, r.sets);
        r.hash = scene.hash();
        grid_bottoms.push_back(grid_bottom(scene));
        r.label = "dem U=" + tag(u) + " f=" + tag(f) + " member " + std::to_string(m);
        std::string name = "U";
        name += tag(u) + "-f" + tag(f) + "-m" + std::to_string(m) + "-" + r.hash;
        r.dir = s.root / "dem" / name;
        s.runs.push_back(r);
      }
  share_starts(s, grid_bottoms);
  if (s.ranks.rank() == 0)
    err << "pipeline: " << s.runs.size() << " CFD-DEM runs (" << s.velocities.size() << " U x "
        << s.freqs.size() << " f x " << s.members << " members) of " << s.scene.source()
        << ", size " << s.request.size << ", " << s.ranks.size() << " rank(s); output in "
        << s.root.string() << "\n";
  // The study's steps, for its progress line: this rank's DEM runs; on rank 0 everything
  // after them, with the held-out case's models for the two other fits (an upper bound: a
  // failed fit or model run skips its own).
  std::set<int> starts;  // the shared starts still needed here
  int mine = 0;
  for (const DemRun& r : s.runs) {
    mine += mine_here(s, r);
    if (mine_here(s, r) && needs_start(r)) starts.insert(r.start);
  }
  steps.plan("dem", mine + static_cast<int>(starts.size()));
  if (s.ranks.rank() == 0) {
    const int cases = static_cast<int>(s.velocities.size() * s.freqs.size()),
              held = static_cast<int>(s.velocities.size());
    steps.plan("analyze", static_cast<int>(s.runs.size()) + cases + 2 * held);
    steps.plan("fit", 3);
    steps.plan("twofluid", cases + 2 * held);
    steps.plan("stability",
               2 * held + 1 + 2 * held);  // local and global per U, the map, held-out locals
  }
}

// This rank's DEM runs (their units dealt round robin), its needed starts first, side by
// side: this rank's share of the cores, one member per core when there are as many members
// as cores (a 2500-bead member runs 1.6x more members per hour that way than one
// multithreaded member at a time, results/ensemble-throughput/), the cores split over the
// members otherwise. dem.threads changes no result (bitwise), so it is not part of a run's
// hash.
int run_dem_phase(const Study& s, Steps& steps, std::string& failure, std::ostream& err) {
  // This rank's starts that one of its runs still needs, then its runs.
  std::vector<bool> needed(s.starts.size(), false);
  std::vector<const DemRun*> mine;
  std::vector<bool> from_start;  // mine[k] begins from its unit's start
  for (const DemRun& r : s.runs) {
    if (!mine_here(s, r)) continue;
    mine.push_back(&r);
    from_start.push_back(needs_start(r));
    if (from_start.back()) needed[static_cast<std::size_t>(r.start)] = true;
  }
  std::vector<const DemRun*> starts;
  for (std::size_t i = 0; i < s.starts.size(); ++i)
    if (needed[i]) starts.push_back(&s.starts[i]);
  const int share = std::max(1, available_cores() / s.ranks.size());
  const int jobs = std::max(
      1, std::min(s.request.jobs > 0 ? s.request.jobs : share, static_cast<int>(mine.size())));
  const int threads = std::max(1, share / jobs);
  auto step = [&](const DemRun& r, const fs::path& restart) {
    std::vector<std::string> args = with_sets({"dem", s.scene_file.string()}, r.sets);
    args.insert(args.end(), {"--set", "dem.threads=" + std::to_string(threads)});
    if (!restart.empty()) args.insert(args.end(), {"--restart", restart.string()});
    args.insert(args.end(), {"--out", r.dir.string(), "--json"});
    return dem_step(r, args);
  };
  const std::string said = steps.prefix();
  err << said << mine.size() << " CFD-DEM run(s) here";
  if (!starts.empty()) err << " from " << starts.size() << " shared settle and fluidize run(s)";
  err << ", " << jobs << " side by side on " << threads << " thread(s) each (" << share
      << " core(s); --jobs)\n";
  const auto dem_start = std::chrono::steady_clock::now();
  int status = 0;
  auto note_failure = [&](const StepSpec& spec, const StepOutcome& o) {
    if (o.skipped || o.code == 0 || status != 0) return;
    status = o.code;
    failure = spec.label + ": " + o.last_error + " (log " + (spec.dir / "step.log").string() + ")";
  };
  std::vector<StepSpec> specs;
  for (const DemRun* r : starts) specs.push_back(step(*r, {}));
  const std::vector<StepOutcome> started = steps.run_side_by_side(specs, jobs, false);
  for (std::size_t k = 0; k < specs.size(); ++k) note_failure(specs[k], started[k]);
  specs.clear();
  // After a failed start its runs wait for a rerun.
  for (std::size_t k = 0; k < mine.size() && status == 0; ++k) {
    const DemRun& r = *mine[k];
    const bool own = fs::exists(r.dir / "dem.ckpt") && !fs::exists(r.dir / "step.json");
    const fs::path from = own ? r.dir / "dem.ckpt"
                          : from_start[k]
                              ? s.starts[static_cast<std::size_t>(r.start)].dir / "dem.ckpt"
                              : fs::path();
    specs.push_back(step(r, from));
  }
  const std::vector<StepOutcome> dem_outcomes = steps.run_side_by_side(specs, jobs, false);
  const double dem_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - dem_start).count();
  int computed_members = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const StepOutcome& o = dem_outcomes[k];
    computed_members += !o.cached && !o.skipped && o.code == 0;
    note_failure(specs[k], o);
  }
  if (interrupted()) status = kExitInterrupted;
  // Members per hour is what the statistics cost (issue 18): the DEM phase's rate.
  if (computed_members > 0)
    err << said << "DEM phase: " << computed_members << " member(s) in " << fmt(dem_wall, 3)
        << " s wall, " << fmt(computed_members * s.duration / dem_wall, 3)
        << " member-simulated s per wall s\n";
  return status;
}

}  // namespace voidwave::pipeline
