// The .tir reader (include/blowout/tir.hpp): the shipped file, every class of error with
// its exact message, the warnings, CRLF line endings.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "blowout/errors.hpp"
#include "blowout/tir.hpp"

using namespace blowout;

namespace {

// A small valid file; the tests below edit it.
const std::string kValid =
    "[MDI_HEADER]\n"                      // 1
    "FILE_TYPE = 'tir'\n"                 // 2
    "[UNITS]\n"                           // 3
    "LENGTH = 'meter'\n"                  // 4
    "FORCE = 'newton'\n"                  // 5
    "ANGLE = 'radians'\n"                 // 6
    "MASS = 'kg'\n"                       // 7
    "TIME = 'second'\n"                   // 8
    "[MODEL]\n"                           // 9
    "PROPERTY_FILE_FORMAT = 'PAC2002'\n"  // 10
    "TYRESIDE = 'LEFT'\n"                 // 11
    "[DIMENSION]\n"                       // 12
    "UNLOADED_RADIUS = 0.344  $ m\n"      // 13
    "WIDTH = 0.245\n"                     // 14
    "[VERTICAL]\n"                        // 15
    "FNOMIN = 4850\n"                     // 16
    "VERTICAL_STIFFNESS = 2.8e5\n"        // 17
    "[SCALING_COEFFICIENTS]\n"            // 18
    "LMUX = 1.0e+00\n"                    // 19
    "LGAX = 1\n"                          // 20
    "[LONGITUDINAL_COEFFICIENTS]\n"       // 21
    "PCX1 = 1.6411\n"                     // 22
    "PDX1 = 1.1739\n"                     // 23
    "PKX1 = 22.303\n"                     // 24
    "PDX3 = 0\n"                          // 25
    "[LATERAL_COEFFICIENTS]\n"            // 26
    "PCY1 = 1.3507\n"                     // 27
    "PDY1 = 1.0489\n"                     // 28
    "PKY1 = -21.92\n"                     // 29
    "PKY2 = 1\n"                          // 30
    "PHY3 = 0.031415\n"                   // 31
    "[ROLLING_COEFFICIENTS]\n"            // 32
    "QSY1 = 0.01\n"                       // 33
    "QSY2 = 0\n";                         // 34

// kValid with its line `line` (1-based) replaced by `text` (which may hold several
// lines, or none).
std::string with_line(int line, const std::string& text) {
  std::string out;
  int n = 1;
  std::size_t pos = 0;
  while (pos < kValid.size()) {
    const std::size_t nl = kValid.find('\n', pos);
    const std::string l = kValid.substr(pos, nl - pos);
    if (n == line) {
      if (!text.empty()) out += text + "\n";
    } else {
      out += l + "\n";
    }
    pos = nl + 1;
    ++n;
  }
  return out;
}

std::string error_of(const std::string& text) {
  try {
    parse_tir(text, "bad.tir");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Tir, ShippedFile) {
  std::vector<std::string> warnings;
  const MagicFormulaCoeffs c = read_tir_file(
      std::string(BLOWOUT_SOURCE_DIR) + "/data/tyres/pac2002_commonroad.tir", &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_TRUE(c.tyre_side_left);
  EXPECT_EQ(c.FNOMIN, 4850.0);
  EXPECT_EQ(c.UNLOADED_RADIUS, 0.344);
  EXPECT_EQ(c.PCX1, 1.6411);
  EXPECT_EQ(c.PKX1, 22.303);
  EXPECT_EQ(c.PVX1, -8.8098e-06);
  EXPECT_EQ(c.PKY1, -21.92);
  EXPECT_EQ(c.PKY2, 1.0);
  EXPECT_EQ(c.RBY2, 9.1916);
  EXPECT_EQ(c.RVY6, -10.704);
  EXPECT_EQ(c.QSY1, 0.01);
  EXPECT_EQ(c.LMUY, 1.0);
  EXPECT_EQ(c.PDX2, 0.0);
}

TEST(Tir, SmallFileAndDefaults) {
  std::vector<std::string> warnings;
  const MagicFormulaCoeffs c = parse_tir(kValid, "ok.tir", &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(c.LMUX, 1.0);
  EXPECT_EQ(c.LKY, 1.0);   // not given: 1
  EXPECT_EQ(c.PEX1, 0.0);  // not given: 0
  EXPECT_EQ(c.PKY2, 1.0);
  EXPECT_EQ(c.QSY1, 0.01);
  EXPECT_EQ(parse_tir(with_line(11, "TYRESIDE = 'RIGHT'"), "ok.tir").tyre_side_left, false);
  EXPECT_EQ(parse_tir(with_line(11, "TYRESIDE = RIGHT"), "ok.tir").tyre_side_left, false);
  EXPECT_EQ(parse_tir(with_line(11, ""), "ok.tir").tyre_side_left, true);
  // Keys of real PAC2002 files the model does not use are accepted (Project Chrono's
  // files carry LKG, LCZ and PTX4).
  EXPECT_EQ(parse_tir(with_line(20, "LKG = 1\nLCZ = 0.44\nLGAX = 1"), "ok.tir").PDX1, 1.1739);
  EXPECT_EQ(parse_tir(with_line(25, "PTX4 = 0.1\nPTX1 = 2.3"), "ok.tir").PDX1, 1.1739);
  // The size, vertical and rolling keys of PAC2002 and MF 6.x files (TNO's, Chrono's,
  // Adams'), which the model does not read: accepted, no warning; QPFZ1, a pressure term,
  // in the MF 6.x warning.
  std::vector<std::string> w;
  const MagicFormulaCoeffs sized = parse_tir(
      with_line(14, "WIDTH = 0.205\nASPECT_RATIO = 0.6\nRIM_RADIUS = 0.19\nRIM_WIDTH = 0.152") +
          "[VERTICAL]\nVERTICAL_DAMPING = 50\nBREFF = 8.4\nDREFF = 0.27\nFREFF = 0.07\n"
          "Q_RE0 = 1\nQ_V1 = 7.7e-4\nQ_V2 = 0.04\nQ_FZ2 = 15.4\nQ_FCX = 0\nQ_FCY = 0\n"
          "Q_CAM = 0\nPFZ1 = 0.7\nQ_FCY2 = -0.5\nQ_CAM1 = 0\nQ_FYS1 = 0\nBOTTOM_OFFST = 0.01\n"
          "BOTTOM_STIFF = 2e6\nMC_CONTOUR_A = 0.5\nMC_CONTOUR_B = 0.5\nQPFZ1 = 0\n"
          "[ROLLING_COEFFICIENTS]\nQSY3 = 0.0004\nQSY4 = 4e-5\nQSY5 = 0\nQSY6 = 0\nQSY7 = 0.85\n"
          "QSY8 = -0.4\n",
      "ok.tir", &w);
  EXPECT_EQ(sized.QSY1, 0.01);
  EXPECT_EQ(sized.UNLOADED_RADIUS, 0.344);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "ok.tir: MF 6.x coefficients that the model does not use, ignored: QPFZ1 (line 58)");
  // Below the smallest double: the nearest one (a subnormal, or 0), as strtod reads it.
  EXPECT_EQ(parse_tir(with_line(25, "PEX1 = 4e-320"), "ok.tir").PEX1, 4e-320);
  EXPECT_EQ(parse_tir(with_line(25, "PDX2 = 1e-400"), "ok.tir").PDX2, 0.0);
}

TEST(Tir, CrlfAndComments) {
  std::string crlf;
  for (char ch : kValid) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  crlf = "$ a comment line\r\n" + crlf + "! another comment\r\n";
  const MagicFormulaCoeffs c = parse_tir(crlf, "crlf.tir");
  EXPECT_EQ(c.FNOMIN, 4850.0);
  EXPECT_EQ(c.QSY1, 0.01);
  EXPECT_EQ(c.PKY1, -21.92);
  // CR alone ends a line too (old Mac files), and the lines are counted the same.
  std::string cr = kValid;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  EXPECT_EQ(parse_tir(cr, "cr.tir").QSY1, 0.01);
  EXPECT_EQ(parse_tir(cr, "cr.tir").PKY1, -21.92);
  std::string bad_cr = with_line(23, "PDX1 = abc");
  std::replace(bad_cr.begin(), bad_cr.end(), '\n', '\r');
  try {
    parse_tir(bad_cr, "cr.tir");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "cr.tir:23: PDX1 = abc is not a number; a number is expected (e.g. 1.1739, "
                 "-8.8098e-06)");
  }
  const MagicFormulaCoeffs d = parse_tir(with_line(16, "FNOMIN=+4.85E+03$nominal load"), "ok.tir");
  EXPECT_EQ(d.FNOMIN, 4850.0);
  // Sections the model does not use are read and ignored, whatever they hold.
  const MagicFormulaCoeffs e =
      parse_tir(kValid +
                    "[SHAPE]\n{radial width}\n 1.0 0.0\n[ALIGNING_COEFFICIENTS]\nQBZ1 = 10.9\n"
                    "[LONG_SLIP_RANGE]\nKPUMIN = -1.5\n[OPERATING_CONDITIONS]\nINFLPRES = 2.2e5\n",
                "ok.tir");
  EXPECT_EQ(e.PCX1, 1.6411);
}

TEST(Tir, Warnings) {
  std::vector<std::string> warnings;
  parse_tir(kValid + "[FANCY_STUFF]\nX = 1\n[INERTA]\nMASS = 9\n", "w.tir", &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0],
            "w.tir:35: unknown section [FANCY_STUFF], not an MF-Tyre/ADAMS section; its contents "
            "are ignored");
  EXPECT_EQ(warnings[1],
            "w.tir:37: unknown section [INERTA], not an MF-Tyre/ADAMS section; its contents are "
            "ignored; did you mean 'INERTIA'?");
  warnings.clear();
  parse_tir(with_line(25, "PPX1 = -0.3\nPPX2 = 0") + "[LATERAL_COEFFICIENTS]\nPPY1 = 0.5\n",
            "w.tir", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "w.tir: MF 6.x coefficients that the model does not use, ignored: PPX1 (line 25), "
            "PPX2 (line 26), PPY1 (line 37)");
  warnings.clear();
  parse_tir(with_line(3, "[CONTACT_PATCH]"), "w.tir", &warnings);  // no [UNITS]
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "w.tir: no [UNITS] section; SI units assumed");
}

