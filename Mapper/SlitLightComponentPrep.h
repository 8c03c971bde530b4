// SlitLightComponentPrep.h: what the mapper keeps for several weighted
// independent components (SlitLightComponents.h): each component's
// normalized densities (and their reslices), tables, and the light tables
// of the voxels' combined opacity, which the slit light crosses.
#ifndef SlitLightComponentPrep_h
#define SlitLightComponentPrep_h

#include "SlitLightKernel.h"
#include "SlitLightPrepared.h"

#include <array>
#include <cmath>
#include <limits>

namespace slitlight
{
struct ComponentPrep
{
  static constexpr int Max = Components::Max;
  Prepared source[Max], resliced[Max];
  Tables tables[Max]; // the frame's, per component
  Tables light;       // opacity per unit distance = density (LightDensity)
  std::array<double, 15> densityKey{}; // the scalars, their time, how many, each one and its window
  std::array<double, 6> lightKey{}; // densityGeneration, the property, its time, the table size, count, scale
  std::array<double, 10> tablesKey{};
  std::array<unsigned long, 2> reslicedKey[Max] = {}; // the volume's reslice and the component's densities
  unsigned long densityGeneration = 0;
  unsigned long lightGeneration = 0; // the source's generation when LightDensity wrote it
};

/// Whether density 0 (a reslice's padding) is empty for each of n components.
inline bool EmptyAtZero(const ComponentPrep& cp, int n)
{
  for (int c = 0; c < n; ++c)
  {
    if (!cp.tables[c].empty[cp.tables[c].Index(0.0f)])
    {
      return false;
    }
  }
  return true;
}

/// The voxels [b, e) of the combined opacity per distance `unit` of n
/// components (densities d[c] through tables tab[c]): the extinctions
/// combined as FP combines opacities, sum(s_c^2) / sum(s_c).
inline void LightDensity(const float* const* d, const Tables* tab, int n, double unit, vtkIdType b,
  vtkIdType e, float* out)
{
  for (vtkIdType v = b; v < e; ++v)
  {
    double s1 = 0.0, s2 = 0.0;
    bool opaque = false;
    for (int c = 0; c < n; ++c)
    {
      const double sigma = tab[c].extinction[tab[c].Index(d[c][v])];
      opaque = opaque || std::isinf(sigma);
      s1 += sigma;
      s2 += sigma * sigma;
    }
    out[v] = opaque ? 1.0f : (s1 > 0.0 ? static_cast<float>(-std::expm1(-s2 / s1 * unit)) : 0.0f);
  }
}

/// Tables whose opacity per distance `unit` is the density itself: the
/// light's, over LightDensity's volume (only extinction and empty are read).
inline void LightTables(int size, double unit, Tables& tab)
{
  const int n = std::max(size, 2);
  tab = Tables();
  tab.size = n;
  tab.unitDistance = unit;
  tab.extinction.resize(n);
  tab.empty.assign(n, 0);
  for (auto* v : { &tab.viewAlpha, &tab.opacity, &tab.scatteringPerUnit })
  {
    v->assign(n, 0.0f);
  }
  for (auto* v : { &tab.scattering, &tab.reflectance, &tab.color })
  {
    v->assign(3 * n, 0.0f);
  }
  tab.litWeight.assign(n, 1.0f);
  for (int i = 0; i < n; ++i)
  {
    const double a = i / (n - 1.0);
    tab.extinction[i] =
      a < 1.0 ? static_cast<float>(-std::log1p(-a) / unit) : std::numeric_limits<float>::infinity();
  }
  tab.empty[0] = 1;
}
}

#endif
