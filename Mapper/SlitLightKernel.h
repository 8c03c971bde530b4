// SlitLightKernel.h: the slit-light illumination model and traversal of
// Li, Xie and Attikiouzel (ICIP 1994), sections 3.2 and 3.3.
//
// No VTK rendering and no OpenGL here: the mapper hands over a normalized
// density volume, look-up tables and the geometry of the slice planes, and
// the kernel fills one image row per slice plane.
//
// Plane coordinates: in every slice plane, u runs along the image columns and
// t along the direction of projection (away from the viewer), both in world
// units; column i sits at u = i * du. The slit light crosses every plane at
// the same point (uL, tL), or is a direction of travel for a light at infinity.
#ifndef SlitLightKernel_h
#define SlitLightKernel_h

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace slitlight
{

/// The preprocessed volume (section 3.1): densities linearly mapped to [0, 1].
struct Volume
{
  const float* density = nullptr;  // x fastest, then y, then z
  const float* gradient = nullptr; // 3 per voxel, d(density)/d(index); null when unshaded
  int dims[3] = { 0, 0, 0 };
};

/// Look-up tables over the normalized density (section 3.3: "the use of
/// look-up tables will speed up the computation").
struct Tables
{
  int size = 0;
  std::vector<float> viewAlpha;   // f_a for one view step (opacity-corrected)
  std::vector<float> extinction;  // -ln(1 - f_a) per world unit, for light paths of any length
  std::vector<float> scattering;  // rgb: f_s for one view step
  std::vector<float> reflectance; // rgb: f_a * colour, the weight of the Phong terms

  int Index(float d) const { return static_cast<int>(d * (this->size - 1) + 0.5f); }
};

/// The light of the slit, as seen in one slice plane.
struct Light
{
  bool positional = false;
  glm::dvec2 position{ 0.0 };           // (u, t) of the slit, positional light
  glm::dvec2 direction{ 0.0, 1.0 };     // unit direction of travel, directional light
  glm::vec3 color{ 1.0f };              // intensity * colour of the slit light
  glm::vec3 ambient{ 0.0f };            // Ambient * light colour: unshadowed (paper: 0)
};

/// Phong reflection (equations 4-7), with the property's coefficients.
struct Reflection
{
  float diffuse = 0.0f;
  float specular = 0.0f;
  float power = 1.0f;
};

/// Where the slice planes and the image columns lie in the volume.
struct View
{
  int width = 0, height = 0;
  glm::dvec3 origin{ 0.0 };    // index coordinates of column 0, row 0, t = 0
  glm::dvec3 colStep{ 0.0 };   // index step per column (no z component)
  glm::dvec3 rowStep{ 0.0 };   // index step per row
  glm::dvec3 depthStep{ 0.0 }; // index step per world unit of t (no z component)
  double du = 1.0;             // world width of a column
  double tMin = 0.0, tMax = 0.0, dt = 1.0;
  glm::dmat3 gradientToView{ 1.0 }; // index gradient -> (u, t, up) world gradient
};

struct Options
{
  bool shadows = true;        // absorption of the incident light (ABSORP_PATH1)
  bool shade = false;         // Phong reflection
  float termination = 0.0f;   // a column stops when its transmittance falls below this
};

/// Scratch memory of one thread, reused from row to row.
struct Scratch
{
  std::vector<float> lightT, transmitted; // ABSORP_PATH1 at this and the next depth
  std::vector<float> viewT;               // ABSORP_PATH2: transmittance to the viewer
  std::vector<float> color;               // rgb accumulated per column
  std::vector<float> density;             // general case: the plane's samples (-1: outside)
  std::vector<float> field;               // general case: light reaching each sample
  std::vector<int> colFirst, colLast;     // depth samples inside the volume, per column
};

namespace detail
{
inline float Lerp(float a, float b, float f)
{
  return a + (b - a) * f;
}

/// One slice plane, interpolated between the two nearest slices.
struct Plane
{
  const Volume* vol = nullptr;
  int k0 = 0, k1 = 0;
  float f = 0.0f;

  /// Density at in-plane index (x, y), or -1 outside the volume.
  float Density(double x, double y) const
  {
    const int nx = vol->dims[0], ny = vol->dims[1];
    if (!(x >= 0.0 && y >= 0.0 && x <= nx - 1 && y <= ny - 1))
    {
      return -1.0f;
    }
    int i = std::min(static_cast<int>(x), std::max(nx - 2, 0));
    int j = std::min(static_cast<int>(y), std::max(ny - 2, 0));
    const float fx = static_cast<float>(x - i), fy = static_cast<float>(y - j);
    const int di = nx > 1 ? 1 : 0, dj = ny > 1 ? nx : 0;
    auto bilinear = [&](int k) {
      const float* p = vol->density + (static_cast<size_t>(k) * ny + j) * nx + i;
      return Lerp(Lerp(p[0], p[di], fx), Lerp(p[dj], p[dj + di], fx), fy);
    };
    return Lerp(bilinear(k0), bilinear(k1), f);
  }

  /// Trilinear gradient in index units (central differences were precomputed).
  glm::vec3 Gradient(double x, double y) const
  {
    const int nx = vol->dims[0], ny = vol->dims[1];
    int i = std::min(static_cast<int>(x), std::max(nx - 2, 0));
    int j = std::min(static_cast<int>(y), std::max(ny - 2, 0));
    const float fx = static_cast<float>(x - i), fy = static_cast<float>(y - j);
    const int di = nx > 1 ? 3 : 0, dj = ny > 1 ? 3 * nx : 0;
    auto bilinear = [&](int k) {
      const float* p = vol->gradient + 3 * ((static_cast<size_t>(k) * ny + j) * nx + i);
      glm::vec3 a(p[0], p[1], p[2]), b(p[di], p[di + 1], p[di + 2]);
      glm::vec3 c(p[dj], p[dj + 1], p[dj + 2]), d(p[dj + di], p[dj + di + 1], p[dj + di + 2]);
      return glm::mix(glm::mix(a, b, fx), glm::mix(c, d, fx), fy);
    };
    return glm::mix(bilinear(k0), bilinear(k1), f);
  }
};

/// Light returned towards the viewer by one sample: isotropic scattering
/// (equation 3) plus Phong reflection (equations 4-6), times the incident light.
template <bool Shade>
inline glm::vec3 Emission(const Tables& tab, int idx, float incident, const Light& light,
  const Reflection& refl, const Plane& plane, const View& view, double x, double y, double u,
  double t)
{
  const float* s = &tab.scattering[3 * idx];
  const float* r = &tab.reflectance[3 * idx];
  glm::vec3 e = incident * light.color * glm::vec3(s[0], s[1], s[2]) +
    light.ambient * glm::vec3(r[0], r[1], r[2]);
  if (Shade)
  {
    glm::vec3 n = glm::vec3(view.gradientToView * glm::dvec3(plane.Gradient(x, y)));
    const float len = glm::length(n);
    if (!(len > 1e-12f) || incident <= 0.0f)
    {
      return e; // no surface, or no light: no reflection (and no NaN)
    }
    n /= len;
    if (n.y > 0.0f)
    {
      n = -n; // two-sided: the normal faces the viewer, who looks along +t
    }
    glm::vec3 l;
    if (light.positional)
    {
      glm::vec2 toLight(
        static_cast<float>(light.position.x - u), static_cast<float>(light.position.y - t));
      const float d = glm::length(toLight);
      l = d > 0.0f ? glm::vec3(toLight / d, 0.0f) : glm::vec3(0.0f, -1.0f, 0.0f);
    }
    else
    {
      l = glm::vec3(-static_cast<float>(light.direction.x), -static_cast<float>(light.direction.y), 0.0f);
    }
    const float ndotl = std::max(glm::dot(n, l), 0.0f);
    glm::vec3 phong = refl.diffuse * ndotl * glm::vec3(r[0], r[1], r[2]);
    if (refl.specular > 0.0f)
    {
      const glm::vec3 reflected = 2.0f * glm::dot(n, l) * n - l;
      const float rdotv = std::max(-reflected.y, 0.0f); // V = (0, -1, 0)
      phong += refl.specular * tab.viewAlpha[idx] * std::pow(rdotv, refl.power) * glm::vec3(1.0f);
    }
    e += incident * light.color * phong;
  }
  return e;
}

/// sqrt(1 + (a / b)^2), the path length per unit step along b; 1 where b = 0.
inline double Hypot1(double a, double b)
{
  return b != 0.0 ? std::sqrt(1.0 + (a / b) * (a / b)) : 1.0;
}

/// Transmittance of the light over a path of length ds through density idx.
inline float LightTransmittance(const Tables& tab, int idx, double ds)
{
  const float sigma = tab.extinction[idx];
  return sigma > 0.0f ? static_cast<float>(std::exp(-static_cast<double>(sigma) * ds)) : 1.0f;
}

/// Linear interpolation in a line of values at fractional position c; samples
/// outside [lo, hi] lie outside the volume, where the light is unattenuated.
inline float SampleLine(const float* line, int stride, int lo, int hi, double c)
{
  if (c < lo - 1 || c > hi + 1)
  {
    return 1.0f;
  }
  const int a = static_cast<int>(std::floor(c));
  const float f = static_cast<float>(c - a);
  const float va = (a >= lo && a <= hi) ? line[static_cast<size_t>(a) * stride] : 1.0f;
  const float vb = (a + 1 >= lo && a + 1 <= hi) ? line[static_cast<size_t>(a + 1) * stride] : 1.0f;
  return Lerp(va, vb, f);
}
} // namespace detail

/**
 * Renders the image rows [rowBegin, rowEnd). Each row is one slice plane;
 * rgba gets 4 floats per pixel, row 0 at the bottom.
 */
class Renderer
{
public:
  const Volume* vol = nullptr;
  const Tables* tab = nullptr;
  Light light;
  Reflection refl;
  View view;
  Options opt;

  void RenderRows(int rowBegin, int rowEnd, float* rgba, Scratch& s) const
  {
    for (int j = rowBegin; j < rowEnd; ++j)
    {
      this->RenderRow(j, rgba + 4 * static_cast<size_t>(j) * view.width, s);
    }
  }

  /// True when every sample of the grid is lit from the viewer's side within
  /// 45 degrees of the view direction: then one front-to-back pass with the
  /// paper's two arrays is exact to the sampling. Otherwise the plane's light
  /// field is swept outwards from the slit first.
  bool SinglePass(int iLo, int iHi) const
  {
    if (!opt.shadows)
    {
      return true;
    }
    if (!light.positional)
    {
      return light.direction.y >= std::abs(light.direction.x);
    }
    const double ahead = view.tMin - light.position.y;
    const double side = std::max(
      std::abs(iLo * view.du - light.position.x), std::abs(iHi * view.du - light.position.x));
    return ahead > 0.0 && ahead >= side;
  }

private:
  int DepthCount() const
  {
    return std::max(1, static_cast<int>(std::ceil((view.tMax - view.tMin) / view.dt)) + 1);
  }

  /// Builds the plane through row j; false when the row misses the volume.
  bool SetUpPlane(int j, detail::Plane& plane) const
  {
    const int nz = vol->dims[2];
    const double z = view.origin.z + j * view.rowStep.z;
    const double tol = nz > 1 ? 1e-9 : 0.5; // a lone slice is seen half a voxel deep
    if (!(z >= -tol && z <= nz - 1 + tol))
    {
      return false;
    }
    plane.vol = vol;
    const double zc = std::min(std::max(z, 0.0), static_cast<double>(nz - 1));
    plane.k0 = std::min(static_cast<int>(zc), std::max(nz - 2, 0));
    plane.k1 = std::min(plane.k0 + 1, nz - 1);
    plane.f = static_cast<float>(zc - plane.k0);
    return true;
  }

  /// Depth samples [first, last] of column i that lie inside the plane's
  /// rectangle (a slab test), or first > last.
  void ColumnRange(const glm::dvec3& base, int i, int nT, int& first, int& last) const
  {
    const glm::dvec3 p = base + static_cast<double>(i) * view.colStep;
    double lo = view.tMin, hi = view.tMax;
    for (int a = 0; a < 2; ++a)
    {
      const double maxIdx = vol->dims[a] - 1;
      const double dir = view.depthStep[a];
      if (std::abs(dir) < 1e-300)
      {
        if (p[a] < -1e-9 || p[a] > maxIdx + 1e-9)
        {
          lo = 1.0;
          hi = 0.0;
        }
        continue;
      }
      double t0 = (0.0 - p[a]) / dir, t1 = (maxIdx - p[a]) / dir;
      if (t0 > t1)
      {
        std::swap(t0, t1);
      }
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    }
    if (lo > hi)
    {
      first = 1;
      last = 0;
      return;
    }
    first = std::max(0, static_cast<int>(std::ceil((lo - view.tMin) / view.dt - 1e-9)));
    last = std::min(nT - 1, static_cast<int>(std::floor((hi - view.tMin) / view.dt + 1e-9)));
  }

  void RenderRow(int j, float* out, Scratch& s) const
  {
    const int w = view.width;
    std::fill(out, out + 4 * static_cast<size_t>(w), 0.0f);
    detail::Plane plane;
    if (!this->SetUpPlane(j, plane))
    {
      return;
    }
    const int nT = this->DepthCount();
    const glm::dvec3 base = view.origin + static_cast<double>(j) * view.rowStep;
    s.colFirst.resize(w);
    s.colLast.resize(w);
    int iLo = w, iHi = -1;
    for (int i = 0; i < w; ++i)
    {
      this->ColumnRange(base, i, nT, s.colFirst[i], s.colLast[i]);
      if (s.colFirst[i] <= s.colLast[i])
      {
        iLo = std::min(iLo, i);
        iHi = std::max(iHi, i);
      }
    }
    if (iLo > iHi)
    {
      return;
    }
    s.viewT.assign(w, 1.0f);
    s.color.assign(3 * static_cast<size_t>(w), 0.0f);
    const bool single = this->SinglePass(iLo, iHi);
    if (opt.shade)
    {
      single ? this->FrontToBack<true>(plane, base, nT, iLo, iHi, s)
             : this->General<true>(plane, base, nT, iLo, iHi, s);
    }
    else
    {
      single ? this->FrontToBack<false>(plane, base, nT, iLo, iHi, s)
             : this->General<false>(plane, base, nT, iLo, iHi, s);
    }
    for (int i = iLo; i <= iHi; ++i)
    {
      float* px = out + 4 * static_cast<size_t>(i);
      px[0] = s.color[3 * i];
      px[1] = s.color[3 * i + 1];
      px[2] = s.color[3 * i + 2];
      px[3] = 1.0f - s.viewT[i];
    }
  }

  /// Where the light ray through column position u at depth t + step crossed
  /// depth t, in column units.
  double BackProjectColumn(double u, double t, double step) const
  {
    if (light.positional)
    {
      const double uL = light.position.x, tL = light.position.y;
      return (uL + (u - uL) * (t - tL) / (t + step - tL)) / view.du;
    }
    return (u - light.direction.x / light.direction.y * step) / view.du;
  }

  /// Length of the light's path between depth rows, through a sample at (u, t).
  double LightPathPerRow(double u, double t) const
  {
    if (light.positional)
    {
      return view.dt * detail::Hypot1(u - light.position.x, t - light.position.y);
    }
    return view.dt / light.direction.y;
  }

  /// Section 3.3: one front-to-back pass over the plane, row of voxels by row
  /// of voxels, with ABSORP_PATH1 (s.lightT, light transmittance per light
  /// ray) and ABSORP_PATH2 (s.viewT / s.color, per image column).
  template <bool Shade>
  void FrontToBack(const detail::Plane& plane, const glm::dvec3& base, int nT, int iLo, int iHi,
    Scratch& s) const
  {
    const int w = view.width;
    s.lightT.assign(w, 1.0f);
    s.transmitted.assign(w, 1.0f);
    const float term = opt.termination;
    for (int k = 0; k < nT; ++k)
    {
      const double t = view.tMin + k * view.dt;
      bool anyOpen = false;
      for (int i = iLo; i <= iHi; ++i)
      {
        float& trans = s.transmitted[i];
        trans = s.lightT[i];
        if (k < s.colFirst[i] || k > s.colLast[i])
        {
          anyOpen = anyOpen || s.viewT[i] > term;
          continue;
        }
        const glm::dvec3 p = base + static_cast<double>(i) * view.colStep + t * view.depthStep;
        const float d = plane.Density(p.x, p.y);
        if (d < 0.0f)
        {
          anyOpen = anyOpen || s.viewT[i] > term;
          continue;
        }
        const int idx = tab->Index(d);
        if (s.viewT[i] > term)
        {
          const double u = i * view.du;
          const glm::vec3 e = detail::Emission<Shade>(
            *tab, idx, s.lightT[i], light, refl, plane, view, p.x, p.y, u, t);
          s.color[3 * i] += s.viewT[i] * e.x;
          s.color[3 * i + 1] += s.viewT[i] * e.y;
          s.color[3 * i + 2] += s.viewT[i] * e.z;
          s.viewT[i] *= 1.0f - tab->viewAlpha[idx];
          anyOpen = anyOpen || s.viewT[i] > term;
        }
        if (opt.shadows)
        {
          trans *= detail::LightTransmittance(*tab, idx, this->LightPathPerRow(i * view.du, t));
        }
      }
      if (!anyOpen)
      {
        break; // adaptive termination: every column of the plane is opaque
      }
      if (opt.shadows)
      {
        for (int i = iLo; i <= iHi; ++i)
        {
          const double c = this->BackProjectColumn(i * view.du, t, view.dt);
          s.lightT[i] = detail::SampleLine(s.transmitted.data(), 1, iLo, iHi, c);
        }
      }
    }
  }

  /// Light in any other place (beside, behind or inside the volume): the
  /// light field of the plane is swept outwards from the slit, each sweep
  /// along the axis within 45 degrees of its light rays, then the view rays
  /// are composited front to back. Every sample is read once.
  template <bool Shade>
  void General(const detail::Plane& plane, const glm::dvec3& base, int nT, int iLo, int iHi,
    Scratch& s) const
  {
    const int w = view.width;
    const size_t n = static_cast<size_t>(nT) * w;
    s.density.assign(n, -1.0f);
    s.field.assign(n, 1.0f);
    for (int i = iLo; i <= iHi; ++i)
    {
      for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
      {
        const glm::dvec3 p =
          base + static_cast<double>(i) * view.colStep + (view.tMin + k * view.dt) * view.depthStep;
        s.density[static_cast<size_t>(k) * w + i] = plane.Density(p.x, p.y);
      }
    }
    this->SweepLight(nT, iLo, iHi, s);

    const float term = opt.termination;
    for (int i = iLo; i <= iHi; ++i)
    {
      for (int k = s.colFirst[i]; k <= s.colLast[i] && s.viewT[i] > term; ++k)
      {
        const size_t at = static_cast<size_t>(k) * w + i;
        const float d = s.density[at];
        if (d < 0.0f)
        {
          continue;
        }
        const int idx = tab->Index(d);
        const double t = view.tMin + k * view.dt;
        const glm::dvec3 p = base + static_cast<double>(i) * view.colStep + t * view.depthStep;
        const glm::vec3 e = detail::Emission<Shade>(
          *tab, idx, s.field[at], light, refl, plane, view, p.x, p.y, i * view.du, t);
        s.color[3 * i] += s.viewT[i] * e.x;
        s.color[3 * i + 1] += s.viewT[i] * e.y;
        s.color[3 * i + 2] += s.viewT[i] * e.z;
        s.viewT[i] *= 1.0f - tab->viewAlpha[idx];
      }
    }
  }

  /// Fills s.field with the light reaching every sample. The plane is cut by
  /// the two diagonals through the slit into four wedges; in each, light rays
  /// run within 45 degrees of one grid axis, so the light is carried line by
  /// line along that axis, away from the slit (a directional light has one
  /// wedge: the whole plane).
  void SweepLight(int nT, int iLo, int iHi, Scratch& s) const
  {
    const int w = view.width;
    const double du = view.du, dt = view.dt, t0 = view.tMin;
    // Plane coordinates of the slit in grid units (column, depth index).
    const bool pos = light.positional;
    const double cL = pos ? light.position.x / du : 0.0;
    const double kL = pos ? (light.position.y - t0) / dt : 0.0;
    auto inDepthWedge = [&](int i, int k) {
      return std::abs((i - cL) * du) <= std::abs((k - kL) * dt);
    };
    auto transmittedAt = [&](size_t at, double ds) {
      const float d = s.density[at];
      return d < 0.0f ? s.field[at] : s.field[at] * detail::LightTransmittance(*tab, tab->Index(d), ds);
    };
    std::vector<float>& line = s.transmitted;
    line.resize(std::max(w, nT));

    // Sweeps along depth (lines are depth rows k).
    for (int dir = -1; dir <= 1; dir += 2)
    {
      if (!pos && !(dir * light.direction.y >= std::abs(light.direction.x)))
      {
        continue;
      }
      int kStart = dir > 0 ? 0 : nT - 1;
      if (pos)
      {
        kStart = dir > 0 ? std::max(0, static_cast<int>(std::floor(kL)) + 1)
                         : std::min(nT - 1, static_cast<int>(std::ceil(kL)) - 1);
      }
      bool havePrev = false;
      for (int k = kStart; k >= 0 && k < nT; k += dir)
      {
        const double t = t0 + k * dt;
        // The previous line's transmitted light, in this wedge only.
        int lo = iHi + 1, hi = iLo - 1;
        if (havePrev)
        {
          const int kp = k - dir;
          for (int i = iLo; i <= iHi; ++i)
          {
            if (!pos || inDepthWedge(i, kp))
            {
              const double ds = pos ? dt * detail::Hypot1((i - cL) * du, t - dir * dt - light.position.y)
                                    : dt / std::abs(light.direction.y);
              line[i] = transmittedAt(static_cast<size_t>(kp) * w + i, ds);
              lo = std::min(lo, i);
              hi = std::max(hi, i);
            }
          }
        }
        for (int i = iLo; i <= iHi; ++i)
        {
          if (pos && !inDepthWedge(i, k))
          {
            continue;
          }
          float lit = 1.0f;
          if (havePrev && lo <= hi)
          {
            double c;
            if (pos)
            {
              const double tp = t - dir * dt;
              c = cL + (i - cL) * (tp - light.position.y) / (t - light.position.y);
            }
            else
            {
              c = i - light.direction.x / light.direction.y * (dir * dt) / du;
            }
            // Rays never cross a wedge edge: a position just beyond it (by
            // rounding to the grid) takes the edge's value.
            if (pos)
            {
              const double r = std::abs(k - dir - kL) * dt / du;
              c = std::min(std::max(c, std::ceil(cL - r)), std::floor(cL + r));
            }
            lit = detail::SampleLine(line.data(), 1, lo, hi, c);
          }
          s.field[static_cast<size_t>(k) * w + i] = lit;
        }
        havePrev = true;
      }
    }

    // Sweeps along the columns (lines are image columns i).
    for (int dir = -1; dir <= 1; dir += 2)
    {
      if (!pos && dir * light.direction.x <= std::abs(light.direction.y))
      {
        continue;
      }
      int iStart = dir > 0 ? iLo : iHi;
      if (pos)
      {
        iStart = dir > 0 ? std::max(iLo, static_cast<int>(std::floor(cL)) + 1)
                         : std::min(iHi, static_cast<int>(std::ceil(cL)) - 1);
      }
      bool havePrev = false;
      for (int i = iStart; i >= iLo && i <= iHi; i += dir)
      {
        const double u = i * du;
        int lo = nT, hi = -1;
        if (havePrev)
        {
          const int ip = i - dir;
          for (int k = 0; k < nT; ++k)
          {
            if (!pos || !inDepthWedge(ip, k))
            {
              const double ds = pos
                ? du * detail::Hypot1(t0 + k * dt - light.position.y, u - dir * du - light.position.x)
                : du / std::abs(light.direction.x);
              line[k] = transmittedAt(static_cast<size_t>(k) * w + ip, ds);
              lo = std::min(lo, k);
              hi = std::max(hi, k);
            }
          }
        }
        for (int k = 0; k < nT; ++k)
        {
          if (pos && inDepthWedge(i, k))
          {
            continue;
          }
          float lit = 1.0f;
          if (havePrev && lo <= hi)
          {
            double c;
            if (pos)
            {
              const double up = u - dir * du;
              c = kL + (k - kL) * (up - light.position.x) / (u - light.position.x);
            }
            else
            {
              c = k - light.direction.y / light.direction.x * (dir * du) / dt;
            }
            if (pos)
            {
              const double r = std::abs(i - dir - cL) * du / dt;
              c = std::min(std::max(c, std::floor(kL - r) + 1.0), std::ceil(kL + r) - 1.0);
            }
            lit = detail::SampleLine(line.data(), 1, lo, hi, c);
          }
          s.field[static_cast<size_t>(k) * w + i] = lit;
        }
        havePrev = true;
      }
    }
  }
};

} // namespace slitlight

#endif
