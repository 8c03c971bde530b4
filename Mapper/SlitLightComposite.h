// SlitLightComposite.h: section 3.3's front-to-back pass over one slice
// plane of a parallel view, specialised at compile time for the terms the
// scene turns on (a term that is off costs nothing: no branch per voxel, no
// gradient, no pow). Included at the end of SlitLightKernel.h.
//
// The two arrays of the paper: ABSORP_PATH1, the transmittance of every
// light ray up to the current line of voxels (a RayBundle, or one value per
// column for light along the view), and ABSORP_PATH2, the transmittance of
// every view ray (per image column), with the colour each has gathered.
#ifndef SlitLightComposite_h
#define SlitLightComposite_h

#include "SlitLightShader.h"

#include <cstdint>
#include <cstring>

namespace slitlight
{

namespace detail
{
/// e^x for x <= 0 to about 2e-7 relative, inlinable: the light rays need one
/// per ray per line of voxels.
SLITLIGHT_INLINE float FastExp(float x)
{
  if (!(x > -87.0f))
  {
    return 0.0f; // (also NaN) beyond float's normal range: no denormals
  }
  const float n = std::floor(x * 1.44269504f + 0.5f);
  const float r = x - n * 0.693145751953125f - n * 1.428606765330187e-06f;
  // e^r on [-ln2/2, ln2/2]: Taylor to degree 6.
  const float p = 1.0f +
    r * (1.0f + r * (0.5f + r * (1.0f / 6 + r * (1.0f / 24 + r * (1.0f / 120 + r * (1.0f / 720))))));
  int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

/// x clamped to [0, hi], NaN to 0.
template <typename Real>
SLITLIGHT_INLINE Real ClampTo(Real x, Real hi)
{
  const Real lo = x > Real(0) ? x : Real(0);
  return lo < hi ? lo : hi;
}
#if SLITLIGHT_SSE2
/// The same in two instructions (GCC compiled the float one above to a
/// compare and three masks per bound): maxss gives its second operand for
/// NaN, minss its second when not less.
SLITLIGHT_INLINE float ClampTo(float x, float hi)
{
  return _mm_cvtss_f32(_mm_min_ss(_mm_max_ss(_mm_set_ss(x), _mm_setzero_ps()), _mm_set_ss(hi)));
}
#endif

/// In-plane lookups of the density and its gradient for one plane (for a
/// tilted plane, in the two slices around the current sample: AtZ).
template <Sampling S>
struct SliceLookup
{
  const Volume* vol = nullptr;
  size_t slice = 0, blocks = 0; // voxels per slice, blocks per slice
  int nz = 1, kCur = -1;
  float zMax = 0.0f;
  const float *d0 = nullptr, *d1 = nullptr; // the plane's two slices (the same for OnSlice)
  const float *g0 = nullptr, *g1 = nullptr; // their gradients (3 per voxel), or null: from the densities
  int gk0 = 0, gk1 = 0;                     // the gradient's two slices (nearest densities: not d0's)
  const float *c0 = nullptr, *c1 = nullptr; // their colours (Volume::colour), or null
  float f = 0.0f;                           // weight of d1
  int nx = 1, ny = 1;
  int di = 0, dj = 0;                       // offsets to the next voxel in x and y (0 for one voxel)
  float xMax = 0.0f, yMax = 0.0f;
  int iLast = 0, jLast = 0; // the last cells' first voxels
  float lo[3] = { 0.0f }, hi[3] = { 0.0f }; // the volume's extent, to rounding (Inside)
  double z = 0.0;                           // the plane's index height (region tests)
  const unsigned char *occ0 = nullptr, *occ1 = nullptr; // the slices' EmptyRadius (null: no skipping)
  const unsigned char *run0 = nullptr, *run1 = nullptr; // the slices' RunAhead (null: none)
  int bx = 0;
  bool freeNearest = false; // a tilted plane of nearest-neighbour densities (Volume::nearest)

  void SetUp(const Plane& plane)
  {
    const Volume& v = *plane.vol;
    vol = &v;
    freeNearest = S == Sampling::Free && v.nearest;
    slice = static_cast<size_t>(v.dims[0]) * v.dims[1];
    blocks = static_cast<size_t>(v.blocks[0]) * v.blocks[1];
    nz = v.dims[2];
    zMax = static_cast<float>(nz - 1);
    kCur = -1;
    nx = v.dims[0];
    ny = v.dims[1];
    di = v.dims[0] > 1 ? 1 : 0;
    dj = v.dims[1] > 1 ? v.dims[0] : 0;
    xMax = static_cast<float>(v.dims[0] - 1);
    yMax = static_cast<float>(v.dims[1] - 1);
    iLast = std::max(v.dims[0] - 2, 0);
    jLast = std::max(v.dims[1] - 2, 0);
    for (int a = 0; a < 3; ++a)
    {
      // (1e-4: float rounding at 256; a lone sample is one voxel thick)
      const float margin = 1e-4f + static_cast<float>(LoneHalf(v.dims[a]));
      lo[a] = -margin;
      hi[a] = static_cast<float>(v.dims[a] - 1) + margin;
    }
    z = plane.z;
    f = plane.f;
    int k0 = plane.k0, k1 = plane.k1;
    if (S == Sampling::Nearest)
    {
      k0 = k1 = f < 0.5f ? plane.k0 : plane.k1;
    }
    d0 = v.density + k0 * slice;
    d1 = v.density + k1 * slice;
    if (v.emptyRadius)
    {
      bx = v.blocks[0];
      occ0 = v.emptyRadius + k0 * blocks;
      occ1 = v.emptyRadius + (S == Sampling::Between ? k1 : k0) * blocks; // the slices read
      if (v.runAhead)
      {
        run0 = v.runAhead + k0 * blocks;
        run1 = v.runAhead + (S == Sampling::Between ? k1 : k0) * blocks;
      }
      // Every ray reads its slice's maps at random columns: ask for all of
      // them now (a miss on them was the costliest load of a plane).
      for (size_t b = 0; b < blocks; b += 64)
      {
        for (const unsigned char* map : { occ0, occ1, run0, run1 })
        {
          if (map)
          {
            SLITLIGHT_PREFETCH(map + b);
          }
        }
      }
    }
    g0 = v.gradient ? v.gradient + 3 * plane.k0 * slice : nullptr;
    g1 = v.gradient ? v.gradient + 3 * plane.k1 * slice : nullptr;
    gk0 = plane.k0;
    gk1 = plane.k1;
    c0 = v.colour ? v.colour + 3 * k0 * slice : nullptr; // (the density's slices: nearest too)
    c1 = v.colour ? v.colour + 3 * k1 * slice : nullptr;
  }

  /// A tilted plane: the slices around index height z become the plane's.
  SLITLIGHT_INLINE void AtZ(float z)
  {
    const float zc = std::min(std::max(z, 0.0f), zMax);
    const int k = std::min(static_cast<int>(zc), std::max(nz - 2, 0));
    f = zc - k;
    if (k != kCur)
    {
      kCur = k;
      const int k1 = std::min(k + 1, nz - 1);
      d0 = vol->density + k * slice;
      d1 = vol->density + k1 * slice;
      g0 = vol->gradient ? vol->gradient + 3 * k * slice : nullptr;
      g1 = vol->gradient ? vol->gradient + 3 * k1 * slice : nullptr;
      gk0 = k;
      gk1 = k1;
      c0 = vol->colour ? vol->colour + 3 * k * slice : nullptr;
      c1 = vol->colour ? vol->colour + 3 * k1 * slice : nullptr;
      if (vol->emptyRadius)
      {
        occ0 = vol->emptyRadius + k * blocks;
        occ1 = vol->emptyRadius + k1 * blocks;
      }
    }
  }

  /// Whether index point p lies within the volume (in z for a tilted plane only).
  template <typename Point>
  SLITLIGHT_INLINE bool Inside(const Point& p) const
  {
    return p.x >= lo[0] && p.y >= lo[1] && p.x <= hi[0] && p.y <= hi[1] &&
      (S != Sampling::Free || (p.z >= lo[2] && p.z <= hi[2]));
  }

  /// Narrows [bLo, bHi] on the line l0 + b perB (index coordinates) to the
  /// part inside the volume that may cross an occupied block: the light
  /// rays beyond it absorb nothing. False: no such part. (A tilted plane's
  /// line is only clipped.)
  template <typename Real>
  bool OccupiedSpan(const glm::vec<3, Real>& l0, const glm::vec<3, Real>& perB, Real& bLo,
    Real& bHi) const
  {
    for (int a = 0; a < (S == Sampling::Free ? 3 : 2); ++a)
    {
      if (perB[a] == Real(0))
      {
        if (!(l0[a] >= lo[a] && l0[a] <= hi[a]))
        {
          return false;
        }
        continue;
      }
      const Real b0 = (lo[a] - l0[a]) / perB[a], b1 = (hi[a] - l0[a]) / perB[a];
      bLo = std::max(bLo, std::min(b0, b1));
      bHi = std::min(bHi, std::max(b0, b1));
    }
    if (S == Sampling::Free || !occ0 || !(bLo <= bHi))
    {
      return bLo <= bHi;
    }
    const glm::vec3 per = PerStep(glm::vec3(perB));
    // (a tenth of a voxel: the rounding of the exits below, and a ray per
    // side more from Band)
    const Real margin = Real(0.1) / std::max(std::abs(perB.x), std::abs(perB.y));
    const Real first = this->FirstOccupied(l0, perB, bLo, bHi, per, margin);
    if (first > bHi)
    {
      return false;
    }
    bHi = std::min(bHi, this->FirstOccupied(l0, perB, bHi, first, -per, -margin) + margin);
    bLo = std::max(bLo, first - margin);
    return true;
  }

  /// The first b from `from` towards `to` where the line may be in an
  /// occupied block (beyond `to`: none), stepping from square of empty
  /// blocks to square; per: the reciprocal of perB (negated backwards),
  /// nudge: a step across a square's edge.
  template <typename Real>
  Real FirstOccupied(const glm::vec<3, Real>& l0, const glm::vec<3, Real>& perB, Real from, Real to,
    const glm::vec3& per, Real nudge) const
  {
    Real b = from;
    while ((to - b) * nudge >= Real(0))
    {
      const glm::vec<3, Real> p = l0 + b * perB;
      const Cell c = this->Locate(p.x, p.y);
      const int r = this->Radius(c);
      if (r == 0)
      {
        return b;
      }
      const Real next = b + static_cast<Real>(this->SquareExit(c, r - 1, per)) * (nudge > 0 ? 1 : -1) + Real(1e-3) * nudge;
      if (next == b)
      {
        // On a square's edge far from the origin the nudge is below b's
        // rounding (float beyond about 1000 voxels): the walk would stand
        // still for ever. Occupied is the safe answer (the line is sampled).
        return b;
      }
      b = next;
    }
    return b;
  }

  /// Where (x, y) falls: the clamped position, its cell's first voxel and
  /// the weights of the cell's far corners.
  struct Cell
  {
    float x, y, fx, fy;
    int i, j;
    size_t at;
  };

  /// Locate in two steps, for a loop that may skip before it interpolates:
  /// Place (the clamped position and the cell) then Weigh (the rest).
  SLITLIGHT_INLINE Cell Place(float x, float y) const
  {
    Cell c;
    c.x = ClampTo(x, xMax);
    c.y = ClampTo(y, yMax);
    c.i = std::min(static_cast<int>(c.x), iLast);
    c.j = std::min(static_cast<int>(c.y), jLast);
    return c;
  }

  SLITLIGHT_INLINE void Weigh(Cell& c) const
  {
    c.fx = c.x - c.i;
    c.fy = c.y - c.j;
    c.at = static_cast<size_t>(c.j) * nx + c.i;
  }

  /// (Real: the precision of the position and of the weights' subtraction.)
  template <typename Real>
  SLITLIGHT_INLINE Cell Locate(Real x, Real y) const
  {
    Cell c;
    const Real cx = ClampTo(x, static_cast<Real>(xMax)), cy = ClampTo(y, static_cast<Real>(yMax));
    c.x = static_cast<float>(cx);
    c.y = static_cast<float>(cy);
    c.i = std::min(static_cast<int>(cx), iLast);
    c.j = std::min(static_cast<int>(cy), jLast);
    c.fx = static_cast<float>(cx - c.i);
    c.fy = static_cast<float>(cy - c.j);
    c.at = static_cast<size_t>(c.j) * nx + c.i;
    return c;
  }

  /// The index in a slice's block maps of the block a cell lies in.
  SLITLIGHT_INLINE size_t BlockAt(const Cell& c) const
  {
    return static_cast<size_t>(c.j >> BlockShift) * bx + (c.i >> BlockShift);
  }

  /// The empty-space distance of the block a cell lies in (0: occupied).
  SLITLIGHT_INLINE int Radius(const Cell& c) const
  {
    const size_t at = this->BlockAt(c);
    return (S == Sampling::Between || S == Sampling::Free) ? std::min(occ0[at], occ1[at]) : occ0[at];
  }

  /// The first sample after k (at cell c, in a block at distance r > 0)
  /// that may lie outside the square of empty blocks around c's: the ray's
  /// exit from it.
  SLITLIGHT_INLINE int Skip(int k, int r, const Cell& c) const
  {
    float steps = this->SquareExit(c, r - 1);
    if (run0 && r > RunReach)
    {
      // Or the exit from the strip of empty blocks ahead, if further (the
      // ray lies in both empty regions up to its exit from either).
      const size_t at = this->BlockAt(c);
      const int n = S == Sampling::Between ? std::min(run0[at], run1[at]) : run0[at];
      steps = std::max(steps, this->StripExit(c, n));
    }
    return After(k, steps);
  }

  /// The samples from c to the ray's exit from the strip of n blocks
  /// (RunAhead, with the RunReach blocks on either side and at its ends).
  SLITLIGHT_INLINE float StripExit(const Cell& c, int n) const
  {
    const int a = c.i >> BlockShift, b = c.j >> BlockShift;
    int lo[2] = { a - RunReach, b - RunReach }, hi[2] = { a + RunReach + 1, b + RunReach + 1 };
    (vol->runSign > 0 ? hi : lo)[vol->runAxis] += vol->runSign * (n - 1);
    return this->BoxExit(c, lo, hi, perStep);
  }

  /// The samples from c to the ray's exit from the square of blocks within
  /// reach of c's (by the clamped position, which moves no faster); per:
  /// the reciprocal of the ray's step, perStep for the view rays.
  SLITLIGHT_INLINE float SquareExit(const Cell& c, int reach) const
  {
    return this->SquareExit(c, reach, perStep);
  }
  SLITLIGHT_INLINE float SquareExit(const Cell& c, int reach, const glm::vec3& per) const
  {
    const int a = c.i >> BlockShift, b = c.j >> BlockShift;
    const int lo[2] = { a - reach, b - reach }, hi[2] = { a + reach + 1, b + reach + 1 };
    return this->BoxExit(c, lo, hi, per);
  }

  /// The samples from c to the ray's exit from blocks [lo, hi) in x and y.
  static SLITLIGHT_INLINE float BoxExit(const Cell& c, const int lo[2], const int hi[2], const glm::vec3& per)
  {
    const float size = static_cast<float>(1 << BlockShift);
    return std::min(
      Exit(c.x, per.x, lo[0] * size, hi[0] * size), Exit(c.y, per.y, lo[1] * size, hi[1] * size));
  }

  /// The ray's exit from [lo, hi) along one axis, in samples (per: the
  /// reciprocal of its step along it).
  static SLITLIGHT_INLINE float Exit(float q, float per, float lo, float hi)
  {
    if (per > 0.0f)
    {
      return (hi - q) * per;
    }
    return per < 0.0f ? (lo - q) * per : std::numeric_limits<float>::infinity();
  }

  /// The first sample after k that may lie beyond an exit `steps` samples
  /// away, rounded down a little so that no sample inside is missed.
  static SLITLIGHT_INLINE int After(int k, float steps)
  {
    const float whole = steps * (1.0f - 1e-5f) - 1e-4f; // (truncated: floor where it counts, >= 1)
    return k + 1 + (whole >= 1.0f ? (whole < 1e8f ? static_cast<int>(whole) : 100000000) : 0);
  }

  /// Asks for the voxels the sample two steps on from c will read (the
  /// rays run across the slice rows: a new row each step, from L3 or memory).
  SLITLIGHT_INLINE void PrefetchAhead(const Cell& c) const
  {
    if (S != Sampling::Free)
    {
      this->PrefetchCell(static_cast<std::ptrdiff_t>(c.at) + ahead);
      if (S == Sampling::OnSlice && next != 0)
      {
        // The next plane's rays pass nearly the same cells a slice on.
        this->PrefetchCell(static_cast<std::ptrdiff_t>(c.at) + next);
      }
    }
  }
  std::ptrdiff_t ahead = 0; // two steps in voxels, rounded
  std::ptrdiff_t next = 0;  // voxels to the next plane's slice (0: none)

  /// The density and gradient rows of the cell whose first voxel is `at`
  /// voxels past d0.
  SLITLIGHT_INLINE void PrefetchCell(std::ptrdiff_t at) const
  {
    SLITLIGHT_PREFETCH(d0 + at);
    SLITLIGHT_PREFETCH(d0 + at + dj);
    if (g0)
    {
      SLITLIGHT_PREFETCH(g0 + 3 * at);
      SLITLIGHT_PREFETCH(g0 + 3 * (at + dj));
    }
  }

  /// The next plane's slice, one on from slice k along the rows' z step.
  void SetNext(int k, double rowStepZ)
  {
    const int step = rowStepZ > 0.0 ? 1 : -1;
    next = k + step >= 0 && k + step < nz ? step * static_cast<std::ptrdiff_t>(slice) : 0;
  }

  /// The view rays' step (index units per sample) for the skips: its reciprocal.
  void SetStep(const glm::vec3& d)
  {
    perStep = PerStep(d);
    ahead = static_cast<std::ptrdiff_t>(std::lround(2.0f * d.y)) * nx + std::lround(2.0f * d.x);
  }
  /// A component below 1e-12 of the largest is rounding noise (an
  /// axis-aligned line of a resliced grid): 0, no exit along it. Its
  /// reciprocal (1e16) made a line lying on a block boundary exit at once,
  /// every time, and FirstOccupied crept along it by nudges (540 million
  /// steps a frame for a side light at elevation 30: 13 s).
  static SLITLIGHT_INLINE glm::vec3 PerStep(const glm::vec3& d)
  {
    const float noise = 1e-12f * std::max(std::max(std::abs(d.x), std::abs(d.y)), std::abs(d.z));
    auto per = [noise](float c) { return std::abs(c) > noise ? 1.0f / c : 0.0f; };
    return glm::vec3(per(d.x), per(d.y), per(d.z));
  }
  glm::vec3 perStep{ 0.0f };

  /// Skip for a tilted plane (sample k at cell c, index height z): the
  /// square of empty blocks holds in the widest slab of slices around that
  /// says so (SlabRadius), else in the two slices of the plane's cell; the
  /// ray leaves at its exit from the square or from the slab's heights.
  SLITLIGHT_INLINE int SkipTilted(const Cell& c, float z, int k) const
  {
    const size_t at = this->BlockAt(c);
    int reach = std::min(occ0[at], occ1[at]) - 1; // empty blocks on every side
    float zLo = static_cast<float>(kCur), zHi = kCur + 1.0f; // the cell's heights
    const unsigned char* slabs[2] = { vol->slabRadius, vol->nearRadius };
    const int halves[2] = { SlabHalf, NearHalf };
    for (int n = 0; n < 2 && nz > 1; ++n)
    {
      const int r = slabs[n][kCur * blocks + at];
      if (r > 0)
      {
        reach = r - 1;
        zLo = static_cast<float>(std::max(0, kCur - halves[n]));
        zHi = static_cast<float>(std::min(nz - 1, kCur + 1 + halves[n]));
        break;
      }
    }
    float steps = this->SquareExit(c, reach);
    if (nz > 1)
    {
      steps = std::min(steps, Exit(std::min(std::max(z, 0.0f), zMax), perStep.z, zLo, zHi));
    }
    return After(k, steps);
  }

  SLITLIGHT_INLINE float Density(const Cell& c) const
  {
    if (S == Sampling::Nearest)
    {
      return d0[this->NearestAt(c)];
    }
    if (S == Sampling::Free && freeNearest)
    {
      return (f < 0.5f ? d0 : d1)[this->NearestAt(c)]; // the nearest of the two slices' voxels
    }
    const float a = this->Bilinear(d0, c);
    return S == Sampling::OnSlice ? a : Lerp(a, this->Bilinear(d1, c), f);
    // (Between and Free: linear between the two slices)
  }

  /// The voxel of a slice nearest to c (its cell [n - 0.5, n + 0.5) holds c).
  SLITLIGHT_INLINE size_t NearestAt(const Cell& c) const
  {
    return static_cast<size_t>(c.y + 0.5f) * nx + static_cast<size_t>(c.x + 0.5f);
  }

  SLITLIGHT_INLINE float Bilinear(const float* d, const Cell& c) const
  {
    const float* p = d + c.at;
    return Lerp(Lerp(p[0], p[di], c.fx), Lerp(p[dj], p[dj + di], c.fx), c.fy);
  }

  /// The interpolated gradient in index units (trilinear between the
  /// plane's two slices, also for nearest-neighbour densities).
  SLITLIGHT_INLINE vec4a Gradient(const Cell& c) const
  {
    if (!g0)
    {
      const vec4a a = this->Differences(gk0, c);
      return S == Sampling::OnSlice ? a : Lerp4(a, this->Differences(gk1, c), f);
    }
    const vec4a a = this->Bilinear3(g0, c);
    return S == Sampling::OnSlice ? a : Lerp4(a, this->Bilinear3(g1, c), f);
  }

  /// Slice k's gradient at c from the densities: the cell's corners'
  /// VoxelDifferences, interpolated as Bilinear3 interpolates stored ones
  /// (the same floats, without a gradient volume).
  SLITLIGHT_INLINE vec4a Differences(int k, const Cell& c) const
  {
    const float* s = vol->density + k * slice;
    const std::ptrdiff_t r = nx;
    if (c.i > 0 && c.i + 2 < nx && c.j > 0 && c.j + 2 < ny && k > 0 && k + 1 < nz)
    {
      // Inside: every difference is over two voxels (VoxelDifferences' x 0.5f).
      const float* p = s + c.at;
      return Lerp4(Lerp4(this->Inner(p, 0, k, c.i, c.j), this->Inner(p, 1, k, c.i + 1, c.j), c.fx),
        Lerp4(this->Inner(p, r, k, c.i, c.j + 1), this->Inner(p, r + 1, k, c.i + 1, c.j + 1), c.fx), c.fy);
    }
    const Neighbours nb = NeighbourSlices(vol->density, static_cast<std::ptrdiff_t>(slice), k, nz);
    const int i1 = c.i + di, j1 = c.j + (dj ? 1 : 0);
    const vec4a a = Lerp4(Border(s, nb, c.i, c.j), Border(s, nb, i1, c.j), c.fx);
    return Lerp4(a, Lerp4(Border(s, nb, c.i, j1), Border(s, nb, i1, j1), c.fx), c.fy);
  }

  /// The differences at voxel p + o, (i, j) of slice k, inside the volume
  /// (named functions, not lambdas: see Bilinear3).
  SLITLIGHT_INLINE vec4a Inner(const float* p, std::ptrdiff_t o, int k, int i, int j) const
  {
    const std::ptrdiff_t r = nx, z = static_cast<std::ptrdiff_t>(slice);
    const vec4a v((p[o + 1] - p[o - 1]) * 0.5f, (p[o + r] - p[o - r]) * 0.5f, (p[o + z] - p[o - z]) * 0.5f, 0.0f);
    if (v.x * v.x + v.y * v.y + v.z * v.z > FlatSquared)
    {
      return v;
    }
    if (i >= GradientReach && i < nx - GradientReach && j >= GradientReach && j < ny - GradientReach &&
      k >= GradientReach && k < nz - GradientReach)
    {
      float g[3];
      InteriorFlatDirection(p + o, r, z, g);
      return vec4a(g[0], g[1], g[2], 0.0f);
    }
    const Neighbours nb = NeighbourSlices(vol->density, z, k, nz);
    return this->Border(vol->density + k * z, nb, i, j);
  }

  /// The differences at voxel (i, j) of slice s, anywhere.
  SLITLIGHT_INLINE vec4a Border(const float* s, const Neighbours& nb, int i, int j) const
  {
    float g[3];
    VoxelDifferences(s, nb, nx, ny, i, j, g);
    return vec4a(g[0], g[1], g[2], 0.0f);
  }

  /// The interpolated colour of dependent components (c0 set): as the
  /// gradient, or the nearest voxel's for nearest-neighbour densities.
  SLITLIGHT_INLINE vec4a Colour(const Cell& c) const
  {
    if (S == Sampling::Nearest)
    {
      return Load4(c0 + 3 * this->NearestAt(c));
    }
    if (S == Sampling::Free && freeNearest)
    {
      return Load4((f < 0.5f ? c0 : c1) + 3 * this->NearestAt(c));
    }
    const vec4a a = this->Bilinear3(c0, c);
    return S == Sampling::OnSlice ? a : Lerp4(a, this->Bilinear3(c1, c), f);
  }

  /// One slice's gradient at c (named functions, not lambdas: GCC left a
  /// lambda here out of line). Each corner is read as four floats, its xyz
  /// and the next voxel's x (the gradient array has a float of padding), so
  /// the three components interpolate together.
  /// (The fourth lane holds a neighbour's x: ignore it.)
  SLITLIGHT_INLINE vec4a Bilinear3(const float* g, const Cell& c) const
  {
    const float* p = g + 3 * c.at;
    const int i3 = 3 * di, j3 = 3 * dj;
    const vec4a a = Lerp4(Load4(p), Load4(p + i3), c.fx);
    const vec4a b = Lerp4(Load4(p + j3), Load4(p + j3 + i3), c.fx);
    return Lerp4(a, b, c.fy);
  }
};

/// A sample's table entry, or -1 where nothing absorbs or returns light
/// (empty, or cut away by cropping or clipping).
struct Entries
{
  const Region* region = nullptr; // null: nothing is cut away
  const unsigned char* empty = nullptr;
  float scale = 0.0f; // the tables' size - 1

  template <Sampling S, typename Point>
  SLITLIGHT_INLINE int Of(
    const SliceLookup<S>& look, const typename SliceLookup<S>::Cell& c, const Point& p) const
  {
    if (region && !region->Visible(p.x, p.y, S == Sampling::Free ? p.z : look.z))
    {
      return -1;
    }
    const int idx = static_cast<int>(ClampTo(look.Density(c), 1.0f) * scale + 0.5f);
    return empty[idx] ? -1 : idx;
  }
};

/// Lit samples of a plane's view rays waiting for their Phong weights, in
/// the order they were met: Shader::PhongN shades them four at a time.
template <typename Acc>
struct LitBatch
{
  static constexpr int Size = 16; // (a multiple of 4)
  vec4a g[Size];                  // index gradients (0 where unlit)
  float u[Size] = {}, t[Size] = {}; // positions in the plane (positional light only)
  float incident[Size];
  float go[Size];           // gradient opacity factors (1 without)
  vec4a colour[Size];       // dependent components: the samples' colours
  bool coloured = false;    // colour holds them
  int idx[Size], ray[Size]; // table entries, view rays
  Acc T[Size];              // each view ray's transmittance in front of the sample
  int n = 0;
};

/// One sample of table entry idx lit by `incident` (equations 3-7): the
/// light it returns towards the viewer is added to the view ray through what
/// lies in front of it, then the view ray is attenuated (ABSORP_PATH2).
template <Incident I, Shading H, bool Positional>
struct Emitter
{
  Shader<H, Positional> shader;
  const float* viewAlpha = nullptr;
  const SampleLight* sampleLight = nullptr;
  const FillLights* fill = nullptr; // null: none (they need the gradient of unlit samples too)
  const GradientOpacity* go = nullptr; // null: none

  /// The gradient opacity factor of index gradient g (with go only).
  SLITLIGHT_INLINE float OpacityFactor(const vec4a& g) const
  {
    const vec4a v = shader.toView[0] * g.x + shader.toView[1] * g.y + shader.toView[2] * g.z;
    return go->Factor(v.x * v.x + v.y * v.y + v.z * v.z);
  }

  /// Adds the sample to view ray `ray`, its reflection (shading on)
  /// worked out later in Flush; the view ray's transmittance is updated
  /// now, so that termination sees it at once.
  /// Returns the sample's gradient opacity factor (1 without). scale
  /// multiplies the opacity and all the sample returns (a perspective
  /// ray's step is longer than the tables' by its slope).
  template <typename Acc, typename Look>
  SLITLIGHT_INLINE float Defer(LitBatch<Acc>& b, std::vector<ViewRay<Acc>>& rays, int ray, int idx,
    float incident, const Look& look, const typename Look::Cell& c, float u, float t,
    float scale = 1.0f) const
  {
    ViewRay<Acc>& r = rays[ray];
    const bool gradient = go || (H != Shading::Off && (incident > 0.0f || fill));
    const vec4a g = gradient ? look.Gradient(c) : vec4a(0.0f);
    const float factor = (go ? this->OpacityFactor(g) : 1.0f) * scale;
    if (H == Shading::Off)
    {
      if (look.c0)
      {
        const vec4a colour = look.Colour(c);
        this->Emit(r, r.T, idx, incident, glm::vec2(0.0f), factor, &colour);
      }
      else
      {
        this->Emit(r, r.T, idx, incident, glm::vec2(0.0f), factor);
      }
      r.T *= Acc(1) - factor * viewAlpha[idx];
      return factor;
    }
    const int k = b.n++;
    b.g[k] = g;
    b.go[k] = factor;
    if (look.c0)
    {
      b.colour[k] = look.Colour(c);
    }
    b.coloured = look.c0 != nullptr;
    if (Positional)
    {
      b.u[k] = u;
      b.t[k] = t;
    }
    b.incident[k] = incident;
    b.idx[k] = idx;
    b.ray[k] = ray;
    b.T[k] = r.T;
    r.T *= Acc(1) - factor * viewAlpha[idx];
    if (b.n == b.Size)
    {
      this->Flush(b, rays);
    }
    return factor;
  }

  /// The deferred samples' light, added to their view rays in order.
  template <typename Acc>
  void Flush(LitBatch<Acc>& b, std::vector<ViewRay<Acc>>& rays) const
  {
    if (H == Shading::Off)
    {
      return;
    }
    for (int k = b.n; k % 4 != 0; ++k)
    {
      b.g[k] = vec4a(0.0f); // (unused lanes)
      b.u[k] = b.t[k] = 0.0f;
    }
    alignas(16) float wx[LitBatch<Acc>::Size], wy[LitBatch<Acc>::Size];
    shader.PhongN(b.g, b.u, b.t, (b.n + 3) / 4 * 4, wx, wy);
    for (int k = 0; k < b.n; ++k)
    {
      this->Emit(rays[b.ray[k]], b.T[k], b.idx[k], b.incident[k], glm::vec2(wx[k], wy[k]), b.go[k],
        b.coloured ? &b.colour[k] : nullptr);
    }
    if (fill)
    {
      for (int k = 0; k < b.n; ++k)
      {
        this->EmitFill(rays[b.ray[k]], b.T[k] * b.go[k], b.idx[k], b.g[k], b.coloured ? &b.colour[k] : nullptr);
      }
    }
    b.n = 0;
  }

  /// The unshadowed fill lights' reflection of a sample with index gradient
  /// g (colour: dependent components' colour, which tints the diffuse term).
  template <typename Acc>
  void EmitFill(ViewRay<Acc>& ray, Acc T, int idx, const vec4a& g, const vec4a* colour) const
  {
    vec4a d, sp;
    shader.Fill(*fill, g, d, sp);
    const SampleLight& sl = sampleLight[idx];
    const vec4a e = colour ? d * sl.fillDiffuse * *colour + sp * sl.fillSpecular
                           : d * sl.fillDiffuse + sp * sl.fillSpecular;
    ray.r += T * e.x;
    ray.g += T * e.y;
    ray.b += T * e.z;
  }

  /// The light of entry idx with Phong weights w and gradient opacity
  /// factor, through transmittance T, into ray. colour (dependent
  /// components; the tables are white then) tints all but the specular term.
  template <typename Acc>
  SLITLIGHT_INLINE void Emit(ViewRay<Acc>& ray, Acc T, int idx, float incident, const glm::vec2& w,
    float factor, const vec4a* colour = nullptr) const
  {
    const SampleLight& sl = sampleLight[idx];
    if (colour)
    {
      this->EmitTinted(ray, T, sl, incident, w, factor, *colour);
      return;
    }
    vec4a lit = sl.scatter;
    if (H != Shading::Off && incident > 0.0f)
    {
      lit += w.x * sl.diffuse;
      if (H == Shading::Phong)
      {
        lit += w.y * sl.specular;
      }
    }
    const vec4a e = factor * (incident * lit + sl.ambient);
    ray.r += T * e.x;
    ray.g += T * e.y;
    ray.b += T * e.z;
  }

  /// Emit's light tinted by a sample's colour: scattering, diffuse and
  /// ambient times the colour, the specular highlight not (as VTK).
  template <typename Acc>
  SLITLIGHT_INLINE void EmitTinted(ViewRay<Acc>& ray, Acc T, const SampleLight& sl, float incident,
    const glm::vec2& w, float factor, const vec4a& colour) const
  {
    vec4a tinted = sl.scatter, specular(0.0f);
    if (H != Shading::Off && incident > 0.0f)
    {
      tinted += w.x * sl.diffuse;
      if (H == Shading::Phong)
      {
        specular = w.y * sl.specular;
      }
    }
    const vec4a e = factor * ((incident * tinted + sl.ambient) * colour + incident * specular);
    ray.r += T * e.x;
    ray.g += T * e.y;
    ray.b += T * e.z;
  }
};

/// The view rays' colour and transmittance, columns [iLo, iHi], into s.
template <typename Acc>
void StoreViewRays(const std::vector<ViewRay<Acc>>& rays, int iLo, int iHi, Scratch& s)
{
  for (int i = iLo; i <= iHi; ++i)
  {
    const ViewRay<Acc>& ray = rays[i - iLo];
    s.color[3 * i] = static_cast<float>(ray.r);
    s.color[3 * i + 1] = static_cast<float>(ray.g);
    s.color[3 * i + 2] = static_cast<float>(ray.b);
    s.viewT[i] = static_cast<float>(ray.T);
  }
}
} // namespace detail

template <Incident I, Shading H, bool Positional>
SLITLIGHT_INLINE detail::Emitter<I, H, Positional> Renderer::MakeEmitter() const
{
  detail::Emitter<I, H, Positional> em;
  detail::Shader<H, Positional>& shader = em.shader;
  const glm::mat3 toView(view.gradientToView);
  for (int c = 0; c < 3; ++c)
  {
    shader.toView[c] = vec4a(toView[c], 0.0f);
  }
  if (H != Shading::Off)
  {
    shader.lightDir = light.toLight;
    shader.halfDir = detail::HalfVector(light.toLight, glm::vec3(0.0f, -1.0f, 0.0f));
    shader.lightPos = glm::vec2(light.position);
    shader.power = refl.power;
    if (H == Shading::Phong && !lookup->pow.empty())
    {
      shader.powTable = lookup->pow.data();
      shader.powSize = static_cast<int>(lookup->pow.size());
    }
  }
  em.viewAlpha = tab->viewAlpha.data();
  em.sampleLight = lookup->sampleLight.data();
  em.fill = H != Shading::Off && fill.count > 0 ? &fill : nullptr;
  em.go = go.table ? &go : nullptr;
  return em;
}

inline detail::Entries Renderer::MakeEntries() const
{
  detail::Entries e;
  e.region = vol->region.active ? &vol->region : nullptr;
  e.empty = tab->empty.data();
  e.scale = static_cast<float>(tab->size - 1);
  return e;
}

template <Sampling S, typename Real>
void Renderer::AbsorbLine(RayBundle& rays, detail::SliceLookup<S>& look,
  const glm::vec<3, Real>& l0, const glm::vec<3, Real>& perB, const glm::vec3& lineStep, double a,
  double da, float path, Real bLo, Real bHi) const
{
  int rLo, rHi;
  if (!look.OccupiedSpan(l0, perB, bLo, bHi))
  {
    return;
  }
  rays.Band(a, bLo, bHi, rLo, rHi);
  const bool region = vol->region.active;
  const float* extinction = tab->extinction.data();
  const float scale = static_cast<float>(tab->size - 1);
  const glm::vec3 perBf(perB);
  for (int r = rLo; r <= rHi; ++r)
  {
    if (rays.T[r] <= 0.0f || (rays.emptyUntil[r] - a) * da > 0.0)
    {
      continue; // fully absorbed already (stays dark), or in empty space
    }
    const Real b = static_cast<Real>(rays.Position(r, a));
    const glm::vec<3, Real> p = l0 + b * perB;
    if (!look.Inside(p) || (region && !vol->region.Visible(p.x, p.y, S == Sampling::Free ? p.z : look.z)))
    {
      continue; // outside the volume: nothing absorbs
    }
    if (S == Sampling::Free)
    {
      look.AtZ(static_cast<float>(p.z));
    }
    const auto c = look.Locate(p.x, p.y);
    const int radius = look.occ0 ? look.Radius(c) : 0;
    if (radius > 0)
    {
      if (S != Sampling::Free)
      {
        // The lines the ray stays within the square of empty blocks around.
        const glm::vec3 step = lineStep + static_cast<float>(da * rays.Slope(r)) * perBf;
        const int lines = look.After(0, look.SquareExit(c, radius - 1, look.PerStep(step))) - 1;
        rays.emptyUntil[r] = a + (lines + 0.5) * da;
      }
      continue;
    }
    const int idx = static_cast<int>(detail::ClampTo(look.Density(c), 1.0f) * scale + 0.5f);
    const float sigma = extinction[idx];
    if (sigma > 0.0f)
    {
      rays.T[r] *= detail::FastExp(-sigma * path * rays.pathPerStep[r]);
    }
  }
}

template <Sampling S, Incident I, Shading H, bool Positional, typename Acc>
void Renderer::Composite(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  detail::SliceLookup<S> look;
  look.SetUp(plane);
  look.SetStep(glm::vec3(view.depthStep * view.dt));
  look.SetNext(plane.k0, view.rowStep.z);
  if (I == Incident::Swept) // (the rest is left out at compile time)
  {
    this->General<S, H, Positional, Acc>(plane, cp, look, s);
    return;
  }
  const detail::Emitter<I, H, Positional> em = this->MakeEmitter<I, H, Positional>();
  const detail::Entries entries = this->MakeEntries();
  const float term = opt.termination;
  const float du = static_cast<float>(view.du), dt = static_cast<float>(view.dt);

  // Index point of (column i, depth sample k): origin + i colStep + k depthStep.
  const glm::dvec3 origin = cp.base + view.tMin * view.depthStep;
  const glm::vec3 colStep(view.colStep), depthStep(view.depthStep * view.dt);

  s.rays.count = 0;
  std::vector<detail::ViewRay<Acc>>& rays = ViewRays<Acc>(s);
  rays.assign(static_cast<size_t>(cp.iHi - cp.iLo + 1), detail::ViewRay<Acc>());

  // One sample of view ray `ray` (equations 3-7, ABSORP_PATH2; its
  // reflection deferred to the batch); returns the density's table index,
  // -1 if nothing is there.
  detail::LitBatch<Acc> batch;
  float factor = 1.0f; // the last sample's gradient opacity factor
  auto sample = [&](int ray, const glm::vec3& p, const typename detail::SliceLookup<S>::Cell& c, float u,
                  float t, float incident) {
    const int idx = entries.Of(look, c, p);
    if (idx >= 0)
    {
      factor = em.Defer(batch, rays, ray, idx, incident, look, c, u, t);
    }
    return idx;
  };
  const Acc termAcc = term; // (converted once, not per step)

  if (I != Incident::Rays)
  {
    // Light along the view or no shadows: every column is independent, so
    // each view ray runs front to back on its own and stops when opaque.
    const float* stepT = lookup->stepTransmittance.data();
    for (int i = cp.iLo; i <= cp.iHi; ++i)
    {
      detail::ViewRay<Acc>& ray = rays[i - cp.iLo];
      const glm::vec3 c0(origin + static_cast<double>(i) * view.colStep);
      float lightT = 1.0f; // ABSORP_PATH1 of this column's light ray
      for (int k = s.colFirst[i]; k <= s.colLast[i] && detail::Open(ray.T, termAcc);)
      {
        const float fk = static_cast<float>(k);
        const glm::vec3 p = c0 + fk * depthStep;
        if (S == Sampling::Free)
        {
          look.AtZ(p.z);
        }
        auto c = look.Place(p.x, p.y);
        const int r = look.occ0 ? look.Radius(c) : 0;
        if (r > 0)
        {
          // Empty space: the light crosses it unchanged.
          k = S == Sampling::Free ? look.SkipTilted(c, p.z, k) : look.Skip(k, r, c);
          continue;
        }
        look.Weigh(c);
        look.PrefetchAhead(c);
        const int idx = sample(i - cp.iLo, p, c, i * du, view.tMin + fk * dt, lightT);
        if (I == Incident::AlongView && idx >= 0)
        {
          lightT *= em.go ? 1.0f - factor * (1.0f - stepT[idx]) : stepT[idx];
        }
        ++k;
      }
    }
  }
  else
  {
    // The paper's line-by-line pass: every view ray advances one sample,
    // then every light ray is absorbed by the line it crosses (equation 2).
    RayBundle& bundle = s.rays;
    double uVolLo, uVolHi;
    this->ColumnSpan(cp.base, uVolLo, uVolHi);
    this->DepthRays(bundle, this->MiddleColumn(uVolLo, uVolHi), +1, cp.iLo, cp.iHi, VTK_SLIT_INF);
    const float tMin = static_cast<float>(view.tMin);
    const glm::vec3 colPerU(view.colStep / view.du);
    for (int k = 0; k < cp.nT; ++k)
    {
      const float fk = static_cast<float>(k);
      const float t = tMin + fk * dt;
      const glm::dvec3 line = origin + static_cast<double>(k) * view.dt * view.depthStep;
      const glm::vec3 l0(line);
      bool anyOpen = false;
      for (int i = cp.iLo; i <= cp.iHi; ++i)
      {
        detail::ViewRay<Acc>& ray = rays[i - cp.iLo];
        const bool isOpen = detail::Open(ray.T, termAcc);
        anyOpen = anyOpen || (isOpen && k <= s.colLast[i]); // a column past the volume is done
        if (k < s.colFirst[i] || k > s.colLast[i] || !isOpen)
        {
          continue;
        }
        const float u = i * du;
        const glm::vec3 p = l0 + static_cast<float>(i) * colStep;
        if (S == Sampling::Free)
        {
          look.AtZ(p.z);
        }
        const auto c = look.Locate(p.x, p.y);
        if (look.occ0 && look.Radius(c) > 0)
        {
          continue; // empty space
        }
        sample(i - cp.iLo, p, c, u, t, bundle.Light(static_cast<double>(t), static_cast<double>(u)));
      }
      if (!anyOpen)
      {
        break; // adaptive termination: every column of the plane is opaque
      }
      this->AbsorbLine(bundle, look, l0, colPerU, depthStep, t, dt, dt, -VTK_SLIT_FLOAT_INF, VTK_SLIT_FLOAT_INF);
    }
  }

  em.Flush(batch, rays);
  detail::StoreViewRays(rays, cp.iLo, cp.iHi, s);
}

/// Any other light (beside, behind or inside the volume): the light reaching
/// every sample of the plane is found first by sweeps outwards from the slit
/// (SweepLight), then the view rays are composited front to back. Only the
/// samples the view rays reach before they are opaque, and that hold
/// something, are lit and composited. (In double, as the light rays: float
/// positions moved the samples across table entries. Never a tilted plane:
/// those are sampled in place only when one pass is exact.)
template <Sampling S, Shading H, bool Positional, typename Acc>
void Renderer::General(const detail::Plane& plane, const CompositePlane& cp,
  detail::SliceLookup<S>& look, Scratch& s) const
{
  const int w = view.width;
  const float* viewAlpha = tab->viewAlpha.data();
  const float term = opt.termination;
  const Acc termAcc = term; // (converted once, not per step)
  const detail::Entries entries = this->MakeEntries();
  // Column i's sample k is at column(i) + (tMin + k dt) depthStep (At).
  auto column = [&](int i) { return cp.base + (i * view.du / view.du) * view.colStep; };
  const detail::Emitter<Incident::Swept, H, Positional> em =
    this->MakeEmitter<Incident::Swept, H, Positional>();
  auto depth = [&](int k) { return view.tMin + k * view.dt; };
  // (entries outside the columns' samples are neither written nor read)
  s.index.resize(static_cast<size_t>(cp.nT) * w);
  s.field.resize(s.index.size());
  for (int i = cp.iLo; i <= cp.iHi; ++i)
  {
    const glm::dvec3 c0 = column(i);
    int k = s.colFirst[i];
    // The view transmittance alone says where the column becomes opaque.
    for (Acc T = 1; k <= s.colLast[i] && detail::Open(T, termAcc);)
    {
      const glm::dvec3 p = c0 + depth(k) * view.depthStep;
      const auto c = look.Locate(p.x, p.y);
      const int r = look.occ0 ? look.Radius(c) : 0;
      // Empty space: the samples up to the skip's end hold nothing.
      const int next = r == 0 ? k + 1 : std::min(s.colLast[i] + 1, look.Skip(k, r, c));
      const int idx = r == 0 ? entries.Of(look, c, p) : -1;
      if (idx >= 0)
      {
        const float factor = em.go ? em.OpacityFactor(look.Gradient(c)) : 1.0f;
        T *= Acc(1) - factor * viewAlpha[idx];
      }
      for (; k < next; ++k)
      {
        s.index[static_cast<size_t>(k) * w + i] = idx;
      }
    }
    s.colLast[i] = k - 1;
  }
  this->SweepLight(look, cp.base, cp.nT, cp.iLo, cp.iHi, s, true);

  std::vector<detail::ViewRay<Acc>>& rays = ViewRays<Acc>(s);
  rays.assign(static_cast<size_t>(cp.iHi - cp.iLo + 1), detail::ViewRay<Acc>());
  detail::LitBatch<Acc> batch;
  for (int i = cp.iLo; i <= cp.iHi; ++i)
  {
    const glm::dvec3 c0 = column(i);
    for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
    {
      const size_t at = static_cast<size_t>(k) * w + i;
      const int idx = s.index[at];
      if (idx >= 0)
      {
        const double t = depth(k);
        const glm::dvec3 p = c0 + t * view.depthStep;
        // (a light across the view: not through the step's own material, LitAcross)
        const float incident = s.field[at] * detail::LitAcross(viewAlpha[idx], detail::AlongView(light, i * view.du, t));
        em.Defer(batch, rays, i - cp.iLo, idx, incident, look, look.Locate(p.x, p.y),
          static_cast<float>(i * view.du), static_cast<float>(t));
      }
    }
  }
  em.Flush(batch, rays);
  detail::StoreViewRays(rays, cp.iLo, cp.iHi, s);
}

/// Picks the specialisation of Composite for this scene's terms.
template <Sampling S, Incident I>
void Renderer::CompositeShaded(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  const bool pos = light.positional;
  const bool dbl = opt.doubleAccumulation;
  if (!opt.shade)
  {
    dbl ? this->Composite<S, I, Shading::Off, false, double>(plane, cp, s)
        : this->Composite<S, I, Shading::Off, false, float>(plane, cp, s);
  }
  else if (refl.specular > 0.0f)
  {
    if (dbl)
    {
      pos ? this->Composite<S, I, Shading::Phong, true, double>(plane, cp, s)
          : this->Composite<S, I, Shading::Phong, false, double>(plane, cp, s);
    }
    else
    {
      pos ? this->Composite<S, I, Shading::Phong, true, float>(plane, cp, s)
          : this->Composite<S, I, Shading::Phong, false, float>(plane, cp, s);
    }
  }
  else if (dbl)
  {
    pos ? this->Composite<S, I, Shading::Diffuse, true, double>(plane, cp, s)
        : this->Composite<S, I, Shading::Diffuse, false, double>(plane, cp, s);
  }
  else
  {
    pos ? this->Composite<S, I, Shading::Diffuse, true, float>(plane, cp, s)
        : this->Composite<S, I, Shading::Diffuse, false, float>(plane, cp, s);
  }
}

template <Sampling S>
void Renderer::CompositeLit(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  if (!opt.shadows)
  {
    this->CompositeShaded<S, Incident::Unshadowed>(plane, cp, s);
  }
  else if (this->LightAlongView())
  {
    this->CompositeShaded<S, Incident::AlongView>(plane, cp, s);
  }
  else if (this->SinglePass(cp.iLo, cp.iHi))
  {
    this->CompositeShaded<S, Incident::Rays>(plane, cp, s);
  }
  else
  {
    this->CompositeShaded<S, Incident::Swept>(plane, cp, s);
  }
}

inline void Renderer::FrontToBack(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  if (plane.free)
  {
    this->CompositeLit<Sampling::Free>(plane, cp, s);
  }
  else if (vol->nearest)
  {
    this->CompositeLit<Sampling::Nearest>(plane, cp, s);
  }
  else if (plane.f == 0.0f || vol->dims[2] == 1)
  {
    this->CompositeLit<Sampling::OnSlice>(plane, cp, s);
  }
  else
  {
    this->CompositeLit<Sampling::Between>(plane, cp, s);
  }
}

} // namespace slitlight

#endif
