#pragma once
// The three error channels of STYLE.md habit 4:
//  - bugs: assert();
//  - bad input: InputError, thrown at parse or construction, message names the source
//    (file:line or --set), the key, the value and the allowed range; exit code 2;
//  - numerical trouble: NumericalError at library boundaries (a root that does not
//    exist, a solver that failed), exit code 3.
// A run stopped by SIGINT or SIGTERM (common/interrupt.hpp) after writing its final
// checkpoint and outputs exits with code 4: not a failure of the run, and restartable
// (the message says how). A process killed by a signal it did not handle (SIGKILL, a
// second SIGINT) gets the shell's 128 + signal instead.
#include <stdexcept>
#include <string>

namespace voidwave {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitInputError = 2;
inline constexpr int kExitNumericalError = 3;
inline constexpr int kExitInterrupted = 4;

}  // namespace voidwave
