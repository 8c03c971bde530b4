// SlitLightFan.h: a perspective row (a plane through the eye,
// SlitLightPerspective.h), composite, in the three passes General takes
// for a parallel plane, with the parallel path's specialised lookups:
//  1. the view rays, each front to back along its own straight line in the
//     volume (a constant index step), empty space skipped, stopping where
//     opaque: which samples are seen, and their table entries;
//  2. the light reaching those samples: the paper's line-by-line pass of a
//     bundle of light rays over the plane's depth rows, or (a light the
//     pass cannot carry) the plane's swept grid read at each sample;
//  3. their light, shaded in each ray's own frame (its direction is the
//     frame's t axis, so the viewer is at -t as in a parallel plane).
// A ray's step is longer than the tables' dt by its slope: its opacity is
// corrected for its own step, and all a sample returns with it.
// Included at the end of SlitLightKernel.h.
#ifndef SlitLightFan_h
#define SlitLightFan_h

namespace slitlight
{

namespace detail
{
/// 1 - e^(-x) for x >= 0 (infinite: 1), accurate also where it is small.
SLITLIGHT_INLINE float OneMinusExp(float x)
{
  return x < 1e-3f ? x * (1.0f - x * (0.5f - x * (1.0f / 6.0f))) : 1.0f - FastExp(-x);
}
}

inline Renderer::FanColumn Renderer::FanColumnOf(const Fan& fan, int i) const
{
  FanColumn col;
  col.slope = fan.f.slope0 + i * fan.f.slopeStep;
  const glm::dvec3 dir = fan.tIdx + col.slope * fan.rIdx;
  col.p0 = glm::vec3(fan.eye + fan.f.tMin * dir);
  col.step = glm::vec3(view.dt * dir);
  col.L = std::sqrt(1.0 + col.slope * col.slope);
  return col;
}

inline void Renderer::FanFast(const Fan& fan, float* out, Scratch& s) const
{
  const bool pos = fan.f.light.positional, dbl = opt.doubleAccumulation;
  if (!opt.shade)
  {
    dbl ? this->FanPasses<Shading::Off, false, double>(fan, out, s)
        : this->FanPasses<Shading::Off, false, float>(fan, out, s);
  }
  else if (refl.specular > 0.0f)
  {
    if (dbl)
    {
      pos ? this->FanPasses<Shading::Phong, true, double>(fan, out, s)
          : this->FanPasses<Shading::Phong, false, double>(fan, out, s);
    }
    else
    {
      pos ? this->FanPasses<Shading::Phong, true, float>(fan, out, s)
          : this->FanPasses<Shading::Phong, false, float>(fan, out, s);
    }
  }
  else if (dbl)
  {
    pos ? this->FanPasses<Shading::Diffuse, true, double>(fan, out, s)
        : this->FanPasses<Shading::Diffuse, false, double>(fan, out, s);
  }
  else
  {
    pos ? this->FanPasses<Shading::Diffuse, true, float>(fan, out, s)
        : this->FanPasses<Shading::Diffuse, false, float>(fan, out, s);
  }
}

template <Shading H, bool Positional, typename Acc>
void Renderer::FanPasses(const Fan& fan, float* out, Scratch& s) const
{
  detail::Emitter<Incident::Swept, H, Positional> em = this->MakeEmitter<Incident::Swept, H, Positional>();
  FillLights unused;
  this->FanColumnShader(fan.f, this->FanColumnOf(fan, fan.iLo), em.shader, unused); // (gradient opacity's lengths)
  this->FanViewPass(fan, em, s);
  this->FanLightPass(fan, s);
  s.viewT.resize(view.width);
  s.color.resize(3 * static_cast<size_t>(view.width));
  this->FanComposite<H, Positional, Acc>(fan, em, s);
  this->WriteColumns(out, fan.iLo, fan.iHi, s);
}

/// Pass 1: s.fanSamples gets, column by column, the samples the view rays
/// reach that hold something, with their table entries.
template <typename E>
void Renderer::FanViewPass(const Fan& fan, const E& em, Scratch& s) const
{
  const float* viewAlpha = tab->viewAlpha.data();
  const float* extinction = tab->extinction.data();
  const float dt = static_cast<float>(view.dt);
  const double termAcc = opt.termination;
  const detail::Entries entries = this->MakeEntries();
  detail::Plane tilted;
  tilted.vol = vol;
  detail::SliceLookup<Sampling::Free> look;
  look.SetUp(tilted);
  s.fanSamples.clear();
  s.fanStart.resize(view.width + 1);
  for (int i = fan.iLo; i <= fan.iHi; ++i)
  {
    s.fanStart[i] = static_cast<int>(s.fanSamples.size());
    const FanColumn col = this->FanColumnOf(fan, i);
    const float ds = static_cast<float>(col.L) * dt;
    look.SetStep(col.step);
    int k = s.colFirst[i];
    for (double T = 1.0; k <= s.colLast[i] && detail::Open(T, termAcc);)
    {
      const glm::vec3 p = col.p0 + static_cast<float>(k) * col.step;
      look.AtZ(p.z);
      auto c = look.Place(p.x, p.y);
      const int r = look.occ0 ? look.Radius(c) : 0;
      if (r > 0)
      {
        k = look.SkipTilted(c, p.z, k); // empty space: nothing there up to the skip's end
        continue;
      }
      look.Weigh(c);
      const int idx = entries.Of(look, c, p);
      if (idx >= 0)
      {
        const float factor = em.go ? em.OpacityFactor(look.Gradient(c)) : 1.0f;
        T *= 1.0 - factor * (viewAlpha[idx] > 0.0f ? detail::OneMinusExp(extinction[idx] * ds) : 0.0f);
        s.fanSamples.push_back({ k, idx });
      }
      ++k;
    }
  }
  s.fanStart[fan.iHi + 1] = static_cast<int>(s.fanSamples.size());
}

/// Pass 2 (shadows on): s.fanLight gets the light reaching every sample of
/// pass 1, line by line of the row's depth samples.
inline void Renderer::FanLightPass(const Fan& fan, Scratch& s) const
{
  if (!opt.shadows)
  {
    return;
  }
  const int iLo = fan.iLo, iHi = fan.iHi;
  const FanPlane& f = fan.f;
  const FanLight fl = this->FanLightSetUp(fan, s);
  const Scratch::FanSample* smp = s.fanSamples.data();
  int kMax = -1;
  for (int i = iLo; i <= iHi; ++i)
  {
    kMax = s.fanStart[i + 1] > s.fanStart[i] ? std::max(kMax, smp[s.fanStart[i + 1] - 1].k) : kMax;
  }
  s.fanLight.resize(s.fanSamples.size());
  std::vector<int>& next = s.colLast; // each column's next sample (colLast is not needed again)
  std::copy(s.fanStart.begin() + iLo, s.fanStart.begin() + iHi + 1, next.begin() + iLo);
  detail::Plane tilted;
  tilted.vol = vol;
  detail::SliceLookup<Sampling::Free> look;
  look.SetUp(tilted);
  for (int k = 0; k <= kMax; ++k)
  {
    const double t = f.tMin + k * view.dt;
    for (int i = iLo; i <= iHi; ++i)
    {
      const int n = next[i];
      if (n < s.fanStart[i + 1] && smp[n].k == k)
      {
        const double u = (f.slope0 + i * f.slopeStep) * t;
        s.fanLight[n] = fl.single ? s.rays.Light(t, u) : this->FanGridLight(fl, s, k, u);
        next[i] = n + 1;
      }
    }
    if (fl.single)
    {
      // Equation 2 for every light ray across depth row k (a line in the volume).
      this->AbsorbLine(s.rays, look, fan.eye + t * fan.tIdx, fan.rIdx, glm::vec3(view.dt * fan.tIdx), t,
        view.dt, static_cast<float>(view.dt), -VTK_SLIT_INF, VTK_SLIT_INF);
    }
  }
}

/// Pass 3: the samples' light (equations 3-7) into their view rays, each
/// column in its own frame.
template <Shading H, bool Positional, typename Acc>
void Renderer::FanComposite(
  const Fan& fan, detail::Emitter<Incident::Swept, H, Positional>& em, Scratch& s) const
{
  const float* viewAlpha = tab->viewAlpha.data();
  const float* extinction = tab->extinction.data();
  const float* litWeight = tab->litWeight.data();
  const float dt = static_cast<float>(view.dt);
  detail::Plane tilted;
  tilted.vol = vol;
  detail::SliceLookup<Sampling::Free> look;
  look.SetUp(tilted);
  FillLights colFill;
  if (em.fill)
  {
    colFill = fill;
    em.fill = &colFill;
  }
  std::vector<detail::ViewRay<Acc>>& rays = ViewRays<Acc>(s);
  rays.assign(static_cast<size_t>(fan.iHi - fan.iLo + 1), detail::ViewRay<Acc>());
  detail::LitBatch<Acc> batch;
  for (int i = fan.iLo; i <= fan.iHi; ++i)
  {
    const FanColumn col = this->FanColumnOf(fan, i);
    this->FanColumnShader(fan.f, col, em.shader, colFill);
    const float L = static_cast<float>(col.L), ds = L * dt;
    for (int n = s.fanStart[i]; n < s.fanStart[i + 1]; ++n)
    {
      const int k = s.fanSamples[n].k, idx = s.fanSamples[n].idx;
      const glm::vec3 p = col.p0 + static_cast<float>(k) * col.step;
      look.AtZ(p.z);
      // The step's own opacity, and the tables' terms scaled to it.
      const float alpha = detail::OneMinusExp(extinction[idx] * ds);
      const float scale = viewAlpha[idx] > 0.0f ? alpha / viewAlpha[idx] : L;
      const double tk = fan.f.tMin + k * view.dt;
      const float along = static_cast<float>(detail::AlongView(fan.f.light, col.slope * tk, tk)); // (LitAcross)
      const float incident =
        opt.shadows ? s.fanLight[n] * static_cast<float>(detail::SelfShadowing(along * alpha)) / litWeight[idx] : 1.0f;
      const float t = static_cast<float>(tk * col.L);
      em.Defer(batch, rays, i - fan.iLo, idx, incident, look, look.Locate(p.x, p.y), 0.0f, t, scale);
    }
    em.Flush(batch, rays); // (the next column has its own frame)
  }
  detail::StoreViewRays(rays, fan.iLo, fan.iHi, s);
}

/// The shader in column col's frame: (u, t) of the row's plane turned so
/// that t runs along the column's ray (u' = (u - slope t) / L,
/// t' = (slope u + t) / L); the sample at (0, t L).
template <Shading H, bool Positional>
void Renderer::FanColumnShader(const FanPlane& f, const FanColumn& col,
  detail::Shader<H, Positional>& shader, FillLights& colFill) const
{
  const View::Perspective& P = view.persp;
  const double c = 1.0 / col.L, sn = col.slope / col.L;
  auto turn = [&](const glm::dvec3& v) { return glm::dvec3(c * v.x - sn * v.y, sn * v.x + c * v.y, v.z); };
  glm::dmat3 toPlane; // index gradient -> (right, T, N) -> the column's frame
  for (int a = 0; a < 3; ++a)
  {
    const glm::dvec3 g = P.gradientToWorld[a];
    toPlane[a] = turn(glm::dvec3(glm::dot(P.rightW, g), glm::dot(f.T, g), glm::dot(f.N, g)));
    shader.toView[a] = vec4a(glm::vec3(toPlane[a]), 0.0f);
  }
  if (H == Shading::Off)
  {
    return;
  }
  const glm::vec3 V(0.0f, -1.0f, 0.0f);
  shader.lightDir = glm::vec3(turn(glm::dvec3(f.light.toLight)));
  shader.halfDir = detail::HalfVector(shader.lightDir, V);
  shader.lightPos = glm::vec2(turn(glm::dvec3(f.light.position, 0.0)));
  for (int k = 0; k < fill.count; ++k)
  {
    const glm::dvec3& l = fill.toLightW[k];
    colFill.toLight[k] = glm::vec3(turn(glm::dvec3(glm::dot(l, P.rightW), glm::dot(l, f.T), glm::dot(l, f.N))));
    colFill.half[k] = detail::HalfVector(colFill.toLight[k], V);
  }
}

} // namespace slitlight

#endif
