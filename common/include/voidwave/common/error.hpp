#pragma once
// The three error channels of STYLE.md habit 4:
//  - bugs: assert();
//  - bad input: InputError, thrown at parse or construction, message names the source
//    (file:line or --set), the key, the value and the allowed range; exit code 2;
//  - numerical trouble: NumericalError at library boundaries (a root that does not
//    exist, a solver that failed), exit code 3.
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

}  // namespace voidwave
