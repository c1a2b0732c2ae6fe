#include "voidwave/stability/report.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"

namespace voidwave::stability {

LocalStability local_stability(const LocalInputs& in, const std::vector<double>& frequencies,
                               const std::string& source) {
  const UniformBed bed = uniform_bed(in.suspension, in.closures, in.superficial_velocity);
  const LocalDispersion d(bed);
  require_well_posed(d, source);
  LocalStability s{bed,
                   difelice_terminal_velocity(in.suspension),
                   d.nu(),
                   d.tau(),
                   d.dynamic_wave_speed_plus(),
                   d.dynamic_wave_speed_minus(),
                   d.wallis_threshold(),
                   d.hyperbolicity_threshold(),
                   d.max_temporal_growth(),
                   d.b() / d.nu(),
                   d.neutral_wavenumber(),
                   d.absolute_mode(),
                   d.classify(),
                   {}};
  for (double f : frequencies) {
    if (!(f > 0.0) || !std::isfinite(f))
      throw InputError("--frequencies: " + fmt(f) + " Hz is out of range: allowed (0, inf)");
    const double omega = 2.0 * std::numbers::pi * f;
    const SpatialMode m = d.downstream_wavenumber(omega);
    s.forcing.push_back({f, m.wavenumber.real(), m.wavenumber.imag(), m.spatial_growth_rate(),
                         omega / m.wavenumber.real(), m.pinched});
  }
  return s;
}

nlohmann::json to_json(const LocalStability& s) {
  nlohmann::json forcing = nlohmann::json::array();
  for (const ForcedWavenumber& f : s.forcing)
    forcing.push_back({{"frequency", f.frequency},
                       {"wavenumber", f.wavenumber},
                       {"spatial_growth_rate", f.spatial_growth_rate},
                       {"phase_speed", f.phase_speed},
                       {"wavenumber_im", f.wavenumber_im},
                       {"pinched", f.pinched}});
  const UniformBed& bed = s.bed;
  return {{"terminal_velocity", s.terminal_velocity},
          {"phi0", bed.solid_fraction},
          {"interstitial_velocity", bed.interstitial_velocity},
          {"kinematic_wave_speed", bed.kinematic_wave_speed},
          {"slip_exponent", bed.slip_exponent},
          {"rho1", bed.rho1},
          {"rho2", bed.rho2},
          {"pressure_slope", bed.pressure_slope},
          {"particle_viscosity", bed.particle_viscosity},
          {"nu", s.nu},
          {"tau", s.tau},
          {"dynamic_wave_speed_plus", s.dynamic_wave_speed_plus},
          {"dynamic_wave_speed_minus", s.dynamic_wave_speed_minus},
          {"wallis_threshold", s.wallis_threshold},
          {"hyperbolicity_threshold", s.hyperbolicity_threshold},
          {"max_temporal_growth_rate", s.max_growth.rate},
          {"wavenumber_at_max_growth", number_or_null(s.max_growth.wavenumber)},
          {"short_wave_growth_rate", s.short_wave_growth_rate},
          {"neutral_wavenumber", number_or_null(s.neutral_wavenumber)},
          {"absolute_frequency_re", s.absolute.frequency.real()},
          {"absolute_frequency_im", s.absolute.frequency.imag()},
          {"absolute_wavenumber_re", s.absolute.wavenumber.real()},
          {"absolute_wavenumber_im", s.absolute.wavenumber.imag()},
          {"classification", std::string(to_string(s.classification))},
          {"forcing", forcing}};
}

std::string forced_response_csv(const GlobalAnalysis& g, const ForcedResponse& r, double frequency,
                                const std::string& provenance) {
  const twofluid::TwoFluidColumn& col = g.column();
  std::ostringstream csv;
  csv << "# voidwave stability global: forced response at f = " << frequency
      << " Hz, A = " << r.amplitude << " m (linear), " << provenance << "\n"
      << "# piston frame: height above the piston [m]; phi = phi_base + Re[x exp(-i 2 pi f t)]\n"
      << "height,base_solid_fraction,amplitude,phase,velocity_amplitude,velocity_phase\n"
      << std::setprecision(9);
  for (int i = 0; i < col.cells(); ++i)
    csv << col.cell_centre(i) << ',' << g.base_state()[2 * i] << ','
        << std::abs(r.solid_fraction[i]) << ',' << std::arg(r.solid_fraction[i]) << ','
        << std::abs(r.particle_velocity[i]) << ',' << std::arg(r.particle_velocity[i]) << '\n';
  return csv.str();
}

GlobalStability global_stability(const twofluid::TwoFluidRun& run,
                                 const std::vector<double>& frequencies, double amplitude,
                                 int mode_count, const std::string& source,
                                 const std::string& provenance, std::ostream& log) {
  if (run.column.boundary != twofluid::Boundary::piston)
    throw InputError(
        source +
        ": stability global analyses the finite piston bed: set twofluid.boundary = \"piston\"");
  const LocalDispersion local(
      uniform_bed(run.column.suspension, run.column.closures, run.column.superficial_velocity));
  require_well_posed(local, source);
  log << "stability global: base state of the unforced bed (" << run.column.cells << " cells, "
      << to_string(run.column.scheme) << ") by time integration of the twofluid model...\n";
  const GlobalAnalysis g(run.column, run.uniform_solid_fraction, run.solid_height, run.integrator);
  log << "  base state residual max |dv/dt| = " << fmt(g.base_residual(), 3) << " m/s^2\n";
  GlobalStability s{g.base_residual(), {}, {}};
  if (mode_count > 0) {
    log << "  eigenvalues of the " << g.column().size() << " x " << g.column().size()
        << " global operator...\n";
    s.modes = g.leading_modes(mode_count);
  }
  for (double f : frequencies) {
    if (!(f > 0.0))
      throw InputError("--frequencies: " + fmt(f) + " Hz is out of range: allowed (0, inf)");
    const ForcedResponse r = g.forced_response(amplitude > 0.0 ? amplitude : 1.0, f);
    s.forcing.push_back({f, r.amplitude, forced_response_csv(g, r, f, provenance),
                         local.downstream_wavenumber(2.0 * std::numbers::pi * f)});
  }
  return s;
}

std::string forced_response_file_name(double frequency) {
  return "forced-" + fmt(frequency, 4) + "Hz.csv";
}

std::string text_report(const LocalStability& r, const std::string& source) {
  std::ostringstream o;
  const UniformBed& bed = r.bed;
  o << "voidwave stability: " << source << "\n\n"
    << "uniform state (PHYSICS.md §3, §6)\n"
    << "  terminal velocity V_t        " << fmt(r.terminal_velocity) << " m/s\n"
    << "  solid fraction phi0          " << fmt(bed.solid_fraction) << "\n"
    << "  interstitial velocity u0     " << fmt(bed.interstitial_velocity) << " m/s\n"
    << "  kinematic wave speed c_k     " << fmt(bed.kinematic_wave_speed) << " m/s\n"
    << "  slip exponent m              " << fmt(bed.slip_exponent) << "\n"
    << "  P'(phi0), mu_p(phi0)         " << fmt(bed.pressure_slope) << " Pa, "
    << fmt(bed.particle_viscosity) << " Pa s\n"
    << "waves\n"
    << "  dynamic wave speeds c+, c-   " << fmt(r.dynamic_wave_speed_plus) << ", "
    << fmt(r.dynamic_wave_speed_minus) << " m/s\n"
    << "  Wallis threshold on P'       " << fmt(r.wallis_threshold)
    << " Pa (long waves unstable below)\n"
    << "  hyperbolicity threshold      " << fmt(r.hyperbolicity_threshold)
    << " Pa (ill-posed below)\n"
    << "  neutral wavenumber k_c       " << fmt(r.neutral_wavenumber) << " 1/m\n"
    << "  max temporal growth          " << fmt(r.max_growth.rate)
    << " 1/s at k = " << fmt(r.max_growth.wavenumber) << " 1/m\n"
    << "  absolute frequency omega0    " << fmt(r.absolute.frequency.real()) << " + "
    << fmt(r.absolute.frequency.imag()) << " i rad/s\n"
    << "  classification               " << to_string(r.classification) << "\n";
  if (!r.forcing.empty()) {
    o << "forced response, downstream branch k+ (Briggs–Bers)\n"
      << "  f [Hz]      Re k+ [1/m]   -Im k+ [1/m]   phase speed [m/s]\n";
    for (const ForcedWavenumber& f : r.forcing)
      o << "  " << std::setw(10) << fmt(f.frequency) << "  " << std::setw(12) << fmt(f.wavenumber)
        << "  " << std::setw(13) << fmt(f.spatial_growth_rate) << "  " << std::setw(12)
        << fmt(f.phase_speed) << (f.pinched ? "  (pinched: absolute)" : "") << "\n";
  }
  return o.str();
}

nlohmann::json to_json(const GlobalStability& g, const std::filesystem::path& dir) {
  nlohmann::json modes = nlohmann::json::array();
  for (const GlobalMode& m : g.modes)
    modes.push_back({{"frequency_re", m.frequency.real()},
                     {"growth_rate", m.frequency.imag()},
                     {"bed_fraction", m.bed_fraction}});
  nlohmann::json forced = nlohmann::json::array();
  for (const GlobalForcing& f : g.forcing)
    forced.push_back({{"frequency", f.frequency},
                      {"amplitude", f.amplitude},
                      {"csv", (dir / forced_response_file_name(f.frequency)).string()},
                      {"local_spatial_growth_rate", f.local.spatial_growth_rate()},
                      {"local_wavenumber", f.local.wavenumber.real()}});
  return {{"base_residual", g.base_residual}, {"modes", modes}, {"forced", forced}};
}

std::string text_report(const GlobalStability& g, const std::string& source,
                        const std::filesystem::path& dir) {
  std::ostringstream o;
  o << "voidwave stability global: " << source << "\n";
  if (!g.modes.empty()) {
    o << "least stable global modes (omega = Re + i growth)\n";
    for (const GlobalMode& m : g.modes)
      o << "  " << std::setw(12) << fmt(m.frequency.real()) << " rad/s   growth " << std::setw(12)
        << fmt(m.frequency.imag()) << " 1/s   in bed " << fmt(m.bed_fraction, 3) << "\n";
  }
  for (const GlobalForcing& f : g.forcing)
    o << "forced response at " << fmt(f.frequency)
      << " Hz: " << (dir / forced_response_file_name(f.frequency)).string()
      << " (local branch: -Im k+ = " << fmt(f.local.spatial_growth_rate()) << " 1/m)\n";
  return o.str();
}

}  // namespace voidwave::stability
