#pragma once
// The typed results of `voidwave stability` (local, PHYSICS.md §6) and the forced-response
// table of `voidwave stability global`: what the command prints, writes and returns as JSON.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "voidwave/stability/global.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/stability/map.hpp"

namespace voidwave {

// The downstream branch k+ at one forcing frequency (Briggs–Bers).
struct ForcedWavenumber {
  double frequency;            // f [Hz]
  double wavenumber;           // Re k+ [1/m]
  double wavenumber_im;        // Im k+ [1/m]
  double spatial_growth_rate;  // -Im k+ [1/m]
  double phase_speed;          // 2 pi f / Re k+ [m/s]
  bool pinched;                // k+ met k- (absolute instability)
};

struct LocalStability {
  UniformBed bed;
  double terminal_velocity;                                  // Di Felice V_t [m/s]
  double nu, tau;                                            // the coefficients of (D) [m^2/s], [s]
  double dynamic_wave_speed_plus, dynamic_wave_speed_minus;  // c+, c- [m/s]
  double wallis_threshold, hyperbolicity_threshold;          // on P' [Pa]
  GrowthMaximum max_growth;
  double short_wave_growth_rate;  // b/nu [1/s]
  double neutral_wavenumber;      // k_c [1/m] (NaN where not defined)
  AbsoluteMode absolute;
  Classification classification;
  std::vector<ForcedWavenumber> forcing;
};

// The local analysis of the scene's uniform bed: throws InputError (naming `source`) when the
// bed is ill-posed, and for a frequency outside (0, inf) (naming --frequencies).
LocalStability local_stability(const LocalInputs& in, const std::vector<double>& frequencies,
                               const std::string& source);
// Every field, in SI units; NaN/inf as null.
nlohmann::json to_json(const LocalStability& s);

// The forced response of the global operator as CSV (height above the piston, base phi,
// amplitude and phase of phi and of v); `provenance` goes into the header.
std::string forced_response_csv(const GlobalAnalysis& g, const ForcedResponse& r, double frequency,
                                const std::string& provenance);

}  // namespace voidwave
