# A project outside this tree uses an install of it as the README says:
# install the build into a fresh prefix, configure Examples/ on its own
# with find_package(SlitLight), build it, and run a frame of it.
# cmake -DBUILD=<build> -DSOURCE=<source> -DWORK=<scratch> -DLIBDIR=lib -DGENERATOR=Ninja -P OutOfTree.cmake
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if (NOT status EQUAL 0)
    message(FATAL_ERROR "${what} failed (${status}):\n${out}\n${err}")
  endif ()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK}")
run("install" "${CMAKE_COMMAND}" --install "${BUILD}" --prefix "${WORK}/prefix")
run("configure" "${CMAKE_COMMAND}" -S "${SOURCE}/Examples" -B "${WORK}/build" -G "${GENERATOR}"
  -DCMAKE_BUILD_TYPE=Release "-DSlitLight_DIR=${WORK}/prefix/${LIBDIR}/cmake/SlitLight")
run("build" "${CMAKE_COMMAND}" --build "${WORK}/build")
run("the example" "${WORK}/build/SlitLightHead" --frames 1)
if (NOT last_output MATCHES "first frame:")
  message(FATAL_ERROR "the example rendered no frame:\n${last_output}")
endif ()
file(REMOVE_RECURSE "${WORK}")
