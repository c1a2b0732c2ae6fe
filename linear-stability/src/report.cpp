#include "voidwave/stability/report.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"

namespace voidwave {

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
  const TwoFluidColumn& col = g.column();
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

}  // namespace voidwave
