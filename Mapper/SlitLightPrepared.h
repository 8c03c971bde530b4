// SlitLightPrepared.h: a volume ready for the kernel (section 3.1's
// normalized densities, their gradients, where its voxels lie), and the
// vtkSMPTools loop the mapper's set-up steps share.
#ifndef SlitLightPrepared_h
#define SlitLightPrepared_h

#include "SlitLightVolumePrep.h"

#include "vtkSMPTools.h"
#include "vtkType.h"

#include <vector>

namespace slitlight
{
/// A normalized density volume with its gradients and its index -> world map.
struct Prepared
{
  std::vector<float> density, gradient;
  std::vector<float> colour; // dependent components: rgb a voxel and a float of padding; else empty
  int dims[3] = { 0, 0, 0 };
  double indexToWorld[16];
  double toSource[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 }; // index -> input index
  vtkMTimeType builtFrom = 0; // the modification time of what it was built from
  bool sobel = false;         // the gradient estimator used
  unsigned long generation = 0;  // counts the rewrites of density (caches built on it compare)
};


/// Runs fn(b, e) over [first, last) with vtkSMPTools, on `threads` threads (0: default).
template <typename Fn>
void ParallelFor(int threads, vtkIdType first, vtkIdType last, vtkIdType grain, Fn&& fn)
{
  if (threads == 1)
  {
    // VTK 9.1's TBB backend kept using every core inside LocalScope(1)
    // (measured: CPU time twice the wall time): one thread is this one.
    if (first < last)
    {
      fn(first, last);
    }
    return;
  }
  auto run = [&]() { vtkSMPTools::For(first, last, grain, fn); };
  if (threads > 0)
  {
    vtkSMPTools::LocalScope(vtkSMPTools::Config{ threads }, run);
  }
  else
  {
    run();
  }
}

/// Gradients by central differences, or by the 3x3x3 Sobel operator.
inline void ComputeGradients(Prepared& v, bool sobel, int threads)
{
  v.gradient.resize(3 * v.density.size() + 1); // (+1: SliceLookup reads four floats a voxel)
  v.sobel = sobel;
  ParallelFor(threads, 0, v.dims[2], 1, [&](vtkIdType b, vtkIdType e) {
    (sobel ? slitlight::SobelGradient : slitlight::CentralDifferences)(
      v.density.data(), v.dims, v.gradient.data(), static_cast<int>(b), static_cast<int>(e));
  });
}

} // namespace slitlight

#endif
