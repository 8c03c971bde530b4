# Builds inside this project's tree, or on its own against a build or an
# install of it: cmake -S Examples -B out -DSlitLight_DIR=<build>/lib/cmake/SlitLight
cmake_minimum_required(VERSION 3.12)
if (CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # (C: Debian's VTK 9.1 exports an MPI target that requires it)
  project(SlitLightExamples LANGUAGES C CXX)
  find_package(SlitLight REQUIRED)
endif ()
find_package(VTK REQUIRED COMPONENTS RenderingOpenGL2 RenderingVolumeOpenGL2 IOImage InteractionStyle
  FiltersSources)
add_executable(SlitLightHead SlitLightHead.cxx)
target_link_libraries(SlitLightHead PRIVATE
  SlitLight::vtkSlitLight VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::IOImage VTK::InteractionStyle VTK::FiltersSources)
vtk_module_autoinit(TARGETS SlitLightHead MODULES
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
