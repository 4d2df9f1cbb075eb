// Input hardening through the real binary: files that are not regular files or are too
// large, keys that would be ignored, values that do not round-trip, messages that echo
// too much or the wrong place, the TOML reader's own defects, and the warnings for runs
// that are legal but surely not meant. Every error: one exact line, exit code 2, nothing
// written.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include "blowout/scenario.hpp"
#include "blowout/sweep.hpp"
#include "cli_helpers.hpp"

using namespace blowout::testing;

namespace {

const std::string kErr = "blowout: error: ";

fs::path fifo(const std::string& name) {
  const fs::path p = scratch() / name;
  EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
  return p;
}

// `args` must fail with exactly `message` on one line, exit code 2, no output.
void expect_bad(const std::string& args, const std::string& message) {
  const fs::path out = scratch() / "out";
  fs::remove_all(out);
  std::string a = args;
  if (a.rfind("run", 0) == 0 || a.rfind("sweep", 0) == 0) a += " --out " + out.string();
  const Cli r = run_cli(a);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err, kErr + message + "\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out)) << "output left behind";
}

std::string q(const fs::path& p) {
  std::string s = "'";  // appended piecewise: GCC 12 warns (-Wrestrict) on "'" + string
  s += p.string();
  s += '\'';
  return s;
}

}  // namespace

TEST(InputFiles, NamedPipesAndDevicesAreRefusedWithoutBlocking) {
  const fs::path f = fifo("f.toml");
  expect_bad("check " + q(f),
             f.string() + ": cannot read scenario file: it is a named pipe, not a regular file");
  expect_bad("run " + q(f),
             f.string() + ": cannot read scenario file: it is a named pipe, not a regular file");
  expect_bad("check /dev/zero",
             "/dev/zero: cannot read scenario file: it is a character device, not a regular file");
  expect_bad("sweep " + q(f),
             f.string() + ": cannot read sweep file: it is a named pipe, not a regular file");
  // A symlink is followed: to a pipe, refused as the pipe.
  const fs::path link = scratch() / "link.toml";
  fs::create_symlink(f, link);
  expect_bad("check " + q(link),
             link.string() + ": cannot read scenario file: it is a named pipe, not a regular file");
}

TEST(InputFiles, ASymlinkToARegularFileIsRead) {
  const fs::path target = write("target.toml", "[vehicle]\nmass_kg = 1500.0\n");
  const fs::path link = scratch() / "link.toml";
  fs::create_symlink(target, link);
  const Cli r = run_cli("check " + q(link));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, link.string() + ": ok (link: FL burst, driver braking, controller none)\n");
}

TEST(InputFiles, ASweepBaseThatIsAPipeIsRefused) {
  const fs::path f = fifo("base.toml");
  const fs::path sw =
      write("sw.toml", "base = \"base.toml\"\n[grid]\n\"initial.speed_mps\" = [20.0]\n");
  expect_bad("sweep " + q(sw), sw.string() + ":1:8: base: " + f.string() +
                                   ": cannot read scenario file: it is a named pipe, not a "
                                   "regular file");
}

TEST(InputFiles, ATyreFileOrPointsFileThatIsAPipeIsRefused) {
  const fs::path f = fifo("t.tir");
  const fs::path sc =
      write("mf.toml", "[tyre.front]\nmodel = \"magic_formula\"\ntir_file = \"t.tir\"\n");
  expect_bad("check " + q(sc), sc.string() + ":3:12: tyre.front.tir_file: " + f.string() +
                                   ": cannot read tyre property file: it is a named pipe, not a "
                                   "regular file");
  const fs::path csv = scratch() / "pts.csv";
  expect_bad("tyre --wheel FL --points " + q(f) + " --out " + q(csv),
             f.string() + ": cannot read points file: it is a named pipe, not a regular file");
  EXPECT_FALSE(fs::exists(csv));
}

TEST(InputFiles, AFileOver16MBIsRefusedBeforeItIsRead) {
  const fs::path big = scratch() / "big.toml";
  { std::ofstream(big) << "# big\n"; }
  fs::resize_file(big, (std::uintmax_t{16} << 20) + 1);  // sparse: nothing to write
  expect_bad("check " + q(big), big.string() +
                                    ": cannot read scenario file: it is larger than 16 MB "
                                    "(16777216 bytes), the most an input file may hold");
  // 16 MB exactly is read (and here is malformed: NUL bytes).
  fs::resize_file(big, std::uintmax_t{16} << 20);
  const Cli r = run_cli("check " + q(big));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.find("larger than"), std::string::npos) << r.err;
}

