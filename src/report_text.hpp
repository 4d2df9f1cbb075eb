#pragma once
// Internal: the wording rules of the reproduction report (src/reproduce.cpp) that its
// tests check value by value.
#include <string>

#include "blowout/simulator.hpp"

namespace blowout::detail {

// The change from `before` to `now` as text: "+12%", "-3%", "0%" (a change that rounds
// to zero has no sign); growth beyond +300% (both of one sign) as the factor to two
// significant figures, "×4.3", "×620" (a percentage such as +61829% would claim digits
// that the numbers beside it do not have); "n/a" from 0.
std::string relative_change(double now, double before);

// Whether mb is the mirror image of ma: every metric the same to 1e-9 of its size, but
// those of a side, which change sign (y, the heading, the final lateral offset and
// heading error), and the detected wheel, which changes side.
bool mirrored_metrics(const Metrics& ma, const Metrics& mb);

}  // namespace blowout::detail
