#include "SlitLightGeometry.h"

#include "vtkCamera.h"
#include "vtkLight.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace slitlight
{
namespace
{
glm::dvec3 Unproject(vtkMatrix4x4* ndcToWorld, double x, double y, double z)
{
  double in[4] = { x, y, z, 1.0 }, out[4];
  ndcToWorld->MultiplyPoint(in, out);
  return glm::dvec3(out[0], out[1], out[2]) / out[3];
}

glm::dvec3 Linear(const double m[16], const glm::dvec3& v)
{
  return glm::dvec3(m[0] * v.x + m[1] * v.y + m[2] * v.z, m[4] * v.x + m[5] * v.y + m[6] * v.z,
    m[8] * v.x + m[9] * v.y + m[10] * v.z);
}

glm::dvec3 Affine(const double m[16], const glm::dvec3& p)
{
  return Linear(m, p) + glm::dvec3(m[3], m[7], m[11]);
}

bool Small(double component, const glm::dvec3& v)
{
  return std::abs(component) <= 1e-7 * glm::length(v);
}

/// The smallest voxel spacing of an index -> world map (1 when degenerate):
/// gradients are taken per this length, so that their size (tested against
/// a fixed threshold for "no surface") does not depend on the units.
double SmallestSpacing(const double m[16])
{
  double s = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    const double len = glm::length(glm::dvec3(m[a], m[4 + a], m[8 + a]));
    s = len > 0.0 && (s == 0.0 || len < s) ? len : s;
  }
  return s > 0.0 ? s : 1.0;
}
}

ImageFrame CameraFrame(vtkCamera* cam, int width, int height)
{
  ImageFrame f;
  f.width = width;
  f.height = height;
  const double aspect = static_cast<double>(width) / height;
  vtkNew<vtkMatrix4x4> ndcToWorld;
  ndcToWorld->DeepCopy(cam->GetCompositeProjectionTransformMatrix(aspect, -1.0, 1.0));
  ndcToWorld->Invert();
  const double x0 = 1.0 / width - 1.0, y0 = 1.0 / height - 1.0;
  f.corner = Unproject(ndcToWorld, x0, y0, -1.0);
  const glm::dvec3 r = Unproject(ndcToWorld, x0 + 2.0 / width, y0, -1.0) - f.corner;
  const glm::dvec3 u = Unproject(ndcToWorld, x0, y0 + 2.0 / height, -1.0) - f.corner;
  const glm::dvec3 d = Unproject(ndcToWorld, x0, y0, 1.0) - f.corner;
  f.du = glm::length(r);
  f.dv = glm::length(u);
  f.right = r / f.du;
  f.up = u / f.dv;
  f.dop = glm::normalize(d);
  f.depthLength = glm::length(d);
  return f;
}

ImageFrame GridFrame(const ImageFrame& pixels, const ImageGrid& g)
{
  ImageFrame f = pixels;
  f.width = g.width;
  f.height = g.height;
  f.corner = pixels.corner + g.x0 * pixels.du * pixels.right + g.y0 * pixels.dv * pixels.up;
  f.du = g.sx * pixels.du;
  f.dv = g.sy * pixels.dv;
  return f;
}

ImageGrid UniformGrid(int width, int height, double imageStep)
{
  ImageGrid g;
  g.width = std::max(1, static_cast<int>(std::ceil(width / imageStep - 1e-9)));
  g.height = std::max(1, static_cast<int>(std::ceil(height / imageStep - 1e-9)));
  g.sx = static_cast<double>(width) / g.width;
  g.sy = static_cast<double>(height) / g.height;
  g.x0 = 0.5 * g.sx - 0.5;
  g.y0 = 0.5 * g.sy - 0.5;
  if (g.width == width && g.height == height)
  {
    g.sx = g.sy = 1.0;
    g.x0 = g.y0 = 0.0;
  }
  return g;
}

ImageGrid SliceGrid(const View& pv, int slices, double columnPixels, double imageStep)
{
  const int w = pv.width, h = pv.height;
  ImageGrid g;
  // Columns: symmetric about the centre, one beyond the image on each side.
  g.sx = std::max(columnPixels, imageStep);
  g.width = static_cast<int>(std::ceil((w + 1) / g.sx)) + 1;
  g.x0 = 0.5 * (w - 1) - 0.5 * (g.width - 1) * g.sx;
  // Rows: pixel row j lies at slice height z = oz + j rz.
  const double oz = pv.origin.z, rz = pv.rowStep.z;
  const double perSlice = rz != 0.0 ? 1.0 / std::abs(rz) : 0.0; // pixels between slices
  if (!(perSlice > 0.0) || !std::isfinite(perSlice) || slices < 1)
  {
    return UniformGrid(w, h, imageStep);
  }
  const int m = std::max(1, static_cast<int>(std::ceil(imageStep / perSlice - 1e-9)));
  g.sy = m * perSlice;
  // The slices k = 0, m, 2m, ... whose rows lie within a grid row of the image.
  double yLo = VTK_DOUBLE_MAX;
  int count = 0;
  for (int k = 0; k < slices; k += m)
  {
    const double y = (k - oz) / rz;
    if (y >= -0.5 - g.sy && y <= h - 0.5 + g.sy)
    {
      yLo = std::min(yLo, y);
      ++count;
    }
  }
  if (count == 0)
  {
    return UniformGrid(w, h, imageStep);
  }
  g.height = count;
  g.y0 = yLo;
  g.boundedRows = true;
  return g;
}

