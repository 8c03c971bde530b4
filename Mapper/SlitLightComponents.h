// SlitLightComponents.h: several weighted independent components, combined
// per sample as vtkFixedPointVolumeRayCastMapper combines them
// (VTKKWRCHelper_LookupAndCombineIndependentColors*): each component's
// interpolated density goes through its own tables (its transfer functions,
// its weight, its material) and is shaded with its own gradient; the
// sample's opacity is sum(a_c^2) / sum(a_c) of the components' opacities
// a_c, the light it returns the sum of theirs (clamped to 1, as FP's).
// The slit light is absorbed by the renderer's own volume, which then holds
// the voxels' combined opacity (the mapper's LightDensity). Composite, on
// slice planes of a parallel view (the mapper reslices oblique views); the
// light field is swept first (SweepLight), then the view rays run front to
// back. Included at the end of SlitLightKernel.h; nothing here runs for one
// component (Renderer::comps is null).
#ifndef SlitLightComponents_h
#define SlitLightComponents_h

namespace slitlight
{

/// One weighted component: its density and gradient (dims and region are
/// the renderer's volume's), tables, slit light (its own Ambient) and material.
struct Component
{
  Volume vol;
  const Tables* tab = nullptr;
  Light light;
  Reflection refl;
};

struct Components
{
  static constexpr int Max = 4;
  int count = 0;
  Component c[Max];
};

namespace detail
{
/// The combined sample of the components at in-plane index (x, y): its
/// opacity (0: nothing there), and with e the light it returns.
template <bool Shade>
struct ComponentSampler
{
  const Components* comps = nullptr;
  Plane planes[Components::Max];
  glm::mat3 toView{ 1.0f };
  const FillLights* fill = nullptr;

  /// `along`: how much of the slit light's path through the step runs
  /// along the view (AlongView; LitAcross).
  float At(double x, double y, float incident, double u, double t, glm::vec3* e, double along = 1.0) const
  {
    float sum = 0.0f, sum2 = 0.0f;
    glm::vec3 light(0.0f);
    const glm::vec3 V(0.0f, -1.0f, 0.0f); // the parallel view's, in (u, t, up)
    for (int c = 0; c < comps->count; ++c)
    {
      const Component& k = comps->c[c];
      const float d = planes[c].Density(x, y);
      if (IsOutside(d))
      {
        return 0.0f; // (the components share the volume's box and region)
      }
      const int idx = k.tab->Index(d);
      if (k.tab->empty[idx])
      {
        continue;
      }
      Sample smp = FromTables(*k.tab, idx);
      smp.lit *= LitAcross(smp.alpha, along);
      sum += smp.alpha;
      sum2 += smp.alpha * smp.alpha;
      if (e)
      {
        auto gradient = [&]() { return toView * planes[c].Gradient(x, y); };
        light += Emission<Shade>(smp, incident, k.light, k.refl, gradient, V, u, t, *fill, fill->toLight);
      }
    }
    if (e)
    {
      *e = glm::min(light, glm::vec3(1.0f));
    }
    return sum > 0.0f ? sum2 / sum : 0.0f;
  }
};
}

template <bool Shade, Sampling S>
void Renderer::ComponentsPlane(const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  detail::ComponentSampler<Shade> sampler;
  sampler.comps = comps;
  sampler.toView = glm::mat3(view.gradientToView);
  sampler.fill = &fill;
  for (int c = 0; c < comps->count; ++c)
  {
    sampler.planes[c] = plane;
    sampler.planes[c].vol = &comps->c[c].vol;
  }
  const int w = view.width;
  const double term = opt.termination;
  auto depth = [&](int k) { return view.tMin + k * view.dt; };
  // The samples that hold something (index 0, else -1), up to where each
  // view ray is opaque: the only ones the light field needs.
  s.index.resize(static_cast<size_t>(cp.nT) * w);
  s.field.resize(s.index.size());
  for (int i = cp.iLo; i <= cp.iHi; ++i)
  {
    double T = 1.0;
    int k = s.colFirst[i];
    while (k <= s.colLast[i] && detail::Open(T, term))
    {
      const glm::dvec3 p = this->At(cp.base, i * view.du, depth(k));
      const float alpha = sampler.At(p.x, p.y, 1.0f, 0.0, 0.0, nullptr);
      s.index[static_cast<size_t>(k++) * w + i] = alpha > 0.0f ? 0 : -1;
      T *= 1.0 - alpha;
    }
    s.colLast[i] = k - 1;
  }
  // The light reaching them, through the combined opacity.
  detail::SliceLookup<S> look;
  look.SetUp(plane);
  look.SetStep(glm::vec3(view.depthStep * view.dt));
  this->SweepLight(look, cp.base, cp.nT, cp.iLo, cp.iHi, s, true);
  for (int i = cp.iLo; i <= cp.iHi; ++i)
  {
    double T = 1.0, rgb[3] = { 0.0, 0.0, 0.0 };
    for (int k = s.colFirst[i]; k <= s.colLast[i]; ++k)
    {
      const size_t at = static_cast<size_t>(k) * w + i;
      if (s.index[at] < 0)
      {
        continue;
      }
      const double t = depth(k);
      const glm::dvec3 p = this->At(cp.base, i * view.du, t);
      glm::vec3 e;
      const float alpha = sampler.At(p.x, p.y, opt.shadows ? s.field[at] : 1.0f, i * view.du, t, &e,
        opt.shadows ? detail::AlongView(light, i * view.du, t) : 1.0); // (unshadowed: lit weight 1)
      for (int c = 0; c < 3; ++c)
      {
        rgb[c] += T * e[c];
      }
      T *= 1.0 - alpha;
    }
    for (int c = 0; c < 3; ++c)
    {
      s.color[3 * i + c] = static_cast<float>(rgb[c]);
    }
    s.viewT[i] = static_cast<float>(T);
  }
}

inline void Renderer::ComponentsFrontToBack(
  const detail::Plane& plane, const CompositePlane& cp, Scratch& s) const
{
  // (the sweep's light rays read the combined opacity as FrontToBack's would)
  const bool slice = plane.f == 0.0f || vol->dims[2] == 1;
  if (opt.shade)
  {
    vol->nearest ? this->ComponentsPlane<true, Sampling::Nearest>(plane, cp, s)
                 : (slice ? this->ComponentsPlane<true, Sampling::OnSlice>(plane, cp, s)
                          : this->ComponentsPlane<true, Sampling::Between>(plane, cp, s));
  }
  else
  {
    vol->nearest ? this->ComponentsPlane<false, Sampling::Nearest>(plane, cp, s)
                 : (slice ? this->ComponentsPlane<false, Sampling::OnSlice>(plane, cp, s)
                          : this->ComponentsPlane<false, Sampling::Between>(plane, cp, s));
  }
}

} // namespace slitlight

#endif
