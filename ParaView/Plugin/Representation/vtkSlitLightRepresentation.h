/**
 * @class   vtkSlitLightRepresentation
 * @brief   ParaView's image volume representation rendered by vtkSlitLightVolumeMapper
 *
 * vtkImageVolumeRepresentation with this project's mapper in place of its
 * volume mapper (as ParaView's NVIDIA IndeX plugin replaces it): the data
 * delivery, transfer functions, volume property (Shade, Ambient, Diffuse,
 * Specular, ScalarOpacityUnitDistance, interpolation), blend mode and
 * cropping are ParaView's; the mapper's own settings are forwarded here.
 * Declared in SlitLightRepresentation.xml as the "Slit Light"
 * representation type of image data.
 *
 * Properties the base class forwards to vtkSmartVolumeMapper only
 * (RequestedRenderMode, GlobalIlluminationReach, VolumetricScatteringBlending,
 * 2D transfer functions) do nothing here.
 */
#ifndef vtkSlitLightRepresentation_h
#define vtkSlitLightRepresentation_h

#include "vtkImageVolumeRepresentation.h"
#include "vtkSlitLightRepresentationModule.h" // For export macro

#include <vector> // For std::vector

class vtkPiecewiseFunction;
class vtkSlitLightVolumeMapper;

class VTKSLITLIGHTREPRESENTATION_EXPORT vtkSlitLightRepresentation
  : public vtkImageVolumeRepresentation
{
public:
  static vtkSlitLightRepresentation* New();
  vtkTypeMacro(vtkSlitLightRepresentation, vtkImageVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Forwarded to vtkSlitLightVolumeMapper (see its documentation).
  void SetShadows(int on);
  void SetSlitLightIndex(int index);
  void SetPreset(int preset);
  void SetNumberOfThreads(int threads);
  void SetDensityWindow(double lo, double hi);
  ///@}

  ///@{
  /**
   * The mapper's explicit scattering function f_s, as (scalar, value)
   * points; no point (the default) leaves the mapper's default (opacity x
   * colour, no f_s).
   */
  void AddScatteringPoint(double scalar, double value);
  void RemoveAllScatteringPoints();
  ///@}

  ///@{
  /**
   * How the data is split between ranks in distributed rendering, as
   * vtkExtentTranslator's modes: 0, 1, 2 slabs across x, y, z (the slice
   * axis of a native view whose view-up is that axis: no light ray crosses a
   * slab), 3 ParaView's default blocks. Default 2 (z slabs). Sources that
   * cannot produce sub-extents are split as they split themselves.
   */
  vtkSetClampMacro(SplitMode, int, 0, 3);
  vtkGetMacro(SplitMode, int);
  ///@}

  /// Asks the input for this rank's slab (SplitMode), then as the base class.
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  /// The mapper itself (for tests and scripts in the same process).
  vtkVolumeMapper* GetVolumeMapper();

protected:
  vtkSlitLightRepresentation();
  ~vtkSlitLightRepresentation() override;

  /// Hands the scattering points to the mapper, then does the base class's work.
  void UpdateMapperParameters() override;

private:
  vtkSlitLightVolumeMapper* SlitLightMapper();
  std::vector<double> ScatteringPoints;
  int SplitMode = 2;
  bool ScatteringChanged = false;

  vtkSlitLightRepresentation(const vtkSlitLightRepresentation&) = delete;
  void operator=(const vtkSlitLightRepresentation&) = delete;
};

#endif
