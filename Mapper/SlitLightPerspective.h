// SlitLightPerspective.h: exact perspective for the slit-light kernel.
//
// Every image row's rays lie in one plane through the eye, spanned by the
// camera's right vector and the row's centre ray T. In that plane column i's
// ray runs u = (slope0 + i slopeStep) t, and the slit light is the point
// where the line through the light along the view-up crosses the plane, so
// the paper's one-plane-one-row traversal applies unchanged: front to back,
// line of samples by line of samples, with the light rays followed exactly.
// Included at the end of SlitLightKernel.h.
#ifndef SlitLightPerspective_h
#define SlitLightPerspective_h

namespace slitlight
{

inline Renderer::FanPlane Renderer::FanPlaneOf(int j) const
{
  const View::Perspective& P = view.persp;
  FanPlane f;
  // The camera's window centre shifts the frustum (VTK's off-axis projection).
  const double y = (2.0 * j + 1.0) / view.height - 1.0 + P.centre[1];
  const glm::dvec3 d = P.dopW + y * P.tanH * P.upW;
  const double len = glm::length(d);
  f.T = d / len;
  f.N = glm::normalize(glm::cross(P.rightW, f.T));
  f.slope0 = (1.0 / view.width - 1.0 + P.centre[0]) * P.tanW / len;
  f.slopeStep = 2.0 / view.width * P.tanW / len;
  f.tMin = VTK_SLIT_INF;
  f.tMax = -VTK_SLIT_INF;
  for (const glm::dvec3& c : P.corners)
  {
    const double t = glm::dot(c - P.eyeW, f.T);
    f.tMin = std::min(f.tMin, t);
    f.tMax = std::max(f.tMax, t);
  }
  f.tBack = f.tMin;
  f.tMin = std::max(f.tMin, 1e-6 * std::max(std::abs(f.tMax), 1.0));
  f.light = light;
  if (P.positional)
  {
    // Where the slit (the line through the light along the view-up) crosses the plane.
    const double along = glm::dot(P.upW, f.N);
    const double sh = std::abs(along) > 1e-12 ? -glm::dot(P.point - P.eyeW, f.N) / along : 0.0;
    const glm::dvec3 q = P.point + sh * P.upW - P.eyeW;
    f.light.positional = true;
    f.light.position = glm::dvec2(glm::dot(q, P.rightW), glm::dot(q, f.T));
  }
  else
  {
    glm::dvec2 w(glm::dot(P.travel, P.rightW), glm::dot(P.travel, f.T));
    const double wl = glm::length(w);
    f.light.positional = false;
    f.light.direction = wl > 0.0 ? w / wl : glm::dvec2(0.0, 1.0);
    // Shading takes the light's own direction, in the row's (right, T, N).
    const glm::dvec3 to = -P.travel;
    const double tl = glm::length(to);
    f.light.toLight = tl > 0.0
      ? glm::vec3(glm::dvec3(glm::dot(to, P.rightW), glm::dot(to, f.T), glm::dot(to, f.N)) / tl)
      : glm::vec3(0.0f, -1.0f, 0.0f);
  }
  return f;
}

/// True when every perspective row can be lit in one front-to-back pass
/// (the light ahead of the samples, within 45 degrees, as SinglePass).
inline bool Renderer::PerspectiveSinglePass() const
{
  for (int j = 0; j < view.height; ++j)
  {
    if (!this->FanSinglePass(this->FanPlaneOf(j)))
    {
      return false;
    }
  }
  return true;
}

/// One row's test for PerspectiveSinglePass.
inline bool Renderer::FanSinglePass(const FanPlane& f) const
{
  if (!opt.shadows || f.tMax <= f.tMin)
  {
    return true;
  }
  if (this->FanLitFromBehindTheEye(f))
  {
    return false; // (the grid's sweep crosses the volume behind the eye)
  }
  if (!f.light.positional)
  {
    return f.light.direction.y >= std::abs(f.light.direction.x);
  }
  const double ahead = f.tMin - f.light.position.y;
  const double sLo = f.slope0, sHi = f.slope0 + (view.width - 1) * f.slopeStep;
  double side = 0.0;
  for (double t : { f.tMin, f.tMax })
  {
    for (double sl : { sLo, sHi })
    {
      side = std::max(side, std::abs(sl * t - f.light.position.x) - (t - f.tMin));
    }
  }
  return ahead > 0.0 && ahead >= side;
}

/// True when light reaches the row's samples through the volume behind the
/// eye (the camera inside its depth range): a light behind the first
/// samples, or a directional one travelling forward that is not a headlight
/// (whose rays start at the eye).
inline bool Renderer::FanLitFromBehindTheEye(const FanPlane& f) const
{
  if (!(f.tBack < f.tMin))
  {
    return false;
  }
  return f.light.positional ? f.light.position.y < f.tMin : f.light.direction.y > 0.0 && !view.persp.fromEye;
}

/// The samples of perspective row j: for every column, the depth samples
/// [colFirst, colLast] of its ray inside the volume and in front of opaque
/// geometry; false when no column has any.
inline bool Renderer::FanSetUp(int j, Fan& fan, Scratch& s) const
{
  const View::Perspective& P = view.persp;
  fan.f = this->FanPlaneOf(j);
  const FanPlane& f = fan.f;
  const int w = view.width;
  if (!(f.tMax > f.tMin))
  {
    return false;
  }
  const double dt = view.dt;
  fan.nT = std::max(1, static_cast<int>(std::ceil((f.tMax - f.tMin) / dt)) + 1);
  fan.eye = P.worldToIndex * P.eyeW + P.worldToIndexOffset;
  fan.rIdx = P.worldToIndex * P.rightW;
  fan.tIdx = P.worldToIndex * f.T;
  const glm::dvec3& eye = fan.eye;

  // Samples of each column inside the volume, by a slab test in 3D.
  s.colFirst.assign(w, 1);
  s.colLast.assign(w, 0);
  int& iLo = fan.iLo;
  int& iHi = fan.iHi;
  iLo = w;
  iHi = -1;
  // The clipping range: eye depth = t (T . dop) along the row's plane.
  const double perDepth = 1.0 / glm::dot(f.T, P.dopW);
  for (int i = 0; i < w; ++i)
  {
    const double sl = f.slope0 + i * f.slopeStep;
    const glm::dvec3 dir = fan.tIdx + sl * fan.rIdx;
    double lo = std::max(f.tMin, view.clipNear * perDepth), hi = std::min(f.tMax, view.clipFar * perDepth);
    for (int a = 0; a < 3; ++a)
    {
      const double minIdx = -detail::LoneHalf(vol->dims[a]);
      const double maxIdx = vol->dims[a] - 1 - minIdx;
      if (std::abs(dir[a]) < 1e-300)
      {
        if (eye[a] < minIdx || eye[a] > maxIdx)
        {
          lo = 1.0;
          hi = 0.0;
        }
        continue;
      }
      double t0 = (minIdx - eye[a]) / dir[a], t1 = (maxIdx - eye[a]) / dir[a];
      if (t0 > t1)
      {
        std::swap(t0, t1);
      }
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    }
    if (lo <= hi)
    {
      s.colFirst[i] = std::max(0, static_cast<int>(std::ceil((lo - f.tMin) / dt - 1e-9)));
      s.colLast[i] = std::min(fan.nT - 1, static_cast<int>(std::floor((hi - f.tMin) / dt + 1e-9)));
      if (s.colFirst[i] <= s.colLast[i])
      {
        iLo = std::min(iLo, i);
        iHi = std::max(iHi, i);
      }
    }
  }
  if (view.stopDepth)
  {
    // Opaque geometry: depth d in [0, 1] is the eye depth
    // 2 n f / (f + n - (2 d - 1)(f - n)); along the row plane t = depth * |d_j|.
    const double n = view.clipNear, fa = view.clipFar;
    const double len = 1.0 / glm::dot(f.T, P.dopW);
    for (int i = iLo; i <= iHi; ++i)
    {
      const double z = 2.0 * view.stopDepth[static_cast<size_t>(j) * w + i] - 1.0;
      const double eyeDepth = 2.0 * n * fa / (fa + n - z * (fa - n));
      const double tStop = eyeDepth * len;
      const int last = static_cast<int>(std::ceil((tStop - f.tMin) / dt)) - 1;
      s.colLast[i] = std::min(s.colLast[i], last);
    }
  }
  return iLo <= iHi;
}

/// The light of a perspective row (shadows on): a bundle of rays crossing
/// the row's samples at most one far column apart when one front-to-back
/// pass can carry it (fl.single); else (a light beside, inside or behind)
/// the light reaching the plane swept out from the slit first on a
/// Cartesian grid of the plane (columns `spacing` apart, the same depth
/// rows) into s.field, as in a parallel view, to be read at each sample
/// (FanGridLight).
inline Renderer::FanLight Renderer::FanLightSetUp(const Fan& fan, Scratch& s) const
{
  const FanPlane& f = fan.f;
  FanLight fl;
  const double sLo = f.slope0 + fan.iLo * f.slopeStep, sHi = f.slope0 + fan.iHi * f.slopeStep;
  fl.uLo = std::min(sLo * f.tMin, sLo * f.tMax);
  fl.uHi = std::max(sHi * f.tMin, sHi * f.tMax);
  fl.spacing = std::max(f.slopeStep * f.tMax, 1e-12);
  fl.single = this->FanSinglePass(f);
  fl.nU = fl.single ? 0 : static_cast<int>(std::ceil((fl.uHi - fl.uLo) / fl.spacing)) + 1;
  if (!fl.single)
  {
    // The grid on whole multiples of its spacing from the centre ray, so
    // that a mirror of the row about it, or a narrower view, keeps it. (An
    // odd width's outer rays end on those multiples: rounded, a hair beyond
    // one gave one side an extra column, the column sweeps' rays there
    // another spacing, and a light's mirror image another shadow.)
    const double first = std::floor(fl.uLo / fl.spacing + 1e-9), last = std::ceil(fl.uHi / fl.spacing - 1e-9);
    if (last - first < 1e8)
    {
      fl.uLo = first * fl.spacing;
      fl.uHi = last * fl.spacing;
      fl.nU = static_cast<int>(last - first) + 1;
    }
  }
  if (!opt.shadows)
  {
    return fl;
  }
  if (!fl.single)
  {
    Renderer grid = *this;
    grid.view.persp.enabled = false;
    grid.view.width = fl.nU;
    grid.view.du = fl.spacing;
    // (from the volume's nearest depth where what lies behind the eye shadows too)
    const double behind = this->FanLitFromBehindTheEye(f) ? std::min((f.tMin - f.tBack) / view.dt, 1e7) : 0.0;
    fl.back = behind > 0.0 ? static_cast<int>(std::ceil(behind)) : 0;
    grid.view.tMin = f.tMin - fl.back * view.dt;
    grid.view.tMax = f.tMin + (fan.nT - 1) * view.dt;
    grid.view.colStep = fl.spacing * fan.rIdx;
    grid.view.depthStep = fan.tIdx;
    grid.light = f.light;
    grid.light.position.x -= fl.uLo;
    detail::Plane tilted;
    tilted.vol = vol;
    tilted.free = true;
    detail::SliceLookup<Sampling::Free> look;
    look.SetUp(tilted);
    s.field.assign(static_cast<size_t>(fan.nT + fl.back) * fl.nU, 1.0f);
    grid.SweepLight(look, fan.eye + fl.uLo * fan.rIdx, fan.nT + fl.back, 0, fl.nU - 1, s);
  }
  else if (f.light.positional)
  {
    const double uL = f.light.position.x, tL = f.light.position.y;
    double lo = VTK_SLIT_INF, hi = -VTK_SLIT_INF;
    for (double t : { f.tMin, f.tMax })
    {
      for (double u : { fl.uLo, fl.uHi })
      {
        lo = std::min(lo, (u - uL) / (t - tL));
        hi = std::max(hi, (u - uL) / (t - tL));
      }
    }
    s.rays.Diverging(tL, uL, lo, hi, f.tMax, fl.spacing, { 0.5 * (f.tMin + f.tMax), fl.uLo, 0.5 * (fl.uLo + fl.uHi) });
  }
  else
  {
    s.rays.Parallel(f.light.direction.x / f.light.direction.y, f.tMin, f.tMax, fl.uLo, fl.uHi, fl.spacing,
      0.5 * (f.tMin + f.tMax));
  }
  return fl;
}

/// The swept light (FanLightSetUp, not single) at depth row k, u along the row.
inline float Renderer::FanGridLight(const FanLight& fl, const Scratch& s, int k, double u) const
{
  const int nU = fl.nU;
  const double c = std::min(std::max((u - fl.uLo) / fl.spacing, 0.0), nU - 1.0);
  const int c0 = std::min(static_cast<int>(c), std::max(nU - 2, 0));
  const int c1 = std::min(c0 + 1, nU - 1);
  const float fr = static_cast<float>(c - c0);
  const float* row = &s.field[static_cast<size_t>(k + fl.back) * nU];
  return row[c0] + (row[c1] - row[c0]) * fr;
}

/// A perspective row: section 3.3's front-to-back pass over a plane
/// through the eye. The samples of column i at depth t lie on its ray,
/// u = (slope0 + i slopeStep) t; the light rays are followed as in a
/// parallel plane, in the plane's own (u, t) frame.
template <bool Shade>
void Renderer::FanRow(const Fan& fan, float* out, Scratch& s) const
{
  const View::Perspective& P = view.persp;
  const FanPlane& f = fan.f;
  const int w = view.width, nT = fan.nT, iLo = fan.iLo, iHi = fan.iHi;
  const double dt = view.dt;
  const glm::dvec3 &eye = fan.eye, &rIdx = fan.rIdx, &tIdx = fan.tIdx;
  glm::dmat3 basisT; // rows: right, T, N
  basisT[0] = glm::dvec3(P.rightW.x, f.T.x, f.N.x);
  basisT[1] = glm::dvec3(P.rightW.y, f.T.y, f.N.y);
  basisT[2] = glm::dvec3(P.rightW.z, f.T.z, f.N.z);
  const glm::dmat3 gradientToPlane = basisT * P.gradientToWorld;
  glm::vec3 fillToLight[FillLights::Max];
  for (int k = 0; k < fill.count; ++k)
  {
    const glm::dvec3& w = fill.toLightW[k];
    fillToLight[k] = glm::vec3(glm::dot(w, P.rightW), glm::dot(w, f.T), glm::dot(w, f.N));
  }
  s.viewT.assign(w, 1.0f);
  s.color.assign(3 * static_cast<size_t>(w), 0.0f);

  // ABSORP_PATH1: rays covering the row's samples, or the light swept over a grid.
  RayBundle& rays = s.rays;
  const FanLight fl = this->FanLightSetUp(fan, s);
  const bool single = fl.single;
  auto lightAt = [&](int k, double u, double t) {
    return !opt.shadows ? 1.0f : (single ? rays.Light(t, u) : this->FanGridLight(fl, s, k, u));
  };

  detail::Plane plane;
  const float term = opt.termination;
  for (int k = 0; k < nT; ++k)
  {
    const double t = f.tMin + k * dt;
    bool anyOpen = false;
    for (int i = iLo; i <= iHi; ++i)
    {
      const bool open = detail::Open(s.viewT[i], term);
      anyOpen = anyOpen || (open && k <= s.colLast[i]);
      if (k < s.colFirst[i] || k > s.colLast[i] || !open)
      {
        continue;
      }
      const double sl = f.slope0 + i * f.slopeStep;
      const double u = sl * t;
      const glm::dvec3 p = fan.At(u, t);
      if (!this->PlaneAt(p.z, plane))
      {
        continue;
      }
      const float d = plane.Density(p.x, p.y);
      if (IsOutside(d))
      {
        continue;
      }
      const int idx = tab->Index(d);
      if (tab->empty[idx])
      {
        continue;
      }
      // The step along this column's ray is longer than dt by its slope.
      detail::Sample smp = detail::StepSample(*tab, idx, this->FanStep(f, i), opt.shadows);
      if (opt.shadows)
      {
        smp.lit = static_cast<float>(detail::SelfShadowing(detail::AlongView(f.light, u, t) * smp.alpha)); // (LitAcross)
      }
      const float incident = lightAt(k, u, t);
      auto gradient = [&]() {
        return glm::vec3(gradientToPlane * glm::dvec3(plane.Gradient(p.x, p.y)));
      };
      if (go.table)
      {
        // VTK's gradient opacity scales the opacity and all it returns.
        const glm::vec3 g = gradient();
        const float factor = go.Factor(glm::dot(g, g));
        smp.alpha *= factor;
        smp.scattering *= factor;
        smp.reflectance *= factor;
      }
      if (vol->colour)
      {
        // Dependent components: the voxels' colour tints all but the specular term.
        const glm::vec3 c = plane.Colour(p.x, p.y);
        smp.scattering *= c;
        smp.reflectance *= c;
      }
      const float alpha = smp.alpha;
      const glm::vec3 V = glm::vec3(glm::normalize(glm::dvec3(-sl, -1.0, 0.0)));
      const glm::vec3 e = detail::Emission<Shade>(smp, incident, f.light, refl, gradient, V, u, t, fill, fillToLight);
      s.color[3 * i] += s.viewT[i] * e.x;
      s.color[3 * i + 1] += s.viewT[i] * e.y;
      s.color[3 * i + 2] += s.viewT[i] * e.z;
      s.viewT[i] *= 1.0f - alpha;
    }
    if (!anyOpen)
    {
      break;
    }
    if (opt.shadows && single)
    {
      for (int r = 0; r < rays.count; ++r)
      {
        if (rays.T[r] <= 0.0f)
        {
          continue;
        }
        const glm::dvec3 p = fan.At(rays.Position(r, t), t);
        if (this->PlaneAt(p.z, plane))
        {
          this->AbsorbRay(rays, r, plane.Density(p.x, p.y), dt);
        }
      }
    }
  }
  this->WriteColumns(out, iLo, iHi, s);
}

} // namespace slitlight

#endif
