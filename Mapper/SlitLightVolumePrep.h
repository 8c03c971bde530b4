// SlitLightVolumePrep.h: section 3.1, preprocessing. Densities of any scalar
// type are mapped linearly to [0, 1] over a density window, and the gradient
// used as the surface normal (section 3.2, [11]) is estimated by central
// differences. No VTK here: the mapper dispatches on the scalar type.
#ifndef SlitLightVolumePrep_h
#define SlitLightVolumePrep_h

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace slitlight
{

/// How far past [0, 1] normalized densities may run (in window widths).
/// They are not clamped to the window: interpolation and the gradients see
/// the data's own slopes across the window's ends, and the tables clamp
/// (Tables::Index), as VTK interpolates scalars and then looks them up.
/// Clamping first made the iso-surfaces near the window's ends follow the
/// voxel faces (terraces one voxel apart: rings) and bent the gradients there.
constexpr double DensityReach = 1e6;

/// Plane::Density's value outside the volume: below every density.
constexpr float OutsideDensity = -std::numeric_limits<float>::infinity();
inline bool IsOutside(float d)
{
  return d < static_cast<float>(-2.0 * DensityReach);
}

/// d = (s - lo) / (hi - lo), within DensityReach of [0, 1] (not clamped to
/// it). A window of zero width maps everything to 0; NaN and Inf voxels are
/// treated as the window's minimum (d = 0), a policy applied everywhere.
template <typename T>
void NormalizeDensity(const T* scalars, std::ptrdiff_t count, int stride, double lo, double hi,
  float* out, std::ptrdiff_t begin, std::ptrdiff_t end)
{
  const double width = hi - lo;
  const double scale = width > 0.0 ? 1.0 / width : 0.0;
  for (std::ptrdiff_t n = begin; n < end && n < count; ++n)
  {
    const double s = static_cast<double>(scalars[n * stride]);
    double d = std::isfinite(s) ? (s - lo) * scale : 0.0;
    d = std::min(std::max(d, -DensityReach), 1.0 + DensityReach);
    out[n] = static_cast<float>(d);
  }
}

/// 1 / h for a difference over h = 0, 1 or 2 voxels (0: none, the axis has one voxel).
inline float Reciprocal(int h)
{
  return h == 2 ? 0.5f : h == 1 ? 1.0f : 0.0f;
}

/// The slices below and above slice k of d (the slice itself at the first
/// and last) and their distance in slices, for VoxelDifferences; the
/// volume itself for FlatVoxelDirection.
struct Neighbours
{
  const float *below, *above;
  float h;
  const float* d;
  std::ptrdiff_t slice;
  int k, nz;
};
inline Neighbours NeighbourSlices(const float* d, std::ptrdiff_t slice, int k, int nz)
{
  const float* s = d + k * slice;
  const bool lo = k > 0, hi = k < nz - 1;
  return { lo ? s - slice : s, hi ? s + slice : s, static_cast<float>((lo ? 1 : 0) + (hi ? 1 : 0)), d,
    slice, k, nz };
}

/// Central differences this small are no direction: 1e-5 of the density
/// window over two voxels, vtkFixedPointVolumeRayCastMapper's tolerance
/// (the square of half of it: ours are halved).
constexpr float FlatSquared = 2.5e-11f;

/// The farthest slice from a voxel its gradient reads (FlatVoxelDirection's
/// differences 3 voxels apart): what a slab streamed must hold around its rows.
constexpr int GradientReach = 3;

/// Differences g (squared length len2) taken as a flat voxel's direction:
/// at length 1e-6 when they are no longer flat (true), else left.
inline bool AsFlatDirection(float g[3], float len2)
{
  if (!(len2 > FlatSquared))
  {
    return false;
  }
  const float scale = 1e-6f / std::sqrt(len2);
  for (int a = 0; a < 3; ++a)
  {
    g[a] *= scale;
  }
  return true;
}

/// vtkFixedPointVolumeRayCastMapper's rule for a voxel whose central
/// differences vanish (a flat interior next to an edge): its normal is
/// taken from differences 2, then 3 voxels apart; its gradient magnitude
/// stays 0. So g is that direction at length 1e-6 (shading normalises it;
/// gradient opacity sees 0), or 0 when the voxel is flat 3 voxels around.
/// Out of line: the inner loops only test for it.
#if defined(__GNUC__)
__attribute__((noinline))
#endif
inline void FlatVoxelDirection(const Neighbours& nb, std::ptrdiff_t nx, std::ptrdiff_t ny,
  std::ptrdiff_t i, std::ptrdiff_t j, float g[3])
{
  const std::ptrdiff_t n[3] = { nx, ny, nb.nz }, at[3] = { i, j, nb.k }, step[3] = { 1, nx, nb.slice };
  const float* voxel = nb.d + nb.k * nb.slice + j * nx + i;
  for (std::ptrdiff_t dist = 2; dist <= GradientReach; ++dist)
  {
    float len2 = 0.0f;
    for (int a = 0; a < 3; ++a)
    {
      // The slope over [at - dist, at + dist] clipped to the volume (one-sided at its faces).
      const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(at[a] - dist, 0) - at[a];
      const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(at[a] + dist, n[a] - 1) - at[a];
      g[a] = hi > lo ? (voxel[hi * step[a]] - voxel[lo * step[a]]) / static_cast<float>(hi - lo) : 0.0f;
      len2 += g[a] * g[a];
    }
    if (AsFlatDirection(g, len2))
    {
      return;
    }
  }
  g[0] = g[1] = g[2] = 0.0f;
}

/// FlatVoxelDirection for a voxel GradientReach or more from every face
/// (no clipping: the same floats), inline: the kernel's samples inside a
/// flat region ask for it at every corner (semi-transparent shells of
/// constant density rendered 4x slower through the general one).
inline void InteriorFlatDirection(const float* voxel, std::ptrdiff_t nx, std::ptrdiff_t slice, float g[3])
{
  const std::ptrdiff_t step[3] = { 1, nx, slice };
  for (std::ptrdiff_t dist = 2; dist <= GradientReach; ++dist)
  {
    float len2 = 0.0f;
    for (int a = 0; a < 3; ++a)
    {
      g[a] = (voxel[dist * step[a]] - voxel[-dist * step[a]]) / static_cast<float>(2 * dist);
      len2 += g[a] * g[a];
    }
    if (AsFlatDirection(g, len2))
    {
      return;
    }
  }
  g[0] = g[1] = g[2] = 0.0f;
}

/// Voxel (i, j, nb.k)'s central differences of the normalized density in
/// index units: one-sided at the borders, zero along an axis of one voxel,
/// FlatVoxelDirection where they vanish. The kernel computes them on the
/// fly from the densities (no gradient volume: 12 bytes a voxel);
/// CentralDifferences stores the same floats. s: the voxel's slice.
inline void VoxelDifferences(const float* s, const Neighbours& nb, std::ptrdiff_t nx, std::ptrdiff_t ny,
  std::ptrdiff_t i, std::ptrdiff_t j, float g[3])
{
  // (x * 0.5f is x / 2.0f to the bit, and x * 1.0f is x: no divisions)
  const std::ptrdiff_t at = i + nx * j;
  const bool xl = i > 0, xh = i < nx - 1, yl = j > 0, yh = j < ny - 1;
  const float hz = nb.h;
  g[0] = (s[at + xh] - s[at - xl]) * Reciprocal(xl + xh);
  g[1] = (s[at + (yh ? nx : 0)] - s[at - (yl ? nx : 0)]) * Reciprocal(yl + yh);
  g[2] = (nb.above[at] - nb.below[at]) * (hz > 1.5f ? 0.5f : hz > 0.5f ? 1.0f : 0.0f);
  if (!(g[0] * g[0] + g[1] * g[1] + g[2] * g[2] > FlatSquared))
  {
    FlatVoxelDirection(nb, nx, ny, i, j, g);
  }
}

/// Central differences (VoxelDifferences) of slices [kBegin, kEnd), 3 floats a voxel.
inline void CentralDifferences(
  const float* d, const int dims[3], float* grad, int kBegin, int kEnd)
{
  const std::ptrdiff_t nx = dims[0], ny = dims[1], slice = nx * ny;
  for (int k = kBegin; k < kEnd; ++k)
  {
    const float* s = d + k * slice;
    const Neighbours nb = NeighbourSlices(d, slice, k, dims[2]);
    for (std::ptrdiff_t j = 0; j < ny; ++j)
    {
      for (std::ptrdiff_t i = 0; i < nx; ++i)
      {
        VoxelDifferences(s, nb, nx, ny, i, j, grad + 3 * (k * slice + j * nx + i));
      }
    }
  }
}

/// Empty-space skipping: the volume's cells are grouped per slice into
/// square blocks of 2^BlockShift x 2^BlockShift cells; a block's range is the
/// lowest and highest density of the voxels its cells interpolate (the
/// cells' corners, so one voxel wider than the block on the far sides).
/// Blocks of 2 x 2 cells leave few empty samples inside occupied ones
/// (a CThead frame: 224,000 samples against 463,000 with 8 x 8 blocks).
constexpr int BlockShift = 1;

inline int BlockCount(int voxels)
{
  const int cells = std::max(voxels - 1, 1);
  return (cells + (1 << BlockShift) - 1) >> BlockShift;
}

/// The block ranges (min, max interleaved) of slice k: the lowest and
/// highest density of the voxels each block's cells interpolate.
inline void BlockRanges(const float* d, const int dims[3], int k, float* range)
{
  const std::ptrdiff_t nx = dims[0], ny = dims[1];
  const int bx = BlockCount(dims[0]), by = BlockCount(dims[1]);
  const int B = 1 << BlockShift;
  const float* slice = d + k * nx * ny;
  for (int b = 0; b < by; ++b)
  {
    for (int a = 0; a < bx; ++a)
    {
      float lo = 1.0f, hi = 0.0f;
      const std::ptrdiff_t j1 = std::min<std::ptrdiff_t>((b + 1) * B, ny - 1);
      const std::ptrdiff_t i1 = std::min<std::ptrdiff_t>((a + 1) * B, nx - 1);
      for (std::ptrdiff_t j = b * B; j <= j1; ++j)
      {
        for (std::ptrdiff_t i = a * B; i <= i1; ++i)
        {
          lo = std::min(lo, slice[j * nx + i]);
          hi = std::max(hi, slice[j * nx + i]);
        }
      }
      float* r = range + 2 * (static_cast<std::ptrdiff_t>(b) * bx + a);
      r[0] = lo;
      r[1] = hi;
    }
  }
}

/// The 3x3x3 Sobel gradient in index units: central differences along each
/// axis smoothed by (1 2 1) / 4 along the other two; borders clamped.
inline void SobelGradient(const float* d, const int dims[3], float* grad, int kBegin, int kEnd)
{
  const std::ptrdiff_t n[3] = { dims[0], dims[1], dims[2] };
  auto at = [&](std::ptrdiff_t i, std::ptrdiff_t j, std::ptrdiff_t k) {
    i = std::min(std::max(i, std::ptrdiff_t(0)), n[0] - 1);
    j = std::min(std::max(j, std::ptrdiff_t(0)), n[1] - 1);
    k = std::min(std::max(k, std::ptrdiff_t(0)), n[2] - 1);
    return d[i + n[0] * (j + n[1] * k)];
  };
  const float w[3] = { 0.25f, 0.5f, 0.25f };
  for (std::ptrdiff_t k = kBegin; k < kEnd; ++k)
  {
    for (std::ptrdiff_t j = 0; j < n[1]; ++j)
    {
      for (std::ptrdiff_t i = 0; i < n[0]; ++i)
      {
        float g[3] = { 0.0f, 0.0f, 0.0f };
        for (int b = -1; b <= 1; ++b)
        {
          for (int c = -1; c <= 1; ++c)
          {
            const float wbc = w[b + 1] * w[c + 1];
            g[0] += wbc * (at(i + 1, j + b, k + c) - at(i - 1, j + b, k + c));
            g[1] += wbc * (at(i + b, j + 1, k + c) - at(i + b, j - 1, k + c));
            g[2] += wbc * (at(i + b, j + c, k + 1) - at(i + b, j + c, k - 1));
          }
        }
        const std::ptrdiff_t o = 3 * (i + n[0] * (j + n[1] * k));
        for (int a = 0; a < 3; ++a)
        {
          // Half the difference over two voxels; zero along an axis of one voxel.
          grad[o + a] = n[a] > 1 ? 0.5f * g[a] : 0.0f;
        }
      }
    }
  }
}

} // namespace slitlight

#endif
