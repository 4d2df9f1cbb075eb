// The real `blowout` binary: outputs, repeatability, and every bad input's error.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "blowout/reproduce.hpp"
#include "blowout/version.hpp"
#include "cli_helpers.hpp"

using nlohmann::json;
using namespace blowout::testing;

TEST(Cli, RunWithoutArgumentsPrintsThePaperCaseSummary) {
  const Cli r = run_cli("run");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("FL burst, driver braking, controller none"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final position x, y            117.37 m, 3.514 m"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("path after blow-out            89.72 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stop time                      6.781 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("100.0 km/h"), std::string::npos);
}

TEST(Cli, RunWritesOutputsAndTheResolvedScenarioRepeatsTheRun) {
  const fs::path out = scratch() / "run1";
  fs::remove_all(out);
  const Cli r = run_cli("run " + (kSource / "scenarios/paper/rl-brake-none.toml").string() +
                        " --out " + out.string() + " --set initial.speed_mps=25 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  for (const char* f : {"timeseries.csv", "summary.json", "scenario.resolved.toml", "road.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // No temporary files left.
  int files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.is_regular_file();
  EXPECT_EQ(files, 4);

  const std::string csv = slurp(out / "timeseries.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* col :
       {"t_s",         "x_m",      "y_m",         "psi_rad",     "vx_mps",    "vy_mps",
        "r_radps",     "beta_rad", "ax_mps2",     "ay_mps2",     "delta_rad", "omega_fl_radps",
        "Fz_rr_N",     "Fx_fr_N",  "Fy_rl_N",     "sx_fl",       "sy_rr",     "Tb_fl_Nm",
        "Tctrl_rr_Nm", "R_rl_m",   "r_ref_radps", "s_smc_radps", "dM_Nm"})
    EXPECT_NE(("," + header + ",").find(std::string(",") + col + ","), std::string::npos) << col;
  // Every column is listed, in the file's order, with its meaning, by `blowout defaults
  // --columns`, and docs/conventions.md holds that list.
  const Cli cols = run_cli("defaults --columns");
  ASSERT_EQ(cols.code, 0) << cols.err;
  std::string listed;
  for (std::size_t p = 0; (p = cols.out.find('`', p)) != std::string::npos;) {
    const std::size_t q = cols.out.find('`', p + 1);
    listed += (listed.empty() ? "" : ",") + cols.out.substr(p + 1, q - p - 1);
    p = q + 1;
  }
  EXPECT_EQ(listed, header);
  const std::string conventions = slurp(kSource / "docs/conventions.md");
  const std::string open = "<!-- timeseries columns: blowout defaults --columns -->\n";
  const std::size_t a = conventions.find(open), b = conventions.find("<!-- end of the timeseries");
  ASSERT_TRUE(a != std::string::npos && b != std::string::npos);
  EXPECT_EQ(conventions.substr(a + open.size(), b - a - open.size()), cols.out)
      << "docs/conventions.md: paste the output of blowout defaults --columns";

  const json summary = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["scenario"], "rl-brake-none");
  EXPECT_EQ(summary["version"], blowout::kVersion);
  for (const char* k :
       {"stop_time_s", "stopped", "x_end_m", "y_end_m", "psi_end_rad", "max_lateral_deviation_m",
        "lane_exit_time_s", "peak_yaw_rate_radps", "peak_sideslip_rad", "path_after_blowout_m",
        "peak_brake_torque_control_Nm"})
    EXPECT_TRUE(summary.contains(k)) << k;
  EXPECT_TRUE(summary["stopped"].get<bool>());

  // Re-running the resolved scenario reproduces the summary exactly.
  const fs::path out2 = scratch() / "run2";
  fs::remove_all(out2);
  ASSERT_EQ(
      run_cli("run " + (out / "scenario.resolved.toml").string() + " -q -o " + out2.string()).code,
      0);
  EXPECT_EQ(slurp(out2 / "summary.json"), slurp(out / "summary.json"));
  EXPECT_EQ(slurp(out2 / "timeseries.csv"), csv);
}

TEST(Cli, CheckValidatesWithoutRunning) {
  const Cli r = run_cli("check " + (kSource / "scenarios/paper/fl-brake-smc.toml").string());
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find(": ok (fl-brake-smc: FL burst, driver braking, controller smc)"),
            std::string::npos)
      << r.out;
}

TEST(Cli, HelpAndVersion) {
  const Cli v = run_cli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out, std::string("blowout ") + blowout::kVersion + "\n");
  const Cli h = run_cli("run --help");
  EXPECT_EQ(h.code, 0);
  for (const char* opt : {"--out", "--set", "--quiet", "scenario"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
  const Cli top = run_cli("--help");
  for (const char* cmd : {"run", "check", "defaults"})
    EXPECT_NE(top.out.find(cmd), std::string::npos);
}

// CliBadInput (cli_helpers.hpp): the test, here; cases here and beside their features.
TEST_P(CliBadInput, OneLineErrorExitTwoNoOutputs) {
  const BadInput& b = GetParam();
  std::string file;
  if (!b.file_text.empty()) file = write(b.name + ".toml", b.file_text).string();
  const fs::path out = scratch() / ("out-" + b.name);
  fs::remove_all(out);
  std::string args = b.args;
  for (std::size_t p; (p = args.find("FILE")) != std::string::npos;) args.replace(p, 4, file);
  // Every `run` also asks for outputs, to show that none are left behind.
  if (args.rfind("run", 0) == 0) args += " --out " + out.string();
  const Cli r = run_cli(args);
  EXPECT_EQ(r.code, 2) << r.err;
  std::string expected = "blowout: error: " + b.message + "\n";
  if (const std::size_t p = expected.find("CASES"); p != std::string::npos) {
    std::string ids;
    for (const auto& c : blowout::reproduction_cases()) ids += (ids.empty() ? "" : " ") + c.id;
    expected.replace(p, 5, ids);
  }
  for (std::size_t p; (p = expected.find("FILE")) != std::string::npos;)
    expected.replace(p, 4, file);
  EXPECT_EQ(r.err, expected);
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out)) << "output left behind";
}

