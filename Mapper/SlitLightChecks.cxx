#include "SlitLightChecks.h"

#include "vtkAlgorithm.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkLight.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace slitlight
{
namespace
{
bool Finite(const double* v, int n)
{
  for (int i = 0; i < n; ++i)
  {
    if (!std::isfinite(v[i]))
    {
      return false;
    }
  }
  return true;
}

std::string Triple(const double v[3])
{
  std::ostringstream s;
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}

/// |v| without overflow or underflow (scaled by its largest component).
double Length(const double v[3])
{
  const double big = std::max(std::abs(v[0]), std::max(std::abs(v[1]), std::abs(v[2])));
  if (!(big > 0.0) || !std::isfinite(big))
  {
    return big;
  }
  const double x = v[0] / big, y = v[1] / big, z = v[2] / big;
  return big * std::sqrt(x * x + y * y + z * z);
}

/// The first node of a function (N values a node: position, values,
/// midpoint, sharpness) with a value that is not finite, or -1.
template <int N, class Function>
int BadNode(Function* f)
{
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double node[N];
    f->GetNodeValue(i, node);
    if (!Finite(node, N))
    {
      return i;
    }
  }
  return -1;
}

std::string FunctionProblem(const char* name, int node)
{
  std::ostringstream s;
  s << "The " << name << " has a NaN or infinite value at node " << node
    << ": give every node a finite position and value.";
  return s.str();
}
}

namespace
{
/// Keeps the first error message an object reports while it observes it.
class FirstError : public vtkCommand
{
public:
  static FirstError* New() { return new FirstError; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    if (data && this->Message.empty())
    {
      this->Message = static_cast<const char*>(data);
    }
  }
  std::string Message;
};

/// A VTK error text's message: its last line without "vtkClass (0x...): ".
std::string MessageOf(const std::string& text)
{
  std::string line;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
  {
    if (l.find_first_not_of(" \t\r") != std::string::npos)
    {
      line = l;
    }
  }
  const std::size_t colon = line.find("): ");
  return colon != std::string::npos && line.compare(0, 3, "vtk") == 0 ? line.substr(colon + 3) : line;
}
}

std::string UpdateSource(vtkAlgorithm* source, int port, bool informationOnly)
{
  vtkNew<FirstError> errors;
  const unsigned long tag = source->AddObserver(vtkCommand::ErrorEvent, errors);
  vtkExecutive* executive = source->GetExecutive();
  const bool ok = (informationOnly ? executive->UpdateInformation() : executive->Update(port)) != 0;
  source->RemoveObserver(tag);
  if (ok && errors->Message.empty() && source->GetErrorCode() == 0)
  {
    return "";
  }
  std::string why = errors->Message.empty() ? std::string("it returned failure") : MessageOf(errors->Message);
  why += why.empty() || why.back() != '.' ? "." : "";
  return std::string("The input's pipeline failed: ") + source->GetClassName() + ": " + why +
    " Fix its input (a file name, a file that reads) and render again.";
}

std::string RendererSizeProblem(vtkRenderer* ren, int width, int height)
{
  const double* v = ren->GetViewport();
  const bool viewport = Finite(v, 4) && v[0] < v[2] && v[1] < v[3] && v[0] >= 0.0 && v[1] >= 0.0 &&
    v[2] <= 1.0 && v[3] <= 1.0;
  if (width >= 1 && height >= 1 && viewport)
  {
    return "";
  }
  vtkRenderWindow* win = ren->GetRenderWindow();
  if (!win)
  {
    return "The renderer is in no render window: add it to one (vtkRenderWindow::AddRenderer) and "
           "set the window's size.";
  }
  const int* size = win->GetSize();
  if (!size || size[0] < 1 || size[1] < 1)
  {
    return "The renderer has no size: set the render window's size.";
  }
  std::ostringstream s;
  s << "The renderer's viewport (" << v[0] << ", " << v[1] << ", " << v[2] << ", " << v[3]
    << ") covers no pixel of its " << size[0] << " x " << size[1]
    << " window or leaves it: give xmin < xmax and ymin < ymax within [0, 1] (vtkRenderer::SetViewport).";
  return s.str();
}

