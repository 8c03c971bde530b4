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

#include "SlitLightRays.h"
#include "SlitLightRegion.h"
#include "SlitLightVolumePrep.h"

#include "SlitLightSimd.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

// The per-sample helpers must be inlined into the specialised loops (GCC
// otherwise called some through the PLT of the shared library).
#if defined(__GNUC__) || defined(__clang__)
#define SLITLIGHT_INLINE inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define SLITLIGHT_INLINE __forceinline
#else
#define SLITLIGHT_INLINE inline
#endif

// A hint that memory will be read soon (no effect where unsupported).
#if defined(__GNUC__) || defined(__clang__)
#define SLITLIGHT_PREFETCH(p) __builtin_prefetch(p)
#else
#define SLITLIGHT_PREFETCH(p) ((void)(p))
#endif

namespace slitlight
{

constexpr double VTK_SLIT_INF = std::numeric_limits<double>::infinity();
constexpr float VTK_SLIT_FLOAT_INF = std::numeric_limits<float>::infinity();

/// The preprocessed volume (section 3.1): densities linearly mapped to [0, 1].
struct Volume
{
  const float* density = nullptr;  // x fastest, then y, then z
  const float* gradient = nullptr; // 3 per voxel, d(density)/d(index); null when unshaded
  // Dependent components: each voxel's rgb (3 per voxel, and a float of
  // padding at the end, as the gradient), which tints the tables' white
  // colour; null for one component (the tables' colour).
  const float* colour = nullptr;
  int dims[3] = { 0, 0, 0 };
  Region region;                   // what cropping and clipping leave
  bool nearest = false;            // nearest-neighbour instead of (tri)linear interpolation
  // Empty-space skipping: per slice and block of cells (SlitLightVolumePrep.h),
  // EmptyRadius's distances (0: something to sample); null: no skipping.
  const unsigned char* emptyRadius = nullptr;
  int blocks[2] = { 0, 0 };
  // Per block: the least emptyRadius over the slices SlabHalf (NearHalf)
  // below to SlabHalf + 1 (NearHalf + 1) above: a tilted plane's ray may
  // cross them all.
  const unsigned char* slabRadius = nullptr;
  const unsigned char* nearRadius = nullptr;
  // Per block: RunAhead along runAxis in direction runSign (null: none).
  const unsigned char* runAhead = nullptr;
  int runAxis = 1, runSign = 1;
};

/// Turns a slice's bx x by blocks, 0 where occupied and 255 where empty,
/// into each block's Chebyshev distance in blocks to the nearest occupied
/// one (at most 255): two chamfer passes over the 8 neighbours.
inline void ChebyshevRadius(unsigned char* r, int bx, int by)
{
  auto relax = [&](int i, int j, int di, int dj) {
    const int a = i + di, b = j + dj;
    if (a >= 0 && a < bx && b >= 0 && b < by)
    {
      const int via = r[static_cast<size_t>(b) * bx + a] + 1;
      unsigned char& here = r[static_cast<size_t>(j) * bx + i];
      here = static_cast<unsigned char>(std::min<int>(here, std::min(via, 255)));
    }
  };
  for (int j = 0; j < by; ++j)
  {
    for (int i = 0; i < bx; ++i)
    {
      relax(i, j, -1, 0);
      relax(i, j, -1, -1);
      relax(i, j, 0, -1);
      relax(i, j, 1, -1);
    }
  }
  for (int j = by - 1; j >= 0; --j)
  {
    for (int i = bx - 1; i >= 0; --i)
    {
      relax(i, j, 1, 0);
      relax(i, j, 1, 1);
      relax(i, j, 0, 1);
      relax(i, j, -1, 1);
    }
  }
}

/// Non-empty entries of the tables up to each index: a density range
/// [lo, hi] is occupied when the count rises across it.
template <typename TablesT>
std::vector<int> OccupiedUpTo(const TablesT& tab)
{
  std::vector<int> upTo(tab.size + 1, 0);
  for (int i = 0; i < tab.size; ++i)
  {
    upTo[i + 1] = upTo[i] + (tab.empty[i] ? 0 : 1);
  }
  return upTo;
}

/// The heights in slices on either side of a tilted plane's cell that a
/// skip may cross: far from anything the wide slab, near a surface the
/// narrow one (measured on the phantom at elevation 30: a wide slab of 4 or
/// 16 skipped less than 8; the narrow one halved the skips).
constexpr int SlabHalf = 8;
constexpr int NearHalf = 2;

/// SlabRadius of slices [kBegin, kEnd) from EmptyRadius's radius of all nz
/// slices (perSlice blocks each): the least over slices k - half to
/// k + 1 + half.
inline void SlabRadius(const unsigned char* radius, size_t perSlice, int nz, int half, int kBegin,
  int kEnd, unsigned char* slab)
{
  for (int k = kBegin; k < kEnd; ++k)
  {
    const int lo = std::max(0, k - half), hi = std::min(nz - 1, k + 1 + half);
    unsigned char* out = slab + k * perSlice;
    std::copy(radius + lo * perSlice, radius + (lo + 1) * perSlice, out);
    for (int kk = lo + 1; kk <= hi; ++kk)
    {
      const unsigned char* r = radius + kk * perSlice;
      for (size_t b = 0; b < perSlice; ++b)
      {
        out[b] = std::min(out[b], r[b]);
      }
    }
  }
}

/// The half-width in blocks of the strips RunAhead measures: a ray at 10
/// degrees to a strip's axis stays in it for at least 11 blocks.
constexpr int RunReach = 2;

/// For each block of slices [kBegin, kEnd) (bx x by blocks each, radius
/// from EmptyRadius): how many blocks in a row, from this one along grid
/// axis `axis` (0: x, 1: y) in direction `sign`, have every block within
/// RunReach of them empty (at most 255; 0 if this one has not). Rays that
/// pass a surface at a few blocks' distance cross the whole strip in one
/// skip, where the squares of ChebyshevRadius shrink to the distance.
inline void RunAhead(const unsigned char* radius, int bx, int by, int axis, int sign, int kBegin,
  int kEnd, unsigned char* run)
{
  const size_t perSlice = static_cast<size_t>(bx) * by;
  const int along = axis == 0 ? bx : by, across = axis == 0 ? by : bx;
  const size_t stepAlong = axis == 0 ? 1 : bx, stepAcross = axis == 0 ? bx : 1;
  for (int k = kBegin; k < kEnd; ++k)
  {
    const unsigned char* r = radius + k * perSlice;
    unsigned char* out = run + k * perSlice;
    for (int c = 0; c < across; ++c)
    {
      int n = 0; // the run from the previous block on
      for (int m = 0; m < along; ++m)
      {
        const int a = sign > 0 ? along - 1 - m : m; // from the far end backwards
        const size_t at = c * stepAcross + a * stepAlong;
        n = r[at] > RunReach ? std::min(n + 1, 255) : 0;
        out[at] = static_cast<unsigned char>(n);
      }
    }
  }
}

/// For each block of slices [kBegin, kEnd) (BlockCount along x and y): 0 if
/// some density its cells interpolate is not empty under the tables
/// (Tables::empty), else the Chebyshev distance in blocks to the nearest
/// such block of its slice (at most 255): a view ray in the slice may cross
/// the whole square of empty blocks around. Built per volume and tables.
template <typename TablesT>
void EmptyRadius(const TablesT& tab, const float* density, const int dims[3], int kBegin,
  int kEnd, unsigned char* radius)
{
  const std::vector<int> upTo = OccupiedUpTo(tab);
  const int bx = BlockCount(dims[0]), by = BlockCount(dims[1]);
  const size_t perSlice = static_cast<size_t>(bx) * by;
  std::vector<float> range(2 * perSlice);
  for (int k = kBegin; k < kEnd; ++k)
  {
    BlockRanges(density, dims, k, range.data());
    unsigned char* r = radius + k * perSlice;
    for (size_t b = 0; b < perSlice; ++b)
    {
      const int lo = tab.Index(range[2 * b]), hi = tab.Index(range[2 * b + 1]);
      r[b] = upTo[hi + 1] - upTo[lo] > 0 ? 0 : 255;
    }
    ChebyshevRadius(r, bx, by);
  }
}

/// Look-up tables over the normalized density (section 3.3: "the use of
/// look-up tables will speed up the computation").
struct Tables
{
  int size = 0;
  std::vector<float> viewAlpha;   // f_a for one view step (opacity-corrected)
  std::vector<float> extinction;  // -ln(1 - f_a) per world unit, for light paths of any length
  std::vector<float> scattering;  // rgb: f_s for one view step
  std::vector<float> reflectance; // rgb: f_a * colour, the weight of the Phong terms
  std::vector<unsigned char> empty; // 1: the density neither absorbs nor returns light
  std::vector<float> opacity;     // f_a per ScalarOpacityUnitDistance (uncorrected)
  std::vector<float> color;       // rgb: c
  std::vector<float> scatteringPerUnit; // explicit f_s per ScalarOpacityUnitDistance
  // With shadows, the share of a step's lit emission that the step's own
  // absorption leaves (detail::SelfShadowing); 1 without shadows.
  std::vector<float> litWeight;
  bool explicitScattering = false;
  bool unshadedScattering = false; // f_s is VTK's unshaded opacity x colour
  double unitDistance = 1.0;      // ScalarOpacityUnitDistance

