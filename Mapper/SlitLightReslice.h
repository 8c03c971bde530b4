// SlitLightReslice.h: the paper's remedy for views off the slice axis
// (section 4.2): rotate the volume first. The normalized volume is resampled
// into the camera's frame (right, direction of projection, view-up), so that
// its slices are the image rows' planes: all at once in core, or a slab of
// output slices at a time from boxes of the input when streaming.
#ifndef SlitLightReslice_h
#define SlitLightReslice_h

#include "SlitLightGeometry.h"
#include "SlitLightPrepared.h"

#include <vector>

namespace slitlight
{
/// The resliced grid's geometry alone (dst's dims, indexToWorld, toSource;
/// its data untouched): an isotropic grid of the given spacing whose axes
/// are the frame's right, dop and up through the world origin (so that it
/// depends on the orientation only). False when it would have more than
/// maxVoxels voxels (`voxels` says how many).
bool ResliceGrid(const ImageFrame& frame, double spacing, double maxVoxels, const int srcDims[3],
  const double srcIndexToWorld[16], Prepared& dst, double& voxels);

/// ResliceGrid, then src resampled into dst (ResampleBox; outside =
/// density 0). False, with dst untouched, when the grid would be too large.
bool Reslice(const ImageFrame& frame, double spacing, bool nearest, int threads, double maxVoxels,
  const Prepared& src, Prepared& dst, double& voxels);

/// Input voxels [lo, lo + dims) (index units of an input of srcDims),
/// `components` floats a voxel, x fastest.
struct InputBox
{
  const float* data = nullptr;
  int lo[3] = { 0, 0, 0 };
  int dims[3] = { 0, 0, 0 };
  int components = 1;
};

/// Output voxels [outLo, outHi] of the grid `grid` (its dims and toSource),
/// resampled from `in`, which must hold every input voxel they read
/// (InputFootprint). Written to out, whose voxel (i, j, k) is at
/// components * (((k - kBase) * ny + j) * nx + i); voxels outside the input
/// are left as they are. Trilinear, or the nearest input voxel's value
/// (nearest interpolation: no second interpolation of interpolated
/// values); as vtkImageReslice's border, a point within half a voxel
/// outside the input takes the nearest face's value.
void ResampleBox(const InputBox& in, const int srcDims[3], const Prepared& grid, const int outLo[3],
  const int outHi[3], int kBase, bool nearest, int threads, float* out);

/// A box of output voxels and the input voxels it reads.
struct Brick
{
  int outLo[3], outHi[3];
  int inLo[3], inHi[3];
};

/// The input voxels output voxels [outLo, outHi] read (with a voxel of
/// margin for rounding); false when none lies in the input.
bool InputFootprint(const Prepared& grid, const int srcDims[3], const int outLo[3], const int outHi[3],
  int inLo[3], int inHi[3]);

/// Output slices [kLo, kHi] cut into bricks (halving x or y, whichever
/// leaves the smaller larger half) until each reads at most maxInputVoxels
/// input voxels (or is one column wide); bricks outside the input are left
/// out.
std::vector<Brick> PlanBricks(const Prepared& grid, const int srcDims[3], int kLo, int kHi,
  double maxInputVoxels);
}

#endif
