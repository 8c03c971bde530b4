/**
 * @class   vtkSlitLightHeadPhantom
 * @brief   procedural CT-like head: a Shepp-Logan-like phantom with a skull shell
 *
 * Produces unsigned short scalars in CT-like units: air 0, skin 900,
 * skull 2400, brain 1100, ventricles 1020 and a few inner structures, with
 * one voxel of anti-aliasing at every boundary. The head's long axis is the
 * slice axis (z) and it faces -y, where its nose protrudes (a light from
 * beside the view casts the nose's shadow on a cheek). The default scene of the slitlight package
 * renders it, since the real data must not be copied into the project.
 */
#ifndef vtkSlitLightHeadPhantom_h
#define vtkSlitLightHeadPhantom_h

#include "vtkImageAlgorithm.h"
#include "vtkSlitLightModule.h" // For export macro

class VTKSLITLIGHT_EXPORT vtkSlitLightHeadPhantom : public vtkImageAlgorithm
{
public:
  static vtkSlitLightHeadPhantom* New();
  vtkTypeMacro(vtkSlitLightHeadPhantom, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Number of voxels along x, y, z (default 128 128 113).
   */
  vtkSetVector3Macro(Dimensions, int);
  vtkGetVector3Macro(Dimensions, int);
  ///@}

  ///@{
  /**
   * Voxel spacing (default 2 2 2, the size of the paper's CT).
   */
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  ///@}

protected:
  vtkSlitLightHeadPhantom();
  ~vtkSlitLightHeadPhantom() override = default;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Dimensions[3] = { 128, 128, 113 };
  double Spacing[3] = { 2.0, 2.0, 2.0 };

private:
  vtkSlitLightHeadPhantom(const vtkSlitLightHeadPhantom&) = delete;
  void operator=(const vtkSlitLightHeadPhantom&) = delete;
};

#endif
