#pragma once
// Internal: the wording rules of the reproduction report (src/reproduce.cpp) that its
// tests check value by value.
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"

namespace blowout::detail {

// The cases' table of the report: its columns, in order, the one place that says what
// each shows and how it prints (the table's rows, its header, the legend under the
// report's title and the tests read them).
enum class CellKind {
  Case,        // the case's name (from the case, not its metrics)
  Controller,  // the case's label
  Number,      // value with `decimals`
  TimeOrNone,  // value with `decimals`, or "none" where it has none (the lane exit)
  StopTime,    // value with `decimals`, and " (not stopped)" where the run did not stop
  YesNo,       // value 1: "yes", 0: "no"
  Detection,   // "<wheel> at <value with decimals>", or "never"
};
struct ReportColumn {
  const char* header;
  CellKind kind;
  const char* meaning;
  // The number the cell prints, in the header's unit (none: the cell prints a word).
  std::optional<double> (*value)(const Scenario&, const Metrics&) = nullptr;
  int decimals = 0;
  // The constant the meaning quotes (its one "%g"), where it quotes one.
  double (*quoted)() = nullptr;
  // printf's format for the value: "%.<decimals>f".
  std::string format() const { return "%." + std::to_string(decimals) + "f"; }
};
std::span<const ReportColumn> report_columns();
// The column with this header (std::logic_error if none has it).
const ReportColumn& report_column(std::string_view header);
// A cell of a case's row (not for the Case and Controller columns).
std::string report_cell(const ReportColumn& c, const Scenario& s, const Metrics& m);

// The change from `before` to `now` as text: "+12%", "-3%", "0%" (a change that rounds
// to zero has no sign); growth beyond +300% (both of one sign) as the factor to two
// significant figures, "×4.3", "×620" (a percentage such as +61829% would claim digits
// that the numbers beside it do not have); "n/a" from 0.
std::string relative_change(double now, double before);

// What the paper's twentyfold friction of the burst tyre does on one road, from the
// no-control cases with it (x20) and without it (x1), the words chosen from the numbers:
// "decides the outcome: the car spins with x20 and not with x1" (or the other way) where
// one of the two spins; else, from the max lateral deviations as the tables print them
// (0.001 m), "matters little: with x1 the max lateral deviation changes by only -4%
// (3.514 → 3.376 m)" (or "stays at ...") within a tenth of the x20 one's, "changes the
// deviation from 1.14 to 2.13 m" (x1 → x20) beyond it.
std::string friction_effect(const Metrics& x20, const Metrics& x1);

// The path follower's setting in the driver section, from each road's scenario (its name
// in a sentence, "the curve"): " (preview 1.0 s, lag 0.2 s); after the blow-out it holds
// its command for the reaction time, and brakes with the paper's torques 1.0 s after the
// onset (on the straight road at 1.5 s, 0.5 s after it, as in the paper)." The preview
// and lag where the roads share them; the torques ("the paper's" where they are, each
// road's where they differ); the first road's braking start against its onset, and that of
// each road with another in brackets.
std::string driver_setting(const std::vector<std::pair<std::string, const Scenario*>>& roads);

// When the wheel-speed detector fired in the dry and the wet case, against each one's
// onset, from the detection times as the tables print them: "fires 0.10 s after the onset
// (FL) dry, 0.10 s after the onset (FL) wet"; "... before the onset ..." for a detection
// before the burst; "does not fire dry and fires ... wet" where one never fired.
std::string detector_timing(const Metrics& dry, double dry_onset_s, const Metrics& wet,
                            double wet_onset_s);

// Whether mb is the mirror image of ma: every metric the same to 1e-9 of its size, but
// those of a side, which change sign (y, the heading, the final lateral offset and
// heading error), and the detected wheel, which changes side.
bool mirrored_metrics(const Metrics& ma, const Metrics& mb);

}  // namespace blowout::detail
