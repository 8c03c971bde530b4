// SlitLightTables.h: VTK transfer functions -> the kernel's look-up tables.
#ifndef SlitLightTables_h
#define SlitLightTables_h

#include "SlitLightKernel.h"

class vtkPiecewiseFunction;
class vtkVolumeProperty;

namespace slitlight
{
/**
 * Samples the property's transfer functions (of `component`, its opacity
 * times `weight`, as VTK weighs independent components) at tableSize
 * scalars spread over the density window [lo, hi]. step is the view-ray
 * sample distance; opacities are corrected from ScalarOpacityUnitDistance
 * to it, as VTK's mappers do. f_s is `scattering` when given; without
 * it, as VTK: 0 when shaded (the light returns by reflection only) and the
 * unshaded opacity x colour when not. With shadows, the light a step
 * absorbs before it scatters is accounted for (Tables::litWeight).
 * white: the colour is 1 (dependent components, whose per-voxel colour,
 * Volume::colour, multiplies the tinted terms).
 * unitScale: world units per data unit (the volume's scale), by which the
 * property's ScalarOpacityUnitDistance, in data units as in VTK, is taken
 * to the world units that step and the light's paths are measured in.
 */
void BuildTables(vtkVolumeProperty* property, int component, double weight,
  vtkPiecewiseFunction* scattering, double lo, double hi, int tableSize, double step, bool shadows,
  bool shade, bool white, double unitScale, Tables& tables);
}

#endif
