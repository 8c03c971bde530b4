# pvbatch tests of the plugin (label "paraview"; tools/paraview.sh runs them
# in its mount namespace). Each test_*.py here runs under pytest inside
# pvbatch (run_pytest.py), so that paraview.simple and the plugin are there.
if (TARGET ParaView::pvbatch)
  set(slitlight_pvbatch "$<TARGET_FILE:ParaView::pvbatch>")
else ()
  find_program(slitlight_pvbatch NAMES pvbatch REQUIRED)
endif ()
find_program(SLITLIGHT_MPIEXEC NAMES mpiexec mpirun)
set(SLITLIGHT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data")
set(slitlight_pv_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/${SLITLIGHT_PYTHON_DESTINATION}:${CMAKE_CURRENT_SOURCE_DIR}"
  "SLITLIGHT_DATA=${SLITLIGHT_DATA_DIR}"
  "SLITLIGHT_PLUGIN=$<TARGET_FILE:SlitLightPlugin>"
  "SLITLIGHT_PVBATCH=${slitlight_pvbatch}"
  "SLITLIGHT_MPIEXEC=${SLITLIGHT_MPIEXEC}"
  "SLITLIGHT_OUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/output")
file(GLOB slitlight_pv_tests RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "test_*.py")
foreach (t IN LISTS slitlight_pv_tests)
  get_filename_component(name "${t}" NAME_WE)
  if (name MATCHES "^test_mpi")
    # These start mpirun themselves: Debian's Python, not an MPI process.
    set(command "${Python3_EXECUTABLE}" -m pytest -q -s -p no:cacheprovider -rs -rx)
  else ()
    set(command "${slitlight_pvbatch}" "${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py")
  endif ()
  add_test(NAME "ParaView.${name}" COMMAND ${command} "${CMAKE_CURRENT_SOURCE_DIR}/${t}")
  set_tests_properties("ParaView.${name}" PROPERTIES
    LABELS paraview
    ENVIRONMENT "${slitlight_pv_env}"
    FAIL_REGULAR_EXPRESSION "no tests ran")
endforeach ()
# test_mpi reads the phantom test_plugin writes.
if (TEST ParaView.test_mpi AND TEST ParaView.test_plugin)
  set_tests_properties(ParaView.test_mpi PROPERTIES DEPENDS ParaView.test_plugin)
endif ()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}")
