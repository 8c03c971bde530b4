// SlitLightRegion.h: the part of the volume that is rendered, as VTK's
// cropping (27 regions) and clipping planes define it. A voxel outside it
// is absent: it neither shows nor absorbs light, so it casts no shadow.
#ifndef SlitLightRegion_h
#define SlitLightRegion_h

#include <glm/glm.hpp>

namespace slitlight
{

struct Region
{
  bool active = false; // false: the whole volume
  // Rendered index -> source index (the input's), identity unless resliced.
  glm::dmat3 toSource{ 1.0 };
  glm::dvec3 toSourceOffset{ 0.0 };
  // Cropping: two planes per axis of the data's physical coordinates, and
  // the 27 region flags (bit x + 3 y + 9 z, each 0 below the first plane,
  // 1 between, 2 above).
  bool cropping = false;
  glm::dmat3 toPhysical{ 1.0 }; // source index -> physical
  glm::dvec3 toPhysicalOffset{ 0.0 };
  double planes[6] = { 0, 0, 0, 0, 0, 0 };
  int flags = 0;
  // Clipping planes in source index space: visible where dot(n, q) + d >= 0.
  int clipCount = 0;
  glm::dvec4 clip[6];
  // A resliced volume's padding (outside the source's index box [lo, hi])
  // is absent too: it holds the density 0, which the transfer functions
  // may well show (a constant volume, or opacity at the window's minimum).
  bool box = false;
  glm::dvec3 boxLo{ 0.0 }, boxHi{ 0.0 };

  bool Visible(double x, double y, double z) const
  {
    const glm::dvec3 q = toSource * glm::dvec3(x, y, z) + toSourceOffset;
    if (box && !(glm::all(glm::greaterThanEqual(q, boxLo)) && glm::all(glm::lessThanEqual(q, boxHi))))
    {
      return false;
    }
    if (cropping)
    {
      const glm::dvec3 p = toPhysical * q + toPhysicalOffset;
      int region = 0, scale = 1;
      for (int a = 0; a < 3; ++a, scale *= 3)
      {
        region += scale * (p[a] < planes[2 * a] ? 0 : p[a] <= planes[2 * a + 1] ? 1 : 2);
      }
      if (!((flags >> region) & 1))
      {
        return false;
      }
    }
    for (int c = 0; c < clipCount; ++c)
    {
      if (glm::dot(glm::dvec3(clip[c]), q) + clip[c].w < 0.0)
      {
        return false;
      }
    }
    return true;
  }
};

} // namespace slitlight

#endif
