#pragma once
// The fuzz targets' entry functions: one input each, bad input must end as an
// InputError (anything else aborts: a crash for libFuzzer, a failed test for the replay).
// The same functions run under libFuzzer (fuzz/libfuzzer_main.cpp, a clang build) and in
// the normal test suite (fuzz/replay.cpp replays the corpus and the saved crashers).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace blowout::fuzz {

// A scenario file's text: loaded, and when valid, its resolved text loaded again must
// give the same resolved text (the round trip of the README).
int scenario(const std::uint8_t* data, std::size_t size);
// A sweep file's text, parsed and validated (every axis value), no case run.
int sweep(const std::uint8_t* data, std::size_t size);
// --set expressions (separated by NUL bytes) over the paper configuration, with the
// scenario's round trip.
int set(const std::uint8_t* data, std::size_t size);
// A .tir tyre property file's text.
int tir(const std::uint8_t* data, std::size_t size);

using Entry = int (*)(const std::uint8_t*, std::size_t);
// The entry named "scenario", "sweep", "set" or "tir"; nullptr for another name.
Entry entry(std::string_view name);

}  // namespace blowout::fuzz