TEST(Tir, Errors) {
  EXPECT_EQ(error_of(with_line(4, "LENGTH = 'mm'")),
            "bad.tir:4: LENGTH = 'mm' is not the SI unit; allowed: 'meter', 'meters', 'metre', "
            "'m' (the model reads SI files only)");
  EXPECT_EQ(error_of(with_line(6, "ANGLE = 'deg'")),
            "bad.tir:6: ANGLE = 'deg' is not the SI unit; allowed: 'radian', 'radians', 'rad' "
            "(the model reads SI files only)");
  EXPECT_EQ(error_of(with_line(5, "FORCE = 'lbf'")),
            "bad.tir:5: FORCE = 'lbf' is not the SI unit; allowed: 'newton', 'n' (the model reads "
            "SI files only)");
  EXPECT_EQ(error_of(with_line(7, "MASS = 'gram'")),
            "bad.tir:7: MASS = 'gram' is not the SI unit; allowed: 'kg', 'kilogram' (the model "
            "reads SI files only)");
  EXPECT_EQ(error_of(with_line(8, "TIME = 'ms'")),
            "bad.tir:8: TIME = 'ms' is not the SI unit; allowed: 'second', 'seconds', 'sec', 's' "
            "(the model reads SI files only)");
  EXPECT_EQ(error_of(with_line(8, "SPEED = 'km/h'")),
            "bad.tir:8: unknown key SPEED in [UNITS]; allowed: LENGTH, FORCE, ANGLE, MASS, TIME, "
            "PRESSURE (SI units)");
  // An unknown key in a coefficient section, with the closest known key.
  EXPECT_EQ(error_of(with_line(25, "PXC1 = 1")),
            "bad.tir:25: unknown key PXC1 in [LONGITUDINAL_COEFFICIENTS]; did you mean 'PCX1'?");
  EXPECT_EQ(error_of(with_line(31, "PKY9 = 1")),
            "bad.tir:31: unknown key PKY9 in [LATERAL_COEFFICIENTS]; did you mean 'PKY1'?");
  EXPECT_EQ(error_of(with_line(20, "LMUYY = 1")),
            "bad.tir:20: unknown key LMUYY in [SCALING_COEFFICIENTS]; did you mean 'LMUY'?");
  EXPECT_EQ(error_of(with_line(31, "QSY1 = 0.01")),
            "bad.tir:31: unknown key QSY1 in [LATERAL_COEFFICIENTS]; QSY1 belongs in "
            "[ROLLING_COEFFICIENTS]");
  // The sections that hold the nominal load, the radius and the rolling resistance are
  // strict too: a misspelt key there is not skipped.
  EXPECT_EQ(error_of(with_line(33, "QSY_1 = 0.01")),
            "bad.tir:33: unknown key QSY_1 in [ROLLING_COEFFICIENTS]; did you mean 'QSY1'?");
  EXPECT_EQ(error_of(with_line(16, "FNOMINAL = 4850")),
            "bad.tir:16: unknown key FNOMINAL in [VERTICAL]; did you mean 'FNOMIN'?");
  EXPECT_EQ(error_of(with_line(13, "UNLOADED_RADUIS = 0.344")),
            "bad.tir:13: unknown key UNLOADED_RADUIS in [DIMENSION]; did you mean "
            "'UNLOADED_RADIUS'?");
  EXPECT_EQ(error_of(with_line(17, "VERTICAL_STIFNESS = 2.8e5")),
            "bad.tir:17: unknown key VERTICAL_STIFNESS in [VERTICAL]; did you mean "
            "'VERTICAL_STIFFNESS'?");
  // A key of another section: where it belongs, not a guess.
  EXPECT_EQ(error_of(with_line(16, "") + "[DIMENSION]\nFNOMIN = 4850\n"),
            "bad.tir:35: unknown key FNOMIN in [DIMENSION]; FNOMIN belongs in [VERTICAL]");
  EXPECT_EQ(error_of(with_line(14, "PCY1 = 1.3")),
            "bad.tir:14: unknown key PCY1 in [DIMENSION]; PCY1 belongs in [LATERAL_COEFFICIENTS]");
  EXPECT_EQ(error_of(with_line(14, "TIRE_MASS = 9")),
            "bad.tir:14: unknown key TIRE_MASS in [DIMENSION]; TIRE_MASS belongs in [VERTICAL]");
  // Nothing close: the keys the section takes.
  EXPECT_EQ(error_of(with_line(33, "ZZZZZZZZZZZZ = 0")),
            "bad.tir:33: unknown key ZZZZZZZZZZZZ in [ROLLING_COEFFICIENTS]; allowed: QSY1, QSY2, "
            "QSY3, QSY4, QSY5, QSY6, QSY7, QSY8");
  // The required shape factors, frictions and slip stiffnesses: zero is no tyre.
  for (const auto& [line, key, dir] :
       {std::tuple{22, "PCX1", "longitudinal"}, std::tuple{23, "PDX1", "longitudinal"},
        std::tuple{24, "PKX1", "longitudinal"}, std::tuple{27, "PCY1", "lateral"},
        std::tuple{28, "PDY1", "lateral"}, std::tuple{29, "PKY1", "lateral"},
        std::tuple{30, "PKY2", "lateral"}}) {
    EXPECT_EQ(error_of(with_line(line, std::string(key) + " = 0.0")),
              "bad.tir:" + std::to_string(line) + ": " + key +
                  " = 0.0 is zero; the tyre would have no " + dir +
                  " force (a required coefficient must be non-zero)");
  }
  // An optional coefficient may be zero; a negative one is a fit's value.
  EXPECT_EQ(parse_tir(with_line(25, "PDX2 = 0"), "ok.tir").PDX2, 0.0);
  EXPECT_EQ(parse_tir(with_line(25, "PDX2 = -0.04"), "ok.tir").PDX2, -0.04);
  // Scaling factors: 0 turns a term off, a negative one is refused.
  EXPECT_EQ(parse_tir(with_line(19, "LMUX = 0"), "ok.tir").LMUX, 0.0);
  EXPECT_EQ(error_of(with_line(19, "LMUX = -1")),
            "bad.tir:19: LMUX = -1 is negative; a scaling factor must be >= 0 (1: as fitted, 0: "
            "the term off)");
  // The keys the model does not use must still be numbers.
  EXPECT_EQ(error_of(with_line(14, "WIDTH = abc")),
            "bad.tir:14: WIDTH = abc is not a number; a number is expected (e.g. 1.1739, "
            "-8.8098e-06)");
  EXPECT_EQ(error_of(with_line(25, "PPX1 = 1e999")),
            "bad.tir:25: PPX1 = 1e999 is out of the range of a double (at most about 1.8e308 in "
            "magnitude)");
  // Non-numeric values.
  EXPECT_EQ(error_of(with_line(23, "PDX1 = abc")),
            "bad.tir:23: PDX1 = abc is not a number; a number is expected (e.g. 1.1739, "
            "-8.8098e-06)");
  EXPECT_EQ(error_of(with_line(23, "PDX1 = '1.1739'")),
            "bad.tir:23: PDX1 = '1.1739' is not a number; a number is expected (e.g. 1.1739, "
            "-8.8098e-06)");
  EXPECT_EQ(error_of(with_line(16, "FNOMIN = 4850 N")),
            "bad.tir:16: FNOMIN = 4850 N is not a number; a number is expected (e.g. 1.1739, "
            "-8.8098e-06)");
  // Beyond a double's range, as the scenario reader says it.
  EXPECT_EQ(error_of(with_line(23, "PDX1 = 1e400")),
            "bad.tir:23: PDX1 = 1e400 is out of the range of a double (at most about 1.8e308 in "
            "magnitude)");
  EXPECT_EQ(error_of(with_line(23, "PDX1 = -2e308")),
            "bad.tir:23: PDX1 = -2e308 is out of the range of a double (at most about 1.8e308 in "
            "magnitude)");
  EXPECT_EQ(error_of(with_line(33, "QSY1 =")),
            "bad.tir:33: QSY1 = (nothing) is not a number; a number is expected (e.g. 1.1739, "
            "-8.8098e-06)");
  // Duplicates.
  EXPECT_EQ(error_of(with_line(25, "PCX1 = 1.7")),
            "bad.tir:25: duplicate key PCX1 in [LONGITUDINAL_COEFFICIENTS] (first given on line "
            "22); each key may be given once");
  EXPECT_EQ(error_of(with_line(17, "FNOMIN = 4000")),
            "bad.tir:17: duplicate key FNOMIN in [VERTICAL] (first given on line 16); each key "
            "may be given once");
  // Missing required coefficients.
  EXPECT_EQ(error_of(with_line(30, "")),
            "bad.tir: missing required coefficient PKY2 in [LATERAL_COEFFICIENTS]");
  EXPECT_EQ(error_of(with_line(16, "")),
            "bad.tir: missing required coefficient FNOMIN in [VERTICAL]");
  EXPECT_EQ(error_of(with_line(13, "")),
            "bad.tir: missing required coefficient UNLOADED_RADIUS in [DIMENSION]");
  EXPECT_EQ(error_of(with_line(24, "")),
            "bad.tir: missing required coefficient PKX1 in [LONGITUDINAL_COEFFICIENTS]");
  // A misspelt header: the section it meant is missing, and the error is at the header.
  EXPECT_EQ(error_of(with_line(26, "[LATERAL_COEFFICENTS]")),
            "bad.tir:26: unknown section [LATERAL_COEFFICENTS], not an MF-Tyre/ADAMS section; "
            "did you mean 'LATERAL_COEFFICIENTS'? (the file has no [LATERAL_COEFFICIENTS], and "
            "its required coefficient PCY1 is missing)");
  // In the wrong section, a coefficient is missing from its own.
  EXPECT_EQ(error_of(with_line(24, "") + "[LATERAL_COEFFICIENTS]\nPKX1 = 22\n"),
            "bad.tir:35: unknown key PKX1 in [LATERAL_COEFFICIENTS]; PKX1 belongs in "
            "[LONGITUDINAL_COEFFICIENTS]");
  // Values out of range.
  EXPECT_EQ(error_of(with_line(16, "FNOMIN = 0")),
            "bad.tir:16: FNOMIN = 0 is not positive; the nominal load (N) must be > 0");
  EXPECT_EQ(error_of(with_line(13, "UNLOADED_RADIUS = -0.3")),
            "bad.tir:13: UNLOADED_RADIUS = -0.3 is not positive; the unloaded radius (m) must be "
            "> 0");
  EXPECT_EQ(error_of(with_line(16, "FNOMIN = 1e-320")),
            "bad.tir:16: FNOMIN = 1e-320 is out of range; the nominal load (N): 1 to 1e6");
  EXPECT_EQ(error_of(with_line(16, "FNOMIN = 1e300")),
            "bad.tir:16: FNOMIN = 1e300 is out of range; the nominal load (N): 1 to 1e6");
  EXPECT_EQ(error_of(with_line(13, "UNLOADED_RADIUS = 1e10")),
            "bad.tir:13: UNLOADED_RADIUS = 1e10 is out of range; the unloaded radius (m): 0.001 "
            "to 10");
  EXPECT_EQ(error_of(with_line(20, "LFZO = 1e-310")),
            "bad.tir:20: LFZO = 1e-310 is out of range; the nominal-load scaling factor: 0.001 "
            "to 1000");
  // Non-zero but so small (or K so large) that B = K / (C D) is beyond a double, in any
  // order of the products: the factor that contributes most, at its line (a scaling
  // factor of 0, the term off, stays allowed).
  const std::string bx =
      " the stiffness factor Bx = PKX1 LKX / (PCX1 LCX PDX1 LMUX) at the "
      "nominal load is beyond the range of a double, and the longitudinal "
      "force would not be finite";
  EXPECT_EQ(error_of(with_line(22, "PCX1 = 1e-310")),
            "bad.tir:22: PCX1 = 1e-310 is too small:" + bx);
  EXPECT_EQ(error_of(with_line(22, "PCX1 = 4e-320")),
            "bad.tir:22: PCX1 = 4e-320 is too small:" + bx);
  EXPECT_EQ(error_of(with_line(19, "LMUX = 1e-300\nLCX = 1e-10")),
            "bad.tir:19: LMUX = 1e-300 is too small:" + bx);
  // C D = 1e-200 1e-200 1e100: as one product it underflows to 0; the model forms
  // (PCX1 LCX) (PDX1 LMUX) = 1e-300 and divides by it.
  std::string tiny = with_line(22, "PCX1 = 1e-200");
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"PDX1 = 1.1739", "PDX1 = 1e-200"},
        {"PKX1 = 22.303", "PKX1 = 1e10"},
        {"LMUX = 1.0e+00", "LMUX = 1e100"}}) {
    ASSERT_NE(tiny.find(from), std::string::npos) << from;
    tiny.replace(tiny.find(from), from.size(), to);
  }
  EXPECT_EQ(error_of(tiny), "bad.tir:22: PCX1 = 1e-200 is too small:" + bx);
  EXPECT_EQ(error_of(with_line(24, "PKX1 = 1e300") + "[SCALING_COEFFICIENTS]\nLKX = 1e10\n"),
            "bad.tir:24: PKX1 = 1e+300 is too large:" + bx);
  EXPECT_EQ(error_of(with_line(28, "PDY1 = -1e-308")),
            "bad.tir:28: PDY1 = -1e-308 is too small: the stiffness factor By = PKY1 sin(2 atan(1 "
            "/ PKY2)) LKY / (PCY1 LCY PDY1 LMUY) at the nominal load is beyond the range of a "
            "double, and the lateral force would not be finite");
  EXPECT_NO_THROW(parse_tir(with_line(19, "LMUX = 0"), "ok.tir"));
  EXPECT_NO_THROW(parse_tir(with_line(22, "PCX1 = 1e-300"), "ok.tir"));  // Bx 1e301: finite
  EXPECT_EQ(error_of(with_line(11, "TYRESIDE = 'MIDDLE'")),
            "bad.tir:11: TYRESIDE = 'MIDDLE' is not a tyre side; allowed: 'LEFT', 'RIGHT'");
  // Syntax.
  EXPECT_EQ(error_of("FNOMIN = 4850\n" + kValid),
            "bad.tir:1: 'FNOMIN = 4850' before the first section header; a .tir file starts "
            "with a [SECTION] header");
  EXPECT_EQ(error_of(with_line(23, "PDX1 1.1739")),
            "bad.tir:23: 'PDX1 1.1739' in [LONGITUDINAL_COEFFICIENTS] is not an assignment; "
            "expected KEY = value");
  EXPECT_EQ(error_of(with_line(21, "[LONGITUDINAL_COEFFICIENTS")),
            "bad.tir:21: malformed section header '[LONGITUDINAL_COEFFICIENTS'; expected [NAME]");
  EXPECT_EQ(error_of(with_line(11, "TYRESIDE = 'LEFT")),
            "bad.tir:11: TYRESIDE = 'LEFT: unterminated string; expected a quoted 'value'");
}

