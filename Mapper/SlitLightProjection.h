// SlitLightProjection.h: VTK's blend modes other than composite, in the
// same traversal: the maximum, minimum or average density along each view
// ray mapped through the transfer functions (unlit), or the additive sum of
// opacity x colour without absorption. The paper's lighting applies to
// composite only. Parallel rows sample their columns, perspective rows each
// column's own ray from the eye. Included at the end of SlitLightKernel.h.
#ifndef SlitLightProjection_h
#define SlitLightProjection_h

namespace slitlight
{
namespace detail
{
/// What one view ray has seen so far, for a projection blend mode.
struct Projection
{
  Blend blend;
  double acc;            // the maximum, minimum or sum of the densities
  glm::dvec3 sum{ 0.0 }; // additive: the summed emission
  double alphaSum = 0.0; // additive: the summed opacity
  int n = 0;             // samples inside the volume (average: inside the range)
  double lo = -1e300, hi = 1e300; // average: the densities averaged
  glm::vec3 colour{ 1.0f };        // dependent components: the chosen sample's (Choose)
  bool coloured = false;

  explicit Projection(const Options& o)
    : blend(o.blend)
    , acc(o.blend == Blend::Minimum ? 2.0 : o.blend == Blend::Maximum ? -1.0 : 0.0)
  {
    if (o.blend == Blend::Average)
    {
      lo = o.averageRange[0];
      hi = o.averageRange[1];
    }
  }

  /// A sample of density d (IsOutside: not counted; else taken clamped to
  /// [0, 1]); step(idx) gives the Sample of the ray's step, used by the
  /// additive sum only. True when it is the ray's first maximum (minimum) so far.
  template <typename StepFn>
  bool Add(const Tables& tab, float d, StepFn step)
  {
    if (IsOutside(d) || !(d >= lo && d <= hi)) // (the range in scalar units: before the clamp)
    {
      return false;
    }
    d = std::min(std::max(d, 0.0f), 1.0f);
    ++n;
    const double dd = d;
    const bool chosen = blend == Blend::Maximum ? dd > acc : dd < acc; // (the first of equals)
    switch (blend)
    {
      case Blend::Maximum:
      case Blend::Minimum:
        acc = chosen ? dd : acc;
        return chosen;
      case Blend::Average:
        acc += d;
        break;
      default:
      {
        const Sample smp = step(tab.Index(d));
        sum += glm::dvec3(smp.reflectance); // opacity x colour, unlit
        alphaSum += smp.alpha;
      }
    }
    return false;
  }

  /// Dependent components: the colour of the sample Add chose.
  void Choose(const glm::vec3& c)
  {
    colour = c;
    coloured = true;
  }

  /// The pixel (rgba); left as it is when the ray saw no sample.
  void Write(const Tables& tab, float* px) const
  {
    if (n == 0)
    {
      return;
    }
    if (blend == Blend::Additive)
    {
      px[0] = static_cast<float>(sum.x);
      px[1] = static_cast<float>(sum.y);
      px[2] = static_cast<float>(sum.z);
      px[3] = static_cast<float>(std::min(alphaSum, 1.0));
      return;
    }
    const double d = blend == Blend::Average ? acc / n : acc;
    const int idx = tab.Index(static_cast<float>(d));
    const float a = tab.opacity[idx];
    for (int c = 0; c < 3; ++c)
    {
      px[c] = a * (coloured ? colour[c] : tab.color[3 * idx + c]); // unlit, as VTK's projections
    }
    px[3] = a;
  }
};
} // namespace detail

inline void Renderer::Project(const detail::Plane& plane, const glm::dvec3& base, int iLo,
  int iHi, float* out, Scratch& s) const
{
  auto step = [&](int idx) { return detail::FromTables(*tab, idx); };
  for (int i = iLo; i <= iHi; ++i)
  {
    detail::Projection ray(opt);
    for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
    {
      const glm::dvec3 p = this->At(base, i * view.du, view.tMin + k * view.dt);
      if (ray.Add(*tab, plane.Density(p.x, p.y), step) && vol->colour)
      {
        ray.Choose(plane.Colour(p.x, p.y));
      }
    }
    ray.Write(*tab, out + 4 * static_cast<size_t>(i));
  }
}

/// Exact perspective: column i's samples lie on its own ray from the eye,
/// each step longer than dt by the ray's slope (which the additive sum's
/// opacity correction takes; the statistics of densities do not need it).
inline void Renderer::FanProject(const Fan& fan, float* out, Scratch& s) const
{
  const FanPlane& f = fan.f;
  for (int i = fan.iLo; i <= fan.iHi; ++i)
  {
    const double sl = f.slope0 + i * f.slopeStep;
    const double ds = this->FanStep(f, i);
    auto step = [&](int idx) { return detail::StepSample(*tab, idx, ds); };
    detail::Projection ray(opt);
    detail::Plane plane;
    for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
    {
      const double t = f.tMin + k * view.dt;
      const glm::dvec3 p = fan.At(sl * t, t);
      if (ray.Add(*tab, this->PlaneAt(p.z, plane) ? plane.Density(p.x, p.y) : OutsideDensity, step) &&
        vol->colour)
      {
        ray.Choose(plane.Colour(p.x, p.y));
      }
    }
    ray.Write(*tab, out + 4 * static_cast<size_t>(i));
  }
}

} // namespace slitlight

#endif
