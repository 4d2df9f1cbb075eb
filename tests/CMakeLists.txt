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
  test_control.cpp
  test_reproduce.cpp
  test_sweep.cpp
  test_io.cpp
  test_cli.cpp
  test_did_you_mean.cpp
  test_magic_formula.cpp
  test_tir.cpp
  test_extensions.cpp
  test_tyre_cli.cpp
  test_road_driver.cpp
  test_input_hardening.cpp
  test_toml_config.cpp
  test_energy.cpp
)
target_link_libraries(blowout_tests PRIVATE blowout::study blowout::io blowout::model GTest::gtest_main)
blowout_target_options(blowout_tests)
# test_toml_config.cpp checks blowout's configuration of toml++ (src/toml.hpp) directly.
target_include_directories(blowout_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(blowout_tests SYSTEM PRIVATE ${BLOWOUT_TOML_INCLUDE_DIRS})
target_compile_definitions(blowout_tests PRIVATE
  BLOWOUT_EXE="$<TARGET_FILE:blowout>"
  BLOWOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(blowout_tests blowout)
gtest_discover_tests(blowout_tests DISCOVERY_TIMEOUT 60)

# The installed package: tools/check-install.sh installs this build into a temporary
# prefix, builds tests/consumer against it and runs the installed CLI (about 10 s).
add_test(NAME Install.PackageConsumerAndInstalledCli
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check-install.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Install.PackageConsumerAndInstalledCli PROPERTIES LABELS install TIMEOUT 300)

# The kill test: a sweep killed (SIGKILL) at random moments and interrupted (SIGINT),
# resumed each time, gives the uninterrupted results byte for byte (about 10 s).
add_test(NAME Sweep.KillAtRandomMomentsAndResume
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/kill-test.sh $<TARGET_FILE:blowout>)
set_tests_properties(Sweep.KillAtRandomMomentsAndResume PROPERTIES TIMEOUT 300)