  /// The entry of density d, clamped to [0, 1] (densities run past it).
  int Index(float d) const
  {
    return static_cast<int>(std::min(std::max(d, 0.0f), 1.0f) * (this->size - 1) + 0.5f);
  }
};

/// The light of the slit, as seen in one slice plane.
struct Light
{
  bool positional = false;
  glm::dvec2 position{ 0.0 };           // (u, t) of the slit, positional light
  glm::dvec2 direction{ 0.0, 1.0 };     // unit direction of travel in the plane (the light rays)
  glm::vec3 toLight{ 0.0f, -1.0f, 0.0f }; // directional: unit (u, t, up) vector to the light (shading)
  glm::vec3 color{ 1.0f };              // intensity * diffuse colour of the slit light
  glm::vec3 specular{ 1.0f };           // intensity * specular colour of the slit light
  glm::vec3 ambient{ 0.0f };            // Ambient * the lights' ambient colours: unshadowed
};

/// The other switched-on lights: directional, unshadowed (VTK's
/// vtkEncodedGradientShader takes every light as directional too).
struct FillLights
{
  static constexpr int Max = 16;
  int count = 0;
  glm::vec3 toLight[Max];   // unit (u, t, up) vector to the light
  glm::vec3 half[Max];      // its half vector with the parallel view's V = (0, -1, 0)
  glm::vec3 diffuse[Max];   // intensity * diffuse colour
  glm::vec3 specular[Max];  // intensity * specular colour
  glm::dvec3 toLightW[Max]; // world vector to the light (perspective rows)
};

/// VTK's gradient opacity: a sample's opacity (and so all it returns) is
/// scaled by table[|world gradient| x scale], the function sampled as the
/// fixed-point mapper samples it (256 entries over [0, a quarter of the
/// scalar range], magnitudes in scalar units per average voxel spacing).
struct GradientOpacity
{
  const float* table = nullptr; // null: none (the function is constant 1 or disabled)
  int size = 0;
  float scale = 0.0f; // table entries per unit of |gradient of density| (world units)

  /// The factor for a gradient of world length2 squared.
  SLITLIGHT_INLINE float Factor(float length2) const
  {
    const float x = std::sqrt(length2) * scale;
    return table[static_cast<int>(std::min(x, static_cast<float>(size - 1)) + 0.5f)];
  }
};

/// Phong reflection (equations 4-7), with the property's coefficients.
struct Reflection
{
  float diffuse = 0.0f;
  float specular = 0.0f;
  float power = 1.0f;
};

namespace detail
{
/// VTK's specular weight (vtkEncodedGradientShader): Blinn's half vector h
/// between the light and the viewer, (n.h)^power where the light reaches
/// the surface (n.l > 0) and n.h > 0.001; 0 elsewhere.
template <typename PowFn>
SLITLIGHT_INLINE float BlinnWeight(float ndotl, float ndoth, PowFn pow)
{
  return ndotl > 0.0f && ndoth > 0.001f ? pow(std::min(ndoth, 1.0f)) : 0.0f;
}

/// The unit half vector between unit vectors l and v (0 when they cancel).
inline glm::vec3 HalfVector(const glm::vec3& l, const glm::vec3& v)
{
  const glm::vec3 h = l + v;
  const float len2 = glm::dot(h, h);
  return len2 > 0.0f ? h * (1.0f / std::sqrt(len2)) : glm::vec3(0.0f);
}
}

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
  // Exact perspective: every row's rays fan out from the eye in the plane
  // through the eye and the row (see Renderer::FanRow).
  struct Perspective
  {
    bool enabled = false;
    glm::dvec3 eyeW{ 0.0 }, rightW{ 1, 0, 0 }, upW{ 0, 0, 1 }, dopW{ 0, 1, 0 }; // world
    glm::dmat3 worldToIndex{ 1.0 };
    glm::dvec3 worldToIndexOffset{ 0.0 };
    glm::dmat3 gradientToWorld{ 1.0 }; // index gradient -> world gradient
    double tanH = 0.0, tanW = 0.0;     // tangents of half the view angle (vertical, horizontal)
    double centre[2] = { 0.0, 0.0 };   // the camera's window centre (NDC shift)
    glm::dvec3 corners[8];             // the volume's corners, world
    // The slit light, world: through `point` along the view-up, or travelling along `travel`.
    bool positional = false;
    glm::dvec3 point{ 0.0 }, travel{ 0.0, 1.0, 0.0 };
    bool fromEye = true; // a headlight: its rays start at the eye
  } persp;
  // Opaque geometry: view rays stop at t = stopDepth[j * width + i] *
  // depthLength (a depth buffer, 0 at the near plane, 1 at the far one).
  const float* stopDepth = nullptr;
  // Parallel views: the far plane's t (the near plane's is 0: the frame's
  // corner lies on it). Samples outside [0, depthLength] are clipped, as
  // VTK's ray casters clip their rays to the camera's clipping range.
  double depthLength = VTK_SLIT_INF;
  // The camera's clipping range (perspective: eye depths of the samples kept).
  double clipNear = 0.0, clipFar = VTK_SLIT_INF;
  // Oblique planes sampled in place (not resliced): every step has a z
  // component. Composite only, with a light for which one pass is exact.
  bool tilted = false;
};

/// How samples along a view ray combine. Composite is the paper's model;
/// the others project the densities without light (as VTK's blend modes).
enum class Blend
{
  Composite,
  Maximum,
  Minimum,
  Average,
  Additive
};

struct Options
{
  Blend blend = Blend::Composite;
  double averageRange[2] = { -1e300, 1e300 }; // average blend: the densities averaged
  bool shadows = true;        // absorption of the incident light (ABSORP_PATH1)
  bool shade = false;         // Phong reflection
  float termination = 0.0f;   // a column stops when its transmittance falls below this
  bool doubleAccumulation = false; // ABSORP_PATH2 in double (the reference), else float
  bool exactPow = false;      // specular power by std::pow, not a table
  double lightRaySpacing = 1.0; // light rays this many columns apart on the farthest line
};

/// How a plane is sampled: on one slice (bilinear), between two (trilinear),
/// or at the nearest voxel.
enum class Sampling
{
  OnSlice,
  Between,
  Nearest,
  Free // a tilted plane (an oblique view, not resliced): trilinear (nearest: the nearest voxel)
};

/// Where the incident light comes from: no shadows (the slit's full
/// intensity everywhere), a light along the view (each column's light ray
/// is its view ray), a bundle of light rays crossing the plane with the
/// view rays, or (any other light) swept over the plane from the slit first.
enum class Incident
{
  Unshadowed,
  AlongView,
  Rays,
  Swept
};

