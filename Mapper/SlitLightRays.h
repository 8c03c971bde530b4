// SlitLightRays.h: ABSORP_PATH1 of section 3.3, the transmittance of every
// light ray of a slice plane up to the current line of voxels.
//
// A sweep crosses the plane line by line along one axis a (depth t, or the
// column axis u); b is the other axis. Each light ray keeps its own
// transmittance and is followed exactly along its straight path, so sharp
// shadows stay sharp however far they are cast; the light at a sample is
// interpolated once, between the two rays that pass either side of it.
#ifndef SlitLightRays_h
#define SlitLightRays_h

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace slitlight
{

struct RayBundle
{
  // Diverging rays leave the slit at (aL, bL) with slopes db/da of
  // first + r * spacing; parallel rays have one slope and start at
  // b = first + r * spacing on the line a = 0.
  bool diverging = false;
  double aL = 0.0, bL = 0.0;
  double slope = 0.0;
  double first = 0.0, spacing = 1.0;
  int count = 0;
  std::vector<float> T;           // ABSORP_PATH1[r]
  std::vector<float> pathPerStep; // sqrt(1 + slope^2): ray r's path per unit step along a
  // Ray r is in empty space on the lines between the current one and
  // emptyUntil[r] (NaN: not known to be), so a sweep leaves it alone there.
  std::vector<double> emptyUntil;
  // The b between which a ray can still reach the plane's samples on a
  // later line of the sweep (a sweep absorbs only those: a slit inside a
  // long, thin volume, or a zoomed view, has rays that never will).
  double reachLo = -std::numeric_limits<double>::infinity();
  double reachHi = std::numeric_limits<double>::infinity();

  double Slope(int r) const { return diverging ? first + r * spacing : slope; }
  float PathPerStep(int r) const { return pathPerStep[r]; }

  /// Where ray r crosses the line a.
  double Position(int r, double a) const
  {
    return diverging ? bL + (a - aL) * (first + r * spacing) : first + r * spacing + a * slope;
  }

  /// True on the slit's own line, where every diverging ray is at bL.
  bool AtSlit(double a) const { return diverging && std::abs(a - aL) < 1e-12; }

  /// The (fractional) index of the ray through (a, b), off the slit's line.
  double Index(double a, double b) const
  {
    return ((diverging ? (b - bL) / (a - aL) : b - a * slope) - first) / spacing;
  }

  /// The rays [rLo, rHi] that cross the line a within [bLo, bHi], and one
  /// beyond each end (all of them on the slit's line when bL is within).
  void Band(double a, double bLo, double bHi, int& rLo, int& rHi) const
  {
    rLo = 0;
    rHi = count - 1;
    if (this->AtSlit(a))
    {
      if (!(bL >= bLo && bL <= bHi))
      {
        rHi = -1;
      }
      return;
    }
    double c0 = this->Index(a, bLo), c1 = this->Index(a, bHi);
    if (c0 > c1)
    {
      std::swap(c0, c1);
    }
    // (clamped to [-1, count] in double first: a ray index far outside does
    // not fit an int; NaN, from an unbounded line, keeps every ray)
    const double n = static_cast<double>(count);
    const double lo = c0 >= -1.0 ? std::min(c0, n) : -1.0;
    const double hi = c1 <= n ? std::max(c1, -1.0) : n;
    rLo = static_cast<int>(std::floor(lo)) - 1;
    rHi = static_cast<int>(std::ceil(hi)) + 1;
    rLo = std::max(rLo, 0);
    rHi = std::min(rHi, count - 1);
  }

  /// The light reaching (a, b): interpolated between the two nearest rays.
  float Light(double a, double b) const
  {
    if (this->AtSlit(a))
    {
      return 1.0f; // at the slit itself
    }
    double c = this->Index(a, b);
    c = std::min(std::max(c, 0.0), static_cast<double>(count - 1));
    const int r = std::min(static_cast<int>(c), std::max(count - 2, 0));
    const float f = static_cast<float>(c - r);
    const float t0 = T[r], t1 = T[std::min(r + 1, count - 1)];
    return t0 + (t1 - t0) * f;
  }

  /// Where rays `step` apart are anchored on a sweep's first line: at its
  /// first b, bLo, so that one runs down every step-th column (a light a
  /// hair off the columns' direction renders as one along them), when that
  /// also places them symmetrically about the middle bMid (as with one or
  /// 1/2^k column); else at bMid (a symmetric scene stays symmetric).
  static double Anchor(double bLo, double bMid, double step)
  {
    const double halves = 2.0 * (bMid - bLo) / step;
    return std::abs(halves - std::round(halves)) <= 1e-9 * std::max(1.0, std::abs(halves)) ? bLo : bMid;
  }

  /// Parallel rays of slope db/da covering b in [bLo, bHi] on every line
  /// a in [aLo, aHi], spacing apart, one through Anchor on the line aRef.
  /// aRef is the plane's middle line, which a mirror of the plane along a
  /// keeps: anchored on the sweep's first line, a light and its mirror image
  /// (swept from the other end) had rays of different phases, and a
  /// symmetric scene's shadows differed by up to 0.25 from their mirror.
  void Parallel(double s, double aLo, double aHi, double bLo, double bHi, double step, double aRef)
  {
    diverging = false;
    slope = s;
    const double lo = bLo - std::max(s * aLo, s * aHi), hi = bHi - std::min(s * aLo, s * aHi);
    // (ray 0's start, before shifting by whole steps)
    this->Cover(Anchor(bLo, 0.5 * (bLo + bHi), step) - s * aRef, lo, hi, step);
  }

  /// A sweep's grid: its anchor line aRef (Parallel), the first and the middle b (bLo, bMid).
  struct Grid
  {
    double aRef, bLo, bMid;
  };

  /// Rays from the slit (a0, b0) with slopes in [sLo, sHi], spaced so that
  /// neighbouring rays are at most `step` apart on the farthest line aFar.
  /// They are placed as Parallel places the rays of the slit's slope to the
  /// middle of aFar: one crosses aFar where such a ray anchored on the grid
  /// (Anchor) would. A far slit's rays so tend to a directional light's, continuously
  /// in its position (placed about the slit's middle slope instead, their
  /// shadow edges stayed up to 0.6 of a ray spacing off at any distance).
  void Diverging(
    double a0, double b0, double sLo, double sHi, double aFar, double step, const Grid& g)
  {
    diverging = true;
    aL = a0;
    bL = b0;
    const double h = step / std::max(std::abs(aFar - a0), step);
    const double toward = (g.bMid - b0) / (aFar - a0);
    const double phase = Anchor(g.bLo, g.bMid, step) + (aFar - g.aRef) * toward;
    const double mid = 0.5 * (sLo + sHi);
    const double anchor = (phase - b0) / (aFar - a0); // the slope of the ray through it
    // (no line beyond the slit, aFar = a0: about the middle)
    this->Cover(std::isfinite(anchor) ? mid + std::remainder(anchor - mid, h) : mid, sLo, sHi, h);
  }

  /// Parallel rays along the a axis, one per column from b0, step apart.
  void Columns(double b0, int n, double step)
  {
    diverging = false;
    slope = 0.0;
    first = b0;
    spacing = step;
    count = n;
    T.assign(count, 1.0f);
    pathPerStep.assign(count, 1.0f);
    emptyUntil.assign(count, std::numeric_limits<double>::quiet_NaN());
  }

private:
  /// Rays at anchor + m step for every whole m covering [lo, hi], and one
  /// beyond each end.
  void Cover(double anchor, double lo, double hi, double step)
  {
    const int mLo = static_cast<int>(std::floor((lo - anchor) / step + 1e-9)) - 1;
    const int mHi = static_cast<int>(std::ceil((hi - anchor) / step - 1e-9)) + 1;
    spacing = step;
    first = anchor + mLo * step;
    count = std::max(2, mHi - mLo + 1);
    this->Reset();
  }

  /// All rays at full strength, with their path lengths per step.
  void Reset()
  {
    T.assign(count, 1.0f);
    emptyUntil.assign(count, std::numeric_limits<double>::quiet_NaN());
    pathPerStep.resize(count);
    for (int r = 0; r < count; ++r)
    {
      const double sl = this->Slope(r);
      pathPerStep[r] = static_cast<float>(std::sqrt(1.0 + sl * sl));
    }
  }
};

} // namespace slitlight

#endif
