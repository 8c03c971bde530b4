#include "SlitLightReslice.h"

#include "vtkMatrix4x4.h"
#include "vtkNew.h"

#include <algorithm>
#include <cmath>

namespace slitlight
{
void ResampleBox(const InputBox& in, const int srcDims[3], const Prepared& grid, const int outLo[3],
  const int outHi[3], int kBase, bool nearest, int threads, float* out)
{
  const int components = in.components;
  const double* m = grid.toSource; // output index -> input index, row major
  const std::ptrdiff_t nx = grid.dims[0], ny = grid.dims[1];
  // Per input axis: the box's stride, and the step to the next voxel (0
  // along an axis of one voxel).
  const std::ptrdiff_t stride[3] = { components, components * static_cast<std::ptrdiff_t>(in.dims[0]),
    components * static_cast<std::ptrdiff_t>(in.dims[0]) * in.dims[1] };
  std::ptrdiff_t step[3];
  for (int r = 0; r < 3; ++r)
  {
    step[r] = srcDims[r] > 1 ? stride[r] : 0;
  }
  auto lerp = [](float u, float v, float t) { return u + (v - u) * t; };
  const std::ptrdiff_t rows = outHi[1] - outLo[1] + 1;
  const vtkIdType lines = static_cast<vtkIdType>(outHi[2] - outLo[2] + 1) * rows;
  ParallelFor(threads, 0, lines, std::max<vtkIdType>(1, rows), [&](vtkIdType lb, vtkIdType le) {
    for (vtkIdType line = lb; line < le; ++line)
    {
      const std::ptrdiff_t k = outLo[2] + line / rows, j = outLo[1] + line % rows;
      // Where output voxel (i, j, k) lands in the input: base + perX * i.
      double base[3], perX[3];
      for (int r = 0; r < 3; ++r)
      {
        base[r] = m[4 * r + 1] * j + m[4 * r + 2] * k + m[4 * r + 3];
        perX[r] = m[4 * r];
      }
      float* row = out + components * (((k - kBase) * ny + j) * nx);
      for (std::ptrdiff_t i = outLo[0]; i <= outHi[0]; ++i)
      {
        std::ptrdiff_t at = 0;
        float w[3];
        bool inside = true;
        for (int r = 0; r < 3 && inside; ++r)
        {
          const double q = base[r] + perX[r] * i, last = srcDims[r] - 1;
          inside = q >= -0.5 && q <= last + 0.5;
          // (nearest: the voxel whose cell [n - 0.5, n + 0.5) holds q, weight 0)
          const double c = std::min(std::max(nearest ? std::floor(q + 0.5) : q, 0.0), last);
          const std::ptrdiff_t n =
            std::min(static_cast<std::ptrdiff_t>(c), std::max<std::ptrdiff_t>(srcDims[r] - 2, 0));
          w[r] = static_cast<float>(c - n);
          at += (n - in.lo[r]) * stride[r];
        }
        if (!inside)
        {
          continue;
        }
        for (int c = 0; c < components; ++c)
        {
          const float* p = in.data + at + c;
          const float x00 = lerp(p[0], p[step[0]], w[0]), x10 = lerp(p[step[1]], p[step[1] + step[0]], w[0]);
          const float x01 = lerp(p[step[2]], p[step[2] + step[0]], w[0]);
          const float x11 = lerp(p[step[2] + step[1]], p[step[2] + step[1] + step[0]], w[0]);
          row[components * i + c] = lerp(lerp(x00, x10, w[1]), lerp(x01, x11, w[1]), w[2]);
        }
      }
    }
  });
}

bool InputFootprint(const Prepared& grid, const int srcDims[3], const int outLo[3], const int outHi[3],
  int inLo[3], int inHi[3])
{
  // The map is affine: its extremes over the box are at the box's corners.
  const double* m = grid.toSource;
  for (int r = 0; r < 3; ++r)
  {
    double lo = VTK_DOUBLE_MAX, hi = -VTK_DOUBLE_MAX;
    for (int c = 0; c < 8; ++c)
    {
      const double i = (c & 1) ? outHi[0] : outLo[0], j = (c & 2) ? outHi[1] : outLo[1],
                   k = (c & 4) ? outHi[2] : outLo[2];
      const double q = m[4 * r] * i + m[4 * r + 1] * j + m[4 * r + 2] * k + m[4 * r + 3];
      lo = std::min(lo, q);
      hi = std::max(hi, q);
    }
    const double last = srcDims[r] - 1;
    if (hi < -0.5 - 1e-6 || lo > last + 0.5 + 1e-6)
    {
      return false;
    }
    // The voxels below and above each sample (a voxel more: rounding).
    const double clo = std::min(std::max(lo, 0.0), last), chi = std::min(std::max(hi, 0.0), last);
    inLo[r] = std::max(0, std::min(static_cast<int>(std::floor(clo)) - 1, srcDims[r] - 2));
    inHi[r] = std::min(srcDims[r] - 1, static_cast<int>(std::floor(chi)) + 2);
  }
  return true;
}

std::vector<Brick> PlanBricks(const Prepared& grid, const int srcDims[3], int kLo, int kHi,
  double maxInputVoxels)
{
  std::vector<Brick> bricks, todo(1);
  todo[0] = { { 0, 0, kLo }, { grid.dims[0] - 1, grid.dims[1] - 1, kHi }, {}, {} };
  while (!todo.empty())
  {
    Brick b = todo.back();
    todo.pop_back();
    if (!InputFootprint(grid, srcDims, b.outLo, b.outHi, b.inLo, b.inHi))
    {
      continue;
    }
    const double voxels = (b.inHi[0] - b.inLo[0] + 1.0) * (b.inHi[1] - b.inLo[1] + 1.0) *
      (b.inHi[2] - b.inLo[2] + 1.0);
    const int wide = b.outHi[0] - b.outLo[0], deep = b.outHi[1] - b.outLo[1];
    if (voxels <= maxInputVoxels || (wide == 0 && deep == 0))
    {
      bricks.push_back(b);
      continue;
    }
    // Halve x or y, whichever leaves the smaller larger half (fewer input
    // voxels read again by the next brick).
    auto halves = [&](int axis, Brick& lo, Brick& hi) {
      lo = hi = b;
      const int mid = b.outLo[axis] + (b.outHi[axis] - b.outLo[axis]) / 2;
      lo.outHi[axis] = mid;
      hi.outLo[axis] = mid + 1;
      double worst = 0.0;
      for (Brick* h : { &lo, &hi })
      {
        int l[3], u[3];
        if (InputFootprint(grid, srcDims, h->outLo, h->outHi, l, u))
        {
          worst = std::max(worst, (u[0] - l[0] + 1.0) * (u[1] - l[1] + 1.0) * (u[2] - l[2] + 1.0));
        }
      }
      return worst;
    };
    Brick xl, xh, yl, yh;
    const double byX = wide > 0 ? halves(0, xl, xh) : VTK_DOUBLE_MAX;
    const double byY = deep > 0 ? halves(1, yl, yh) : VTK_DOUBLE_MAX;
    todo.push_back(byX <= byY ? xh : yh);
    todo.push_back(byX <= byY ? xl : yl);
  }
  return bricks;
}

bool ResliceGrid(const ImageFrame& frame, double spacing, double maxVoxels, const int srcDims[3],
  const double srcIndexToWorld[16], Prepared& dst, double& voxels)
{
  // Axes right, dop, up through the world origin, so that the grid depends
  // on the orientation only (pans and zooms reuse it).
  const glm::dvec3 axes[3] = { frame.right, frame.dop, frame.up };
  double lo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  double hi[3] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
  const double* m = srcIndexToWorld;
  for (int c = 0; c < 8; ++c)
  {
    const double idx[3] = { (c & 1) ? srcDims[0] - 1.0 : 0.0, (c & 2) ? srcDims[1] - 1.0 : 0.0,
      (c & 4) ? srcDims[2] - 1.0 : 0.0 };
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
  if (!(voxels <= maxVoxels) || !(std::max(count[0], std::max(count[1], count[2])) <= 2147483647.0))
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

  // Output index -> input index.
  vtkNew<vtkMatrix4x4> worldToIn;
  worldToIn->DeepCopy(srcIndexToWorld);
  worldToIn->Invert();
  vtkNew<vtkMatrix4x4> outToIn;
  vtkMatrix4x4::Multiply4x4(worldToIn, outToWorld, outToIn);
  std::copy(&outToIn->Element[0][0], &outToIn->Element[0][0] + 16, dst.toSource);
  return true;
}

bool Reslice(const ImageFrame& frame, double spacing, bool nearest, int threads, double maxVoxels,
  const Prepared& src, Prepared& dst, double& voxels)
{
  if (!ResliceGrid(frame, spacing, maxVoxels, src.dims, src.indexToWorld, dst, voxels))
  {
    return false;
  }
  const int whole[3] = { dst.dims[0] - 1, dst.dims[1] - 1, dst.dims[2] - 1 }, origin[3] = { 0, 0, 0 };
  const size_t count = static_cast<size_t>(dst.dims[0]) * dst.dims[1] * dst.dims[2];
  // Each field written straight into dst (the old grid freed first: never two alive).
  auto resample = [&](const std::vector<float>& from, int components, std::vector<float>& to) {
    std::vector<float>().swap(to);
    to.assign(components * count, 0.0f);
    InputBox in;
    in.data = from.data();
    std::copy(src.dims, src.dims + 3, in.dims);
    in.components = components;
    ResampleBox(in, src.dims, dst, origin, whole, 0, nearest, threads, to.data());
  };
  resample(src.density, 1, dst.density);
  if (src.colour.empty())
  {
    dst.colour.clear();
  }
  else
  {
    // Dependent components' colour, 3 a voxel (+1 float: SliceLookup reads four).
    resample(src.colour, 3, dst.colour);
    dst.colour.push_back(0.0f);
  }
  dst.gradient.clear();
  ++dst.generation;
  return true;
}
} // namespace slitlight
