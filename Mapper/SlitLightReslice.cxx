#include "SlitLightReslice.h"

#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkImageReslice.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <algorithm>
#include <cmath>

namespace
{
/// `components` floats a voxel on a grid of dims resliced along axes
/// (output index -> input index) onto outDims voxels: linear, outside 0.
void ResliceField(const float* data, int components, const int dims[3], vtkMatrix4x4* axes,
  const int outDims[3], int threads, std::vector<float>& out)
{
  vtkNew<vtkImageData> in;
  in->SetDimensions(dims);
  vtkNew<vtkFloatArray> d;
  d->SetNumberOfComponents(components);
  // Borrowed, not copied (save = 1: the array never frees or writes it).
  d->SetArray(const_cast<float*>(data),
    static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2] * components, 1);
  in->GetPointData()->SetScalars(d);
  vtkNew<vtkImageReslice> reslice;
  reslice->SetInputData(in);
  reslice->SetResliceAxes(axes);
  reslice->SetOutputSpacing(1.0, 1.0, 1.0);
  reslice->SetOutputOrigin(0.0, 0.0, 0.0);
  reslice->SetOutputExtent(0, outDims[0] - 1, 0, outDims[1] - 1, 0, outDims[2] - 1);
  reslice->SetInterpolationModeToLinear();
  reslice->SetBackgroundLevel(0.0);
  if (threads > 0)
  {
    reslice->SetNumberOfThreads(threads);
  }
  reslice->Update();
  vtkDataArray* result = reslice->GetOutput()->GetPointData()->GetScalars();
  const float* op = static_cast<const float*>(result->GetVoidPointer(0));
  out.assign(op, op + result->GetNumberOfTuples() * components);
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
