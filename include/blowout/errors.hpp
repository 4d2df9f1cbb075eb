#pragma once
// The two kinds of failure the library reports. The command line prints the message
// and exits with 2 (InputError) or 1 (SimulationError).
#include <stdexcept>

namespace blowout {

// Bad input: a one-line message naming the file, line and key, what is wrong and
// what is allowed.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that cannot go on (a state became NaN, the step size collapsed, the load loop
// did not converge); the message says at what time and which quantity.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace blowout
