// SlitLightSimd.h: four floats in one SIMD register where GLM can (SSE on
// x86; plain C++ elsewhere): rgba pixels, rgb colours and gradients with a
// spare lane. The module is built with GLM_FORCE_INTRINSICS (CMakeLists.txt).
#ifndef SlitLightSimd_h
#define SlitLightSimd_h

#include <cstring>

// SSE2 intrinsics where the processor has them (-DSLITLIGHT_SSE2=0 builds
// the plain C++ that must give the same images, to check them).
#ifndef SLITLIGHT_SSE2
#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#define SLITLIGHT_SSE2 1
#else
#define SLITLIGHT_SSE2 0
#endif
#endif
#if SLITLIGHT_SSE2
#include <emmintrin.h>
#endif

#include <glm/glm.hpp>
#if GLM_CONFIG_ALIGNED_GENTYPES == GLM_ENABLE
#include <glm/gtc/type_aligned.hpp>
#endif

namespace slitlight
{
#if GLM_CONFIG_ALIGNED_GENTYPES == GLM_ENABLE
using vec4a = glm::aligned_vec4;
#else
using vec4a = glm::vec4;
#endif

/// Four floats from p (any alignment).
inline vec4a Load4(const float* p)
{
  vec4a v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// a + (b - a) f in every lane.
inline vec4a Lerp4(const vec4a& a, const vec4a& b, float f)
{
  return a + (b - a) * f;
}
} // namespace slitlight

#endif