std::string IndexToWorldProblem(const double m[16], const int dims[3])
{
  if (!Finite(m, 16))
  {
    return "The volume's index-to-world matrix is not finite (a NaN or infinite spacing, origin, "
           "direction or vtkVolume transform): give finite values.";
  }
  double columns[3][3], shortest = kMaxSpacing;
  for (int a = 0; a < 3; ++a)
  {
    for (int r = 0; r < 3; ++r)
    {
      columns[a][r] = m[4 * r + a];
    }
    const double len = Length(columns[a]);
    if (!(len >= kMinSpacing && len <= kMaxSpacing))
    {
      std::ostringstream s;
      s << "The volume's spacing along axis " << a << " is " << len
        << " world units (its spacing x direction x the vtkVolume's scale), outside the supported "
        << kMinSpacing << " .. " << kMaxSpacing
        << ": give it a positive spacing in that range (scale the data and the camera together).";
      return s.str();
    }
    shortest = std::min(shortest, len);
  }
  // Singular: the axes' volume is tiny against their lengths' product.
  double unit[3][3];
  for (int a = 0; a < 3; ++a)
  {
    const double len = Length(columns[a]);
    for (int r = 0; r < 3; ++r)
    {
      unit[a][r] = columns[a][r] / len;
    }
  }
  if (!(std::abs(vtkMath::Determinant3x3(unit[0], unit[1], unit[2])) > 1e-9))
  {
    return "The volume's axes are degenerate (its direction matrix or the vtkVolume's matrix is "
           "singular): give it three independent axes.";
  }
  double centre[3], across[3];
  for (int r = 0; r < 3; ++r)
  {
    centre[r] = m[4 * r + 3];
    across[r] = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      centre[r] += columns[a][r] * 0.5 * (dims[a] - 1);
      across[r] += std::abs(columns[a][r]) * (dims[a] - 1);
    }
  }
  if (!(Length(across) / shortest <= kMaxVoxelsFromOrigin))
  {
    std::ostringstream s;
    s << "The volume is " << Length(across) / shortest << " of its smallest voxels (" << shortest
      << ") across: beyond " << kMaxVoxelsFromOrigin
      << " its samples lose their positions; resample it to a less extreme aspect ratio.";
    return s.str();
  }
  const double far = Length(centre) / shortest;
  if (!(far <= kMaxVoxelsFromOrigin))
  {
    std::ostringstream s;
    s << "The volume lies " << Length(centre) << " world units from the origin, " << far
      << " of its voxels: beyond " << kMaxVoxelsFromOrigin
      << " its samples lose their positions; move it nearer the origin (its origin or the "
         "vtkVolume's position), and the camera with it.";
    return s.str();
  }
  return "";
}

std::string CameraProblem(vtkCamera* cam, const double centre[3], double diagonal)
{
  double pos[3], focal[3], up[3], dop[3], clip[2];
  cam->GetPosition(pos);
  cam->GetFocalPoint(focal);
  cam->GetViewUp(up);
  cam->GetClippingRange(clip);
  const double scale = cam->GetParallelProjection() ? cam->GetParallelScale() : cam->GetViewAngle();
  if (!Finite(pos, 3) || !Finite(focal, 3) || !Finite(up, 3) || !Finite(clip, 2) || !std::isfinite(scale))
  {
    return "The camera's position " + Triple(pos) + ", focal point " + Triple(focal) + ", view-up " +
      Triple(up) + ", clipping range or " +
      (cam->GetParallelProjection() ? "parallel scale" : "view angle") + " is not finite: give finite values.";
  }
  for (int i = 0; i < 3; ++i)
  {
    dop[i] = focal[i] - pos[i];
  }
  const double distance = Length(dop);
  if (!(distance > 1e-12 * std::max(diagonal, Length(pos))))
  {
    return "The camera's position is its focal point " + Triple(focal) +
      ": move it back along the view direction (vtkCamera::SetPosition).";
  }
  double across[3];
  const double lu = Length(up);
  double u[3] = { up[0] / (lu > 0.0 ? lu : 1.0), up[1] / (lu > 0.0 ? lu : 1.0), up[2] / (lu > 0.0 ? lu : 1.0) };
  double d[3] = { dop[0] / distance, dop[1] / distance, dop[2] / distance };
  vtkMath::Cross(d, u, across);
  if (!(lu > 0.0) || !(Length(across) > 1e-6))
  {
    return "The camera's view-up " + Triple(up) +
      " is zero or parallel to its view direction: give a view-up across it (vtkCamera::SetViewUp, "
      "then OrthogonalizeViewUp).";
  }
  if (cam->GetParallelProjection() && !(scale > 0.0))
  {
    std::ostringstream s;
    s << "The camera's parallel scale " << scale
      << " is not positive: set the view's half-height in world units (vtkCamera::SetParallelScale).";
    return s.str();
  }
  if (!(clip[1] - clip[0] > 1e-9 * std::max(std::abs(clip[0]), std::abs(clip[1]))))
  {
    std::ostringstream s;
    s << "The camera's clipping range (" << clip[0] << ", " << clip[1]
      << ") is empty: give near < far (vtkRenderer::ResetCameraClippingRange).";
    return s.str();
  }
  double fromVolume[3] = { pos[0] - centre[0], pos[1] - centre[1], pos[2] - centre[2] };
  const double away = Length(fromVolume) / std::max(diagonal, 1e-300);
  if (!(away <= kMaxCameraDiagonals))
  {
    std::ostringstream s;
    s << "The camera is " << away << " volume diagonals from the volume: beyond " << kMaxCameraDiagonals
      << " the view rays lose their positions; move it nearer (a parallel view does not change with "
         "its distance).";
    return s.str();
  }
  return "";
}

