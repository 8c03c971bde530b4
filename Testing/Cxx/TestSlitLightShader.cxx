// The reflection four samples at a time (Shader::PhongN, SSE2 where the
// processor has it) gives the same bits as one sample at a time
// (Shader::Phong), which the images' references were made with: random
// gradients, zero and tiny ones, normals facing the viewer or away, the
// directional and the positional light (the slit on a sample too), diffuse
// only and Phong, with the power table and with std::pow. And a flat
// voxel's direction inline (InteriorFlatDirection, the kernel's interior
// samples) is FlatVoxelDirection's to the bit.
//
// Usage: TestSlitLightShader (exit status 0: all equal)
#include "SlitLightKernel.h"

#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace
{
using slitlight::vec4a;
using slitlight::Shading;

bool SameBits(float a, float b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <Shading H, bool Positional>
int Compare(const char* name, bool table, std::mt19937& rng)
{
  slitlight::detail::Shader<H, Positional> shader;
  // A rotation with a scaling per axis (anisotropic spacing), as the mapper's.
  const glm::mat3 toView = glm::mat3(0.8f, -0.6f, 0.0f, 0.36f, 0.48f, -0.8f, 0.48f, 0.64f, 0.6f) *
    glm::mat3(1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.5f);
  for (int c = 0; c < 3; ++c)
  {
    shader.toView[c] = vec4a(toView[c], 0.0f);
  }
  shader.lightDir = glm::normalize(glm::vec3(0.3f, -0.9f, 0.0f));
  shader.lightPos = glm::vec2(40.0f, -25.0f);
  shader.power = 20.0f;
  std::vector<float> pow(16384);
  for (size_t i = 0; i < pow.size(); ++i)
  {
    pow[i] = std::pow(static_cast<float>(i) / (pow.size() - 1), shader.power);
  }
  if (table)
  {
    shader.powTable = pow.data();
    shader.powSize = static_cast<int>(pow.size());
  }

  const int n = 4096;
  std::vector<vec4a> g(n);
  std::vector<float> u(n), t(n);
  std::uniform_real_distribution<float> any(-1.0f, 1.0f), where(-60.0f, 60.0f);
  for (int k = 0; k < n; ++k)
  {
    const float scale = k % 7 == 0 ? 1e-13f : (k % 11 == 0 ? 0.0f : 1.0f); // tiny and zero gradients
    g[k] = vec4a(any(rng) * scale, any(rng) * scale, any(rng) * scale, any(rng));
    u[k] = where(rng);
    t[k] = where(rng);
  }
  u[5] = shader.lightPos.x; // a sample on the slit
  t[5] = shader.lightPos.y;
  std::vector<float> wx(n), wy(n);
  shader.PhongN(g.data(), u.data(), t.data(), n, wx.data(), wy.data());
  int bad = 0;
  for (int k = 0; k < n; ++k)
  {
    const glm::vec2 w = shader.Phong(g[k], u[k], t[k]);
    if (!SameBits(w.x, wx[k]) || !SameBits(w.y, wy[k]))
    {
      if (bad++ < 5)
      {
        std::printf("%s: sample %d: Phong (%.9g, %.9g), PhongN (%.9g, %.9g)\n", name, k, w.x, w.y, wx[k], wy[k]);
      }
    }
  }
  std::printf("%s%s: %d of %d samples differ\n", name, table ? ", power table" : ", std::pow", bad, n);
  return bad;
}

/// Voxels of a 12^3 volume of plateaus (flat for 1, 2 or 3 voxels around, or
/// everywhere): every voxel GradientReach from the faces.
int CompareFlatDirections(std::mt19937& rng)
{
  const int n = 12;
  const std::ptrdiff_t slice = n * n;
  std::vector<float> d(static_cast<size_t>(n) * slice);
  std::uniform_int_distribution<int> level(0, 3);
  for (size_t v = 0; v < d.size(); ++v)
  {
    const int i = static_cast<int>(v % n), j = static_cast<int>(v / n % n), k = static_cast<int>(v / slice);
    // (steps and plateaus; slices 0-6 flat: their interior voxels have no direction)
    d[v] = k < 7 || (i + j / 2 + k / 3) % 5 < 3 ? 0.25f : 0.25f + 0.1f * level(rng);
  }
  int bad = 0, flat = 0;
  for (int k = slitlight::GradientReach; k < n - slitlight::GradientReach; ++k)
  {
    for (int j = slitlight::GradientReach; j < n - slitlight::GradientReach; ++j)
    {
      for (int i = slitlight::GradientReach; i < n - slitlight::GradientReach; ++i)
      {
        const slitlight::Neighbours nb = slitlight::NeighbourSlices(d.data(), slice, k, n);
        float a[3], b[3];
        slitlight::FlatVoxelDirection(nb, n, n, i, j, a);
        slitlight::InteriorFlatDirection(d.data() + k * slice + j * n + i, n, slice, b);
        flat += a[0] != 0.0f || a[1] != 0.0f || a[2] != 0.0f;
        for (int c = 0; c < 3; ++c)
        {
          bad += !SameBits(a[c], b[c]);
        }
      }
    }
  }
  const int voxels = (n - 6) * (n - 6) * (n - 6);
  std::printf("flat voxel directions: %d different of %d components (%d of %d voxels with a direction)\n", bad,
    3 * voxels, flat, voxels);
  return bad > 0 || flat == 0 || flat == voxels;
}
}

int main()
{
  std::mt19937 rng(20261214);
  int bad = 0;
  for (const bool table : { true, false })
  {
    bad += Compare<Shading::Phong, false>("Phong, directional", table, rng);
    bad += Compare<Shading::Phong, true>("Phong, positional", table, rng);
    bad += Compare<Shading::Diffuse, false>("diffuse, directional", table, rng);
    bad += Compare<Shading::Diffuse, true>("diffuse, positional", table, rng);
  }
  bad += CompareFlatDirections(rng);
  std::printf("SLITLIGHT_SSE2 %d: %s\n", SLITLIGHT_SSE2, bad ? "FAILED" : "all the same bits");
  return bad ? 1 : 0;
}
