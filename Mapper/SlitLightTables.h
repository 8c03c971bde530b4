// SlitLightTables.h: VTK transfer functions -> the kernel's look-up tables.
#ifndef SlitLightTables_h
#define SlitLightTables_h

#include "SlitLightKernel.h"

class vtkPiecewiseFunction;
class vtkVolumeProperty;

namespace slitlight
{
/**
 * Samples the property's transfer functions (component 0) at tableSize
 * scalars spread over the density window [lo, hi]. step is the view-ray
 * sample distance; opacities are corrected from ScalarOpacityUnitDistance
 * to it, as VTK's mappers do. scattering, when given, replaces the default
 * f_s = opacity x colour. With shadows, the light a step absorbs before it
 * scatters is accounted for (Tables::litWeight).
 */
void BuildTables(vtkVolumeProperty* property, vtkPiecewiseFunction* scattering, double lo,
  double hi, int tableSize, double step, bool shadows, Tables& tables);
}

#endif
