// The real `blowout tyre` binary: the forces it tabulates, the brush model's linear range,
// the mirror of the two sides, every bad input's error, and the plot.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "blowout/scenario.hpp"
#include "blowout/vehicle.hpp"
#include "cli_helpers.hpp"

using namespace blowout;
using namespace blowout::testing;

namespace {

const std::string kMf =
    " --set tyre.front.model=magic_formula --set tyre.front.tir_file=builtin:pac2002_commonroad.tir"
    " --set tyre.rear.model=magic_formula --set tyre.rear.tir_file=builtin:pac2002_commonroad.tir";
const std::vector<std::string> kMfSets{
    "tyre.front.model=magic_formula", "tyre.front.tir_file=builtin:pac2002_commonroad.tir",
    "tyre.rear.model=magic_formula", "tyre.rear.tir_file=builtin:pac2002_commonroad.tir"};

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return int(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (std::size_t c; (c = line.find(',', start)) != std::string::npos; start = c + 1)
    f.push_back(line.substr(start, c - start));
  f.push_back(line.substr(start));
  return f;
}

Table read_csv(const fs::path& p) {
  std::istringstream in(slurp(p));
  Table t;
  std::string line;
  std::getline(in, line);
  t.header = split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const std::string& f : split(line)) row.push_back(std::stod(f));
    t.rows.push_back(row);
  }
  return t;
}

// Runs `blowout tyre ARGS --wheel W --points (text) --out`; returns the table.
Table tyre_points(const std::string& wheel, const std::string& points, const std::string& args) {
  const fs::path in = write("points-" + wheel + ".csv", points);
  const fs::path out = scratch() / ("out-" + wheel + ".csv");
  const Cli r = run_cli("tyre" + args + " --wheel " + wheel + " --points " + in.string() +
                        " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return read_csv(out);
}

void expect_close(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), 1e-12 * std::abs(want)) << what << ": " << got << " vs " << want;
}

}  // namespace

TEST(TyreCli, PointsEqualWheelTyreForce) {
  const std::string points =
      "sy,progress,Fz_N,sx\n"
      "0.05,0,4000,0.02\n"
      "-0.1,0.5,3500,0.3\n"
      "0.2,1,5000,-0.1\n"
      "0.01,1,0,0.5\n"
      "0,0.25,6000,1\n";
  for (const std::string& set : {std::string(), kMf}) {
    const Model md(load_scenario("", set.empty() ? std::vector<std::string>{} : kMfSets));
    for (int w : {kFL, kRR}) {
      const Table t = tyre_points(std::string(kWheelNames[w]), points, set);
      ASSERT_EQ(t.header,
                (std::vector<std::string>{"sy", "progress", "Fz_N", "sx", "Fx_N", "Fy_N"}));
      ASSERT_EQ(t.rows.size(), 5u);
      for (const auto& row : t.rows) {
        const TyreForce F = wheel_tyre_force(md, w, row[1], true, row[3], row[0], row[2]);
        expect_close(row[4], F.Fx, "Fx");
        expect_close(row[5], F.Fy, "Fy");
      }
      // Fz = 0 carries no force.
      EXPECT_EQ(t.rows[3][4], 0.0);
      EXPECT_EQ(t.rows[3][5], 0.0);
    }
  }
}

TEST(TyreCli, WithoutProgressTheTyreIsNominal) {
  const Model md(load_scenario("", {"blowout.wheel=FL"}));
  const Table t = tyre_points("FL", "Fz_N,sx,sy\n4000,0.2,0.1\n", " --set blowout.wheel=FL");
  ASSERT_EQ(t.rows.size(), 1u);
  const TyreForce F = wheel_tyre_force(md, kFL, 0.0, false, 0.2, 0.1, 4000.0);
  expect_close(t.rows[0][3], F.Fx, "Fx");
  expect_close(t.rows[0][4], F.Fy, "Fy");
  // The burst tyre differs.
  EXPECT_NE(wheel_tyre_force(md, kFL, 1.0, true, 0.2, 0.1, 4000.0).Fx, F.Fx);
}

