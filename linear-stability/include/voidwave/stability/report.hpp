#pragma once
// The typed results of `voidwave stability` (local, PHYSICS.md §6) and the forced-response
// table of `voidwave stability global`: what the command prints, writes and returns as JSON.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "voidwave/stability/global.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/stability/map.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::stability {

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
// What `voidwave stability` prints: the uniform state, its waves and the forced k+ table.
std::string text_report(const LocalStability& s, const std::string& source);

// The forced response of the global operator as CSV (height above the piston, base phi,
// amplitude and phase of phi and of v); `provenance` goes into the header.
std::string forced_response_csv(const GlobalAnalysis& g, const ForcedResponse& r, double frequency,
                                const std::string& provenance);

// `voidwave stability global`: the finite piston bed's base state, its `mode_count` least
// stable modes, and its forced response at each frequency (piston amplitude `amplitude`, or
// 1 m where it is 0: the response is linear) beside the uniform bed's k+.
struct GlobalForcing {
  double frequency;   // f [Hz]
  double amplitude;   // the piston's [m]
  std::string csv;    // forced_response_csv
  SpatialMode local;  // the uniform bed's downstream branch k+ at f
};
struct GlobalStability {
  double base_residual;  // max |dv/dt| of the base state [m/s^2]
  std::vector<GlobalMode> modes;
  std::vector<GlobalForcing> forcing;
};
// Throws InputError naming `source` for a periodic column, an ill-posed bed or a frequency
// outside (0, inf); `log` gets a line before each long phase (base state, eigenvalues).
GlobalStability global_stability(const twofluid::TwoFluidRun& run,
                                 const std::vector<double>& frequencies, double amplitude,
                                 int mode_count, const std::string& source,
                                 const std::string& provenance, std::ostream& log);
// The forced-response file name of frequency f ("forced-2Hz.csv").
std::string forced_response_file_name(double frequency);
// global.json's fields (the CSVs named in `dir`) and the text `voidwave stability global` prints.
nlohmann::json to_json(const GlobalStability& g, const std::filesystem::path& dir);
std::string text_report(const GlobalStability& g, const std::string& source,
                        const std::filesystem::path& dir);

}  // namespace voidwave::stability
