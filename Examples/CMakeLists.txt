find_package(VTK REQUIRED COMPONENTS FiltersSources)
add_executable(SlitLightHead SlitLightHead.cxx)
target_link_libraries(SlitLightHead PRIVATE
  SlitLight::vtkSlitLight VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::IOImage VTK::InteractionStyle VTK::FiltersSources)
vtk_module_autoinit(TARGETS SlitLightHead MODULES
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
