# The Python module `blowout` (docs/python.md): the compiled part blowout._core and the
# package blowout/, laid out in build/python so that PYTHONPATH=build/python imports it.
pybind11_add_module(blowout_python MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(blowout_python PRIVATE blowout::study blowout::io tomlplusplus::tomlplusplus)
# The internal scenario-document header (src/scenario_toml.hpp): the dict is validated by
# the same loader as a file.
target_include_directories(blowout_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
blowout_target_options(blowout_python)
set(BLOWOUT_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set_target_properties(blowout_python PROPERTIES
  OUTPUT_NAME _core
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/blowout)
# -s: the module is about a third of the size.
target_link_options(blowout_python PRIVATE $<$<CONFIG:Release>:-s>)

# The pure-Python part, copied beside the compiled one (again whenever it changes).
set(_py_sources blowout/__init__.py)
set(_py_outputs "")
foreach(f IN LISTS _py_sources)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_CURRENT_BINARY_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND _py_outputs ${CMAKE_CURRENT_BINARY_DIR}/${f})
endforeach()
add_custom_target(blowout_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(blowout_python blowout_python_files)

# Installed into the interpreter's site-packages, relative to the install prefix (the
# posix_prefix scheme: lib/python3.X/site-packages, which is ~/.local's user site; for
# /usr/local on Debian pass -DBLOWOUT_PYTHON_INSTALL_DIR=lib/python3/dist-packages).
if(NOT DEFINED CACHE{BLOWOUT_PYTHON_INSTALL_DIR})
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
    OUTPUT_VARIABLE _py_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(BLOWOUT_PYTHON_INSTALL_DIR ${_py_platlib} CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
endif()
if(BLOWOUT_INSTALL)
  install(TARGETS blowout_python LIBRARY DESTINATION ${BLOWOUT_PYTHON_INSTALL_DIR}/blowout)
  install(FILES ${_py_sources} DESTINATION ${BLOWOUT_PYTHON_INSTALL_DIR}/blowout)
endif()

# The pytest suite (python/tests), the examples and the plotting scripts' tests.
if(BLOWOUT_BUILD_TESTS)
  add_test(NAME Python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Python.pytest PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};BLOWOUT_EXE=$<TARGET_FILE:blowout>;BLOWOUT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The shipped examples (examples/), each writing its figure into build/python/examples.
if(BLOWOUT_BUILD_TESTS)
  foreach(example tune_smc monte_carlo plot_timeseries)
    add_test(NAME Python.example.${example}
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/${example}.py
        ${CMAKE_CURRENT_BINARY_DIR}/examples)
    set_tests_properties(Python.example.${example} PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
endif()
