# Static inside the plugin's library (as ParaView's representation example):
# the plugin is then one file beside the mapper's library.
vtk_module_add_module(SlitLight::vtkSlitLightRepresentation
  FORCE_STATIC
  CLASSES vtkSlitLightRepresentation)
paraview_add_server_manager_xmls(
  XMLS SlitLightRepresentation.xml)
