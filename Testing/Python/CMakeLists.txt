# Every test_*.py here is one ctest test run by pytest with Debian's Python.
file(GLOB slitlight_python_tests RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "test_*.py")
set(slitlight_python_env "PYTHONPATH=${SLITLIGHT_PYTHONPATH}" "SLITLIGHT_DATA=${SLITLIGHT_DATA_DIR}"
  "SLITLIGHT_REFERENCE_DIR=${SLITLIGHT_REFERENCE_DIR}" "SLITLIGHT_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  ${SLITLIGHT_SANITIZER_ENV} ${SLITLIGHT_PRELOAD_ENV})
foreach (t IN LISTS slitlight_python_tests)
  get_filename_component(name "${t}" NAME_WE)
  add_test(NAME "Python.${name}"
    COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider -rs "${CMAKE_CURRENT_SOURCE_DIR}/${t}")
  set_tests_properties("Python.${name}" PROPERTIES
    ENVIRONMENT "${slitlight_python_env}"
    # pytest's "no tests collected" must not pass silently
    FAIL_REGULAR_EXPRESSION "no tests ran")
endforeach ()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}")
