#include "vtkSlitLightHeadPhantom.h"

#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkNew.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkSlitLightHeadPhantom);

namespace
{
/// An ellipsoid in head coordinates ([-1, 1] on every axis), rotated about z.
struct Ellipsoid
{
  double cx, cy, cz; // centre
  double ax, ay, az; // semi-axes
  double degrees;    // rotation about z
  double value;      // CT-like value painted inside
};

// Painted in order: each one replaces what lies under it. The head sits a
// little behind the centre and fits the default 128 x 128 x 113 volume
// (z spans +-0.88) with its blurred edges; the nose protrudes from the face
// towards -y, so that a light from beside the view casts its shadow on the
// cheek (the default scene's visible shadow).
const Ellipsoid kHead[] = {
  { 0.0, 0.05, 0.0, 0.72, 0.88, 0.84, 0.0, 900.0 },    // skin and soft tissue
  { 0.0, -0.80, -0.12, 0.075, 0.15, 0.22, 0.0, 900.0 }, // nose
  { 0.0, 0.05, 0.0, 0.68, 0.84, 0.80, 0.0, 2400.0 },   // skull
  { 0.0, 0.05, 0.02, 0.63, 0.79, 0.75, 0.0, 1100.0 },  // brain
  { 0.13, 0.0, 0.05, 0.11, 0.31, 0.22, -18.0, 1020.0 },  // right ventricle
  { -0.13, 0.0, 0.05, 0.16, 0.41, 0.28, 18.0, 1020.0 },  // left ventricle
  { 0.0, 0.35, -0.15, 0.21, 0.25, 0.30, 0.0, 1160.0 },   // inner structure
  { 0.0, -0.1, 0.25, 0.046, 0.046, 0.05, 0.0, 1400.0 },  // small dense lesion
  { -0.08, -0.605, 0.0, 0.046, 0.023, 0.05, 0.0, 1300.0 },
  { 0.06, -0.605, -0.1, 0.023, 0.046, 0.05, 0.0, 1300.0 },
  { 0.0, -0.25, -0.55, 0.2, 0.18, 0.12, 0.0, 2000.0 },   // skull base
};
}

vtkSlitLightHeadPhantom::vtkSlitLightHeadPhantom()
{
  this->SetNumberOfInputPorts(0);
}

int vtkSlitLightHeadPhantom::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  for (int a = 0; a < 3; ++a)
  {
    if (this->Dimensions[a] < 1 || !(this->Spacing[a] > 0.0))
    {
      vtkErrorMacro("Dimensions must be at least 1 and spacings positive.");
      return 0;
    }
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  int extent[6] = { 0, this->Dimensions[0] - 1, 0, this->Dimensions[1] - 1, 0,
    this->Dimensions[2] - 1 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), this->Spacing, 3);
  double origin[3] = { 0.0, 0.0, 0.0 };
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_UNSIGNED_SHORT, 1);
  return 1;
}

int vtkSlitLightHeadPhantom::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* out = vtkImageData::GetData(outputVector);
  const int* d = this->Dimensions;
  out->SetDimensions(d[0], d[1], d[2]);
  out->SetSpacing(this->Spacing);
  out->SetOrigin(0.0, 0.0, 0.0);
  vtkNew<vtkUnsignedShortArray> scalars;
  scalars->SetName("density");
  scalars->SetNumberOfTuples(static_cast<vtkIdType>(d[0]) * d[1] * d[2]);
  unsigned short* p = scalars->GetPointer(0);

  // Head coordinates span [-1, 1] over the larger in-plane extent and the
  // same physical scale along z, so anisotropic spacing keeps the shape.
  const double half = 0.5 * std::max((d[0] - 1) * this->Spacing[0], (d[1] - 1) * this->Spacing[1]);
  const double scale = half > 0.0 ? 1.0 / half : 1.0;
  const double centre[3] = { 0.5 * (d[0] - 1) * this->Spacing[0],
    0.5 * (d[1] - 1) * this->Spacing[1], 0.5 * (d[2] - 1) * this->Spacing[2] };
  const double minSpacing = std::min(this->Spacing[0], std::min(this->Spacing[1], this->Spacing[2]));
  // Band-limited boundaries, as a CT scanner's point spread gives: each
  // surface is a step blurred by a Gaussian of one voxel's standard
  // deviation (10 % to 90 % over 2.6 voxels; 0.7 % of it is left at the
  // Nyquist frequency), so that the sampled volume is not terraced by
  // trilinear interpolation (rings in shaded renderings).
  const double sigma = minSpacing * scale;
  const double reach = 4.0 * sigma; // beyond it the edge is 0 or 1 (to 3e-5)
  const double invSqrt2Sigma = 1.0 / (std::sqrt(2.0) * sigma);
  struct Rotation
  {
    double c, s;
  };
  Rotation rotation[sizeof(kHead) / sizeof(kHead[0])];
  for (size_t n = 0; n < sizeof(kHead) / sizeof(kHead[0]); ++n)
  {
    rotation[n] = { std::cos(kHead[n].degrees * 3.14159265358979 / 180.0),
      std::sin(kHead[n].degrees * 3.14159265358979 / 180.0) };
  }

  vtkSMPTools::For(0, d[2], [&](vtkIdType k0, vtkIdType k1) {
    for (vtkIdType k = k0; k < k1; ++k)
    {
      const double z = (k * this->Spacing[2] - centre[2]) * scale;
      for (int j = 0; j < d[1]; ++j)
      {
        const double y = (j * this->Spacing[1] - centre[1]) * scale;
        for (int i = 0; i < d[0]; ++i)
        {
          const double x = (i * this->Spacing[0] - centre[0]) * scale;
          double v = 0.0;
          for (size_t n = 0; n < sizeof(kHead) / sizeof(kHead[0]); ++n)
          {
            const Ellipsoid& e = kHead[n];
            const double c = rotation[n].c, s = rotation[n].s;
            const double px = x - e.cx, py = y - e.cy, pz = z - e.cz;
            const double rx = (c * px + s * py) / e.ax, ry = (-s * px + c * py) / e.ay, rz = pz / e.az;
            const double r = std::sqrt(rx * rx + ry * ry + rz * rz);
            // Signed distance to the surface (inside positive), to first
            // order: (1 - r) / |grad r|.
            const double gx = rx / e.ax, gy = ry / e.ay, gz = rz / e.az;
            const double g = std::sqrt(gx * gx + gy * gy + gz * gz);
            const double dist = g > 0.0 ? (1.0 - r) * r / g : reach;
            if (dist <= -reach)
            {
              continue; // outside: nothing of it here
            }
            const double coverage = dist >= reach ? 1.0 : 0.5 * std::erfc(-dist * invSqrt2Sigma);
            v += (e.value - v) * coverage;
          }
          p[i + static_cast<vtkIdType>(d[0]) * (j + static_cast<vtkIdType>(d[1]) * k)] =
            static_cast<unsigned short>(std::lround(v));
        }
      }
    }
  });
  out->GetPointData()->SetScalars(scalars);
  return 1;
}

void vtkSlitLightHeadPhantom::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimensions: " << this->Dimensions[0] << " " << this->Dimensions[1] << " "
     << this->Dimensions[2] << "\n";
  os << indent << "Spacing: " << this->Spacing[0] << " " << this->Spacing[1] << " "
     << this->Spacing[2] << "\n";
}