INSTANTIATE_TEST_SUITE_P(
    All, CliBadInput,
    ::testing::Values(
        BadInput{
            "directory", "", "run " + fs::temp_directory_path().string(),
            fs::temp_directory_path().string() + ": cannot read scenario file: it is a directory"},
        BadInput{"missing", "", "run " + (fs::temp_directory_path() / "no-such.toml").string(),
                 (fs::temp_directory_path() / "no-such.toml").string() +
                     ": cannot read scenario file: no such file"},
        BadInput{
            "malformed", "[vehicle\nmass_kg = 1\n", "run FILE",
            "FILE:1:9: malformed TOML: Error while parsing table header: expected ']', saw '\\n'"},
        BadInput{"unknown_section", "[vehical]\nmass_kg = 1\n", "run FILE",
                 "FILE:1:2: unknown key 'vehical'; did you mean 'vehicle'?"},
        BadInput{"sweep_file", "base = \"x.toml\"\n[grid]\n\"initial.speed_mps\" = [20]\n",
                 "check FILE",
                 "FILE:1:1: unknown key 'base'; 'base' is a sweep file's key, and a scenario has "
                 "none (a sweep file runs with `blowout sweep`; a sweep's base is a "
                 "scenario)"},
        BadInput{"sweep_grid", "[grid]\n\"initial.speed_mps\" = [20]\n", "run FILE",
                 "FILE:1:2: unknown key 'grid'; 'grid' is a sweep file's key, and a scenario has "
                 "none (a sweep file runs with `blowout sweep`; a sweep's base is a "
                 "scenario)"},
        BadInput{
            "unknown_key", "[tyre.front]\nfrictoin = 0.5\n", "run FILE",
            "FILE:2:1: unknown key 'tyre.front.frictoin'; did you mean 'tyre.front.friction'?"},
        BadInput{"wrong_type", "[vehicle]\nmass_kg = \"heavy\"\n", "run FILE",
                 "FILE:2:11: vehicle.mass_kg: expected a number (kg), got a string"},
        BadInput{"mass", "[vehicle]\nmass_kg = 0\n", "run FILE",
                 "FILE:2:11: vehicle.mass_kg: must be > 0 (kg), got 0"},
        BadInput{"friction", "[tyre.rear]\nfriction = -0.9\n", "run FILE",
                 "FILE:2:12: tyre.rear.friction: must be > 0 (-), got -0.9"},
        BadInput{"length", "[vehicle]\ntrack_front_m = 0.0\n", "run FILE",
                 "FILE:2:17: vehicle.track_front_m: must be > 0 (m), got 0"},
        BadInput{"radius", "[tyre.front]\nrolling_radius_m = -0.3\n", "run FILE",
                 "FILE:2:20: tyre.front.rolling_radius_m: must be > 0 (m), got -0.3"},
        BadInput{"tyre_model", "[tyre.front]\nmodel = \"magic\"\n", "run FILE",
                 "FILE:2:9: tyre.front.model: unknown value \"magic\"; allowed: \"brush\", "
                 "\"magic_formula\""},
        BadInput{"mf_without_file", "[tyre.rear]\nmodel = \"magic_formula\"\n", "run FILE",
                 "FILE:2:9: tyre.rear.tir_file: a magic_formula tyre needs a .tir property file "
                 "(tyre.rear.tir_file = \"my-tyre.tir\", or builtin:NAME for a file of "
                 "data/tyres/)"},
        BadInput{"duplicate_quoted_key", "\"blowout.onset_s\" = 1.0\n\"blowout.onset_s\" = 2.0\n",
                 "run FILE",
                 "FILE:2:21: malformed TOML: Error while parsing key-value pair: cannot redefine "
                 "existing floating-point '\"blowout.onset_s\"'"},
        BadInput{"duplicate_quoted_table", "[\"blowout\"]\nwheel = \"RL\"\n[\"blowout\"]\n",
                 "run FILE",
                 "FILE:3:1: malformed TOML: Error while parsing table header: cannot redefine "
                 "existing table '\"blowout\"'"},
        BadInput{"mf_without_file_set", "", "run --set tyre.front.model=magic_formula",
                 "--set 'tyre.front.model=magic_formula': tyre.front.tir_file: a magic_formula "
                 "tyre needs a .tir property file (tyre.front.tir_file = \"my-tyre.tir\", or "
                 "builtin:NAME for a file of data/tyres/)"},
        BadInput{"mf_empty_file", "[tyre.rear]\nmodel = \"magic_formula\"\ntir_file = \"\"\n",
                 "run FILE",
                 "FILE:3:12: tyre.rear.tir_file: an empty path; a magic_formula tyre needs a .tir "
                 "property file (tyre.rear.tir_file = \"my-tyre.tir\", or builtin:NAME for a "
                 "file of data/tyres/)"},
        BadInput{"mf_empty_file_set",
                 "[tyre.rear]\nmodel = \"magic_formula\"\ntir_file = "
                 "\"builtin:pac2002_commonroad.tir\"\n",
                 "run FILE --set 'tyre.rear.tir_file=\"\"'",
                 "--set 'tyre.rear.tir_file=\"\"': tyre.rear.tir_file: an empty path; a "
                 "magic_formula tyre needs a .tir property file (tyre.rear.tir_file = "
                 "\"my-tyre.tir\", or builtin:NAME for a file of data/tyres/)"},
        BadInput{"tir_for_brush", "[tyre.front]\ntir_file = \"x.tir\"\n", "run FILE",
                 "FILE:2:12: tyre.front.tir_file: a .tir file is read only by a magic_formula "
                 "tyre, and tyre.front.model is \"brush\" (set tyre.front.model = "
                 "\"magic_formula\")"},
        BadInput{"tir_missing",
                 "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = \"/nonexistent/x.tir\"\n",
                 "run FILE",
                 "FILE:3:12: tyre.front.tir_file: /nonexistent/x.tir: cannot read tyre property "
                 "file: no such file"},
        BadInput{"builtin_missing", "",
                 "run --set tyre.front.model=magic_formula --set "
                 "tyre.front.tir_file=builtin:nothing.tir",
                 "--set 'tyre.front.tir_file=builtin:nothing.tir': tyre.front.tir_file: "
                 "builtin:nothing.tir: no such shipped tyre file; shipped: pac2002_commonroad.tir"},
        BadInput{"brush_key_for_mf",
                 "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = "
                 "\"builtin:pac2002_commonroad.tir\"\nfriction = 0.3\n",
                 "run FILE",
                 "FILE:4:12: tyre.front.friction: read only by a brush tyre, and this axle's model "
                 "is \"magic_formula\" (its .tir file gives its stiffness and friction; a wet "
                 "road: road.friction_factor)"},
        BadInput{"roll_share", "[vehicle]\nroll_stiffness_front_share = 1.5\n", "run FILE",
                 "FILE:2:30: vehicle.roll_stiffness_front_share: must be in [0, 1] (-), got 1.5"},
        BadInput{"drag", "[vehicle]\ndrag_area_m2 = -1\n", "run FILE",
                 "FILE:2:16: vehicle.drag_area_m2: must be >= 0 (m^2), got -1"},
        BadInput{"air", "[vehicle]\nair_density_kgpm3 = 0\n", "run FILE",
                 "FILE:2:21: vehicle.air_density_kgpm3: must be > 0 (kg/m^3), got 0"},
        BadInput{"preset", "[vehicle]\npreset = \"bmw\"\n", "run FILE",
                 "FILE:2:10: vehicle.preset: unknown value \"bmw\"; allowed: \"paper\", "
                 "\"ford_escort\", \"bmw_320i\", \"vw_vanagon\""},
        BadInput{"road_friction", "[road]\nfriction_factor = 0\n", "run FILE",
                 "FILE:2:19: road.friction_factor: must be > 0 (-), got 0"},
        BadInput{"rolling_resistance", "[tyre.rear]\nrolling_resistance = -0.01\n", "run FILE",
                 "FILE:2:22: tyre.rear.rolling_resistance: must be >= 0 (-), got -0.01"},
        BadInput{"ratio_rr", "[blowout]\nratio_rolling_resistance = -1\n", "run FILE",
                 "FILE:2:28: blowout.ratio_rolling_resistance: must be > 0 (-), got -1"},
        BadInput{"duration", "[blowout]\nduration_s = 0\n", "run FILE",
                 "FILE:2:14: blowout.duration_s: must be > 0 (s), got 0"},
        BadInput{"ratio", "[blowout]\nratio_radius = -1\n", "run FILE",
                 "FILE:2:16: blowout.ratio_radius: must be > 0 (-), got -1"},
        BadInput{"sample_time", "[controller]\nsample_time_s = 0\n", "run FILE",
                 "FILE:2:17: controller.sample_time_s: must be >= 1e-06 (s), got 0"},
        BadInput{"output_interval", "[simulation]\noutput_interval_s = -0.01\n", "run FILE",
                 "FILE:2:21: simulation.output_interval_s: must be >= 1e-06 (s), got -0.01"},
        BadInput{"t_end", "[simulation]\nt_end_s = 0\n", "run FILE",
                 "FILE:2:11: simulation.t_end_s: must be > 0 (s), got 0"},
        BadInput{"wheel", "[blowout]\nwheel = \"FX\"\n", "run FILE",
                 "FILE:2:9: blowout.wheel: unknown value \"FX\"; allowed: \"FL\", \"FR\", \"RL\", "
                 "\"RR\", \"none\""},
        BadInput{"steer_order", "[driver.steer]\npoints = [[0.0, 0.0], [2.0, 0.01], [1.0, 0.0]]\n",
                 "run FILE",
                 "FILE:2:36: driver.steer.points: times must increase strictly, got 1 s after 2 s"},
        BadInput{"steer_shape", "[driver.steer]\npoints = [[0.0, 0.0, 1.0]]\n", "run FILE",
                 "FILE:2:11: driver.steer.points: expected an array of [t_s, delta_rad] pairs, got "
                 "[ 0.0, 0.0, 1.0 ]"},
        BadInput{"nan", "[initial]\nspeed_mps = nan\n", "run FILE",
                 "FILE:2:13: initial.speed_mps: must be a finite number, got nan"},
        BadInput{"inf", "[vehicle]\nyaw_inertia_kgm2 = inf\n", "run FILE",
                 "FILE:2:20: vehicle.yaw_inertia_kgm2: must be a finite number, got inf"},
        BadInput{"set_syntax", "", "run --set blowout.wheel",
                 "--set 'blowout.wheel': expected section.key=value, e.g. blowout.wheel=RL"},
        BadInput{"set_value", "", "run --set 'initial.speed_mps=[1,'",
                 "--set 'initial.speed_mps=[1,': '[1,' is not a TOML value (Error while parsing "
                 "array: encountered end-of-file); allowed: a number, \"string\", bare word, "
                 "boolean, array or inline table"},
        // An inline table is a value a --set takes: what is wrong with this one is said.
        BadInput{"set_inline_table", "", "run --set 'vehicle={mass_kg=1500, mass_kg=1600}'",
                 "--set 'vehicle={mass_kg=1500, mass_kg=1600}': '{mass_kg=1500, mass_kg=1600}' "
                 "is not a TOML value (Error while parsing key-value pair: cannot redefine "
                 "existing integer 'mass_kg'); allowed: a number, \"string\", bare word, "
                 "boolean, array or inline table"},
        BadInput{
            "set_key", "", "run --set blowout.whel=RL",
            "--set 'blowout.whel=RL': unknown key 'blowout.whel'; did you mean 'blowout.wheel'?"},
        BadInput{"controller_type", "[controller]\ntype = \"mpc\"\n", "run FILE",
                 "FILE:2:8: controller.type: unknown value \"mpc\"; allowed: \"none\", \"smc\", "
                 "\"pid\", \"lqr\""},
        BadInput{"abs_thresholds", "[controller]\nabs = true\nabs_slip_low = 0.2\n", "run FILE",
                 "FILE:3:16: controller.abs_slip_low: controller.abs_slip_low (0.2) must be below "
                 "controller.abs_slip_high (0.15)"},
        BadInput{"abs_thresholds_abs_off", "[controller]\nabs_slip_high = 0.04\n", "run FILE",
                 "FILE:2:17: controller.abs_slip_high: controller.abs_slip_low (0.05) must be "
                 "below controller.abs_slip_high (0.04)"},
        BadInput{"abs_release", "[controller]\nabs_release_factor = 1\n", "run FILE",
                 "FILE:2:22: controller.abs_release_factor: must be in (0, 1) (-), got 1"},
        BadInput{"abs_reapply_speed", "[controller]\nabs_reapply_speed_mps = -1\n", "run FILE",
                 "FILE:2:25: controller.abs_reapply_speed_mps: must be >= 0 (m/s), got -1"},
        BadInput{"abs_bool", "[controller]\nabs = \"yes\"\n", "run FILE",
                 "FILE:2:7: controller.abs: expected true or false, got a string"},
        BadInput{"abs_and_slip_limit", "[controller]\nabs = true\nslip_limit = 0.1\n", "run FILE",
                 "FILE:2:7: controller.abs: the ABS replaces the slip limiter: set "
                 "controller.slip_limit = 0 or controller.abs = false, not both"},
        BadInput{"lqr_weight", "[controller]\nlqr_r_moment = 0\n", "run FILE",
                 "FILE:2:16: controller.lqr_r_moment: must be > 0 (1/(N m)^2), got 0"},
        BadInput{"lqr_weight_negative", "", "run --set controller.lqr_q_yaw_rate=-1",
                 "--set 'controller.lqr_q_yaw_rate=-1': controller.lqr_q_yaw_rate: must be > 0 "
                 "(1/(rad/s)^2), got -1"},
        BadInput{"detect_threshold", "[controller]\ndetect_threshold = 0\n", "run FILE",
                 "FILE:2:20: controller.detect_threshold: must be > 0 (-), got 0"},
        BadInput{"detect_samples", "[controller]\ndetect_samples = 2.5\n", "run FILE",
                 "FILE:2:18: controller.detect_samples: must be a whole number of samples, got "
                 "2.5"},
        BadInput{"allocation", "[controller]\nallocation = \"left\"\n", "run FILE",
                 "FILE:2:14: controller.allocation: unknown value \"left\"; allowed: "
                 "\"opposite_side\", \"both_sides\""},
        BadInput{"gain_k", "[controller]\ngain_k = 0.0\n", "run FILE",
                 "FILE:2:10: controller.gain_k: must be > 0 (rad/s^2), got 0"},
        BadInput{"boundary_layer", "[controller]\nboundary_layer = -0.02\n", "run FILE",
                 "FILE:2:18: controller.boundary_layer: must be > 0 (rad/s), got -0.02"},
        BadInput{"lambda", "", "run --set controller.lambda=-2",
                 "--set 'controller.lambda=-2': controller.lambda: must be >= 0 (1/s), got -2"},
        BadInput{"reproduce_case", "", "reproduce --out /tmp/blowout-never --only nope",
                 "--only: unknown case 'nope'; cases: CASES"},
        BadInput{"check_range", "[blowout]\nonset_s = -1\n", "check FILE",
                 "FILE:2:11: blowout.onset_s: must be >= 0 (s), got -1"},
        BadInput{"bad_option", "", "run --speed 3",
                 "The following argument was not expected: --speed (see blowout --help)"}),
    [](const auto& info) { return info.param.name; });

