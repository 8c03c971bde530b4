set(classes
  vtkSlitLightVolumeMapper
  vtkSlitLightHeadPhantom)
set(private_headers
  SlitLightKernel.h
  SlitLightComposite.h
  SlitLightComponents.h
  SlitLightComponentPrep.h
  SlitLightPerspective.h
  SlitLightProjection.h
  SlitLightRays.h
  SlitLightRegion.h
  SlitLightImage.h
  SlitLightVolumePrep.h
  SlitLightChecks.h
  SlitLightGeometry.h
  SlitLightTables.h
  SlitLightPrepared.h
  SlitLightReslice.h
  SlitLightShader.h
  SlitLightSimd.h
  SlitLightStreaming.h)

vtk_module_add_module(SlitLight::vtkSlitLight
  CLASSES ${classes}
  SOURCES SlitLightChecks.cxx SlitLightGeometry.cxx SlitLightReslice.cxx SlitLightStreaming.cxx SlitLightTables.cxx
  PRIVATE_HEADERS ${private_headers})
vtk_module_link(SlitLight::vtkSlitLight PRIVATE glm::glm)
# GLM's aligned vec4 in SSE registers where the processor has them
# (SlitLightSimd.h); plain C++ elsewhere.
vtk_module_definitions(SlitLight::vtkSlitLight PRIVATE GLM_FORCE_INTRINSICS)
