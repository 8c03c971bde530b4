// SlitLightReslice.h: the paper's remedy for views off the slice axis
// (section 4.2): rotate the volume first. vtkImageReslice resamples the
// normalized volume into the camera's frame (right, direction of
// projection, view-up), so that its slices are the image rows' planes.
#ifndef SlitLightReslice_h
#define SlitLightReslice_h

#include "SlitLightGeometry.h"
#include "SlitLightPrepared.h"

namespace slitlight
{
/// Resamples src into dst on an isotropic grid of the given spacing whose
/// axes are the frame's right, dop and up through the world origin (so that
/// it depends on the orientation only); linear, outside = density 0.
/// False, with dst untouched, when the grid would have more than maxVoxels
/// voxels (`voxels` says how many).
bool Reslice(const ImageFrame& frame, double spacing, int threads, double maxVoxels,
  const Prepared& src, Prepared& dst, double& voxels);
}

#endif
