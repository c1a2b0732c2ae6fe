// Error types of the DEM library (STYLE.md habit 4).
//   ParameterError   bad input at construction: names field, value and rule.
//   SimulationError  numerical trouble during a run (NaN, overlap > d/2, a particle
//                    leaving the container): names step, particle id and likely cause.
//   CheckpointError  unreadable / inconsistent checkpoint file, I/O failures.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace voidwave::dem {

class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, std::int64_t step, std::int64_t particle_id)
      : std::runtime_error(what), step_(step), particle_id_(particle_id) {}
  std::int64_t step() const { return step_; }
  std::int64_t particle_id() const { return particle_id_; }  // -1: not particle-specific

 private:
  std::int64_t step_;
  std::int64_t particle_id_;
};

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace voidwave::dem
