#pragma once
// Helpers for the tests that run the real `blowout` binary.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

// A fresh directory for this test process, removed when it ends.
inline fs::path scratch() {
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

}  // namespace blowout::testing