TEST(Cli, UnwritableOutputDirectoryIsAnInputError) {
  const fs::path file = write("plainfile", "x");
  const Cli r = run_cli("run --out " + (file / "sub").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (file / "sub").string() +
                       ": cannot create output directory: Not a directory\n");
}

TEST(Cli, AByteOrderMarkMayStartAScenarioFile) {
  const std::string text = "name = \"marked\"\n[blowout]\nwheel = \"RL\"\n";
  const fs::path plain = write("plain.toml", text),
                 marked = write("marked.toml", "\xEF\xBB\xBF" + text);
  const Cli a = run_cli("run " + plain.string()), b = run_cli("run " + marked.string());
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(b.out, a.out);
  EXPECT_NE(a.out.find("RL"), std::string::npos) << a.out;
}

TEST(Cli, AFileNameThatIsNotUtf8NamesTheRunWithReplacementCharacters) {
  // The default name is the file's: its bytes that are not UTF-8 become U+FFFD in the
  // JSON outputs (summary.json must be UTF-8), as they do in the resolved scenario.
  const fs::path file = write(
      "n\xff"
      "ame.toml",
      "[blowout]\nwheel = \"RL\"\n");
  const fs::path out = scratch() / "not-utf8";
  const Cli r = run_cli("run -q \"" + file.string() + "\" --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j.at("scenario").get<std::string>(),
            "n\xEF\xBF\xBD"
            "ame");
  EXPECT_NE(slurp(out / "scenario.resolved.toml").find("name = \"n\\ufffdame\""),
            std::string::npos);
}

