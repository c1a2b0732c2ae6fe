#pragma once
// Stability maps: any two numeric scene keys swept on a grid; at each point the local
// analysis of PHYSICS.md §6 (classification, and the spatial branch at the forcing
// frequency). The scene is read and validated once; each point only resets numbers.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "voidwave/stability/local.hpp"

namespace voidwave {
class Scene;
}  // namespace voidwave

namespace voidwave::stability {

// Everything the local analysis reads from a scene, as numbers.
struct LocalInputs {
  Suspension suspension;
  twofluid::Closures closures;
  double superficial_velocity;            // U [m/s]
  double forcing_frequency;               // f [Hz]; NaN when the scene has no [base]
  bool derived_richardson_zaki_exponent;  // n from the correlation, recomputed per point
};
LocalInputs local_inputs_from_scene(const Scene& scene);

// Sets one numeric scene key; throws InputError (naming `origin`) when the key is unknown,
// out of range, not numeric, or does not apply to the scene's closure models.
void set_number(LocalInputs& inputs, std::string_view key, double value, std::string_view origin);

struct MapAxis {
  std::string key;
  double lo, hi;
  int count;
  double value(int j) const { return count == 1 ? lo : lo + (hi - lo) * j / (count - 1); }
};
// "KEY=LO:HI:N", e.g. "fluid.superficial_velocity=0.012:0.06:100".
MapAxis parse_map_axis(std::string_view spec, std::string_view flag);

// Codes written to the CSV: the Classification values, then 4 = no uniform state.
inline constexpr int kNoUniformState = 4;

struct MapPoint {
  double x, y;
  int classification;           // Classification as int, or kNoUniformState
  double solid_fraction;        // phi0
  double wavenumber;            // Re k+ at the forcing frequency [1/m]
  double spatial_growth_rate;   // -Im k+ [1/m]
  double phase_speed;           // omega / Re k+ [m/s]
  double absolute_growth_rate;  // Im omega0 [1/s]
  double wallis_margin;         // (P'_Wallis - P') / P'_Wallis [-]: > 0 long waves unstable
};

MapPoint evaluate_map_point(LocalInputs inputs, const MapAxis& x, int i, const MapAxis& y, int j);

struct MapResult {
  std::vector<MapPoint> points;  // x-major: points[i * y.count + j]
  double seconds;                // wall time of the sweep
  int threads;
};
// Refuses maps too large to hold, before any work (compute_map calls it first).
// Memory: the MapPoint results (72 B a point) and map.csv (<= 150 B a point: nine numbers
// of 9 significant digits), held up to three times while it is built and copied: ~520 B a
// point at the peak, an upper bound (measured on the seed's (U, f) map of 10^6 points:
// 246 MiB peak, 87.5 B a point of map.csv). Work: 1.4e5 to 2e5 points/s per core (measured,
// same map, 2 threads). Limits: kMapMaxPoints (10^7 points: up to 1.5 GB of map.csv, about
// a minute of one core) and half the machine's physical memory.
inline constexpr double kMapMaxPoints = 1e7;
inline constexpr double kMapBytesPerPoint = 72.0 + 3.0 * 150.0;  // peak memory [B]
inline constexpr double kMapCsvBytesPerPoint = 150.0;            // map.csv, at most [B]
inline constexpr double kMapPointsPerCoreSecond = 1.4e5;         // measured, seed scene
// Throws InputError with the estimate ("... 1e+10 points would need ~4.8e+03 GiB ...; the
// limit is ...; use fewer points") when x.count * y.count exceeds kMapMaxPoints or the
// memory estimate exceeds memory_limit_bytes (<= 0: no memory limit).
void require_map_fits(const MapAxis& x, const MapAxis& y, double memory_limit_bytes);

// Throws InputError (require_map_fits, with half the physical memory) before any work.
MapResult compute_map(const LocalInputs& base, const MapAxis& x, const MapAxis& y);

std::string map_csv(const MapResult& r, const MapAxis& x, const MapAxis& y, const Scene& scene);

// The sweep's summary written beside map.csv (at `csv`): points, time, rate, and the count
// of each classification; and the one line `voidwave stability map` prints of it.
nlohmann::json to_json(const MapResult& r, const std::string& csv);
std::string text_summary(const MapResult& r, const std::string& csv);

}  // namespace voidwave::stability