TEST(IgnoredValues, AQuotedDottedKeyIsRefused) {
  const fs::path a = write("a.toml", "\"vehicle.mass_kg\" = -5.0\n");
  expect_bad("run " + q(a), a.string() +
                                ":1:1: \"vehicle.mass_kg\": a quoted key with a dot names no "
                                "scenario key; write it unquoted (vehicle.mass_kg = ...) or as a "
                                "table ([vehicle])");
  const fs::path b = write("b.toml", "\"tyre.front\" = { friction = -1.0 }\n");
  expect_bad("run " + q(b), b.string() +
                                ":1:1: \"tyre.front\": a quoted key with a dot names no scenario "
                                "key; write it unquoted (tyre.front = ...) or as a table "
                                "([tyre.front])");
  const fs::path c = write("c.toml", "[tyre]\n\"front.friction\" = -1.0\n");
  expect_bad("check " + q(c), c.string() +
                                  ":2:1: \"front.friction\": a quoted key with a dot names no "
                                  "scenario key; write it unquoted (tyre.front.friction = ...) or "
                                  "as a table ([tyre.front])");
  // Unquoted, the same key is read.
  const fs::path ok = write("ok.toml", "vehicle.mass_kg = -5.0\n");
  expect_bad("check " + q(ok), ok.string() + ":1:19: vehicle.mass_kg: must be > 0 (kg), got -5");
}

TEST(IgnoredValues, ASetWithANewlineOrControlCharacterIsRefused) {
  expect_bad("run --set \"$(printf 'initial.speed_mps=20\\nvehicle.mass_kg = -1')\"",
             "--set 'initial.speed_mps=20\\u000avehicle.mass_kg = -1': a control character "
             "(U+000A, a newline); a --set takes one key=value on one line, without control "
             "characters");
  expect_bad("check " + (kSource / "scenarios/example.toml").string() +
                 " --set \"$(printf 'name=a\\033[31mb')\"",
             "--set 'name=a\\u001b[31mb': a control character (U+001B); a --set takes one "
             "key=value on one line, without control characters");
}

TEST(RoundTrip, ANameWithControlCharactersLoadsBackBitForBit) {
  const fs::path f = write("n.toml", "name = \"a\\u007fb\\u0001c\\td\\\\e\\\"f\"\n");
  const fs::path out = scratch() / "out1", out2 = scratch() / "out2";
  ASSERT_EQ(run_cli("run " + q(f) + " -q --set simulation.t_end_s=2 -o " + q(out)).code, 0);
  const std::string resolved = slurp(out / "scenario.resolved.toml");
  EXPECT_NE(resolved.find("name = \"a\\u007fb\\u0001c\\u0009d\\\\e\\\"f\""), std::string::npos)
      << resolved;
  const Cli r = run_cli("run " + q(out / "scenario.resolved.toml") + " -q -o " + q(out2));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(out2 / "scenario.resolved.toml"), resolved);
  EXPECT_EQ(slurp(out2 / "summary.json"), slurp(out / "summary.json"));
  EXPECT_EQ(slurp(out2 / "timeseries.csv"), slurp(out / "timeseries.csv"));
}

TEST(RoundTrip, EveryControlCharacterAndUnicodeInTextFields) {
  std::string name;
  for (int c = 1; c < 0x20; ++c) name += static_cast<char>(c);
  name += "\x7f\"\\ Щ 😀";
  blowout::Scenario s;
  s.name = name;
  s.description = "line 1\nline 2\r\n";
  const fs::path f = write("r.toml", blowout::resolved_toml(s));
  const blowout::Scenario back = blowout::load_scenario(f.string());
  EXPECT_EQ(back.name, name);
  EXPECT_EQ(back.description, s.description);
  EXPECT_EQ(blowout::resolved_toml(back), blowout::resolved_toml(s));
}

