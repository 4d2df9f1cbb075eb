// A libFuzzer target (clang, -fsanitize=fuzzer): BLOWOUT_FUZZ_ENTRY names the entry of
// fuzz/entries.hpp.
#include "entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return blowout::fuzz::BLOWOUT_FUZZ_ENTRY(data, size);
}
