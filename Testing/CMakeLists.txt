# Tests find the shared real data beside the source tree; those that need it
# skip with a message when it is absent.
set(SLITLIGHT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data")
set(SLITLIGHT_PYTHONPATH "${CMAKE_BINARY_DIR}/${SLITLIGHT_PYTHON_DESTINATION}")
set(SLITLIGHT_BASELINE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Data/Baseline")
set(SLITLIGHT_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Data/Reference")
add_subdirectory(Cxx)
if (SLITLIGHT_WRAP_PYTHON)
  add_subdirectory(Python)
endif ()