bool PlaneView(const ImageFrame& f, const double indexToWorld[16], const int dims[3],
  double sampleDistance, View& view)
{
  vtkNew<vtkMatrix4x4> w2i;
  w2i->DeepCopy(indexToWorld);
  w2i->Invert();
  const double* m = &w2i->Element[0][0];

  view.width = f.width;
  view.height = f.height;
  view.origin = Affine(m, f.corner);
  view.colStep = Linear(m, f.right * f.du);
  view.rowStep = Linear(m, f.up * f.dv);
  view.depthStep = Linear(m, f.dop);
  view.du = f.du;
  view.dt = sampleDistance;
  view.depthLength = f.depthLength;

  // Depth range of the volume's corners along the direction of projection.
  double tMin = VTK_DOUBLE_MAX, tMax = -VTK_DOUBLE_MAX;
  for (int c = 0; c < 8; ++c)
  {
    const glm::dvec3 idx((c & 1) ? dims[0] - 1 : 0, (c & 2) ? dims[1] - 1 : 0, (c & 4) ? dims[2] - 1 : 0);
    const double t = glm::dot(Affine(indexToWorld, idx) - f.corner, f.dop);
    tMin = std::min(tMin, t);
    tMax = std::max(tMax, t);
  }
  view.tMin = tMin;
  view.tMax = tMax;

  // Index gradient -> world gradient is the transpose of world -> index;
  // then onto (right, dop, up).
  const glm::dvec3 gx = Linear(m, glm::dvec3(1, 0, 0)), gy = Linear(m, glm::dvec3(0, 1, 0)),
                   gz = Linear(m, glm::dvec3(0, 0, 1));
  // Row r of (world -> index) is the index-gradient weights of world axis r.
  glm::dmat3 toWorld; // columns: world gradient of a unit index gradient along x, y, z
  toWorld[0] = glm::dvec3(gx.x, gy.x, gz.x);
  toWorld[1] = glm::dvec3(gx.y, gy.y, gz.y);
  toWorld[2] = glm::dvec3(gx.z, gy.z, gz.z);
  glm::dmat3 basisT; // rows: right, dop, up
  basisT[0] = glm::dvec3(f.right.x, f.dop.x, f.up.x);
  basisT[1] = glm::dvec3(f.right.y, f.dop.y, f.up.y);
  basisT[2] = glm::dvec3(f.right.z, f.dop.z, f.up.z);
  view.gradientToView = basisT * toWorld * SmallestSpacing(indexToWorld);

  const bool planar = Small(view.colStep.z, view.colStep) && Small(view.depthStep.z, view.depthStep) &&
    Small(view.rowStep.x, view.rowStep) && Small(view.rowStep.y, view.rowStep);
  if (planar)
  {
    view.colStep.z = view.depthStep.z = 0.0;
    view.rowStep.x = view.rowStep.y = 0.0;
  }
  return planar;
}

glm::vec3 LightColor(const double rgb[3], double intensity)
{
  // Within [0, the largest float] (NaN: 0), so that the kernel never
  // multiplies an infinite light by a zero weight.
  glm::vec3 out;
  for (int c = 0; c < 3; ++c)
  {
    const double v = rgb[c] * intensity;
    out[c] = v > 0.0 ? static_cast<float>(std::min(v, static_cast<double>(FLT_MAX))) : 0.0f;
  }
  return out;
}

namespace
{
/// The unit vector from a light's focal point to its position (world), or 0.
glm::dvec3 ToLight(vtkLight* vtkL)
{
  double pos[3], focal[3];
  vtkL->GetTransformedPosition(pos);
  vtkL->GetTransformedFocalPoint(focal);
  glm::dvec3 to(pos[0] - focal[0], pos[1] - focal[1], pos[2] - focal[2]);
  to /= std::max(std::abs(to.x), std::max(std::abs(to.y), std::abs(to.z))); // (a tiny or huge one: no under/overflow)
  const double len = glm::length(to);
  return len > 0.0 && std::isfinite(len) ? to / len : glm::dvec3(0.0);
}

/// A world vector in the frame's (u, t, up) coordinates.
glm::vec3 InFrame(const ImageFrame& f, const glm::dvec3& w)
{
  return glm::vec3(glm::dot(w, f.right), glm::dot(w, f.dop), glm::dot(w, f.up));
}
}