std::string PropertyProblem(vtkVolumeProperty* p, int c, bool gradientOpacity)
{
  const std::pair<const char*, double> material[] = { { "Ambient", p->GetAmbient(c) },
    { "Diffuse", p->GetDiffuse(c) }, { "Specular", p->GetSpecular(c) },
    { "SpecularPower", p->GetSpecularPower(c) } };
  for (const auto& m : material)
  {
    if (!(m.second >= 0.0 && std::isfinite(m.second)))
    {
      std::ostringstream s;
      s << "The volume property's " << m.first << " " << m.second
        << " is negative or not finite: give a finite value of 0 or more.";
      return s.str();
    }
  }
  const double unit = p->GetScalarOpacityUnitDistance(c);
  if (!(unit > 0.0 && std::isfinite(unit)))
  {
    std::ostringstream s;
    s << "The volume property's ScalarOpacityUnitDistance " << unit
      << " is not positive and finite: give the distance its opacities are per, in world units.";
    return s.str();
  }
  int bad = BadNode<4>(p->GetScalarOpacity(c));
  if (bad >= 0)
  {
    return FunctionProblem("scalar opacity function", bad);
  }
  bad = p->GetColorChannels(c) == 1 ? BadNode<4>(p->GetGrayTransferFunction(c))
                                     : BadNode<6>(p->GetRGBTransferFunction(c));
  if (bad >= 0)
  {
    return FunctionProblem("colour transfer function", bad);
  }
  bad = gradientOpacity ? BadNode<4>(p->GetGradientOpacity(c)) : -1;
  return bad >= 0 ? FunctionProblem("gradient opacity function", bad) : "";
}

std::string SettingProblem(const std::vector<std::pair<const char*, double>>& settings)
{
  for (const auto& s : settings)
  {
    if (!std::isfinite(s.second))
    {
      std::ostringstream out;
      out << s.first << " is " << s.second << ": give a finite value.";
      return out.str();
    }
  }
  return "";
}

std::string ClippingProblem(vtkPlaneCollection* planes)
{
  const int n = planes ? planes->GetNumberOfItems() : 0;
  for (int k = 0; k < n; ++k)
  {
    vtkPlane* plane = planes->GetItem(k);
    double o[3], normal[3];
    plane->GetOrigin(o);
    plane->GetNormal(normal);
    if (!Finite(o, 3) || !Finite(normal, 3))
    {
      std::ostringstream s;
      s << "Clipping plane " << k << " (origin " << Triple(o) << ", normal " << Triple(normal)
        << ") is not finite: give finite values.";
      return s.str();
    }
  }
  return "";
}

std::string LightProblem(vtkLight* l)
{
  double p[3], focal[3], travel[3], colour[3];
  l->GetTransformedPosition(p);
  l->GetTransformedFocalPoint(focal);
  l->GetDiffuseColor(colour);
  if (!Finite(p, 3))
  {
    return "its position " + Triple(p) + " is not finite";
  }
  if (!std::isfinite(l->GetIntensity()) || !Finite(colour, 3))
  {
    return "its intensity or colour is not finite";
  }
  if (l->GetPositional())
  {
    return "";
  }
  for (int i = 0; i < 3; ++i)
  {
    travel[i] = focal[i] - p[i];
  }
  const double len = Length(travel);
  if (!(len > 0.0) || !std::isfinite(len))
  {
    return "its direction (from its position " + Triple(p) + " to its focal point " + Triple(focal) +
      ") is zero or not finite";
  }
  return "";
}
}