TEST(TyreCli, BrushLinearRange) {
  const Scenario s = load_scenario("", {});
  const double ktx = s.tyre_front.tread_stiffness_x_Npm2, a = s.tyre_front.half_contact_length_m;
  const Table t = tyre_points("FL", "Fz_N,sx,sy\n4000,1e-4,0\n4000,-2e-4,0\n5000,0.001,0\n", "");
  ASSERT_EQ(t.rows.size(), 3u);
  for (const auto& row : t.rows) {
    expect_close(row[3], -2.0 * ktx * a * a * row[1], "Fx");
    EXPECT_EQ(row[4], 0.0);
  }
}

TEST(TyreCli, LeftAndRightMirror) {
  const std::string points = "Fz_N,sx,sy\n4000,0,0.05\n4000,0.1,-0.1\n3000,0.5,0.2\n";
  const std::string mirrored = "Fz_N,sx,sy\n4000,0,-0.05\n4000,0.1,0.1\n3000,0.5,-0.2\n";
  for (const std::string& set : {std::string(), kMf}) {
    const Table fl = tyre_points("FL", mirrored, set), fr = tyre_points("FR", points, set);
    ASSERT_EQ(fl.rows.size(), 3u);
    ASSERT_EQ(fr.rows.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      expect_close(fr.rows[i][4], -fl.rows[i][4], "Fy mirror");
      expect_close(fr.rows[i][3], fl.rows[i][3], "Fx mirror");
      EXPECT_NE(fr.rows[i][4], 0.0);
    }
  }
}

// One bad input: the points file ("" = none), the arguments, the exact error message.
struct BadTyre {
  std::string name;
  std::string points;   // written to <name>.csv, passed as --points unless args has no IN
  std::string args;     // @IN stands for the points file, @OUT for the output
  std::string message;  // @IN, @OUT as in args
};

void PrintTo(const BadTyre& b, std::ostream* os) {
  *os << b.name;
}

class TyreCliBadInput : public ::testing::TestWithParam<BadTyre> {};