/// Reflection terms: none, diffuse only, diffuse and specular.
enum class Shading
{
  Off,
  Diffuse,
  Phong
};

/// Everything the specialised pass needs about one plane.
struct CompositePlane
{
  glm::dvec3 base{ 0.0 }; // index point of column 0 at t = 0
  int nT = 0, iLo = 0, iHi = -1;
};

/// Tables that depend on the frame's step and reflection, built once per
/// frame by Renderer::PrepareFrame.
/// What a sample of one density returns towards the viewer per unit of
/// incident light, with the frame's light colour, reflection coefficients
/// and self-shadowing (Tables::litWeight) folded in (rgb in x, y, z).
struct SampleLight
{
  vec4a scatter{ 0.0f };  // f_s
  vec4a diffuse{ 0.0f };  // times max(N.L, 0)
  vec4a specular{ 0.0f }; // times BlinnWeight: (N.H)^power
  vec4a ambient{ 0.0f };  // unshadowed, not times the incident light
  vec4a fillDiffuse{ 0.0f };  // the fill lights': times their diffuse sum
  vec4a fillSpecular{ 0.0f }; // times their specular sum
};

struct FrameTables
{
  std::vector<float> stepTransmittance; // light transmittance over one view step, per density
  std::vector<SampleLight> sampleLight; // per density
  std::vector<float> pow;               // x^SpecularPower on [0, 1] (empty: exact pow)
  float powOf = 0.0f;                   // the power it was built for
};

namespace detail
{
template <Sampling S>
struct SliceLookup; // SlitLightComposite.h
template <Incident I, Shading H, bool Positional>
struct Emitter;
template <Shading H, bool Positional>
struct Shader; // SlitLightShader.h
struct Entries;

/// A view ray's colour and transmittance (ABSORP_PATH2), in Acc precision.
template <typename Acc>
struct ViewRay
{
  Acc T = 1, r = 0, g = 0, b = 0;
};
}

/// Scratch memory of one thread, reused from row to row.
struct Scratch
{
  RayBundle rays;                         // ABSORP_PATH1: the light rays
  std::vector<float> viewT;               // ABSORP_PATH2: transmittance to the viewer
  std::vector<float> color;               // rgb accumulated per column
  std::vector<int> index;                 // general case: the samples' table entries (-1: nothing there)
  std::vector<float> field;               // general case: light reaching each sample
  std::vector<int> colFirst, colLast;     // depth samples inside the volume, per column
  // Perspective: the samples the view rays reach that hold something, column
  // by column (column i's from fanStart[i]), and the light reaching each.
  struct FanSample
  {
    int k, idx; // depth sample, table entry
  };
  std::vector<FanSample> fanSamples;
  std::vector<int> fanStart;
  std::vector<float> fanLight;
  std::vector<detail::ViewRay<float>> viewRaysFloat;
  std::vector<detail::ViewRay<double>> viewRaysDouble;
};

template <typename Acc>
std::vector<detail::ViewRay<Acc>>& ViewRays(Scratch& s);
template <>
inline std::vector<detail::ViewRay<float>>& ViewRays<float>(Scratch& s)
{
  return s.viewRaysFloat;
}
template <>
inline std::vector<detail::ViewRay<double>>& ViewRays<double>(Scratch& s)
{
  return s.viewRaysDouble;
}

namespace detail
{
SLITLIGHT_INLINE float Lerp(float a, float b, float f)
{
  return a + (b - a) * f;
}

/// How far beyond its samples the volume reaches along an axis of n
/// samples: a lone sample is drawn one voxel thick (+-0.5), so that a slice
/// or a sheet seen edge-on shows (VTK's GPU mapper gives it no thickness,
/// the fixed-point one draws nothing); else the samples' own extent.
inline double LoneHalf(int n)
{
  return n > 1 ? 0.0 : 0.5;
}

/// One slice plane, interpolated between the two nearest slices.
struct Plane
{
  const Volume* vol = nullptr;
  int k0 = 0, k1 = 0;
  float f = 0.0f;
  double z = 0.0; // index z of the plane
  bool free = false; // a tilted plane (perspective): each sample finds its own slices

