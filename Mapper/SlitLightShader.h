// SlitLightShader.h: the reflection of the slit light (section 3.2,
// equations 4-7) with gradient normals, two-sided, as VTK shades volumes:
// diffuse max(N.L, 0) and Blinn's specular (N.H)^power (BlinnWeight), for
// one sample (Phong) or four at once (PhongN: the same operations lane by
// lane, so the same bits); and the fill lights' (Fill). Included by
// SlitLightComposite.h.
#ifndef SlitLightShader_h
#define SlitLightShader_h

#include <cmath>

namespace slitlight
{
namespace detail
{

/// The reflection of the slit light in a parallel view (equations 4-7),
/// with what does not change within a frame worked out once.
template <Shading H, bool Positional>
struct Shader
{
  vec4a toView[3];            // index gradient -> (u, t, up): the matrix's columns
  glm::vec3 lightDir{ 0.0f }; // directional: unit vector to the light
  glm::vec3 halfDir{ 0.0f };  // directional: the half vector of lightDir and the viewer
  glm::vec2 lightPos{ 0.0f }; // positional: (u, t) of the slit
  float power = 1.0f;
  const float* powTable = nullptr; // x^power on [0, 1], powSize entries; null: std::pow
  int powSize = 0;

  SLITLIGHT_INLINE float Pow(float x) const
  {
    if (!powTable)
    {
      return std::pow(x, power);
    }
    const float c = x * (powSize - 1);
    const int i = std::min(static_cast<int>(c), powSize - 2);
    return Lerp(powTable[i], powTable[i + 1], c - i);
  }

  /// The unit normal (two-sided: facing the viewer, V = -t) of index
  /// gradient g; false where there is no surface.
  SLITLIGHT_INLINE bool Normal(const vec4a& g, glm::vec3& n) const
  {
    const vec4a v = toView[0] * g.x + toView[1] * g.y + toView[2] * g.z;
    n = glm::vec3(v.x, v.y, v.z);
    const float len2 = n.x * n.x + n.y * n.y + n.z * n.z;
    if (!(len2 > 1e-24f))
    {
      return false; // no surface: no reflection (and no NaN)
    }
    n *= 1.0f / std::sqrt(len2);
    if (n.y > 0.0f)
    {
      n = -n;
    }
    return true;
  }

  /// The weights of a sample with index gradient g at (u, t): max(N.L, 0)
  /// for the diffuse term and BlinnWeight for the specular one.
  SLITLIGHT_INLINE glm::vec2 Phong(const vec4a& g, float u, float t) const
  {
    glm::vec3 n;
    if (!this->Normal(g, n))
    {
      return glm::vec2(0.0f);
    }
    glm::vec3 l = lightDir, h = halfDir;
    if (Positional)
    {
      const float tx = lightPos.x - u, ty = lightPos.y - t;
      const float d = std::sqrt(tx * tx + ty * ty);
      l = d > 0.0f ? glm::vec3(tx / d, ty / d, 0.0f) : glm::vec3(0.0f, -1.0f, 0.0f);
      // h = (l + V) / |l + V| with V = (0, -1, 0)
      const float hy = l.y - 1.0f, h2 = l.x * l.x + hy * hy;
      const float inv = h2 > 0.0f ? 1.0f / std::sqrt(h2) : 0.0f;
      h = glm::vec3(l.x * inv, hy * inv, 0.0f);
    }
    const float ndotl = (n.x * l.x + n.y * l.y) + n.z * l.z;
    glm::vec2 w(std::max(ndotl, 0.0f), 0.0f);
    if (H == Shading::Phong)
    {
      const float ndoth = (n.x * h.x + n.y * h.y) + n.z * h.z;
      w.y = BlinnWeight(ndotl, ndoth, [this](float x) { return this->Pow(x); });
    }
    return w;
  }

