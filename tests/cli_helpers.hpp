#pragma once
// Helpers for the tests that run the real `blowout` binary or write files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace blowout::testing {

namespace fs = std::filesystem;

inline const fs::path kSource = BLOWOUT_SOURCE_DIR;

struct Cli {
  int code;  // exit code (-1 if killed)
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// This test process's directory, removed when it ends.
inline const fs::path& process_dir() {
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("blowout-tests-" + std::to_string(::getpid()));
    Dir() {
      fs::remove_all(path);
      fs::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

// Counts the tests started in this process, repeats (--gtest_repeat) included.
class TestCounter : public ::testing::EmptyTestEventListener {
 public:
  static inline int started = 0;
  void OnTestStart(const ::testing::TestInfo&) override { ++started; }
};
inline const bool kTestCounterInstalled =
    (::testing::UnitTest::GetInstance()->listeners().Append(new TestCounter), true);

// A fresh directory for the running test: unique to the process and to this run of the
// test, so parallel processes, tests in one process and repeated runs never share one.
inline fs::path scratch() {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::to_string(TestCounter::started);
  if (t) name += std::string("-") + t->test_suite_name() + "." + t->name();
  for (char& c : name)
    if (c == '/') c = '_';  // parameterised tests are named Suite/Test/0
  const fs::path dir = process_dir() / name;
  fs::create_directories(dir);
  return dir;
}

inline fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// Runs `blowout ARGS` with no standard input; captures its output and exit code.
inline Cli run_cli(const std::string& args) {
  const fs::path o = scratch() / "stdout", e = scratch() / "stderr";
  const std::string cmd = std::string(BLOWOUT_EXE) + " " + args + " >" + o.string() + " 2>" +
                          e.string() + " </dev/null";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

// The lines of a text, without their line ends.
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// One bad input: its arguments, the text its one-line error must hold. The test
// (exit 2, that one line, nothing written) is in test_cli.cpp; other files add cases
// with INSTANTIATE_TEST_SUITE_P(Name, CliBadInput, ...).
struct BadInput {
  std::string name;
  std::string file_text;  // written to <name>.toml and passed as the scenario ("" = none)
  std::string args;
  std::string message;  // expected in the error line; FILE stands for the file's path
};

inline void PrintTo(const BadInput& b, std::ostream* os) {
  *os << b.name;
}

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

}  // namespace blowout::testing
