// SlitLightImage.h: image helpers with no VTK in them.
#ifndef SlitLightImage_h
#define SlitLightImage_h

#include "SlitLightSimd.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace slitlight
{
/// Where a computed image's pixels lie in the full-size image: grid pixel
/// (i, j) is centred on pixel (x0 + i sx, y0 + j sy).
struct ImageGrid
{
  int width = 1, height = 1;
  double x0 = 0.0, y0 = 0.0, sx = 1.0, sy = 1.0;
  bool boundedRows = false; // pixels beyond the first or last grid row are empty

  bool FullSize(int w, int h) const
  {
    return width == w && height == h && x0 == 0.0 && y0 == 0.0 && sx == 1.0 && sy == 1.0;
  }
};

/// No output holds NaN or Inf: NaN is 0, and beyond the float range (an
/// intensity of 1e38 and more) a value saturates at the largest float.
inline float Finite(float v)
{
  const float big = std::numeric_limits<float>::max();
  // (comparisons, not std::isfinite: they compile to selects, no branch)
  const float capped = v > big ? big : v;
  return capped >= -big ? capped : 0.0f; // NaN and -Inf fail the test
}

/// Finite() over [begin, end).
inline void MakeFinite(float* v, std::ptrdiff_t begin, std::ptrdiff_t end)
{
  for (std::ptrdiff_t n = begin; n < end; ++n)
  {
    v[n] = Finite(v[n]);
  }
}

/// Where each full-size column reads the grid: its two grid columns and
/// the weight of the second (worked out once per frame, not per pixel).
struct ResampleColumns
{
  std::vector<int> x0, x1;
  std::vector<float> fx;

  void SetUp(const ImageGrid& g, int w)
  {
    const int cw = g.width;
    x0.resize(w);
    x1.resize(w);
    fx.resize(w);
    for (int i = 0; i < w; ++i)
    {
      const double x = std::min(std::max((i - g.x0) / g.sx, 0.0), cw - 1.0);
      x0[i] = std::min(static_cast<int>(x), std::max(cw - 2, 0));
      x1[i] = std::min(x0[i] + 1, cw - 1);
      fx[i] = static_cast<float>(x - x0[i]);
    }
  }
};

/// Bilinear resampling of the grid's RGBA image onto full-size rows
/// [jBegin, jEnd) of a w-pixel-wide image (cols set up for g and w), made
/// finite.
inline void Resample(const float* coarse, const ImageGrid& g, const ResampleColumns& cols, float* out,
  int w, int jBegin, int jEnd)
{
  const int cw = g.width, ch = g.height;
  for (int j = jBegin; j < jEnd; ++j)
  {
    float* row = out + 4 * static_cast<size_t>(j) * w;
    const double yRaw = (j - g.y0) / g.sy;
    if (g.boundedRows && !(yRaw >= -1e-6 && yRaw <= ch - 1 + 1e-6))
    {
      std::fill(row, row + 4 * static_cast<size_t>(w), 0.0f);
      continue;
    }
    const double y = std::min(std::max(yRaw, 0.0), ch - 1.0);
    const int y0 = std::min(static_cast<int>(y), std::max(ch - 2, 0));
    const int y1 = std::min(y0 + 1, ch - 1);
    const float fy = static_cast<float>(y - y0);
    const float* top = coarse + 4 * static_cast<size_t>(y0) * cw;
    const float* bottom = coarse + 4 * static_cast<size_t>(y1) * cw;
    for (int i = 0; i < w; ++i)
    {
      const float fx = cols.fx[i];
      const int x0 = 4 * cols.x0[i], x1 = 4 * cols.x1[i];
      const vec4a t = Lerp4(Load4(top + x0), Load4(top + x1), fx);
      const vec4a u = Lerp4(Load4(bottom + x0), Load4(bottom + x1), fx);
      const vec4a v = Lerp4(t, u, fy);
      float* o = row + 4 * static_cast<size_t>(i);
      for (int k = 0; k < 4; ++k)
      {
        o[k] = Finite(v[k]);
      }
    }
  }
}
}

#endif