  /// The fill lights' diffuse and specular sums (rgb) at index gradient g.
  SLITLIGHT_INLINE void Fill(const FillLights& fill, const vec4a& g, vec4a& diffuse, vec4a& specular) const
  {
    diffuse = specular = vec4a(0.0f);
    glm::vec3 n;
    if (!this->Normal(g, n))
    {
      return;
    }
    for (int k = 0; k < fill.count; ++k)
    {
      const glm::vec3& l = fill.toLight[k];
      const float ndotl = glm::dot(n, l);
      diffuse += vec4a(std::max(ndotl, 0.0f) * fill.diffuse[k], 0.0f);
      if (H == Shading::Phong)
      {
        const float ndoth = glm::dot(n, fill.half[k]);
        specular += vec4a(BlinnWeight(ndotl, ndoth, [this](float x) { return this->Pow(x); }) * fill.specular[k], 0.0f);
      }
    }
  }

  /// Phong for the samples g[0..n) at (u[k], t[k]), n a multiple of 4: the
  /// diffuse weights into wx, the specular ones into wy. Four lanes cost
  /// about what one sample did (the shaded samples were a third of a
  /// plane's time).
  void PhongN(const vec4a* g, const float* u, const float* t, int n, float* wx, float* wy) const
  {
#if SLITLIGHT_SSE2
    // (std::max(a, b) is _mm_max_ps(b, a): both give a for NaN)
    const __m128 zero = _mm_setzero_ps(), minus0 = _mm_set1_ps(-0.0f);
    __m128 m[3][3]; // m[c][r]: toView[c][r] in every lane (loaded once: wx may alias them)
    for (int c = 0; c < 3; ++c)
    {
      for (int r = 0; r < 3; ++r)
      {
        m[c][r] = _mm_set1_ps(toView[c][r]);
      }
    }
    const __m128 lightLanes[3] = { _mm_set1_ps(lightDir.x), _mm_set1_ps(lightDir.y),
      _mm_set1_ps(lightDir.z) };
    const __m128 halfLanes[3] = { _mm_set1_ps(halfDir.x), _mm_set1_ps(halfDir.y), _mm_set1_ps(halfDir.z) };
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 slitU = _mm_set1_ps(lightPos.x), slitT = _mm_set1_ps(lightPos.y);
    const Pow4Table pow4 = this->MakePow4();
    for (int k = 0; k < n; k += 4)
    {
      __m128 gx = Load(g[k]), gy = Load(g[k + 1]), gz = Load(g[k + 2]), gw = Load(g[k + 3]);
      _MM_TRANSPOSE4_PS(gx, gy, gz, gw); // lane j: sample k + j
      __m128 v[3];
      for (int r = 0; r < 3; ++r)
      {
        v[r] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(m[0][r], gx), _mm_mul_ps(m[1][r], gy)), _mm_mul_ps(m[2][r], gz));
      }
      const __m128 len2 =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(v[0], v[0]), _mm_mul_ps(v[1], v[1])), _mm_mul_ps(v[2], v[2]));
      const __m128 surface = _mm_cmpgt_ps(len2, _mm_set1_ps(1e-24f)); // else no reflection
      const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(len2));
      __m128 nv[3];
      for (int r = 0; r < 3; ++r)
      {
        nv[r] = _mm_mul_ps(v[r], inv);
      }
      // Two-sided: flip the normals whose t component is positive.
      const __m128 flip = _mm_and_ps(_mm_cmpgt_ps(nv[1], zero), minus0);
      for (int r = 0; r < 3; ++r)
      {
        nv[r] = _mm_xor_ps(nv[r], flip);
      }
      __m128 l[3] = { lightLanes[0], lightLanes[1], lightLanes[2] };
      __m128 h[3] = { halfLanes[0], halfLanes[1], halfLanes[2] };
      if (Positional)
      {
        const __m128 tx = _mm_sub_ps(slitU, _mm_loadu_ps(u + k));
        const __m128 ty = _mm_sub_ps(slitT, _mm_loadu_ps(t + k));
        const __m128 d = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(tx, tx), _mm_mul_ps(ty, ty)));
        const __m128 away = _mm_cmpgt_ps(d, zero);
        l[0] = _mm_and_ps(away, _mm_div_ps(tx, d));
        l[1] = Select(away, _mm_div_ps(ty, d), _mm_set1_ps(-1.0f));
        l[2] = zero;
        const __m128 hy = _mm_sub_ps(l[1], one);
        const __m128 h2 = _mm_add_ps(_mm_mul_ps(l[0], l[0]), _mm_mul_ps(hy, hy));
        const __m128 hInv = _mm_and_ps(_mm_cmpgt_ps(h2, zero), _mm_div_ps(one, _mm_sqrt_ps(h2)));
        h[0] = _mm_mul_ps(l[0], hInv);
        h[1] = _mm_mul_ps(hy, hInv);
        h[2] = zero;
      }
      const __m128 ndotl =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(nv[0], l[0]), _mm_mul_ps(nv[1], l[1])), _mm_mul_ps(nv[2], l[2]));
      _mm_storeu_ps(wx + k, _mm_and_ps(surface, _mm_max_ps(zero, ndotl)));
      if (H == Shading::Phong)
      {
        const __m128 ndoth =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(nv[0], h[0]), _mm_mul_ps(nv[1], h[1])), _mm_mul_ps(nv[2], h[2]));
        // BlinnWeight: n.l > 0 and n.h > 0.001 (no surface: 0, so that the
        // table index stays in range)
        const __m128 lit = _mm_and_ps(
          surface, _mm_and_ps(_mm_cmpgt_ps(ndotl, zero), _mm_cmpgt_ps(ndoth, _mm_set1_ps(0.001f))));
        const __m128 x = _mm_and_ps(lit, _mm_min_ps(ndoth, one));
        _mm_storeu_ps(wy + k, _mm_and_ps(lit, this->Pow4(pow4, x)));
      }
      else
      {
        _mm_storeu_ps(wy + k, zero);
      }
    }