TEST(Messages, ALongKeyOrValueIsCutAt80Characters) {
  const std::string key(1'000'000, 'k');
  const fs::path big = write("k.toml", key + " = 1\n");
  const fs::path small = write("s.toml", "zzzzzzzzzzzzzzzzzzzzz = 1\n");
  const Cli ref = run_cli("check " + q(small));
  ASSERT_EQ(ref.code, 2);
  std::string expected = ref.err;
  const std::size_t p = expected.find("zzzzzzzzzzzzzzzzzzzzz");
  ASSERT_NE(p, std::string::npos) << expected;
  expected.replace(p, 21, std::string(80, 'k') + "...");
  for (std::size_t at; (at = expected.find(small.string())) != std::string::npos;)
    expected.replace(at, small.string().size(), big.string());
  const Cli r = run_cli("check " + q(big));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, expected);
  EXPECT_LT(r.err.size(), 1000u + big.string().size());

  const fs::path v =
      write("v.toml", "[tyre.front]\nmodel = \"" + std::string(100'000, 'm') + "\"\n");
  expect_bad("check " + q(v), v.string() + ":2:9: tyre.front.model: unknown value \"" +
                                  std::string(80, 'm') +
                                  "...\"; allowed: \"brush\", \"magic_formula\"");
}

TEST(Messages, ADeeplyNestedArrayIsEchoedOnOneLine) {
  const std::string deep = std::string(200, '[') + std::string(200, ']');
  const fs::path f = write("d.toml", "[driver.steer]\npoints = [" + deep + "]\n");
  std::string echo;
  while (echo.size() < 80) echo += "[ ";
  expect_bad("check " + q(f), f.string() +
                                  ":2:11: driver.steer.points: expected an array of [t_s, "
                                  "delta_rad] pairs, got " +
                                  echo.substr(0, 77) + "...");
}

TEST(Messages, SetErrorsNameTheOptionAndItsText) {
  expect_bad("run --set 'vehicle={mass_kg=-1}'",
             "--set 'vehicle={mass_kg=-1}': vehicle.mass_kg: must be > 0 (kg), got -1");
  expect_bad("run --set Vehicle.mass_kg=1",
             "--set 'Vehicle.mass_kg=1': unknown key 'Vehicle'; did you mean 'vehicle'?");
  {  // A known section: the whole key is named (the list of valid keys follows).
    const Cli r =
        run_cli("check " + (kSource / "scenarios/example.toml").string() + " --set road.x=1");
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(
        r.err.rfind(kErr + "--set 'road.x=1': unknown key 'road.x'; valid keys in [road]: ", 0), 0u)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  }
  expect_bad("run --set road.frictoin_factor=1",
             "--set 'road.frictoin_factor=1': unknown key 'road.frictoin_factor'; did you mean "
             "'road.friction_factor'?");
  expect_bad("run --set initial.speed_mps=1e400",
             "--set 'initial.speed_mps=1e400': 1e400 is out of the range of a double (at most "
             "about 1.8e308 in magnitude)");
  expect_bad("run --set initial.speed_mps=-1e400",
             "--set 'initial.speed_mps=-1e400': -1e400 is out of the range of a double (at most "
             "about 1.8e308 in magnitude)");
}

TEST(Messages, TerminalEscapeCodesAreNotEchoed) {
  const fs::path f =
      write("e.toml", "name = \"x\\u001b[2Jy\"\n[tyre.front]\nmodel = \"\\u001b[31mred\"\n");
  expect_bad("check " + q(f), f.string() +
                                  ":3:9: tyre.front.model: unknown value \"\\u001b[31mred\"; "
                                  "allowed: \"brush\", \"magic_formula\"");
  const fs::path g = write("g.toml", "name = \"x\\u001b[2Jy\"\n");
  const Cli r = run_cli("check " + q(g));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, g.string() + ": ok (x\\u001b[2Jy: FL burst, driver braking, controller none)\n");
  const Cli run = run_cli("run " + q(g) + " --set simulation.t_end_s=2");
  EXPECT_EQ(run.code, 0);
  EXPECT_EQ(run.out.find('\x1b'), std::string::npos);
  EXPECT_NE(run.out.find("x\\u001b[2Jy: FL burst"), std::string::npos) << run.out;
}

TEST(Messages, LegalButSurelyNotMeantRunsWarn) {
  const std::string ex = (kSource / "scenarios/example.toml").string();
  const Cli r = run_cli("check " + ex +
                        " --set simulation.v_stop_mps=30 --set blowout.onset_s=15 "
                        "--set driver.steer.angle_rad=-2");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "blowout: warning: simulation.v_stop_mps = 30 m/s is at or above initial.speed_mps = "
            "27.7778 m/s: the run ends at its start\n"
            "blowout: warning: blowout.onset_s = 15 s is at or after simulation.t_end_s = 15 s: "
            "the tyre does not burst in the run\n"
            "blowout: warning: driver.steer: a steer angle of -2 rad (-114.592 deg) is beyond +-1 "
            "rad; steer angles are in radians\n");
  const fs::path p = write("p.toml", "[driver.steer]\npoints = [[0.0, 0.0], [1.0, 1.5]]\n");
  const Cli s = run_cli("check " + q(p));
  EXPECT_EQ(s.code, 0);
  EXPECT_EQ(s.err,
            "blowout: warning: driver.steer: a steer angle of 1.5 rad (85.9437 deg) is beyond +-1 "
            "rad; steer angles are in radians\n");
  // No warning for the paper case, nor without a burst wheel.
  EXPECT_EQ(run_cli("check " + ex).err, "");
  EXPECT_EQ(run_cli("check " + ex + " --set blowout.onset_s=20 --set blowout.wheel=none").err, "");
}

