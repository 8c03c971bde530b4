cmake_minimum_required(VERSION 3.12)
# C is needed too: Debian's VTK 9.1 exports an MPI target that requires it.
project(SlitLight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 14)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()
# Without this Debian's VTK 9.1 silently builds the module static inside the Python module.
set(BUILD_SHARED_LIBS ON)

option(SLITLIGHT_WRAP_PYTHON "Build the Python wrapping (slitlight package)" ON)
option(SLITLIGHT_BUILD_TESTING "Build the tests" ON)
option(SLITLIGHT_BUILD_EXAMPLES "Build the C++ examples" ON)
option(SLITLIGHT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SLITLIGHT_PARAVIEW_PLUGIN "Build the ParaView plugin (ParaView/) against ParaView's own VTK (tools/paraview.sh)" OFF)
option(SLITLIGHT_NATIVE "Optimise for the local processor (-march=native); off for portable builds" OFF)

if (SLITLIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif ()
if (SLITLIGHT_NATIVE)
  add_compile_options(-march=native)
endif ()

if (SLITLIGHT_PARAVIEW_PLUGIN)
  # Python first: ParaView's config needs it found. RemotingViews, not the
  # default components, so that Qt's CMake files are not required.
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  find_package(ParaView REQUIRED COMPONENTS RemotingViews)
endif ()
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms
  ImagingCore RenderingCore RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2
  IOImage IOXML TestingRendering InteractionStyle)
find_package(glm REQUIRED)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

vtk_module_scan(
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Mapper/vtk.module"
  REQUEST_MODULES SlitLight::vtkSlitLight
  PROVIDES_MODULES slitlight_modules
  ENABLE_TESTS OFF)
vtk_module_build(
  MODULES ${slitlight_modules}
  INSTALL_EXPORT SlitLight
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/slitlight")
# find_package(SlitLight) from the build tree (SlitLight_DIR=<build>/lib/cmake/SlitLight)
# and from an install.
set(slitlight_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/SlitLight")
configure_file(cmake/SlitLightConfig.cmake.in "${CMAKE_BINARY_DIR}/${slitlight_cmake_dir}/SlitLightConfig.cmake" @ONLY)
include(CMakePackageConfigHelpers)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/${slitlight_cmake_dir}/SlitLightConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_BINARY_DIR}/${slitlight_cmake_dir}/SlitLightConfig.cmake"
  "${CMAKE_BINARY_DIR}/${slitlight_cmake_dir}/SlitLightConfigVersion.cmake"
  DESTINATION "${slitlight_cmake_dir}" COMPONENT development)

if (SLITLIGHT_WRAP_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  set(SLITLIGHT_PYTHON_DESTINATION "lib/python3/dist-packages" CACHE STRING
    "Where the slitlight package goes, relative to the build and install prefixes")
  vtk_module_wrap_python(
    MODULES ${slitlight_modules}
    PYTHON_PACKAGE "slitlight"
    MODULE_DESTINATION "${SLITLIGHT_PYTHON_DESTINATION}"
    CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/slitlight"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    INSTALL_HEADERS OFF
    TARGET SlitLight::PythonModules)
  add_subdirectory(Python)
endif ()

if (SLITLIGHT_PARAVIEW_PLUGIN)
  enable_testing()
  add_subdirectory(ParaView)
endif ()
if (SLITLIGHT_BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif ()
if (SLITLIGHT_BUILD_EXAMPLES)
  add_subdirectory(Examples)
endif ()