TEST(Cli, NumericalFailureExitsOneAndLeavesNoOutput) {
  const fs::path out = scratch() / "out-numerical";
  fs::remove_all(out);
  const Cli r = run_cli("run --set numerics.rel_tol=1e-300 --set numerics.abs_tol=1e-300 --out " +
                        out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("blowout: error: paper-default: numerical failure at t = ", 0), 0u)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, Rk4BeyondItsStabilityLimitWarnsOnceAndStillWrites) {
  // 4e-4 s is too long for the paper car's wheel spins near the stop (7200 1/s): one
  // warning line, the run's outputs as usual. 3.8e-4 s is within the limit: none.
  const fs::path out = scratch() / "out-rk4-unstable";
  fs::remove_all(out);
  const Cli r = run_cli("run -q --set numerics.method=rk4 --set numerics.fixed_step_s=4e-4 --out " +
                        out.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "blowout: warning: paper-default: numerics.fixed_step_s = 0.0004 s is beyond rk4's "
            "stability limit: the stiffest wheel spin or actuator reached a decay rate of 7200 "
            "1/s, for which rk4 is stable only with steps up to 2.785 / rate = 0.000387 s; the "
            "results may be inaccurate (use numerics.fixed_step_s <= 0.000387 or an adaptive "
            "numerics.method)\n");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  const Cli ok = run_cli("run -q --set numerics.method=rk4 --set numerics.fixed_step_s=3.8e-4");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
}