TEST(SetValues, AnyBareWordIsAString) {
  const std::string ex = (kSource / "scenarios/example.toml").string();
  for (const std::string name : {"ss-v10", "my run", "café", "a,b#c", "x=y", "100km/h"}) {
    const Cli r = run_cli("check " + ex + " --set 'name=" + name + "'");
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_EQ(r.out, ex + ": ok (" + name + ": FL burst, driver braking, controller none)\n");
  }
  // A number, a boolean, an array or a table is still read as such.
  expect_bad("run --set name=12", "--set 'name=12': name: expected a string, got an integer");
  expect_bad("run --set name=true", "--set 'name=true': name: expected a string, got a boolean");
  expect_bad("run --set 'initial.speed_mps=12abc'",
             "--set 'initial.speed_mps=12abc': '12abc' is not a number (Error while parsing "
             "decimal integer: expected digit, saw 'a')");
  expect_bad("run --set \"$(printf 'name=\\377')\"",
             "--set 'name=\\xff': '\\xff' is not a TOML value; allowed: a number, \"string\", bare "
             "word, boolean, array or inline table");
}

TEST(TomlReader, Toml330DefectsAreBadInput) {
  const fs::path a = write("a.toml", "[[[a]]]\n");
  expect_bad("run " + q(a), a.string() +
                                ":1:3: malformed TOML: a table name cannot start with '['; "
                                "expected [table] or [[array-of-tables]]");
  // A character beyond ASCII outside a string: refused where it stands (FILE:LINE:COL).
  const auto non_ascii_at = [](const char* name, const std::string& text, const char* where,
                               const char* character) {
    const fs::path p = write(name, text);
    expect_bad("run " + q(p), p.string() + where + ": malformed TOML: unexpected character '" +
                                  character +
                                  "' outside a string or a comment (only ASCII is allowed there)");
  };
  non_ascii_at("b.toml", "x = [Щ]\n", ":1:6", "Щ");
  non_ascii_at("c.toml", "y = 1\n  x = \"ok\" # Щ\n z = é\n", ":3:6", "é");
  // toml++ reads ahead through a quote that cannot start a string (fuzzing found it).
  non_ascii_at("j.toml", "x = 2\"Щ\"\n", ":1:7", "Щ");
  non_ascii_at("la.toml", "x = [5.0[\"é\"]]\n", ":1:11", "é");
  // Up to five quotes close a multi-line string, the first ones its last characters:
  // toml++ reads Щ outside the string, so must the check before it; in an array, where
  // the quote after the closing ones would start a string (fuzzing found it).
  non_ascii_at("mq.toml", "x = ['''a''''Щ']\n", ":1:14", "Щ");
  non_ascii_at("mb.toml", "x = [\"\"\"a\"\"\"\"\"Щ\"]\n", ":1:15", "Щ");
  const fs::path mq_ok = write("mq_ok.toml", "description = '''it''''\nname = \"\"\"a\"\"\"\"\"\n");
  const blowout::Scenario quoted = blowout::load_scenario(mq_ok.string());
  EXPECT_EQ(quoted.description, "it'");
  EXPECT_EQ(quoted.name, "a\"\"");
  // A line-ending backslash in a """string""" and then a character beyond ASCII: valid
  // TOML, which toml++ 3.3.0 reads only with src/toml.hpp's repair (an invalid escape
  // such as \é is its parse error).
  const fs::path bs = write("bs.toml", "description = \"\"\"a \\\n   é \\u00e9\"\"\"\n");
  EXPECT_EQ(blowout::load_scenario(bs.string()).description, "a é é");
  // But toml++ takes U+3000, U+00A0, U+FEFF ... for white space there and drops them
  // (TOML's white space is space and tab): refused, with the way around it.
  // (The message shows the byte-order mark and the line separator as \u escapes: they
  // show nothing.)
  const std::pair<const char*, const char*> spaces[] = {
      {"\u3000", "\u3000"}, {"\u00a0", "\u00a0"}, {"\ufeff", "\\ufeff"}, {"\u2028", "\\u2028"}};
  for (const auto& [space, shown] : spaces) {
    const fs::path us =
        write("us.toml", std::string("description = \"\"\"a \\\n   ") + space + "x\"\"\"\n");
    expect_bad("run " + q(us), us.string() + ":2:4: cannot read the character '" +
                                   std::string(shown) +
                                   "' after a backslash in a \"\"\"string\"\"\" (the TOML "
                                   "reader, toml++ 3.3.0, takes it for white space and drops it); "
                                   "write it as a \\u escape");
  }
  const fs::path be = write("be.toml", "description = \"\"\"a \\é\"\"\"\n");
  expect_bad("run " + q(be), be.string() +
                                 ":1:21: malformed TOML: Error while parsing string: unknown "
                                 "escape sequence '\\é'");
  expect_bad("run --set 'initial.speed_mps=2\"Щ\"'",
             "--set 'initial.speed_mps=2\"Щ\"': '2\"Щ\"' is not a number");
  // Non-ASCII text in strings and comments is fine.
  const fs::path d = write("d.toml", "# Щ\nname = \"Щ é\"\ndescription = '''\nЩ\n'''  # é\n");
  const Cli r = run_cli("check " + q(d));
  EXPECT_EQ(r.code, 0) << r.err;
  const fs::path k = write("k.toml",
                           "\"name\" = \"Щ\"\nvehicle.\"mass_kg\" = 1500.0 # Щ\n"
                           "[ \"tyre\" . 'front' ]\nmodel = 'brush' # Щ\n[driver.steer]\n"
                           "points = [ # Щ\n  [0.0, 0.0],\n  [1.0, 0.1], # é\n]\n");
  const Cli rk = run_cli("check " + q(k));
  EXPECT_EQ(rk.code, 0) << rk.err;
  EXPECT_EQ(rk.out, k.string() + ": ok (Щ: FL burst, driver braking, controller none)\n");
  // Floats in an echoed array are formatted by blowout (toml++'s formatter overflows).
  const fs::path e = write("e.toml", "[driver.steer]\npoints = [[1e300, -1e308, 2.0]]\n");
  expect_bad("run " + q(e), e.string() +
                                ":2:11: driver.steer.points: expected an array of [t_s, "
                                "delta_rad] pairs, got [ 1e+300, -1e+308, 2.0 ]");
}

