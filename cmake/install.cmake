# Install rules and the CMake package: find_package(blowout [COMPONENTS model io study]).
# Each layer has its own export set, so a project that asks only for `model` needs none
# of the file-format libraries.

set(BLOWOUT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/blowout)

install(DIRECTORY include/blowout/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/blowout
  FILES_MATCHING PATTERN "*.hpp")
install(FILES ${BLOWOUT_GENERATED_DIR}/blowout/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/blowout)

foreach(layer model io study)
  install(TARGETS blowout_${layer} EXPORT blowout-${layer}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT blowout-${layer}-targets
    NAMESPACE blowout::
    DESTINATION ${BLOWOUT_CMAKE_DIR})
  # The same targets for a project that uses this build tree without installing it.
  export(EXPORT blowout-${layer}-targets
    NAMESPACE blowout::
    FILE ${CMAKE_CURRENT_BINARY_DIR}/blowout-${layer}-targets.cmake)
endforeach()

install(TARGETS blowout RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The command line's data: plotting scripts, scenarios, tyre data (when present).
install(FILES tools/plot_reproduction.py tools/plot_sweep.py tools/plot_tyre.py
  tools/plot_style.py tools/plot_run.py tools/plot_smc_gains.py
  DESTINATION ${BLOWOUT_INSTALL_DATA_SUBDIR}/tools)
install(DIRECTORY scenarios/ DESTINATION ${BLOWOUT_INSTALL_DATA_SUBDIR}/scenarios)
install(DIRECTORY data/ DESTINATION ${BLOWOUT_INSTALL_DATA_SUBDIR}/data OPTIONAL)

configure_package_config_file(cmake/blowoutConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/blowoutConfig.cmake
  INSTALL_DESTINATION ${BLOWOUT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/blowoutConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/blowoutConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/blowoutConfigVersion.cmake
  DESTINATION ${BLOWOUT_CMAKE_DIR})
