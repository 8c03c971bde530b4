// SlitLightProjection.h: VTK's blend modes other than composite, in the
// same traversal: the maximum, minimum or average density along each view
// ray mapped through the transfer functions (unlit), or the additive sum of
// opacity x colour without absorption. The paper's lighting applies to
// composite only. Included at the end of SlitLightKernel.h.
#ifndef SlitLightProjection_h
#define SlitLightProjection_h

namespace slitlight
{

inline void Renderer::Project(const detail::Plane& plane, const glm::dvec3& base, int iLo,
  int iHi, float* out, Scratch& s) const
{
  for (int i = iLo; i <= iHi; ++i)
  {
    double acc = opt.blend == Blend::Minimum ? 2.0 : opt.blend == Blend::Maximum ? -1.0 : 0.0;
    glm::dvec3 sum(0.0);
    double alphaSum = 0.0;
    int n = 0;
    for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
    {
      const glm::dvec3 p = this->At(base, i * view.du, view.tMin + k * view.dt);
      const float d = plane.Density(p.x, p.y);
      if (d < 0.0f)
      {
        continue;
      }
      ++n;
      switch (opt.blend)
      {
        case Blend::Maximum:
          acc = std::max(acc, static_cast<double>(d));
          break;
        case Blend::Minimum:
          acc = std::min(acc, static_cast<double>(d));
          break;
        case Blend::Average:
          acc += d;
          break;
        default:
        {
          const int idx = tab->Index(d);
          sum += glm::dvec3(tab->scattering[3 * idx], tab->scattering[3 * idx + 1],
            tab->scattering[3 * idx + 2]);
          alphaSum += tab->viewAlpha[idx];
        }
      }
    }
    float* px = out + 4 * static_cast<size_t>(i);
    if (n == 0)
    {
      continue;
    }
    if (opt.blend == Blend::Additive)
    {
      px[0] = static_cast<float>(sum.x);
      px[1] = static_cast<float>(sum.y);
      px[2] = static_cast<float>(sum.z);
      px[3] = static_cast<float>(std::min(alphaSum, 1.0));
      continue;
    }
    const double d = opt.blend == Blend::Average ? acc / n : acc;
    const int idx = tab->Index(static_cast<float>(d));
    const float a = tab->opacity[idx];
    for (int c = 0; c < 3; ++c)
    {
      px[c] = a * tab->color[3 * idx + c]; // unlit, as VTK's projections
    }
    px[3] = a;
  }
}

} // namespace slitlight

#endif