TEST(Tir, UnreadableFile) {
  try {
    read_tir_file("/nonexistent/dir/tyre.tir");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "/nonexistent/dir/tyre.tir: cannot read tyre property file: no such file");
  }
  try {
    read_tir_file(BLOWOUT_SOURCE_DIR);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), std::string(BLOWOUT_SOURCE_DIR) +
                                         ": cannot read tyre property file: it is a directory");
  }
}

TEST(Tir, EchoedValuesAreCutAndShowNoControlCharacters) {
  EXPECT_EQ(error_of(with_line(16, "FNOMIN = " + std::string(1000, '9') + "x")),
            "bad.tir:16: FNOMIN = " + std::string(80, '9') +
                "... is not a number; a number is expected (e.g. 1.1739, -8.8098e-06)");
  EXPECT_EQ(error_of(with_line(11, "TYRESIDE = '\x1b[2J'")),
            "bad.tir:11: TYRESIDE = '\\u001b[2J' is not a tyre side; allowed: 'LEFT', 'RIGHT'");
  EXPECT_EQ(error_of(with_line(22, std::string(200, 'P') + " = 1")),
            "bad.tir:22: unknown key " + std::string(80, 'P') +
                "... in [LONGITUDINAL_COEFFICIENTS]; allowed: PCX1, PDX1, PDX2, PEX1, PEX2, PEX3, "
                "PEX4, PKX1, PKX2, PKX3, PHX1, PHX2, PVX1, PVX2, RBX1, RBX2, RCX1, REX1, REX2, "
                "RHX1, PDX3, PTX1, PTX2, PTX3, PTX4, PPX1, PPX2, PPX3, PPX4, RBX3");
  // A zero-width space or a byte-order mark inside a key is shown, not printed raw.
  EXPECT_EQ(error_of(with_line(22, "\u200bPCX1 = 1.6")),
            "bad.tir:22: '\\u200bPCX1' in [LONGITUDINAL_COEFFICIENTS] is not a key; expected KEY = "
            "value with KEY made of letters, digits and _");
}

TEST(Tir, APipeOrDeviceIsNotRead) {
  try {
    read_tir_file("/dev/zero");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "/dev/zero: cannot read tyre property file: it is a character device, not a "
                 "regular file");
  }
}
