find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(blowout_tests
  test_tyre.cpp
  test_vehicle.cpp
  test_simulator.cpp
  test_imex.cpp
  test_integrator.cpp
  test_scenario.cpp
  test_controller.cpp
  test_reproduce.cpp
  test_sweep.cpp
  test_cli.cpp
)
target_link_libraries(blowout_tests PRIVATE blowout_core GTest::gtest_main)
target_compile_definitions(blowout_tests PRIVATE
  BLOWOUT_EXE="$<TARGET_FILE:blowout>"
  BLOWOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(blowout_tests blowout)
gtest_discover_tests(blowout_tests DISCOVERY_TIMEOUT 60)
