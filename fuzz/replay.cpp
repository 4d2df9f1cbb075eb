// Replays saved fuzz inputs through an entry of fuzz/entries.hpp, with any compiler:
//   blowout_fuzz_replay TARGET FILE_OR_DIR...
// Exit 0 when every input ends normally (an entry aborts on a finding); 2 on bad usage.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "entries.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s scenario|sweep|set|tir FILE_OR_DIR...\n", argv[0]);
    return 2;
  }
  const blowout::fuzz::Entry run = blowout::fuzz::entry(argv[1]);
  if (!run) {
    std::fprintf(stderr, "%s: unknown target '%s'; allowed: scenario, sweep, set, tir\n", argv[0],
                 argv[1]);
    return 2;
  }
  std::vector<fs::path> files;
  for (int i = 2; i < argc; ++i) {
    const fs::path p = argv[i];
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "%s: no such file or directory '%s'\n", argv[0], argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "replay %s: %s\n", argv[1], f.string().c_str());
    run(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }
  std::printf("%s: %zu inputs replayed, no finding\n", argv[1], files.size());
  return 0;
}