void FillLightOf(const ImageFrame& f, vtkLight* vtkL, FillLights& fill)
{
  const int k = fill.count++;
  double rgb[3];
  vtkL->GetDiffuseColor(rgb);
  fill.diffuse[k] = LightColor(rgb, vtkL->GetIntensity());
  vtkL->GetSpecularColor(rgb);
  fill.specular[k] = LightColor(rgb, vtkL->GetIntensity());
  fill.toLightW[k] = ToLight(vtkL);
  fill.toLight[k] = InFrame(f, fill.toLightW[k]);
  fill.half[k] = detail::HalfVector(fill.toLight[k], glm::vec3(0.0f, -1.0f, 0.0f));
}

Light PlaneLight(const ImageFrame& f, vtkLight* vtkL, bool& offPlane)
{
  Light l;
  offPlane = false;
  double pos[3], focal[3], rgb[3];
  vtkL->GetTransformedPosition(pos);
  vtkL->GetTransformedFocalPoint(focal);
  vtkL->GetDiffuseColor(rgb);
  l.color = LightColor(rgb, vtkL->GetIntensity());
  vtkL->GetSpecularColor(rgb);
  l.specular = LightColor(rgb, vtkL->GetIntensity());
  const glm::dvec3 p(pos[0], pos[1], pos[2]);
  if (vtkL->GetPositional())
  {
    l.positional = true;
    l.position = glm::dvec2(glm::dot(p - f.corner, f.right), glm::dot(p - f.corner, f.dop));
    return l;
  }
  // Shading takes the light's own direction; its rays (shadows), the
  // direction projected onto the slice planes.
  const glm::dvec3 to = ToLight(vtkL);
  l.toLight = glm::length(to) > 0.0 ? InFrame(f, to) : glm::vec3(0.0f, -1.0f, 0.0f);
  glm::dvec3 travel = glm::dvec3(focal[0], focal[1], focal[2]) - p;
  travel /= std::max(std::abs(travel.x), std::max(std::abs(travel.y), std::abs(travel.z)));
  glm::dvec2 inPlane(glm::dot(travel, f.right), glm::dot(travel, f.dop));
  const double len = glm::length(inPlane), full = glm::length(travel);
  if (!(len > 0.0))
  {
    offPlane = true;
    l.direction = glm::dvec2(0.0, 1.0); // straight down the slit: treated as a headlight
    return l;
  }
  offPlane = len < full * std::cos(vtkMath::RadiansFromDegrees(1.0));
  l.direction = inPlane / len;
  return l;
}

Light Headlight()
{
  Light l;
  l.positional = false;
  l.direction = glm::dvec2(0.0, 1.0);
  l.color = glm::vec3(1.0f);
  return l;
}

/// The kernel's perspective camera: VTK's camera frame, the view angle, the
/// volume's index <-> world maps and corners, and the slit light in world
/// coordinates (none: a headlight along the view).
void SetUpPerspective(vtkCamera* cam, double aspect, const double indexToWorld[16],
  const int dims[3], vtkLight* light, slitlight::View::Perspective& P)
{
  vtkMatrix4x4* vt = cam->GetViewTransformMatrix(); // rows: right, up, -dop
  for (int a = 0; a < 3; ++a)
  {
    P.rightW[a] = vt->GetElement(0, a);
    P.upW[a] = vt->GetElement(1, a);
    P.dopW[a] = -vt->GetElement(2, a);
  }
  const double* eye = cam->GetPosition();
  P.eyeW = glm::dvec3(eye[0], eye[1], eye[2]);
  const double half = std::tan(vtkMath::RadiansFromDegrees(cam->GetViewAngle()) / 2.0);
  P.tanH = cam->GetUseHorizontalViewAngle() ? half / aspect : half;
  P.tanW = P.tanH * aspect;
  cam->GetWindowCenter(P.centre);
  vtkNew<vtkMatrix4x4> w2i;
  w2i->DeepCopy(indexToWorld);
  w2i->Invert();
  const double spacing = SmallestSpacing(indexToWorld);
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      P.worldToIndex[c][r] = w2i->GetElement(r, c);
      P.gradientToWorld[r][c] = w2i->GetElement(r, c) * spacing; // the transpose, per voxel
    }
    P.worldToIndexOffset[r] = w2i->GetElement(r, 3);
  }
  for (int c = 0; c < 8; ++c)
  {
    const double idx[3] = { (c & 1) ? dims[0] - 1.0 : 0.0, (c & 2) ? dims[1] - 1.0 : 0.0,
      (c & 4) ? dims[2] - 1.0 : 0.0 };
    for (int r = 0; r < 3; ++r)
    {
      P.corners[c][r] = indexToWorld[4 * r + 3] + indexToWorld[4 * r] * idx[0] +
        indexToWorld[4 * r + 1] * idx[1] + indexToWorld[4 * r + 2] * idx[2];
    }
  }
  P.positional = light && light->GetPositional();
  P.fromEye = !light || light->LightTypeIsHeadlight();
  if (!light)
  {
    P.travel = P.dopW;
    return;
  }
  double pos[3], focal[3];
  light->GetTransformedPosition(pos);
  light->GetTransformedFocalPoint(focal);
  P.point = glm::dvec3(pos[0], pos[1], pos[2]);
  P.travel = glm::dvec3(focal[0], focal[1], focal[2]) - P.point;
}
}
