# C++ tests. Executables open windows only under Xvfb (tools/test.sh).
add_executable(TestSlitLightScenes TestSlitLightScenes.cxx)
target_link_libraries(TestSlitLightScenes PRIVATE
  SlitLight::vtkSlitLight VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::IOImage VTK::IOXML VTK::TestingRendering VTK::InteractionStyle)
vtk_module_autoinit(TARGETS TestSlitLightScenes MODULES
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)

# The kernel's four-lane reflection against its one-sample form (no VTK
# rendering: the kernel headers alone, built as the module builds them).
add_executable(TestSlitLightShader TestSlitLightShader.cxx)
target_link_libraries(TestSlitLightShader PRIVATE SlitLight::vtkSlitLight glm::glm)
target_include_directories(TestSlitLightShader PRIVATE "${CMAKE_SOURCE_DIR}/Mapper")
target_compile_definitions(TestSlitLightShader PRIVATE GLM_FORCE_INTRINSICS)
add_test(NAME Cxx.Shader COMMAND TestSlitLightShader)
if (SLITLIGHT_SANITIZE)
  set_tests_properties(Cxx.Shader PROPERTIES ENVIRONMENT "${SLITLIGHT_SANITIZER_ENV}")
endif ()

set(slitlight_scenes phantom cthead_soft_front cthead_soft_side cthead_bone_front cthead_bone_side)
foreach (scene IN LISTS slitlight_scenes)
  add_test(NAME "Cxx.Scene.${scene}"
    COMMAND TestSlitLightScenes ${scene}
      -D "${SLITLIGHT_DATA_DIR}" -R "${SLITLIGHT_REFERENCE_DIR}"
      -V "${SLITLIGHT_BASELINE_DIR}/${scene}.png" -T "${CMAKE_BINARY_DIR}/Testing/Temporary")
  set_tests_properties("Cxx.Scene.${scene}" PROPERTIES SKIP_RETURN_CODE 125)
  if (SLITLIGHT_SANITIZE)
    set_tests_properties("Cxx.Scene.${scene}" PROPERTIES ENVIRONMENT "${SLITLIGHT_SANITIZER_ENV}")
  endif ()
endforeach ()

# Regenerates the stored references and baselines after an intended change
# of the images: cmake --build build --target slitlight_regenerate_references
set(regen_commands)
foreach (scene IN LISTS slitlight_scenes)
  list(APPEND regen_commands COMMAND xvfb-run -a -s "-screen 0 1280x1024x24 -noreset"
    $<TARGET_FILE:TestSlitLightScenes> ${scene} -D "${SLITLIGHT_DATA_DIR}" -R "${SLITLIGHT_REFERENCE_DIR}"
    -V "${SLITLIGHT_BASELINE_DIR}/${scene}.png" -T "${CMAKE_BINARY_DIR}/Testing/Temporary" --regenerate)
endforeach ()
add_custom_target(slitlight_regenerate_references ${regen_commands} DEPENDS TestSlitLightScenes VERBATIM)

# find_package(SlitLight) from an install, as a project outside this tree
# uses it (README, C++). Not sanitized: the example is built without the
# sanitizers the installed library would need.
if (NOT SLITLIGHT_SANITIZE AND SLITLIGHT_BUILD_EXAMPLES)
  add_test(NAME Cxx.OutOfTreeProject
    COMMAND "${CMAKE_COMMAND}" "-DBUILD=${CMAKE_BINARY_DIR}" "-DSOURCE=${CMAKE_SOURCE_DIR}"
      "-DWORK=${CMAKE_BINARY_DIR}/Testing/OutOfTree" "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}"
      "-DGENERATOR=${CMAKE_GENERATOR}" -P "${CMAKE_CURRENT_SOURCE_DIR}/OutOfTree.cmake")
endif ()