  /// Density at in-plane index (x, y), or OutsideDensity outside the volume.
  float Density(double x, double y) const
  {
    const int nx = vol->dims[0], ny = vol->dims[1];
    const double eps = 1e-6; // rounding at the volume's faces
    const double ex = eps + LoneHalf(nx), ey = eps + LoneHalf(ny);
    if (!(x >= -ex && y >= -ey && x <= nx - 1 + ex && y <= ny - 1 + ey))
    {
      return OutsideDensity;
    }
    if (vol->region.active && !vol->region.Visible(x, y, z))
    {
      return OutsideDensity; // cropped or clipped away: absent
    }
    x = std::min(std::max(x, 0.0), nx - 1.0);
    y = std::min(std::max(y, 0.0), ny - 1.0);
    if (vol->nearest)
    {
      const size_t i = static_cast<size_t>(x + 0.5), j = static_cast<size_t>(y + 0.5);
      const size_t k = static_cast<size_t>(f < 0.5f ? k0 : k1);
      return vol->density[(k * ny + j) * nx + i];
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

  /// Trilinear gradient in index units: of the stored gradients (Sobel),
  /// else of the voxels' central differences computed here (the same floats).
  glm::vec3 Gradient(double x, double y) const
  {
    return vol->gradient ? this->Trilinear3(vol->gradient, x, y) : this->TrilinearDifferences(x, y);
  }

  /// The voxels' colour (Volume::colour) at in-plane index (x, y): trilinear,
  /// or the nearest voxel's.
  glm::vec3 Colour(double x, double y) const
  {
    if (vol->nearest)
    {
      const int nx = vol->dims[0], ny = vol->dims[1];
      const size_t i = static_cast<size_t>(std::min(std::max(x, 0.0), nx - 1.0) + 0.5);
      const size_t j = static_cast<size_t>(std::min(std::max(y, 0.0), ny - 1.0) + 0.5);
      const float* p = vol->colour + 3 * ((static_cast<size_t>(f < 0.5f ? k0 : k1) * ny + j) * nx + i);
      return glm::vec3(p[0], p[1], p[2]);
    }
    return this->Trilinear3(vol->colour, x, y);
  }

private:
  /// A field of 3 floats per voxel, trilinear at (x, y) between the plane's slices.
  glm::vec3 Trilinear3(const float* field, double x, double y) const
  {
    const size_t nx = vol->dims[0], ny = vol->dims[1];
    return this->Trilinear(x, y, [&](int k, int i, int j) {
      const float* p = field + 3 * ((k * ny + j) * nx + i);
      return glm::vec3(p[0], p[1], p[2]);
    });
  }

  /// Trilinear3 of the central differences (VoxelDifferences), computed here.
  glm::vec3 TrilinearDifferences(double x, double y) const
  {
    const int nx = vol->dims[0], ny = vol->dims[1];
    const std::ptrdiff_t slice = static_cast<std::ptrdiff_t>(nx) * ny;
    return this->Trilinear(x, y, [&](int k, int i, int j) {
      const Neighbours nb = NeighbourSlices(vol->density, slice, k, vol->dims[2]);
      float g[3];
      VoxelDifferences(vol->density + k * slice, nb, nx, ny, i, j, g);
      return glm::vec3(g[0], g[1], g[2]);
    });
  }

  /// corner(k, i, j) (a voxel's vec3) trilinear at (x, y) between the plane's slices.
  template <typename Corner>
  glm::vec3 Trilinear(double x, double y, Corner corner) const
  {
    const int nx = vol->dims[0], ny = vol->dims[1];
    const int i = std::min(static_cast<int>(x), std::max(nx - 2, 0));
    const int j = std::min(static_cast<int>(y), std::max(ny - 2, 0));
    const float fx = static_cast<float>(x - i), fy = static_cast<float>(y - j);
    const int i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j;
    auto bilinear = [&](int k) {
      return glm::mix(glm::mix(corner(k, i, j), corner(k, i1, j), fx),
        glm::mix(corner(k, i, j1), corner(k, i1, j1), fx), fy);
    };
    return glm::mix(bilinear(k0), bilinear(k1), f);
  }
};

/// A step of opacity alpha absorbs part of the incident light before it
/// scatters or reflects it. For light along the view the light at depth s
/// into the step has fallen by e^(-sigma s), as the view ray has, so the
/// step returns int_0^h sigma e^(-2 sigma s) ds = alpha (1 - alpha / 2)
/// rather than alpha: the emission of a lit step is weighted by 1 - alpha / 2.
/// (Exact along the view; for light rays within 45 degrees of it, whose
/// path through the step is up to sqrt(2) longer, it is the same to first
/// order.) Without it an opaque step returns its full colour whatever the
/// step, and the image never converges as the step is refined.
inline double SelfShadowing(double alpha)
{
  return 1.0 - 0.5 * alpha;
}

/// How much of a light's path through a view sample's step runs along
/// the view (either way) rather than across it, at (u, t) of a plane lit
/// by `l`: 1 within 45 degrees of the view, falling as the tangent of
/// its angle to the columns to 0 for a light across the view.
inline double AlongView(const Light& l, double u, double t)
{
  const double dx = l.positional ? u - l.position.x : l.direction.x;
  const double dy = l.positional ? t - l.position.y : l.direction.y;
  const double ax = std::abs(dx), ay = std::abs(dy);
  return ay >= ax ? 1.0 : ay / ax; // (at the slit, 0 / 0: 1)
}

/// The factor on the light a sample of view opacity alpha reads, for a
/// light `along` (AlongView) the view. The tables weigh what a sample
/// returns by SelfShadowing(alpha): its own step's absorption of a light
/// that crosses the step along the view. A light across the view reaches
/// every depth of the step through the columns beside it, whose
/// absorption the sweep carries already, not through the step: weighed
/// by 1 - alpha / 2 again, a light beside the head came out darker the
/// longer the step (0.837 of the Reference's brightness at Balanced, one
/// sample a voxel, on CThead: bench/presets_shadows.py).
inline float LitAcross(float alpha, double along)
{
  return along >= 1.0 ? 1.0f
                      : static_cast<float>(SelfShadowing(along * alpha) / SelfShadowing(alpha));
}

/// An explicit f_s (per ScalarOpacityUnitDistance `unit`) over a step ds
/// through extinction sigma (per world unit), seen through the step's own
/// absorption: f_s / unit * (1 - e^(-sigma ds)) / sigma.
inline double ExplicitScattering(double fs, double sigma, double ds, double unit)
{
  const double x = sigma * ds;
  return fs / unit * (x > 1e-8 ? -std::expm1(-x) / sigma : ds);
}

/// Transmittance of the light over a path of length ds through density idx.
inline float LightTransmittance(const Tables& tab, int idx, float ds)
{
  const float sigma = tab.extinction[idx];
  return sigma > 0.0f ? std::exp(-sigma * ds) : 1.0f;
}

/// What one sample holds for the light: its opacity for the view step, the
/// light it scatters (f_s) and the weight of its Phong terms (f_a x colour).
struct Sample
{
  float alpha;
  glm::vec3 scattering, reflectance;
  float lit = 1.0f; // Tables::litWeight
};

inline Sample FromTables(const Tables& tab, int idx)
{
  const float* s = &tab.scattering[3 * idx];
  const float* r = &tab.reflectance[3 * idx];
  return { tab.viewAlpha[idx], glm::vec3(s[0], s[1], s[2]), glm::vec3(r[0], r[1], r[2]),
    tab.litWeight[idx] };
}

/// The same for a view step of length ds (a perspective ray's step is
/// longer than SampleDistance by its slope): opacity-corrected for ds.
/// With shadows, the lit terms are weighted for the step's own absorption.
inline Sample StepSample(const Tables& tab, int idx, double ds, bool shadows = false)
{
  const float alpha = 1.0f - LightTransmittance(tab, idx, static_cast<float>(ds));
  const float* c = &tab.color[3 * idx];
  const glm::vec3 colour(c[0], c[1], c[2]);
  const glm::vec3 scattering = tab.explicitScattering
    ? glm::vec3(static_cast<float>(
        ExplicitScattering(tab.scatteringPerUnit[idx], tab.extinction[idx], ds, tab.unitDistance)))
    : (tab.unshadedScattering ? alpha * colour : glm::vec3(0.0f));
  return { alpha, scattering, alpha * colour,
    shadows ? static_cast<float>(SelfShadowing(alpha)) : 1.0f };
}

/// Light returned towards the viewer by one sample: isotropic scattering
/// (equation 3) plus reflection (equations 4-6: VTK's diffuse and Blinn
/// specular terms) of the slit light, times the incident light, and of the
/// unshadowed fill lights. V is the unit vector to the viewer in (u, t, up);
/// gradient() gives the density gradient in the same frame, and is called
/// only when needed; fillToLight the fill lights' directions in that frame.
template <bool Shade, typename GradientFn>
inline glm::vec3 Emission(const Sample& smp, float incident, const Light& light,
  const Reflection& refl, GradientFn gradient, const glm::vec3& V, double u, double t,
  const FillLights& fill, const glm::vec3* fillToLight)
{
  const float lit = incident * smp.lit;
  glm::vec3 e = lit * light.color * smp.scattering + light.ambient * smp.reflectance;
  if (!Shade || (incident <= 0.0f && fill.count == 0))
  {
    return e;
  }
  glm::vec3 n = gradient();
  const float len = glm::length(n);
  if (!(len > 1e-12f))
  {
    return e; // no surface: no reflection (and no NaN)
  }
  n /= len;
  if (glm::dot(n, V) < 0.0f)
  {
    n = -n; // two-sided: the normal faces the viewer
  }
  auto pow = [&](float x) { return std::pow(x, refl.power); };
  auto reflect = [&](const glm::vec3& l, const glm::vec3& diffuse, const glm::vec3& specular) {
    const float ndotl = glm::dot(n, l);
    glm::vec3 r = (refl.diffuse * std::max(ndotl, 0.0f)) * diffuse * smp.reflectance;
    if (refl.specular > 0.0f)
    {
      const float w = BlinnWeight(ndotl, glm::dot(n, HalfVector(l, V)), pow);
      r += (refl.specular * smp.alpha * w) * specular;
    }
    return r;
  };
  if (incident > 0.0f)
  {
    glm::vec3 l = light.toLight;
    if (light.positional)
    {
      glm::vec2 toLight(
        static_cast<float>(light.position.x - u), static_cast<float>(light.position.y - t));
      const float d = glm::length(toLight);
      l = d > 0.0f ? glm::vec3(toLight / d, 0.0f) : V;
    }
    e += lit * reflect(l, light.color, light.specular);
  }
  for (int k = 0; k < fill.count; ++k)
  {
    e += reflect(fillToLight[k], fill.diffuse[k], fill.specular[k]);
  }
  return e;
}

/// A view ray goes on while light still reaches the viewer through it and
/// its transmittance has not fallen below the termination threshold.
/// (Real: the accumulator's type; the threshold converted to it once.)
template <typename Real>
inline bool Open(Real transmittance, Real threshold)
{
  return transmittance > Real(0) && transmittance >= threshold;
}

} // namespace detail

struct Components; // several weighted independent components (SlitLightComponents.h)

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
  FillLights fill;
  GradientOpacity go;
  View view;
  Options opt;
  const FrameTables* lookup = nullptr;
  const Components* comps = nullptr; // null: one component

