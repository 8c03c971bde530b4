// SlitLightImage.h: image helpers with no VTK in them.
#ifndef SlitLightImage_h
#define SlitLightImage_h

#include <algorithm>
#include <cmath>
#include <cstddef>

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

/// Bilinear resampling of the grid's RGBA image onto full-size rows
/// [jBegin, jEnd) of a w-pixel-wide image.
inline void Resample(const float* coarse, const ImageGrid& g, float* out, int w, int jBegin, int jEnd)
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
    for (int i = 0; i < w; ++i)
    {
      const double x = std::min(std::max((i - g.x0) / g.sx, 0.0), cw - 1.0);
      const int x0 = std::min(static_cast<int>(x), std::max(cw - 2, 0));
      const int x1 = std::min(x0 + 1, cw - 1);
      const float fx = static_cast<float>(x - x0);
      const float* a = coarse + 4 * (static_cast<size_t>(y0) * cw + x0);
      const float* b = coarse + 4 * (static_cast<size_t>(y0) * cw + x1);
      const float* c = coarse + 4 * (static_cast<size_t>(y1) * cw + x0);
      const float* d = coarse + 4 * (static_cast<size_t>(y1) * cw + x1);
      float* o = row + 4 * static_cast<size_t>(i);
      for (int k = 0; k < 4; ++k)
      {
        const float top = a[k] + (b[k] - a[k]) * fx, bottom = c[k] + (d[k] - c[k]) * fx;
        o[k] = top + (bottom - top) * fy;
      }
    }
  }
}
}

#endif
