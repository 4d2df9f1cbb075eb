#pragma once
// `blowout tyre`: one wheel's steady-state tyre forces (wheel_tyre_force in vehicle.hpp)
// tabulated at the rows of a CSV file, and the grid of the usual curves for plotting.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "blowout/vehicle.hpp"

namespace blowout {

// The wheel named "FL", "FR", "RL" or "RR"; an InputError names the allowed ones.
int parse_wheel(std::string_view name);

// A tyre point's quantities, and why a value of one is not a point's, empty when it is:
// Fz_N in [0, 1e6] (N; beyond, no tyre's, and the formulas overflow), sx and sy within
// -1e6..1e6 (sy = tan(alpha): 89.99994 deg), progress in [0, 1]; each finite.
enum class TyrePointQuantity { Fz, Sx, Sy, Progress };
std::string tyre_point_problem(TyrePointQuantity q, double v);

// Reads the points file: a header with the columns Fz_N, sx, sy and optionally progress
// (the blow-out progress 0..1, as if this wheel burst), in any order, then one row a
// point. Returns the output CSV: the input columns and Fx_N, Fy_N (N, wheel frame).
// Bad input (a missing file, an unknown or missing column, a row with the wrong number of
// fields, a non-number, Fz < 0, progress outside [0, 1], a header without rows) throws
// an InputError naming the file, line and column.
std::string tyre_points_csv(const Model& model, int wheel, const std::filesystem::path& points);

// The grid `blowout tyre --plot` draws (tools/plot_tyre.py), one row a point, columns
// curve,state,load_factor,alpha_deg,Fz_N,sx,sy,Fx_N,Fy_N:
//   curve 0: Fx against sx in [-0.3, 1] (sy = 0),
//   curve 1: Fy against the slip angle in [-15, 15] deg (sx = 0),
//            both at 0.5, 1 and 1.5 times the wheel's static load (load_factor);
//   curve 2: the combined-slip envelope at the static load: slip angles 1, 2, 4, 8 deg
//            (alpha_deg), sx swept over [-0.3, 1].
// state 0 is the nominal tyre; with a progress, state 1 rows give the tyre as if it burst,
// at that progress.
std::string tyre_curves_csv(const Model& model, int wheel, std::optional<double> progress);

}  // namespace blowout