  /// Builds (or keeps, where unchanged) the per-frame tables in `ft` once
  /// the tables, the view step and the reflection are set, and uses them.
  void PrepareFrame(FrameTables& ft)
  {
    FrameTables& lookup = ft;
    this->lookup = &ft;
    lookup.stepTransmittance.resize(tab->size);
    for (int i = 0; i < tab->size; ++i)
    {
      lookup.stepTransmittance[i] =
        detail::LightTransmittance(*tab, i, static_cast<float>(view.dt));
    }
    // A table of x^p is accurate to about p^2 / (8 n^2) (n entries): kept
    // below 1e-5 for p <= 128; beyond that, or with exact lighting, pow.
    const bool table = refl.specular > 0.0f && refl.power <= 128.0f && !opt.exactPow;
    if (!table)
    {
      lookup.pow.clear();
    }
    else if (lookup.pow.empty() || lookup.powOf != refl.power)
    {
      const int n = 16384;
      lookup.powOf = refl.power;
      lookup.pow.resize(n);
      for (int i = 0; i < n; ++i)
      {
        lookup.pow[i] = std::pow(static_cast<float>(i) / (n - 1), refl.power);
      }
    }
    lookup.sampleLight.resize(tab->size);
    const vec4a color(light.color, 0.0f), specular(light.specular, 0.0f), ambient(light.ambient, 0.0f);
    for (int i = 0; i < tab->size; ++i)
    {
      const vec4a sc(tab->scattering[3 * i], tab->scattering[3 * i + 1], tab->scattering[3 * i + 2], 0.0f);
      const vec4a rf(tab->reflectance[3 * i], tab->reflectance[3 * i + 1], tab->reflectance[3 * i + 2], 0.0f);
      const float lit = tab->litWeight[i];
      SampleLight& l = lookup.sampleLight[i];
      l.scatter = lit * color * sc;
      l.diffuse = refl.diffuse * lit * color * rf;
      l.specular = (refl.specular * tab->viewAlpha[i] * lit) * specular;
      l.ambient = ambient * rf;
      l.fillDiffuse = refl.diffuse * rf;
      l.fillSpecular = vec4a(refl.specular * tab->viewAlpha[i]);
      l.fillSpecular.w = 0.0f;
    }
  }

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

  /// The slices [lo, hi] row j reads at a native view (not tilted, not
  /// perspective): its plane's two and GradientReach more on each side for
  /// the gradients (central differences, and a flat voxel's normal from 3
  /// voxels away): streaming loads just those; false: none.
  bool RowSlices(int j, int& lo, int& hi) const
  {
    detail::Plane plane;
    if (!this->PlaneAt(view.origin.z + j * view.rowStep.z, plane))
    {
      return false;
    }
    lo = std::max(plane.k0 - GradientReach, 0);
    hi = std::min(plane.k1 + GradientReach, vol->dims[2] - 1);
    return true;
  }

private:
  int DepthCount() const
  {
    return std::max(1, static_cast<int>(std::ceil((view.tMax - view.tMin) / view.dt)) + 1);
  }

  /// Builds the plane through row j; false when the row misses the volume.
  bool SetUpPlane(int j, detail::Plane& plane) const
  {
    if (view.tilted)
    {
      plane.vol = vol;
      plane.free = true;
      return true;
    }
    return this->PlaneAt(view.origin.z + j * view.rowStep.z, plane);
  }

  /// What ColumnRange needs of the volume's box and the view, worked out
  /// once per row (reciprocals: no division per column).
  struct ColumnBox
  {
    int axes = 2;
    double lo[3], hi[3], perDir[3]; // perDir 0: the rays run parallel to the faces
    double perDt = 1.0;
  };

  ColumnBox BoxForColumns() const
  {
    ColumnBox box;
    box.axes = view.tilted ? 3 : 2;
    for (int a = 0; a < 3; ++a)
    {
      box.lo[a] = -detail::LoneHalf(vol->dims[a]);
      box.hi[a] = vol->dims[a] - 1 - box.lo[a];
      const double dir = view.depthStep[a];
      box.perDir[a] = std::abs(dir) < 1e-300 ? 0.0 : 1.0 / dir;
    }
    box.perDt = 1.0 / view.dt;
    return box;
  }