TEST(SweepKeys, DottedKeysMayBeQuotedOrNotInEverySection) {
  const std::string base = (kSource / "scenarios/paper/rl-brake-none.toml").string();
  const fs::path quoted = write("q.toml", "base = \"" + base +
                                              "\"\n[grid]\n\"initial.speed_mps\" = [20.0, 25.0]\n"
                                              "[random]\nsamples = 3\n\"blowout.onset_s\" = { "
                                              "uniform = [0.5, 1.5] }\n");
  const fs::path bare = write("b.toml", "base = \"" + base +
                                            "\"\n[grid]\ninitial.speed_mps = [20.0, 25.0]\n"
                                            "[random]\nsamples = 3\nblowout.onset_s = { uniform "
                                            "= [0.5, 1.5] }\n");
  const fs::path range = write("r.toml", "base = \"" + base +
                                             "\"\n[grid]\ninitial.speed_mps = { from = 20.0, to = "
                                             "30.0, count = 3 }\ntyre.front.friction = [0.9]\n");
  EXPECT_EQ(blowout::check_sweep(quoted), 6);
  EXPECT_EQ(blowout::check_sweep(bare), 6);
  EXPECT_EQ(blowout::check_sweep(range), 3);
  const fs::path typo = write("t.toml", "[grid]\nvehicle.mass_gk = [1500.0]\n");
  expect_bad("sweep " + q(typo), typo.string() +
                                     ":2:19: [grid] \"vehicle.mass_gk\": unknown scenario key; did "
                                     "you mean 'vehicle.mass_kg'? (keys are written section.key, "
                                     "as in scenarios/example.toml)");
}

// A count is written as a whole number (detect_samples = 7, not 7.0) and reads back.
TEST(RoundTrip, ACountIsWrittenWithoutAFraction) {
  blowout::Scenario s;
  s.controller.detection = blowout::DetectionMethod::WheelSpeed;
  s.controller.detect_samples = 7;
  const std::string text = blowout::resolved_toml(s);
  EXPECT_NE(text.find("\ndetect_samples = 7  # -, a whole number in [1, 1000]: "),
            std::string::npos)
      << text;
  const fs::path f = write("count.toml", text);
  EXPECT_EQ(blowout::load_scenario(f.string()).controller.detect_samples, 7.0);
}