TEST(Cli, ARunDirectoryKeepsItsWarningsInSummaryJson) {
  // The scenario's warning (a burst after the end), then the run's (rk4 beyond its
  // limit), in summary.json as on stderr; a run without warnings has no such key.
  const fs::path out = scratch() / "out-warnings", quiet = scratch() / "out-no-warnings";
  fs::remove_all(out);
  fs::remove_all(quiet);
  const Cli r = run_cli(
      "run -q --set numerics.method=rk4 --set numerics.fixed_step_s=4e-4 --set "
      "blowout.onset_s=20 --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_TRUE(j.contains("warnings")) << j.dump();
  ASSERT_EQ(j["warnings"].size(), 2u);
  const std::string late = j["warnings"][0], rk4 = j["warnings"][1];
  EXPECT_EQ(late,
            "blowout.onset_s = 20 s is at or after simulation.t_end_s = 15 s: the tyre does not "
            "burst in the run");
  EXPECT_EQ(rk4.rfind("numerics.fixed_step_s = 0.0004 s is beyond rk4's stability limit", 0), 0u);
  EXPECT_EQ(r.err,
            "blowout: warning: " + late + "\nblowout: warning: paper-default: " + rk4 + "\n");
  ASSERT_EQ(run_cli("run -q --out " + quiet.string()).code, 0);
  EXPECT_FALSE(nlohmann::json::parse(slurp(quiet / "summary.json")).contains("warnings"));
}

TEST(CliTyreFile, BadTirFilesAreRefusedWithTheirLine) {
  // A .tir file next to the scenario, named relative to it; each defect names the tyre
  // file and its line, exit 2, nothing written.
  const std::string good = slurp(kSource / "data/tyres/pac2002_commonroad.tir");
  struct Case {
    std::string from, to, message;
  };
  const Case cases[] = {
      {"PCX1                     = 1.6411", "PCX1 = abc",
       "PCX1 = abc is not a number; a number is expected (e.g. 1.1739, -8.8098e-06)"},
      {"PCX1                     = 1.6411", "PCXX1 = 1.6411",
       "unknown key PCXX1 in [LONGITUDINAL_COEFFICIENTS]; did you mean 'PCX1'?"},
      {"LENGTH                   = 'meter'", "LENGTH = 'mm'",
       "LENGTH = 'mm' is not the SI unit; allowed: 'meter', 'meters', 'metre', 'm' (the model "
       "reads SI files only)"},
  };
  for (const Case& c : cases) {
    const std::size_t at = good.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    std::string text = good;
    text.replace(at, c.from.size(), c.to);
    const std::size_t line = std::count(good.begin(), good.begin() + at, '\n') + 1;
    const fs::path tir = write("bad-tyre.tir", text);
    const fs::path sc =
        write("mf.toml", "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = \"bad-tyre.tir\"\n");
    const fs::path out = scratch() / "out-tir";
    const Cli r = run_cli("run " + sc.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err, "blowout: error: " + sc.string() + ":3:12: tyre.front.tir_file: " +
                         tir.string() + ":" + std::to_string(line) + ": " + c.message + "\n");
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(CliTyreFile, ANegativeRollingResistanceFromTheFileIsRefused) {
  // QSY1 becomes the axle's rolling_resistance, whose own check (>= 0) has run before the
  // file is read: a negative QSY1 would drive the car. Refused, unless the key is set.
  std::string text = slurp(kSource / "data/tyres/pac2002_commonroad.tir");
  const std::string from = "QSY1                     = 0.01";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "QSY1 = -0.05");
  const auto line = std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n'));
  const fs::path tir = write("negative-qsy1.tir", text);
  const fs::path sc = write("mf-qsy1.toml",
                            "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = "
                            "\"negative-qsy1.tir\"\n");
  const fs::path out = scratch() / "out-qsy1";
  Cli r = run_cli("run " + sc.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + sc.string() +
                       ":3:12: tyre.front.tir_file: " + tir.string() + ":" + line +
                       ": QSY1 = -0.05 is negative; it is taken as tyre.front.rolling_resistance, "
                       "which must be >= 0 (set tyre.front.rolling_resistance to use this file)\n");
  EXPECT_FALSE(fs::exists(out));
  r = run_cli("check " + sc.string() + " --set tyre.front.rolling_resistance=0.01");
  EXPECT_EQ(r.code, 0) << r.err;
}

// ---- Figures: paths reach the plotting scripts as they are; bad targets are bad input ----

bool python_plots() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

TEST(CliFigures, PathsReachTheScriptsAsTheyAre) {
  if (!python_plots()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  // Quotes and semicolons in the names: no shell reads them (they once ran `touch`).
  const fs::path dir = scratch();
  const fs::path png = dir / "a';touch INJECTED;'.png";
  Cli r = run_cli("tyre --wheel FL --plot \"" + png.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(png));
  const fs::path run = dir / "r';touch INJECTED;'un";
  ASSERT_EQ(run_cli("run -q --set simulation.t_end_s=2 --out \"" + run.string() + "\"").code, 0);
  r = run_cli("plot \"" + run.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(run / "run.png"));
  const fs::path repro = dir / "p';touch INJECTED;'x";
  r = run_cli("reproduce --only fl-brake-none --jobs 1 --out \"" + repro.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(repro / "summary.md"));
  EXPECT_FALSE(fs::exists(dir / "INJECTED"));
  EXPECT_FALSE(fs::exists(fs::current_path() / "INJECTED"));
}

TEST(CliFigures, BadTargetsAndRunDirectoriesAreInputErrors) {
  if (!python_plots()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const fs::path dir = scratch();
  const fs::path run = dir / "run";
  ASSERT_EQ(run_cli("run -q --set simulation.t_end_s=2 --out " + run.string()).code, 0);
  // A folder where the figure should go: refused before the script runs.
  fs::create_directory(dir / "d.png");
  Cli r = run_cli("plot " + run.string() + " --out " + (dir / "d.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (dir / "d.png").string() +
                       ": cannot write output file: it is a directory\n");
  r = run_cli("tyre --wheel FL --plot " + (dir / "d.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (dir / "d.png").string() +
                       ": cannot write output file: it is a directory\n");
  // An interpreter that does not exist.
  r = run_cli("plot " + run.string() + " --python /nonexistent/python3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "blowout: error: --python: '/nonexistent/python3': cannot run it (No such file or "
            "directory)\n");
  // A damaged run: the script's one line, exit 2.
  const std::string ts = slurp(run / "timeseries.csv");
  std::ofstream(run / "timeseries.csv") << ts.substr(0, ts.size() / 2);
  r = run_cli("plot " + run.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("blowout: error: " + run.string() + ": not a readable run directory: ", 0),
            0u)
      << r.err;
  EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
  // Nothing left behind by any of them.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"d.png", "run", "stderr", "stdout"}));
  EXPECT_FALSE(fs::exists(run / "run.png"));
}

// ---- Bounded work, resolvable intervals, commands and paths (the io hardening) ----

INSTANTIATE_TEST_SUITE_P(
    Bounds, CliBadInput,
    ::testing::Values(
        BadInput{"rk4_steps", "",
                 "run -q --set numerics.method=rk4 --set numerics.fixed_step_s=1e-12",
                 "--set 'numerics.fixed_step_s=1e-12': numerics.fixed_step_s = 1e-12 with "
                 "simulation.t_end_s = 15: 1.5e13 rk4 steps; "
                 "at most 1e8 a run (raise numerics.fixed_step_s or lower simulation.t_end_s)"},
        // Each segment between events ends with a cut step: counted, so that a run the
        // check lets through cannot exceed the bound (t_end / h alone is 99,999,667 here).
        BadInput{"rk4_steps_with_segments", "",
                 "run -q --set numerics.method=rk4 --set numerics.fixed_step_s=3.00001e-7 --set "
                 "simulation.t_end_s=30",
                 "--set 'numerics.fixed_step_s=3.00001e-7': numerics.fixed_step_s = 3.00001e-07 "
                 "with simulation.t_end_s = 30: 100002675 rk4 steps; at most 1e8 a run (raise "
                 "numerics.fixed_step_s or lower simulation.t_end_s)"},
        // A tolerance looser than a tenth lets a step err by as much as the state it changes.
        BadInput{"rel_tol_one", "[numerics]\nrel_tol = 1.0\n", "run FILE",
                 "FILE:2:11: numerics.rel_tol: must be in (0, 0.1] (-), got 1"},
        BadInput{"rel_tol_just_above", "", "run -q --set numerics.rel_tol=0.10000001",
                 "--set 'numerics.rel_tol=0.10000001': numerics.rel_tol: must be in (0, 0.1] (-), "
                 "got 0.10000001"},
        BadInput{"abs_tol_huge", "", "run -q --set numerics.abs_tol=1e6",
                 "--set 'numerics.abs_tol=1e6': numerics.abs_tol: must be in (0, 0.1] (-), got "
                 "1e+06"},
        BadInput{"output_rows", "",
                 "run -q --set simulation.output_interval_s=1e-6 --set simulation.t_end_s=60",
                 "--set 'simulation.output_interval_s=1e-6': simulation.output_interval_s = 1e-06 "
                 "with simulation.t_end_s = 60: 6e7 output "
                 "rows; at most 1e7 a run (raise simulation.output_interval_s or lower "
                 "simulation.t_end_s)"},
        BadInput{"long_run", "", "run -q --set simulation.t_end_s=1e6",
                 "--set 'simulation.t_end_s=1e6': simulation.output_interval_s = 0.01 with "
                 "simulation.t_end_s = 1e+06: 1e8 "
                 "output rows; at most 1e7 a run (raise simulation.output_interval_s or lower "
                 "simulation.t_end_s)"},
        BadInput{"controller_samples", "",
                 "run -q --set controller.type=smc --set controller.sample_time_s=1e-6 --set "
                 "simulation.output_interval_s=1 --set simulation.t_end_s=1000",
                 "--set 'controller.sample_time_s=1e-6': controller.sample_time_s = 1e-06 with "
                 "simulation.t_end_s = 1000: 1e9 "
                 "controller samples; at most 1e8 a run (raise controller.sample_time_s or lower "
                 "simulation.t_end_s)"},
        // From a file: where the file sets the interval, else the end time.
        BadInput{"output_rows_file", "[simulation]\nt_end_s = 1e9\noutput_interval_s = 1e-6\n",
                 "run FILE",
                 "FILE:3:21: simulation.output_interval_s = 1e-06 with simulation.t_end_s = 1e+09: "
                 "1e15 output rows; at most 1e7 a run (raise simulation.output_interval_s or lower "
                 "simulation.t_end_s)"},
        // The --set that made it too long, not the file's interval.
        BadInput{"long_run_set", "[simulation]\noutput_interval_s = 0.01\n",
                 "run FILE --set simulation.t_end_s=1e6",
                 "--set 'simulation.t_end_s=1e6': simulation.output_interval_s = 0.01 with "
                 "simulation.t_end_s = 1e+06: 1e8 output rows; at most 1e7 a run (raise "
                 "simulation.output_interval_s or lower simulation.t_end_s)"},
        BadInput{"check_long_run", "[simulation]\nt_end_s = 1e9\n", "check FILE",
                 "FILE:2:11: simulation.output_interval_s = 0.01 with simulation.t_end_s = 1e+09: "
                 "1e11 output rows; at most 1e7 a run (raise simulation.output_interval_s or "
                 "lower simulation.t_end_s)"},
        BadInput{"long_run_file", "[simulation]\nt_end_s = 1e9\n", "run FILE",
                 "FILE:2:11: simulation.output_interval_s = 0.01 with simulation.t_end_s = 1e+09: "
                 "1e11 output rows; at most 1e7 a run (raise simulation.output_interval_s or "
                 "lower simulation.t_end_s)"},
        BadInput{"output_unresolved", "",
                 "run -q --set simulation.t_end_s=1e-3 --set simulation.output_interval_s=5e-10",
                 "--set 'simulation.output_interval_s=5e-10': simulation.output_interval_s: must "
                 "be >= 1e-06 (s), got 5e-10"},
        BadInput{"sample_unresolved", "",
                 "run -q --set controller.type=smc --set controller.sample_time_s=5e-10",
                 "--set 'controller.sample_time_s=5e-10': controller.sample_time_s: must be >= "
                 "1e-06 (s), got 5e-10"},
        BadInput{"unknown_command", "", "frobnicate",
                 "unknown command 'frobnicate' (commands: run, check, defaults, reproduce, "
                 "sweep, merge, tyre, plot; see blowout --help)"},
        BadInput{"no_command", "", "",
                 "missing a command; usage: blowout COMMAND [ARGS] (commands: run, check, "
                 "defaults, reproduce, sweep, merge, tyre, plot; see blowout --help)"},
        BadInput{"command_typo", "", "swep x.toml",
                 "unknown command 'swep'; did you mean 'sweep'? (commands: run, check, defaults, "
                 "reproduce, sweep, merge, tyre, plot; see blowout --help)"},
        BadInput{"check_missing", "", "check",
                 "check: missing the scenario file; usage: blowout check SCENARIO.toml [--set "
                 "SECTION.KEY=VALUE]..."},
        BadInput{"check_empty", "", "check ''", "scenario file: empty path"},
        BadInput{"plot_missing", "", "plot",
                 "plot: missing the run directory; usage: blowout plot RUN_DIR... [--out "
                 "FIGURE.png]"},
        BadInput{"plot_empty", "", "plot ''", "run directory: empty path"},
        // An empty --out is refused, not taken for the default DIR/run.png.
        BadInput{"plot_out_empty", "x", "plot FILE --out ''", "--out: empty path"},
        BadInput{"run_empty", "", "run ''", "scenario file: empty path"},
        BadInput{"reproduce_missing", "", "reproduce --no-plots",
                 "reproduce: missing --out DIR; usage: blowout reproduce --out DIR [--only "
                 "CASE]... [--jobs N] [--no-plots]"},
        BadInput{"reproduce_jobs", "", "reproduce --out /tmp/blowout-never --jobs -1",
                 "--jobs: must be between 1 and 256 (0: all cores), got -1"}),
    [](const auto& info) { return info.param.name; });

TEST(CliPaths, ReproduceChecksThePlottingBeforeItRunsAndWritesNothing) {
  const fs::path out = scratch() / "repro-no-plots";
  const std::string base = "reproduce --only fl-brake-smc --out " + out.string();
  const Cli py = run_cli(base + " --python /nonexistent/python3");
  EXPECT_EQ(py.code, 2);
  EXPECT_EQ(py.err,
            "blowout: error: --python: '/nonexistent/python3' does not run, or cannot import "
            "numpy and matplotlib (run tools/install-deps.sh for python3-matplotlib, or pass "
            "--no-plots)\n");
  EXPECT_EQ(py.out, "");
  const Cli script = run_cli(base + " --plot-script " + (scratch() / "nope.py").string());
  EXPECT_EQ(script.code, 2);
  EXPECT_EQ(script.err, "blowout: error: --plot-script: " + (scratch() / "nope.py").string() +
                            ": no such file; it draws the figures (tools/plot_reproduction.py), "
                            "or pass --no-plots\n");
  EXPECT_FALSE(fs::exists(out)) << "nothing written";
}

TEST(CliPaths, AnEmptyOutputPathIsRefused) {
  const Cli r = run_cli("run -q --out ''");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: --out: empty path\n");
  const Cli p = run_cli("reproduce --out '' --no-plots");
  EXPECT_EQ(p.code, 2);
  EXPECT_EQ(p.err, "blowout: error: --out: empty path\n");
}

TEST(CliPaths, AFailedRunRemovesTheParentsItCreated) {
  const fs::path top = scratch() / "a";
  const Cli r =
      run_cli("run -q --set numerics.rel_tol=1e-300 --set numerics.abs_tol=1e-300 --out " +
              (top / "b" / "c").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_FALSE(fs::exists(top)) << "a/b left behind";
}

TEST(CliTime, TheShortestIntervalsStillAdvanceTime) {
  // 1 ms at 100 km/h on 1 us rows: 1001 rows, the car 27.8 mm further.
  const fs::path out = scratch() / "fine";
  const Cli r = run_cli(
      "run -q --set simulation.t_end_s=1e-3 --set simulation.output_interval_s=1e-6 --set "
      "controller.type=smc --set controller.sample_time_s=1e-6 --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream csv(slurp(out / "timeseries.csv"));
  std::string line, last;
  int rows = -1;
  while (std::getline(csv, line)) ++rows, last = line;
  EXPECT_EQ(rows, 1001);
  const double t = std::stod(last), x = std::stod(last.substr(last.find(',') + 1));
  EXPECT_DOUBLE_EQ(t, 1e-3);
  EXPECT_NEAR(x, 100.0 / 3.6 * 1e-3, 1e-6);
}
