# The ParaView plugin: a "Slit Light" representation of image data
# (vtkSlitLightRepresentation), built against ParaView's own VTK by
# tools/paraview.sh (SLITLIGHT_PARAVIEW_PLUGIN=ON).
set("_paraview_plugin_default_SlitLightPlugin" ON)
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS slitlight_plugins
  REQUIRES_MODULES slitlight_plugin_modules)
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-plugins"
  PLUGINS ${slitlight_plugins})
add_subdirectory(Testing)
