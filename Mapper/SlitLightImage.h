// SlitLightImage.h: image helpers with no VTK in them.
#ifndef SlitLightImage_h
#define SlitLightImage_h

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace slitlight
{
/// Bilinear upsampling of an RGBA image of cw x ch pixels to w x h, both
/// covering the same viewport (pixel centres at (i + 0.5) / size).
inline void Upsample(const float* coarse, int cw, int ch, float* out, int w, int h)
{
  for (int j = 0; j < h; ++j)
  {
    const double y = std::min(std::max((j + 0.5) * ch / h - 0.5, 0.0), ch - 1.0);
    const int y0 = std::min(static_cast<int>(y), std::max(ch - 2, 0));
    const int y1 = std::min(y0 + 1, ch - 1);
    const float fy = static_cast<float>(y - y0);
    for (int i = 0; i < w; ++i)
    {
      const double x = std::min(std::max((i + 0.5) * cw / w - 0.5, 0.0), cw - 1.0);
      const int x0 = std::min(static_cast<int>(x), std::max(cw - 2, 0));
      const int x1 = std::min(x0 + 1, cw - 1);
      const float fx = static_cast<float>(x - x0);
      const float* a = coarse + 4 * (static_cast<size_t>(y0) * cw + x0);
      const float* b = coarse + 4 * (static_cast<size_t>(y0) * cw + x1);
      const float* c = coarse + 4 * (static_cast<size_t>(y1) * cw + x0);
      const float* d = coarse + 4 * (static_cast<size_t>(y1) * cw + x1);
      float* o = out + 4 * (static_cast<size_t>(j) * w + i);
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
