# Fuzzing (docs/fuzzing.md). The entry functions are plain C++; the replay driver runs
# the seed corpus and the saved crashers in the normal test suite with any compiler.
add_library(blowout_fuzz_entries STATIC entries.cpp)
target_link_libraries(blowout_fuzz_entries PUBLIC blowout::study blowout::io)
target_include_directories(blowout_fuzz_entries PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(blowout_fuzz_entries SYSTEM PRIVATE ${BLOWOUT_TOML_INCLUDE_DIRS})
blowout_target_options(blowout_fuzz_entries)

set(BLOWOUT_FUZZ_TARGETS scenario sweep set tir)

if(BLOWOUT_BUILD_TESTS)
  add_executable(blowout_fuzz_replay replay.cpp)
  target_link_libraries(blowout_fuzz_replay PRIVATE blowout_fuzz_entries)
  blowout_target_options(blowout_fuzz_replay)
  foreach(t IN LISTS BLOWOUT_FUZZ_TARGETS)
    add_test(NAME Fuzz.Replay.${t}
      COMMAND blowout_fuzz_replay ${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
              ${CMAKE_CURRENT_SOURCE_DIR}/crashers/${t})
    set_tests_properties(Fuzz.Replay.${t} PROPERTIES LABELS fuzz TIMEOUT 300)
  endforeach()
endif()

# libFuzzer targets, blowout_fuzz_TARGET: clang only (BLOWOUT_FUZZ=ON, which also
# instruments the whole build; tools/fuzz.sh).
if(BLOWOUT_FUZZ)
  foreach(t IN LISTS BLOWOUT_FUZZ_TARGETS)
    add_executable(blowout_fuzz_${t} libfuzzer_main.cpp)
    target_compile_definitions(blowout_fuzz_${t} PRIVATE BLOWOUT_FUZZ_ENTRY=${t})
    target_link_libraries(blowout_fuzz_${t} PRIVATE blowout_fuzz_entries)
    target_link_options(blowout_fuzz_${t} PRIVATE -fsanitize=fuzzer)
    blowout_target_options(blowout_fuzz_${t})
  endforeach()
endif()
