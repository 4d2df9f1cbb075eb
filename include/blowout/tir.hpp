#pragma once
// A strict reader of ADAMS/TYDEX .tir tyre property files (PAC2002 / MF 5.2; MF 6.x
// files are read for the coefficients the model uses). docs/model.md describes the
// rules: SI units only, the sections the model does not use are read and ignored, an
// unknown key in a coefficient section is an error with a hint (the section it belongs
// in, a likely typo or the keys allowed), and every error is an InputError with a
// one-line message `FILE:LINE: what is wrong; what is allowed`.
#include <string>
#include <string_view>
#include <vector>

#include "blowout/magic_formula.hpp"

namespace blowout {

// Parses the text of a .tir file; `origin` names it in messages. Warnings (an unknown
// section, MF 6.x coefficients the model does not use) are appended to *warnings when
// given. Throws InputError.
MagicFormulaCoeffs parse_tir(std::string_view text, const std::string& origin,
                             std::vector<std::string>* warnings = nullptr);

// Reads and parses the file at `path` (named by that path in messages).
MagicFormulaCoeffs read_tir_file(const std::string& path,
                                 std::vector<std::string>* warnings = nullptr);

}  // namespace blowout
