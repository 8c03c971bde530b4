# The pure-Python part of the slitlight package goes beside the wrapped module.
set(slitlight_py __init__.py __main__.py cli.py reading.py scenes.py quality.py progress.py)
foreach (f IN LISTS slitlight_py)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/slitlight/${f}"
    "${CMAKE_BINARY_DIR}/${SLITLIGHT_PYTHON_DESTINATION}/slitlight/${f}" COPYONLY)
  install(FILES "slitlight/${f}" DESTINATION "${SLITLIGHT_PYTHON_DESTINATION}/slitlight")
endforeach ()
# Where the source tree is, so that the shared data beside it can be found.
file(WRITE "${CMAKE_BINARY_DIR}/${SLITLIGHT_PYTHON_DESTINATION}/slitlight/_config.py"
  "SOURCE_DIR = \"${CMAKE_SOURCE_DIR}\"\n")
