#include "SlitLightTables.h"

#include "vtkColorTransferFunction.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slitlight
{
void BuildTables(vtkVolumeProperty* property, int component, double weight,
  vtkPiecewiseFunction* scattering, double lo, double hi, int tableSize, double step, bool shadows,
  bool shade, bool white, double unitScale, Tables& tab)
{
  const int n = std::max(tableSize, 2);
  tab.size = n;
  tab.viewAlpha.assign(n, 0.0f);
  tab.extinction.assign(n, 0.0f);
  tab.scattering.assign(3 * n, 0.0f);
  tab.reflectance.assign(3 * n, 0.0f);
  tab.empty.assign(n, 0);
  tab.opacity.assign(n, 0.0f);
  tab.color.assign(3 * n, 0.0f);
  tab.scatteringPerUnit.assign(n, 0.0f);
  tab.litWeight.assign(n, 1.0f);
  tab.explicitScattering = scattering != nullptr;

  vtkPiecewiseFunction* opacity = property->GetScalarOpacity(component);
  const bool grey = property->GetColorChannels(component) == 1;
  vtkPiecewiseFunction* greyTF = grey ? property->GetGrayTransferFunction(component) : nullptr;
  vtkColorTransferFunction* rgbTF = grey ? nullptr : property->GetRGBTransferFunction(component);
  double unit = property->GetScalarOpacityUnitDistance(component);
  if (!(unit > 0.0))
  {
    unit = 1.0;
  }
  unit *= unitScale > 0.0 && std::isfinite(unitScale) ? unitScale : 1.0;
  const double exponent = step / unit;
  tab.unitDistance = unit;

  for (int i = 0; i < n; ++i)
  {
    const double s = lo + (hi - lo) * i / (n - 1.0);
    double a = opacity->GetValue(s) * weight;
    a = std::isfinite(a) ? std::min(std::max(a, 0.0), 1.0) : 0.0;
    // VTK's opacity correction: the opacity of a step of length `step`.
    const double aView = 1.0 - std::pow(1.0 - a, exponent);
    tab.viewAlpha[i] = static_cast<float>(aView);
    tab.opacity[i] = static_cast<float>(a);
    tab.extinction[i] = a < 1.0 ? static_cast<float>(-std::log1p(-a) / unit)
                                : std::numeric_limits<float>::infinity();
    double rgb[3] = { 1.0, 1.0, 1.0 }; // white: each sample's own colour tints the tables
    if (!white && grey)
    {
      rgb[0] = rgb[1] = rgb[2] = greyTF->GetValue(s);
    }
    else if (!white)
    {
      rgbTF->GetColor(s, rgb);
    }
    const double fsValue = scattering ? scattering->GetValue(s) : 0.0;
    const double fs = std::isfinite(fsValue) ? std::min(std::max(fsValue, 0.0), 1.0) : 0.0;
    tab.scatteringPerUnit[i] = static_cast<float>(fs);
    // An explicit f_s over one step, seen through the step's own absorption.
    const double fsStep = detail::ExplicitScattering(fs, tab.extinction[i], step, unit);
    if (shadows)
    {
      tab.litWeight[i] = static_cast<float>(detail::SelfShadowing(aView));
    }
    for (int c = 0; c < 3; ++c)
    {
      const double colour = std::isfinite(rgb[c]) ? std::min(std::max(rgb[c], 0.0), 1.0) : 0.0;
      tab.reflectance[3 * i + c] = static_cast<float>(aView * colour);
      tab.color[3 * i + c] = static_cast<float>(colour);
      tab.scattering[3 * i + c] =
        static_cast<float>(scattering ? fsStep : (shade ? 0.0 : aView * colour));
    }
    const float* sc = &tab.scattering[3 * i];
    tab.empty[i] = tab.viewAlpha[i] == 0.0f && tab.extinction[i] == 0.0f && sc[0] == 0.0f &&
      sc[1] == 0.0f && sc[2] == 0.0f;
    tab.unshadedScattering = !scattering && !shade;
  }
}
}
