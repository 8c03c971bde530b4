// SlitLightGeometry.h: VTK camera and volume placement -> the kernel's slice
// planes. Pixel (i, j) is the world point that VTK's camera maps to the centre
// of that pixel; each image row is one plane spanned by the row direction and
// the direction of projection.
#ifndef SlitLightGeometry_h
#define SlitLightGeometry_h

#include "SlitLightImage.h"
#include "SlitLightKernel.h"

class vtkCamera;
class vtkLight;

namespace slitlight
{
/// The camera's image frame in world coordinates.
struct ImageFrame
{
  int width = 0, height = 0;
  glm::dvec3 corner{ 0.0 }; // pixel (0, 0) centre on the near plane
  glm::dvec3 right{ 1, 0, 0 }, up{ 0, 0, 1 }, dop{ 0, 1, 0 }; // unit vectors
  double du = 1.0, dv = 1.0; // world size of a pixel
  double depthLength = 0.0;  // world distance from the near to the far plane
};

/// The frame of a parallel-projection camera for an image of width x height.
ImageFrame CameraFrame(vtkCamera* parallelCamera, int width, int height);

/// The frame of the computed image: grid pixel (i, j) lies at pixel
/// (x0 + i sx, y0 + j sy) of the full-size frame `pixels`.
ImageFrame GridFrame(const ImageFrame& pixels, const ImageGrid& grid);

/// A grid of one computed pixel per `imageStep` pixels, covering the same
/// viewport (VTK's ImageSampleDistance).
ImageGrid UniformGrid(int width, int height, double imageStep);

/**
 * The paper's one plane per slice: grid rows on the slices z = k of a
 * planar view (`pixelView`, the view of the full-size frame), every m-th
 * slice where slices are closer than `imageStep` pixels; grid columns
 * `columnPixels` apart (at least imageStep), symmetric about the image's
 * centre. Pixel rows beyond the first and last slice are outside the volume.
 */
ImageGrid SliceGrid(const View& pixelView, int slices, double columnPixels, double imageStep);

/**
 * Kernel view for a volume whose index -> world map is indexToWorld
 * (row-major 4x4). Returns false when the slice planes are not index planes
 * z = const (the volume must be resliced first).
 */
bool PlaneView(const ImageFrame& frame, const double indexToWorld[16], const int dims[3],
  double sampleDistance, View& view);

/// Plane coordinates of a VTK light (already following the camera).
/// offPlane is set when a directional light leaves the slice planes by more
/// than a degree (it is then projected onto them).
Light PlaneLight(const ImageFrame& frame, vtkLight* light, bool& offPlane);

/// Intensity x colour, as the kernel takes it.
glm::vec3 LightColor(const double rgb[3], double intensity);

/// Appends a VTK light to the fill lights (directional, unshadowed),
/// seen in the frame's (u, t, up) coordinates (fill.count < FillLights::Max).
void FillLightOf(const ImageFrame& frame, vtkLight* light, FillLights& fill);

/// A directional headlight of intensity 1 along the direction of projection.
Light Headlight();

/// The kernel's perspective camera: VTK's camera frame, the view angle, the
/// volume's index <-> world maps and corners, and the slit light in world
/// coordinates (none: a headlight along the view).
void SetUpPerspective(vtkCamera* cam, double aspect, const double indexToWorld[16],
  const int dims[3], vtkLight* light, View::Perspective& P);
}

#endif