#else
    for (int k = 0; k < n; ++k)
    {
      const glm::vec2 w = this->Phong(g[k], u[k], t[k]);
      wx[k] = w.x;
      wy[k] = w.y;
    }
#endif
  }

#if SLITLIGHT_SSE2
  static SLITLIGHT_INLINE __m128 Load(const vec4a& a) { return _mm_loadu_ps(&a.x); }

  /// mask ? a : b, lane by lane.
  static SLITLIGHT_INLINE __m128 Select(__m128 mask, __m128 a, __m128 b)
  {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  }

  /// The power table's constants in every lane.
  struct Pow4Table
  {
    __m128 last, lastCell; // powSize - 1, powSize - 2
  };
  Pow4Table MakePow4() const
  {
    return { _mm_set1_ps(static_cast<float>(powSize - 1)), _mm_set1_ps(static_cast<float>(powSize - 2)) };
  }

  /// Pow of four values >= 0 (as Pow: min(int(c), size - 2) is
  /// int(min(c, size - 2)) for c >= 0).
  SLITLIGHT_INLINE __m128 Pow4(const Pow4Table& p4, __m128 x) const
  {
    alignas(16) float in[4], out[4];
    if (!powTable)
    {
      _mm_store_ps(in, x);
      for (int k = 0; k < 4; ++k)
      {
        out[k] = this->Pow(in[k]);
      }
      return _mm_load_ps(out);
    }
    const __m128 c = _mm_mul_ps(x, p4.last);
    const __m128i i = _mm_cvttps_epi32(_mm_min_ps(c, p4.lastCell));
    alignas(16) int at[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(at), i);
    alignas(16) float a[4], b[4];
    for (int k = 0; k < 4; ++k)
    {
      a[k] = powTable[at[k]];
      b[k] = powTable[at[k] + 1];
    }
    const __m128 lo = _mm_load_ps(a);
    const __m128 f = _mm_sub_ps(c, _mm_cvtepi32_ps(i));
    return _mm_add_ps(lo, _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b), lo), f));
  }
#endif
};

} // namespace detail
} // namespace slitlight

#endif
