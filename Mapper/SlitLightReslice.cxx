#include "SlitLightReslice.h"

#include "vtkMatrix4x4.h"
#include "vtkNew.h"

#include <algorithm>
#include <cmath>

namespace
{
/// Where output index o lands in the input (index units), one axis.
struct Axis
{
  double base, perX; // at o = (0, j, k), and per output x
};

/// `components` floats a voxel on a grid of dims resampled along axes
/// (output index -> input index) onto outDims voxels, written straight into
/// out (no second copy of the resliced grid: the old one is freed first).
/// Trilinear; as vtkImageReslice's border, a point within half a voxel
/// outside the grid takes the nearest face's value, and beyond it is 0.
void ResliceField(const float* data, int components, const int dims[3], vtkMatrix4x4* axes,
  const int outDims[3], int threads, std::vector<float>& out)
{
  std::vector<float>().swap(out);
  const std::ptrdiff_t nx = outDims[0], ny = outDims[1], nz = outDims[2];
  out.assign(static_cast<size_t>(nx * ny * nz * components), 0.0f);
  // Per input axis: the stride, and the step to the next voxel (0 along an axis of one voxel).
  const std::ptrdiff_t stride[3] = { components, components * dims[0],
    components * static_cast<std::ptrdiff_t>(dims[0]) * dims[1] };
  std::ptrdiff_t step[3];
  for (int r = 0; r < 3; ++r)
  {
    step[r] = dims[r] > 1 ? stride[r] : 0;
  }
  auto lerp = [](float u, float v, float t) { return u + (v - u) * t; };
  slitlight::ParallelFor(threads, 0, nz, 1, [&](vtkIdType kb, vtkIdType ke) {
    for (std::ptrdiff_t k = kb; k < ke; ++k)
    {
      for (std::ptrdiff_t j = 0; j < ny; ++j)
      {
        Axis a[3];
        for (int r = 0; r < 3; ++r)
        {
          a[r] = { axes->GetElement(r, 1) * j + axes->GetElement(r, 2) * k + axes->GetElement(r, 3),
            axes->GetElement(r, 0) };
        }
        float* row = out.data() + components * (k * ny + j) * nx;
        for (std::ptrdiff_t i = 0; i < nx; ++i)
        {
          std::ptrdiff_t at = 0;
          float w[3];
          bool inside = true;
          for (int r = 0; r < 3 && inside; ++r)
          {
            const double q = a[r].base + a[r].perX * i, last = dims[r] - 1;
            inside = q >= -0.5 && q <= last + 0.5;
            const double c = std::min(std::max(q, 0.0), last);
            const std::ptrdiff_t n = std::min(static_cast<std::ptrdiff_t>(c), std::max<std::ptrdiff_t>(dims[r] - 2, 0));
            w[r] = static_cast<float>(c - n);
            at += n * stride[r];
          }
          if (!inside)
          {
            continue;
          }
          for (int c = 0; c < components; ++c)
          {
            const float* p = data + at + c;
            const float x00 = lerp(p[0], p[step[0]], w[0]), x10 = lerp(p[step[1]], p[step[1] + step[0]], w[0]);
            const float x01 = lerp(p[step[2]], p[step[2] + step[0]], w[0]);
            const float x11 = lerp(p[step[2] + step[1]], p[step[2] + step[1] + step[0]], w[0]);
            row[components * i + c] = lerp(lerp(x00, x10, w[1]), lerp(x01, x11, w[1]), w[2]);
          }
        }
      }
    }
  });
}
}

namespace slitlight
{
bool Reslice(const ImageFrame& frame, double spacing, int threads, double maxVoxels,
  const Prepared& src, Prepared& dst, double& voxels)
{
  // The resliced grid: axes right, dop, up through the world origin, so that
  // it depends on the orientation only (pans and zooms reuse it).
  const glm::dvec3 axes[3] = { frame.right, frame.dop, frame.up };
  double lo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double hi[3] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  const double* m = src.indexToWorld;
  for (int c = 0; c < 8; ++c)
  {
    const double idx[3] = { (c & 1) ? src.dims[0] - 1.0 : 0.0, (c & 2) ? src.dims[1] - 1.0 : 0.0,
      (c & 4) ? src.dims[2] - 1.0 : 0.0 };
    glm::dvec3 w(m[3], m[7], m[11]);
    for (int r = 0; r < 3; ++r)
    {
      w[r] += m[4 * r] * idx[0] + m[4 * r + 1] * idx[1] + m[4 * r + 2] * idx[2];
    }
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], glm::dot(w, axes[a]));
      hi[a] = std::max(hi[a], glm::dot(w, axes[a]));
    }
  }
  double count[3];
  voxels = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = std::floor(lo[a] / spacing) * spacing;
    count[a] = std::ceil((hi[a] - lo[a]) / spacing - 1e-9) + 1.0;
    voxels *= count[a];
  }
  if (!(voxels <= maxVoxels))
  {
    return false;
  }
  vtkNew<vtkMatrix4x4> outToWorld;
  for (int a = 0; a < 3; ++a)
  {
    dst.dims[a] = static_cast<int>(count[a]);
  }
  for (int r = 0; r < 3; ++r)
  {
    for (int a = 0; a < 3; ++a)
    {
      outToWorld->SetElement(r, a, axes[a][r] * spacing);
    }
    outToWorld->SetElement(r, 3, axes[0][r] * lo[0] + axes[1][r] * lo[1] + axes[2][r] * lo[2]);
  }
  std::copy(&outToWorld->Element[0][0], &outToWorld->Element[0][0] + 16, dst.indexToWorld);

  // vtkImageReslice works in index space here: output index -> input index.
  vtkNew<vtkMatrix4x4> worldToIn;
  worldToIn->DeepCopy(src.indexToWorld);
  worldToIn->Invert();
  vtkNew<vtkMatrix4x4> axesMatrix;
  vtkMatrix4x4::Multiply4x4(worldToIn, outToWorld, axesMatrix);
  std::copy(&axesMatrix->Element[0][0], &axesMatrix->Element[0][0] + 16, dst.toSource);

  ResliceField(src.density.data(), 1, src.dims, axesMatrix, dst.dims, threads, dst.density);
  if (src.colour.empty())
  {
    dst.colour.clear();
  }
  else
  {
    // Dependent components' colour, 3 a voxel (+1 float: SliceLookup reads four).
    ResliceField(src.colour.data(), 3, src.dims, axesMatrix, dst.dims, threads, dst.colour);
    dst.colour.push_back(0.0f);
  }
  dst.gradient.clear();
  ++dst.generation;
  return true;
}
} // namespace slitlight