  /// Depth samples [first, last] of column i that lie inside the plane's
  /// rectangle (a slab test), or first > last.
  void ColumnRange(const glm::dvec3& base, int i, int nT, const ColumnBox& box, int& first, int& last) const
  {
    const glm::dvec3 p = base + static_cast<double>(i) * view.colStep;
    double lo = std::max(view.tMin, 0.0), hi = std::min(view.tMax, view.depthLength); // (the clipping range)
    for (int a = 0; a < box.axes; ++a)
    {
      if (box.perDir[a] == 0.0)
      {
        if (p[a] < box.lo[a] - 1e-6 || p[a] > box.hi[a] + 1e-6)
        {
          lo = 1.0;
          hi = 0.0;
        }
        continue;
      }
      double t0 = (box.lo[a] - p[a]) * box.perDir[a], t1 = (box.hi[a] - p[a]) * box.perDir[a];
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
    // (1e-6 of a step: rounding of world coordinates far from the origin, 2e-9 at 1e7)
    first = std::max(0, static_cast<int>(std::ceil((lo - view.tMin) * box.perDt - 1e-6)));
    last = std::min(nT - 1, static_cast<int>(std::floor((hi - view.tMin) * box.perDt + 1e-6)));
  }

  void RenderRow(int j, float* out, Scratch& s) const
  {
    const int w = view.width;
    std::fill(out, out + 4 * static_cast<size_t>(w), 0.0f);
    if (view.persp.enabled)
    {
      Fan fan;
      if (!this->FanSetUp(j, fan, s))
      {
        return;
      }
      if (opt.blend != Blend::Composite)
      {
        this->FanProject(fan, out, s);
      }
      else if (opt.exactPow || comps || vol->nearest)
      {
        // DoublePrecision's reference: every sample set up on its own, in double.
        opt.shade ? this->FanRow<true>(fan, out, s) : this->FanRow<false>(fan, out, s);
      }
      else
      {
        this->FanFast(fan, out, s);
      }
      return;
    }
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
    const ColumnBox box = this->BoxForColumns();
    for (int i = 0; i < w; ++i)
    {
      this->ColumnRange(base, i, nT, box, s.colFirst[i], s.colLast[i]);
      if (view.stopDepth)
      {
        // Samples at or behind an opaque surface are hidden.
        const double tStop = view.stopDepth[static_cast<size_t>(j) * w + i] * view.depthLength;
        const int last = static_cast<int>(std::ceil((tStop - view.tMin) / view.dt)) - 1;
        s.colLast[i] = std::min(s.colLast[i], last);
      }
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
    if (opt.blend != Blend::Composite)
    {
      this->Project(plane, base, iLo, iHi, out, s);
      return;
    }
    CompositePlane cp;
    cp.base = base;
    cp.nT = nT;
    cp.iLo = iLo;
    cp.iHi = iHi;
    comps ? this->ComponentsFrontToBack(plane, cp, s) : this->FrontToBack(plane, cp, s);
    this->WriteColumns(out, iLo, iHi, s);
  }

  /// ABSORP_PATH2's result for columns [iLo, iHi]: the colour and 1 - transmittance.
  void WriteColumns(float* out, int iLo, int iHi, const Scratch& s) const
  {
    for (int i = iLo; i <= iHi; ++i)
    {
      float* px = out + 4 * static_cast<size_t>(i);
      px[0] = s.color[3 * i];
      px[1] = s.color[3 * i + 1];
      px[2] = s.color[3 * i + 2];
      px[3] = 1.0f - s.viewT[i];
    }
  }

  /// In-plane index coordinates of the plane point (u, t).
  glm::dvec3 At(const glm::dvec3& base, double u, double t) const
  {
    return base + (u / view.du) * view.colStep + t * view.depthStep;
  }

  /// Follows every ray of the bundle across the line a of a sweep: each ray
  /// is absorbed by the voxel it crosses there (equation 2), over its own
  /// path length to the next line. alongDepth: the lines are depth rows.
  /// The rays that can still reach the plane's samples (rays.reachLo,
  /// reachHi), on screen or not (AbsorbLine clips the line to the volume's
  /// occupied span): limited to the samples' columns, a zoomed view lost
  /// the shadows of what lay beside the screen.
  template <typename Look>
  void Absorb(RayBundle& rays, Look& look, const glm::dvec3& base, double a, double step,
    double next, bool alongDepth) const
  {
    // The line's points in index coordinates: l0 + b perB (At); perA: along a.
    const glm::dvec3 perA = alongDepth ? view.depthStep : view.colStep / view.du;
    const glm::dvec3 perB = alongDepth ? view.colStep / view.du : view.depthStep;
    this->AbsorbLine(rays, look, base + a * perA, perB, glm::vec3((next - a) * perA), a, next - a,
      static_cast<float>(step), rays.reachLo, rays.reachHi);
  }

  /// Where the volume's box lies along the plane's columns (u, the box's
  /// corners projected onto the plane at base): columns the image may not have.
  void ColumnSpan(const glm::dvec3& base, double& uLo, double& uHi) const
  {
    const glm::dvec3 c = view.colStep / view.du, d = view.depthStep;
    const double cc = glm::dot(c, c), cd = glm::dot(c, d), dd = glm::dot(d, d);
    const double det = cc * dd - cd * cd;
    uLo = VTK_SLIT_INF;
    uHi = -VTK_SLIT_INF;
    if (!(std::abs(det) > 0.0))
    {
      return;
    }
    for (int k = 0; k < 8; ++k)
    {
      glm::dvec3 q;
      for (int a = 0; a < 3; ++a)
      {
        const double h = detail::LoneHalf(vol->dims[a]);
        q[a] = (k >> a) & 1 ? vol->dims[a] - 1 + h : -h;
      }
      const glm::dvec3 r = q - base;
      const double u = (dd * glm::dot(c, r) - cd * glm::dot(d, r)) / det;
      uLo = std::min(uLo, u);
      uHi = std::max(uHi, u);
    }
  }

  /// A sweep across the columns, before its first image column aEnd: the
  /// light crosses the volume beside the screen from aStart (the volume's
  /// side, or the slit: fromSlit), absorbed line by line, nothing written:
  /// on the columns the screen would have for the last ~3 voxels (so that
  /// a zoomed view is the crop of the whole view where the light enters
  /// it), farther out about a voxel apart (a whole number of columns).
  /// Returns whether any line was crossed (then the slit's partial step is
  /// taken here).
  template <typename Look>
  bool AbsorbBeside(RayBundle& rays, Look& look, const glm::dvec3& base, double aStart, double aEnd, int dir,
    bool fromSlit) const
  {
    const double span = dir * (aEnd - aStart), du = view.du;
    if (!(span > 0.0))
    {
      return false;
    }
    const double columnsPerVoxel = std::min(1.0 / std::max(glm::length(view.colStep), 1e-300), 1e6);
    const double h = du * std::max(1.0, std::floor(columnsPerVoxel));
    // Fine lines aEnd - dir q du (q = 1..fine), then coarse ones fineEnd - dir q h.
    const int fine = static_cast<int>(std::min(std::ceil(span / du), std::ceil(3.0 * columnsPerVoxel)));
    const double fineEnd = aEnd - dir * fine * du, rest = span - fine * du;
    int coarse = rest > 0.0 ? static_cast<int>(std::min(std::ceil(rest / h), 1e7)) : 0;
    int fineFirst = fine;
    if (fromSlit)
    {
      // The first line beyond the slit, and the partial step to it.
      if (coarse > 0)
      {
        --coarse;
        this->AbsorbFromSlit(rays, look, base, aStart, fineEnd - dir * coarse * h, h, dir, false);
      }
      else
      {
        fineFirst = static_cast<int>(std::ceil(span / du)) - 1;
        this->AbsorbFromSlit(rays, look, base, aStart, aEnd - dir * fineFirst * du, du, dir, false);
      }
    }
    for (int q = coarse; q >= 1; --q)
    {
      const double a = fineEnd - dir * q * h;
      this->Absorb(rays, look, base, a, h, a + dir * h, false);
    }
    for (int q = fineFirst; q >= 1; --q)
    {
      const double a = aEnd - dir * q * du;
      this->Absorb(rays, look, base, a, du, a + dir * du, false);
    }
    return true;
  }

  /// Before the first line aFirst of a sweep from the slit aL, the rays
  /// cross the partial step from the slit, absorbed as every step is: by
  /// the line before, at aFirst - dir step (here on the far side of the
  /// slit, within a step of it). Without it the image jumped by a step's
  /// absorption as the slit crossed a line of samples.
  template <typename Look>
  void AbsorbFromSlit(RayBundle& rays, Look& look, const glm::dvec3& base, double aL,
    double aFirst, double step, int dir, bool alongDepth) const
  {
    const double partial = dir * (aFirst - aL);
    if (partial > 0.0 && partial <= step * (1.0 + 1e-9))
    {
      this->Absorb(rays, look, base, aFirst - dir * step, partial, aFirst, alongDepth);
    }
  }

  /// Equation 2 along the line l0 + b perB (index coordinates) at a: each
  /// ray that crosses it within [bLo, bHi] is absorbed over `path` x its
  /// path per step, where something is (SliceLookup::OccupiedSpan). The
  /// next line is at a + da, lineStep further: a ray in empty space is left
  /// alone for the lines it stays there (RayBundle::emptyUntil).
  template <Sampling S, typename Real>
  void AbsorbLine(RayBundle& rays, detail::SliceLookup<S>& look, const glm::vec<3, Real>& l0,
    const glm::vec<3, Real>& perB, const glm::vec3& lineStep, double a, double da, float path,
    Real bLo, Real bHi) const;

  detail::Entries MakeEntries() const;

  template <Incident I, Shading H, bool Positional>
  detail::Emitter<I, H, Positional> MakeEmitter() const;

  /// Equation 2 for light ray r crossing density d (IsOutside: outside).
  void AbsorbRay(RayBundle& rays, int r, float d, double step) const
  {
    if (!IsOutside(d))
    {
      rays.T[r] *= detail::LightTransmittance(
        *tab, tab->Index(d), static_cast<float>(step * rays.PathPerStep(r)));
    }
  }

  /// The rays for a sweep along depth in direction dir (+1: away from the
  /// viewer) over columns [iLo, iHi]; for a slit, the slopes are limited to
  /// `maxSlope` (1: the 45-degree wedge; infinite: everything ahead);
  /// uMid: the volume's middle column (MiddleColumn).
  void DepthRays(RayBundle& rays, double uMid, int dir, int iLo, int iHi, double maxSlope) const
  {
    const double uLo = iLo * view.du, uHi = iHi * view.du;
    // Rays reach the samples' columns (and a column and a step beyond, where
    // a corner of the volume may lie between samples) from the side they
    // move away from: the slit's, or a directional light's upwind side.
    const double margin = view.du + view.dt;
    const double move = light.positional ? 0.0 : dir * light.direction.x / light.direction.y;
    const double uL = light.position.x;
    rays.reachLo = (light.positional ? uL < uLo : move > 0.0) ? -VTK_SLIT_INF : uLo - margin;
    rays.reachHi = (light.positional ? uL > uHi : move < 0.0) ? VTK_SLIT_INF : uHi + margin;
    if (!light.positional)
    {
      const double s = light.direction.x / light.direction.y;
      rays.Parallel(s, view.tMin, view.tMax, uLo, uHi, view.du * opt.lightRaySpacing, this->MiddleDepth());
      return;
    }
    const double tL = light.position.y;
    const double aNear = dir > 0 ? std::max(view.tMin, tL) : std::min(view.tMax, tL);
    const double aFar = dir > 0 ? view.tMax : view.tMin;
    double sLo = VTK_SLIT_INF, sHi = -VTK_SLIT_INF;
    for (double a : { aNear, aFar })
    {
      const double da = a - tL;
      if (std::abs(da) < 1e-12)
      {
        sLo = -maxSlope;
        sHi = maxSlope;
        continue;
      }
      for (double u : { uLo, uHi })
      {
        sLo = std::min(sLo, (u - uL) / da);
        sHi = std::max(sHi, (u - uL) / da);
      }
    }
    sLo = std::max(sLo, -maxSlope);
    sHi = std::min(sHi, maxSlope);
    rays.Diverging(tL, uL, sLo, std::max(sHi, sLo), aFar, view.du * opt.lightRaySpacing,
      { this->MiddleDepth(), uLo, uMid });
  }

  /// Maximum, minimum or average density along each view ray, mapped
  /// through the transfer functions; or the additive sum of the emission
  /// (SlitLightProjection.h).
  void Project(const detail::Plane& plane, const glm::dvec3& base, int iLo, int iHi, float* out,
    Scratch& s) const;

  /// Section 3.3: one front-to-back pass over the plane with the paper's
  /// two arrays, specialised for the scene's terms (SlitLightComposite.h).
  void FrontToBack(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;
  template <Sampling S>
  void CompositeLit(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;
  template <Sampling S, Incident I>
  void CompositeShaded(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;
  template <Sampling S, Incident I, Shading H, bool Positional, typename Acc>
  void Composite(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;
  /// The same for several weighted components (SlitLightComponents.h).
  void ComponentsFrontToBack(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;
  template <bool Shade, Sampling S>
  void ComponentsPlane(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const;

  /// The lines light rays are anchored on (RayBundle::Parallel): the
  /// volume's middle depth and middle column in the plane, kept by a mirror
  /// of the plane and fixed to the volume, so that panning or zooming the
  /// view by whole columns moves no light ray across the volume.
  double MiddleDepth() const { return 0.5 * (view.tMin + view.tMax); }
  /// The middle of the volume's columns [uVolLo, uVolHi] (ColumnSpan; the
  /// screen's where the span is degenerate).
  double MiddleColumn(double uVolLo, double uVolHi) const
  {
    return uVolLo <= uVolHi ? 0.5 * (uVolLo + uVolHi) : 0.5 * (view.width - 1) * view.du;
  }

  /// A directional light travelling along the view (a headlight): each
  /// column's light ray is its view ray (to rounding: a headlight's
  /// projected direction may be a hair off).
  bool LightAlongView() const
  {
    return !light.positional && std::abs(light.direction.x) <= 1e-9 * light.direction.y;
  }

  template <Sampling S, Shading H, bool Positional, typename Acc>
  void General(const detail::Plane& plane, const CompositePlane& cp, detail::SliceLookup<S>& look,
    Scratch& s) const;

  /// Fills s.field with the light reaching every sample (sparse: only
  /// samples [colFirst, colLast] of each column that s.index says hold
  /// something). The two diagonals
  /// through the slit cut the plane into four wedges; in each, the light
  /// rays run within 45 degrees of one grid axis and are followed line by
  /// line along it, away from the slit. A directional light has one wedge:
  /// the whole plane, swept along the axis nearer its direction.
  template <typename Look>
  void SweepLight(Look& look, const glm::dvec3& base, int nT, int iLo, int iHi, Scratch& s,
    bool sparse = false) const
  {
    if (!opt.shadows)
    {
      return;
    }
    const int w = view.width;
    const double du = view.du, dt = view.dt;
    const bool pos = light.positional;
    const double uL = light.position.x, tL = light.position.y;
    // Which wedge a sample belongs to: depth-wise when |du| <= |dt| from the
    // slit. A sample on a diagonal is depth-wise whatever the rounding of the
    // slit's position (a light and its mirror image, their slits placed from
    // the frame's corner with opposite rounding, split it otherwise: the two
    // sweeps' rays differ by up to a ray spacing there).
    auto depthWise = [&](int i, int k) {
      const double across = std::abs(i * du - uL), along = std::abs(view.tMin + k * dt - tL);
      return across <= along + 1e-9 * std::max(std::max(across, along), du);
    };
    auto needed = [&](int i, int k) {
      return !sparse ||
        (k >= s.colFirst[i] && k <= s.colLast[i] && s.index[static_cast<size_t>(k) * w + i] >= 0);
    };
    RayBundle& rays = s.rays;
    // The volume's columns, the screen's or not: the rays are laid out on
    // them, and the light crosses them before the screen.
    double uVolLo, uVolHi;
    this->ColumnSpan(base, uVolLo, uVolHi);
    const double uMid = this->MiddleColumn(uVolLo, uVolHi);
    if (pos)
    {
      // A line of samples exactly through the slit is in no depth sweep
      // (each starts at the first line beyond it), and its samples beside
      // the slit belong to the column sweeps: a sample exactly at the slit
      // is in none. Nothing lies between it and the light.
      const double kSlit = (tL - view.tMin) / dt;
      const double iSlit = std::floor(uL / du);
      if (std::floor(kSlit) == kSlit && kSlit >= 0.0 && kSlit < nT && iSlit >= iLo - 1.0 && iSlit <= iHi + 1.0)
      {
        const int k = static_cast<int>(kSlit);
        for (int i = std::max(iLo, static_cast<int>(iSlit) - 1); i <= std::min(iHi, static_cast<int>(iSlit) + 1); ++i)
        {
          if (depthWise(i, k) && needed(i, k))
          {
            s.field[static_cast<size_t>(k) * w + i] = 1.0f;
          }
        }
      }
    }

    for (int dir = -1; dir <= 1; dir += 2)
    {
      // Along depth: the lines are the depth rows k.
      if (pos || dir * light.direction.y >= std::abs(light.direction.x))
      {
        this->DepthRays(rays, uMid, dir, iLo, iHi, pos ? 1.0 : VTK_SLIT_INF);
        int kFirst = dir > 0 ? 0 : nT - 1;
        if (pos)
        {
          // The first depth row beyond the slit, in the sweep's direction.
          kFirst = dir > 0 ? std::max(0, static_cast<int>(std::floor((tL - view.tMin) / dt)) + 1)
                           : std::min(nT - 1, static_cast<int>(std::ceil((tL - view.tMin) / dt)) - 1);
          this->AbsorbFromSlit(rays, look, base, tL, view.tMin + kFirst * dt, dt, dir, true);
        }
        for (int k = kFirst; k >= 0 && k < nT; k += dir)
        {
          const double t = view.tMin + k * dt;
          int i0 = iLo, i1 = iHi;
          if (pos)
          {
            // The wedge's columns, and one more each side (depthWise decides).
            const double half = std::abs(t - tL);
            // (clamped in double: a far slit's wedge does not fit an int)
            i0 = static_cast<int>(std::max<double>(iLo, std::floor((uL - half) / du) - 1));
            i1 = static_cast<int>(std::min<double>(iHi, std::ceil((uL + half) / du) + 1));
          }
          for (int i = i0; i <= i1; ++i)
          {
            if (needed(i, k) && (!pos || depthWise(i, k)))
            {
              s.field[static_cast<size_t>(k) * w + i] = rays.Light(t, i * du);
            }
          }
          this->Absorb(rays, look, base, t, dt, t + dir * dt, true);
        }
      }
      // Along the columns: the lines are the columns i.
      if (pos || dir * light.direction.x > std::abs(light.direction.y))
      {
        const double tLo = view.tMin, tHi = view.tMin + (nT - 1) * dt;
        rays.reachLo = -VTK_SLIT_INF; // (the lines span the volume's whole depth)
        rays.reachHi = VTK_SLIT_INF;
        if (!pos)
        {
          rays.Parallel(light.direction.y / light.direction.x, iLo * du, iHi * du, tLo, tHi,
            dt * opt.lightRaySpacing, uMid);
        }
        else
        {
          const double aNear = dir > 0 ? std::max(iLo * du, uL) : std::min(iHi * du, uL);
          if (dir * ((dir > 0 ? iHi : iLo) * du - uL) <= 0.0)
          {
            continue; // no column lies on this side of the slit
          }
          // (spaced on the volume's far side, not the screen's)
          const double aFar = dir > 0 ? std::max(iHi * du, uVolHi) : std::min(iLo * du, uVolLo);
          double sLo = 1.0, sHi = -1.0;
          for (double a : { aNear, aFar })
          {
            const double da = a - uL;
            if (std::abs(da) < 1e-12)
            {
              sLo = -1.0;
              sHi = 1.0;
              continue;
            }
            for (double t : { tLo, tHi })
            {
              sLo = std::min(sLo, (t - tL) / da);
              sHi = std::max(sHi, (t - tL) / da);
            }
          }
          sLo = std::max(sLo, -1.0);
          sHi = std::min(sHi, 1.0);
          rays.Diverging(uL, tL, sLo, std::max(sLo, sHi), aFar, dt * opt.lightRaySpacing,
            { uMid, tLo, 0.5 * (tLo + tHi) });
        }
        const int beyondSlit = dir > 0 ? static_cast<int>(std::floor(uL / du)) + 1
                                       : static_cast<int>(std::ceil(uL / du)) - 1;
        const int iFirst = pos ? (dir > 0 ? std::max(iLo, beyondSlit) : std::min(iHi, beyondSlit))
                               : (dir > 0 ? iLo : iHi);
        // The volume beside the screen, between the light and the first
        // column: from the slit where it lies in the volume's span, else
        // from the volume's side.
        const double volumeSide = dir > 0 ? uVolLo : uVolHi;
        const bool slitBeside = pos && iFirst != beyondSlit;
        const bool slitInSpan = slitBeside && dir * uL >= dir * volumeSide;
        const bool beside = (!pos || slitBeside) &&
          this->AbsorbBeside(rays, look, base, slitInSpan ? uL : volumeSide, iFirst * du, dir, slitInSpan);
        if (pos && !beside)
        {
          this->AbsorbFromSlit(rays, look, base, uL, iFirst * du, du, dir, false);
        }
        for (int i = iFirst; i >= iLo && i <= iHi; i += dir)
        {
          const double u = i * du;
          for (int k = sparse ? s.colFirst[i] : 0; k <= (sparse ? s.colLast[i] : nT - 1); ++k)
          {
            if (needed(i, k) && (!pos || !depthWise(i, k)))
            {
              s.field[static_cast<size_t>(k) * w + i] = rays.Light(u, view.tMin + k * dt);
            }
          }
          this->Absorb(rays, look, base, u, du, u + dir * du, false);
        }
      }
    }
  }
public:
  /// The plane of perspective row j: the eye, the camera's right vector and
  /// T, the unit direction of the row's centre ray; column i's ray has
  /// lateral slope slope0 + i * slopeStep per unit of t.
  struct FanPlane
  {
    glm::dvec3 T{ 0.0 }, N{ 0.0 };
    double slope0 = 0.0, slopeStep = 0.0;
    double tMin = 0.0, tMax = 0.0;
    // The volume's nearest depth in the plane, behind the eye when the eye
    // is inside the volume's depth range (the samples start at tMin > 0).
    double tBack = 0.0;
    Light light;
  };


  /// The plane of perspective row j, with the slit light's crossing.
  FanPlane FanPlaneOf(int j) const;

  /// True when every perspective row can be lit in one front-to-back pass
  /// (the light ahead of the samples, within 45 degrees, as SinglePass).
  bool PerspectiveSinglePass() const;
  bool FanSinglePass(const FanPlane& f) const;
  bool FanLitFromBehindTheEye(const FanPlane& f) const;

private:
  /// Perspective row j's plane with its samples (columns [iLo, iHi] have some).
  struct Fan
  {
    FanPlane f;
    int nT = 0;                  // depth samples, at t = f.tMin + k dt
    glm::dvec3 eye, rIdx, tIdx;  // index coordinates of the eye, the right vector and T
    int iLo = 0, iHi = -1;
    glm::dvec3 At(double u, double t) const { return eye + u * rIdx + t * tIdx; }
  };

  /// Fills fan and s.colFirst / s.colLast for perspective row j; false when
  /// the row misses the volume (SlitLightPerspective.h).
  bool FanSetUp(int j, Fan& fan, Scratch& s) const;

  /// The view step along column i's ray: dt x sqrt(1 + slope^2).
  double FanStep(const FanPlane& f, int i) const
  {
    const double sl = f.slope0 + i * f.slopeStep;
    return view.dt * std::sqrt(1.0 + sl * sl);
  }

  /// A perspective row, composite (SlitLightPerspective.h).
  template <bool Shade>
  void FanRow(const Fan& fan, float* out, Scratch& s) const;

  /// How a perspective row is lit (FanLightSetUp): by a bundle crossing
  /// its samples, or swept on a grid of nU columns from uLo, spacing apart.
  struct FanLight
  {
    bool single = true;
    double uLo = 0.0, uHi = 0.0, spacing = 1.0;
    int nU = 0;
    int back = 0; // the grid's depth rows behind the fan's first (tBack)
  };
  FanLight FanLightSetUp(const Fan& fan, Scratch& s) const;
  float FanGridLight(const FanLight& fl, const Scratch& s, int k, double u) const;

  /// Column i of a perspective row in index coordinates: sample k at
  /// p0 + k step; L = sqrt(1 + slope^2), its path per unit of t.
  struct FanColumn
  {
    glm::vec3 p0, step;
    double slope, L;
  };
  FanColumn FanColumnOf(const Fan& fan, int i) const;

  /// A perspective row, composite, in three passes (SlitLightFan.h): the
  /// view rays, the light reaching what they see, then its light.
  void FanFast(const Fan& fan, float* out, Scratch& s) const;
  template <Shading H, bool Positional, typename Acc>
  void FanPasses(const Fan& fan, float* out, Scratch& s) const;
  template <typename E>
  void FanViewPass(const Fan& fan, const E& em, Scratch& s) const;
  void FanLightPass(const Fan& fan, Scratch& s) const;
  template <Shading H, bool Positional, typename Acc>
  void FanComposite(const Fan& fan, detail::Emitter<Incident::Swept, H, Positional>& em, Scratch& s) const;
  template <Shading H, bool Positional>
  void FanColumnShader(const FanPlane& f, const FanColumn& col, detail::Shader<H, Positional>& shader,
    FillLights& colFill) const;

  /// A perspective row, projection blend modes (SlitLightProjection.h).
  void FanProject(const Fan& fan, float* out, Scratch& s) const;

  /// The slice plane at index height z (false: outside the volume).
  bool PlaneAt(double z, detail::Plane& plane) const
  {
    const int nz = vol->dims[2];
    // Rounding at the end slices (1e-6, as Density's faces: an origin of 1e7
    // puts the top row 2e-9 outside); a lone slice is one voxel thick.
    const double tol = 1e-6 + detail::LoneHalf(nz);
    if (!(z >= -tol && z <= nz - 1 + tol))
    {
      return false;
    }
    plane.vol = vol;
    double zc = std::min(std::max(z, 0.0), static_cast<double>(nz - 1));
    if (std::abs(zc - std::round(zc)) < 1e-7)
    {
      zc = std::round(zc); // on a slice (to rounding): one slice to read, not two
    }
    plane.k0 = std::min(static_cast<int>(zc), std::max(nz - 2, 0));
    plane.k1 = std::min(plane.k0 + 1, nz - 1);
    plane.f = static_cast<float>(zc - plane.k0);
    plane.z = zc;
    return true;
  }
};

} // namespace slitlight

#include "SlitLightComposite.h"   // Renderer's front-to-back pass
#include "SlitLightPerspective.h" // Renderer's perspective rows
#include "SlitLightFan.h"         // Renderer's perspective rows, composite, fast
#include "SlitLightProjection.h"  // Renderer's blend modes other than composite
#include "SlitLightComponents.h"  // Renderer's several weighted components

#endif