TEST_P(TyreCliBadInput, OneLineErrorExitTwoNoOutput) {
  const BadTyre& b = GetParam();
  const std::string in = b.points.empty() ? (scratch() / "no-such.csv").string()
                                          : write(b.name + ".csv", b.points).string();
  const std::string out = (scratch() / ("out-" + b.name + ".csv")).string();
  auto subst = [&](std::string s) {
    for (std::size_t p; (p = s.find("@IN")) != std::string::npos;) s.replace(p, 3, in);
    for (std::size_t p; (p = s.find("@OUT")) != std::string::npos;) s.replace(p, 4, out);
    return s;
  };
  const Cli r = run_cli("tyre " + subst(b.args));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err, "blowout: error: " + subst(b.message) + "\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out)) << "output left behind";
  for (const auto& e : fs::directory_iterator(scratch()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

const std::string kPoints = "--wheel FL --points @IN --out @OUT";

INSTANTIATE_TEST_SUITE_P(
    All, TyreCliBadInput,
    ::testing::Values(
        BadTyre{"missing", "", kPoints, "@IN: cannot read points file: no such file"},
        BadTyre{"empty", "\n", kPoints,
                "@IN: empty points file; expected a header with the columns Fz_N, sx, sy "
                "(progress optional)"},
        // Nothing to compute: a header alone (blank lines after it are no rows).
        BadTyre{"header_only", "Fz_N,sx,sy\n", kPoints,
                "@IN:1: a header and no points; expected one row a point after it"},
        BadTyre{"header_only_blank_lines", "\nFz_N,sx,sy,progress\n\n  \n", kPoints,
                "@IN:2: a header and no points; expected one row a point after it"},
        BadTyre{"unknown_column", "Fz_N,sx,sy,camber\n4000,0,0,0\n", kPoints,
                "@IN:1: column 4: unknown column 'camber'; allowed: Fz_N, sx, sy, progress"},
        BadTyre{"twice", "Fz_N,sx,sx,sy\n", kPoints, "@IN:1: column 3: column 'sx' appears twice"},
        BadTyre{"missing_column", "Fz_N,sx\n4000,0\n", kPoints,
                "@IN:1: missing column 'sy'; needed: Fz_N, sx, sy (progress optional)"},
        BadTyre{"fields", "Fz_N,sx,sy\n4000,0,0\n4000,0.1\n", kPoints,
                "@IN:3: expected 3 fields (Fz_N,sx,sy), got 2"},
        BadTyre{"not_a_number", "Fz_N,sx,sy\n4000,0,0\n4000,abc,0\n", kPoints,
                "@IN:3: column 2 (sx): expected a number, got 'abc'"},
        BadTyre{"empty_field", "Fz_N,sx,sy\n4000,,0\n", kPoints,
                "@IN:2: column 2 (sx): expected a number, got ''"},
        BadTyre{"nan", "sy,sx,Fz_N\nnan,0,4000\n", kPoints,
                "@IN:2: column 1 (sy): must be a finite number, got nan"},
        BadTyre{"sign_and_minus", "Fz_N,sx,sy\n4000,+-0.05,0\n", kPoints,
                "@IN:2: column 2 (sx): expected a number, got '+-0.05'"},
        BadTyre{"beyond_double", "Fz_N,sx,sy\n4000,0,1e999\n", kPoints,
                "@IN:2: column 3 (sy): '1e999' is out of the range of a double (at most about "
                "1.8e308 in magnitude)"},
        BadTyre{"zero_width_space", "\u200bFz_N,sx,sy\n4000,0,0\n", kPoints,
                "@IN:1: column 1: unknown column '\\u200bFz_N'; allowed: Fz_N, sx, sy, progress"},
        BadTyre{"negative_load", "sx,sy,Fz_N\n0,0,-5\n", kPoints,
                "@IN:2: column 3 (Fz_N): must be >= 0 (N), got -5"},
        BadTyre{"load_too_large", "Fz_N,sx,sy\n1e308,0.05,0.02\n", kPoints,
                "@IN:2: column 1 (Fz_N): must be at most 1e6 (N), got 1e+308"},
        BadTyre{"slip_too_large", "Fz_N,sx,sy\n4000,0,-1e300\n", kPoints,
                "@IN:2: column 3 (sy): must be within -1e6..1e6 (-), got -1e+300"},
        BadTyre{"nul_in_field", std::string("Fz_N,sx,sy\n4000,0.02\0,0\n", 23), kPoints,
                "@IN:2: column 2 (sx): expected a number, got '0.02\\u0000'"},
        BadTyre{"long_field", "Fz_N,sx,sy\n4000," + std::string(200, '7') + "x,0\n", kPoints,
                "@IN:2: column 2 (sx): expected a number, got '" + std::string(80, '7') + "...'"},
        BadTyre{"progress", "Fz_N,sx,sy,progress\n4000,0,0,1\n4000,0,0,1.5\n", kPoints,
                "@IN:3: column 4 (progress): must be in [0, 1] (-), got 1.5"},
        BadTyre{"wheel", "Fz_N,sx,sy\n", "--wheel FX --points @IN --out @OUT",
                "--wheel: unknown wheel 'FX'; allowed: FL, FR, RL, RR"},
        BadTyre{"neither", "", "--wheel FL",
                "tyre: give --points IN.csv --out OUT.csv, or --plot FILE.png"},
        BadTyre{"both", "Fz_N,sx,sy\n", "--wheel FL --points @IN --plot @OUT.png",
                "tyre: --points and --plot exclude each other; give one"},
        BadTyre{"no_out", "Fz_N,sx,sy\n", "--wheel FL --points @IN",
                "tyre: --points needs --out OUT.csv"},
        // An empty name is refused as one, not taken for a missing option.
        BadTyre{"points_empty", "", "--wheel FL --points '' --out @OUT", "--points: empty path"},
        BadTyre{"out_empty", "Fz_N,sx,sy\n4000,0,0\n", "--wheel FL --points @IN --out ''",
                "--out: empty path"},
        BadTyre{"plot_empty", "", "--wheel FL --plot ''", "--plot: empty path"},
        BadTyre{"out_with_plot", "", "--wheel FL --plot x.png --out @OUT",
                "tyre: --out goes with --points; --plot names its own file"},
        BadTyre{"progress_with_points", "Fz_N,sx,sy\n", kPoints + " --progress 1",
                "tyre: --progress goes with --plot; with --points, give a progress column"},
        BadTyre{"progress_range", "", "--wheel FL --plot @OUT.png --progress 2",
                "--progress: must be in [0, 1], got 2"},
        // --progress is read as the points file's numbers are: not CLI11's (which took ""
        // as 0 and 0x1 as 1, and said "Could not convert" of the rest).
        BadTyre{"progress_not_a_number", "", "--wheel FL --plot @OUT.png --progress abc",
                "--progress: expected a number in [0, 1], got 'abc'"},
        BadTyre{"progress_empty", "", "--wheel FL --plot @OUT.png --progress ''",
                "--progress: expected a number in [0, 1], got ''"},
        BadTyre{"progress_hex", "", "--wheel FL --plot @OUT.png --progress 0x1",
                "--progress: expected a number in [0, 1], got '0x1'"},
        BadTyre{"progress_nan", "", "--wheel FL --plot @OUT.png --progress nan",
                "--progress: expected a number in [0, 1], got 'nan'"},
        BadTyre{"plot_not_png", "", "--wheel FL --plot @OUT.txt",
                "--plot: expected a .png file name, got '@OUT.txt'"},
        BadTyre{"plot_dir", "", "--wheel FL --plot @OUT/x.png",
                "@OUT/x.png: cannot write output file: no directory @OUT"},
        BadTyre{"scenario_set", "Fz_N,sx,sy\n", kPoints + " --set vehicle.mass_kg=0",
                "--set 'vehicle.mass_kg=0': vehicle.mass_kg: must be > 0 (kg), got 0"},
        BadTyre{"no_wheel", "Fz_N,sx,sy\n", "--points @IN --out @OUT",
                "--wheel is required (see blowout --help)"}),
    [](const auto& info) { return info.param.name; });

TEST(TyreCli, AByteOrderMarkIsRead) {
  const std::string points = "Fz_N,sx,sy\n4000,0.02,0.05\n";
  EXPECT_EQ(tyre_points("FL", "\xEF\xBB\xBF" + points, "").rows,
            tyre_points("FL", points, "").rows);
}

// The numbers as the .tir reader reads them: a leading '+', an exponent, a value below the
// smallest double as 0.
TEST(TyreCli, NumbersAreReadAsTheTirReaderReadsThem) {
  EXPECT_EQ(tyre_points("FL", "Fz_N,sx,sy\n+4e3,+2E-2,5e-2\n4000,1e-400,0\n", "").rows,
            tyre_points("FL", "Fz_N,sx,sy\n4000,0.02,0.05\n4000,0,0\n", "").rows);
}

TEST(TyreCli, NonFiniteForcesAreNotWritten) {
  // Coefficients can still overflow: LMUX = 1e308 with PDX1 = 1e10 makes mux infinite,
  // and at zero slip Fx = mux Fz sin(0) is not a number.
  std::string tir = slurp(kSource / "data/tyres/pac2002_commonroad.tir");
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"LMUX                     = 1 ", "LMUX = 1e308 "},
        {"PDX1                     = 1.1739", "PDX1 = 1e10"}}) {
    ASSERT_NE(tir.find(from), std::string::npos) << from;
    tir.replace(tir.find(from), from.size(), to);
  }
  const fs::path file = write("huge-mux.tir", tir);
  const fs::path in = write("points.csv", "Fz_N,sx,sy\n4000,0,0\n4000,-0.05,0.02\n");
  const fs::path out = scratch() / "forces.csv";
  const Cli r =
      run_cli("tyre --wheel FL --points " + in.string() + " --out " + out.string() +
              " --set tyre.front.model=magic_formula --set tyre.front.tir_file=" + file.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("blowout: error: " + in.string() +
                            ":2: the tyre's forces are not finite at this point (Fx ",
                        0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("N): check the tyre's coefficients\n"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// --out naming the points file (by another spelling, or a link to it) is refused, and
// the points stay as they were.
TEST(TyreCli, OutputOverThePointsIsRefused) {
  const std::string points = "Fz_N,sx,sy\n4000,0.02,0.05\n";
  const fs::path in = write("same.csv", points);
  const fs::path link = scratch() / "same-link.csv";
  fs::create_symlink(in, link);
  for (const fs::path& out : {in, in.parent_path() / "." / in.filename(), link}) {
    const Cli r = run_cli("tyre --wheel FL --points " + in.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << out;
    EXPECT_EQ(r.err, "blowout: error: tyre: --out " + out.string() +
                         " is the points file itself; name another file for the forces\n");
    EXPECT_EQ(slurp(in), points);
  }
}

// Nor over the scenario or a .tir file it reads (both left as they were).
TEST(TyreCli, OutputOverTheScenarioOrItsTyreFileIsRefused) {
  const std::string points = "Fz_N,sx,sy\n4000,0.02,0.05\n";
  const fs::path in = write("inputs-points.csv", points);
  const std::string tir = slurp(kSource / "data/tyres/pac2002_commonroad.tir");
  const fs::path tir_file = write("inputs-tyre.tir", tir);
  const std::string scenario =
      "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = \"inputs-tyre.tir\"\n";
  const fs::path sc = write("inputs-scenario.toml", scenario);
  for (const fs::path& out : {sc, tir_file}) {
    const Cli r = run_cli("tyre " + sc.string() + " --wheel FL --points " + in.string() +
                          " --out " + out.string());
    EXPECT_EQ(r.code, 2) << out;
    EXPECT_EQ(r.err, "blowout: error: tyre: --out " + out.string() +
                         " is an input of the command (" +
                         (out == sc ? sc.string() : fs::absolute(tir_file).string()) +
                         "); name another file for the forces\n");
    EXPECT_EQ(slurp(sc), scenario);
    EXPECT_EQ(slurp(tir_file), tir);
  }
  // Another file is written as before.
  EXPECT_EQ(run_cli("tyre " + sc.string() + " --wheel FL --points " + in.string() + " --out " +
                    (scratch() / "inputs-forces.csv").string())
                .code,
            0);
}

// The run's bounds concern runs: a scenario too long to run still gives its tyres.
TEST(TyreCli, TheRunsBoundsDoNotConcernTheTyreCommand) {
  const std::string points = "Fz_N,sx,sy\n4000,0.02,0.05\n";
  const std::string longest =
      " --set simulation.t_end_s=1e9 --set simulation.output_interval_s=1e-6";
  EXPECT_EQ(run_cli("run -q" + longest).code, 2);
  const Table t = tyre_points("FL", points, longest);
  EXPECT_EQ(t.rows, tyre_points("FL", points, "").rows);
}

TEST(TyreCli, PlotWritesAPng) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  for (const std::string& set : {std::string(), kMf}) {
    const fs::path png = scratch() / (set.empty() ? "brush.png" : "mf.png");
    const Cli r = run_cli("tyre --wheel FL --plot " + png.string() + " --progress 1" + set);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out, "figure: " + png.string() + "\n");
    const std::string bytes = slurp(png);
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
  }
  // Nothing but the figures (and the captured output) left behind.
  for (const auto& e : fs::directory_iterator(scratch())) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "brush.png" || name == "mf.png" || name == "stdout" || name == "stderr")
        << name;
  }
}
