#pragma once
// Named cars (vehicle.preset): the scenario a preset starts from. Their numbers and
// sources: docs/presets.md.
#include "blowout/params.hpp"

namespace blowout {

// The paper configuration with the preset's body, wheels, tyres and brake split.
// Preset::Paper is Scenario{}. The Magic Formula tyres of the other presets are read
// from the shipped builtin:pac2002_commonroad.tir.
Scenario preset_scenario(Preset preset);

}  // namespace blowout
