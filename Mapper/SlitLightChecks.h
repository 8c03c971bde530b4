#ifndef SlitLightChecks_h
#define SlitLightChecks_h
/**
 * Checks of hostile input where it enters the mapper (docs/stability.md):
 * each returns why the input cannot be rendered as one line (naming the
 * problem and what to do), or an empty string when it can.
 */
#include <string>
#include <utility>
#include <vector>

class vtkAlgorithm;
class vtkCamera;
class vtkLight;
class vtkPlaneCollection;
class vtkRenderer;
class vtkVolumeProperty;

namespace slitlight
{
/// The supported length of a voxel's edge (index -> world column), and how
/// many voxels from the world's origin the volume may lie: beyond, float
/// and double arithmetic lose the samples' positions (measured: spacings
/// of 1e-30 and 1e39 render wrong, an origin 1e14 voxels away moves edges).
constexpr double kMinSpacing = 1e-18, kMaxSpacing = 1e36, kMaxVoxelsFromOrigin = 1e12;
/// How many volume diagonals the camera may stand from the volume.
constexpr double kMaxCameraDiagonals = 1e12;

/// Updates output `port` of the input's source (informationOnly: its
/// information, not its data); its failure (it returned failure or
/// reported an error, which is caught, not printed), or "".
std::string UpdateSource(vtkAlgorithm* source, int port, bool informationOnly = false);
/// Why the renderer's width x height pixels cannot be rendered (no window,
/// a zero window, a viewport that is not finite or not within [0, 1]), or "".
std::string RendererSizeProblem(vtkRenderer* ren, int width, int height);
/// A sample index -> world matrix (row-major 4x4) that cannot be rendered:
/// non-finite, a zero, tiny or huge spacing, singular, or far from the origin.
std::string IndexToWorldProblem(const double m[16], const int dims[3]);
/// A camera that cannot be rendered: non-finite, degenerate or too far from
/// a volume of this centre and diagonal.
std::string CameraProblem(vtkCamera* cam, const double centre[3], double diagonal);
/// The material and transfer functions of a component that are not finite,
/// negative where they must not be, or a non-positive unit distance.
std::string PropertyProblem(vtkVolumeProperty* p, int component, bool gradientOpacity);
/// The first of (name, value) that is NaN or infinite.
std::string SettingProblem(const std::vector<std::pair<const char*, double>>& settings);
/// Clipping planes that are not finite.
std::string ClippingProblem(vtkPlaneCollection* planes);
/// Why a light cannot be used (a non-finite position, direction, intensity
/// or colour; a directional light without a direction), or "".
std::string LightProblem(vtkLight* l);
}

#endif
