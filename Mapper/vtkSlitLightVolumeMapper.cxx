#include "vtkSlitLightVolumeMapper.h"

#include "SlitLightChecks.h"
#include "SlitLightComponentPrep.h"
#include "SlitLightGeometry.h"
#include "SlitLightImage.h"
#include "SlitLightKernel.h"
#include "SlitLightPrepared.h"
#include "SlitLightReslice.h"
#include "SlitLightStreaming.h"
#include "SlitLightTables.h"
#include "SlitLightVolumePrep.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkLight.h"
#include "vtkLightCollection.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkPointData.h"
#include "vtkRayCastImageDisplayHelper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimerLog.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <array>
#include <cstring>
#include <sstream>
#include <string>
#include <limits>
#include <new>
#if defined(__SSE2__) || defined(_M_X64)
#include <xmmintrin.h>
#endif
#include <cmath>
#include <vector>

vtkStandardNewMacro(vtkSlitLightVolumeMapper);

namespace
{
// Limits that keep every index and allocation addressable (docs/stability.md).
constexpr double kMaxPoints = 4611686018427387904.0; // 2^62 input points
constexpr double kMaxSamplesPerRay = 16777216.0;     // 2^24
constexpr double kMaxSamplesPerRow = 134217728.0;    // 2^27: a row's stored light field
/// The resliced grid: 64 times the input (anisotropy and rotation), at
/// least 2^27 voxels, at most what an int extent addresses.
double kMaxReslicedVoxels(const slitlight::Prepared& source)
{
  const double n = static_cast<double>(source.dims[0]) * source.dims[1] * source.dims[2];
  return std::min(2147483647.0, std::max(134217728.0, 64.0 * n));
}
}
vtkCxxSetObjectMacro(vtkSlitLightVolumeMapper, ScatteringFunction, vtkPiecewiseFunction);

namespace
{
/// Denormal floats flushed to zero while it lives (x86 SSE: FTZ and DAZ),
/// then the thread's previous mode back. A transmittance decaying over
/// thousands of steps would otherwise crawl through the denormals, many
/// times slower than normal arithmetic (docs/stability.md); values below
/// 1e-38 make no visible difference.
class FlushDenormals
{
public:
#if defined(__SSE2__) || defined(_M_X64)
  FlushDenormals()
    : Saved(_mm_getcsr())
  {
    _mm_setcsr(this->Saved | 0x8040); // FTZ (bit 15) and DAZ (bit 6)
  }
  ~FlushDenormals() { _mm_setcsr(this->Saved); }

private:
  unsigned int Saved;
#endif
};

/// Renders the listed image rows in parallel (a streamed slab's).
struct RowListFunctor
{
  const slitlight::Renderer* renderer;
  float* rgba;
  const std::vector<int>* rows = nullptr;
  vtkSMPThreadLocal<slitlight::Scratch> scratch;
  void Initialize() {}
  void operator()(vtkIdType b, vtkIdType e)
  {
    FlushDenormals flush;
    for (vtkIdType n = b; n < e; ++n)
    {
      const int j = (*rows)[n];
      renderer->RenderRows(j, j + 1, rgba, scratch.Local());
    }
  }
  void Reduce() {}
};

/// Renders image rows in parallel; each thread keeps its scratch arrays.
struct RowFunctor
{
  const slitlight::Renderer* renderer;
  float* rgba;
  vtkSMPThreadLocal<slitlight::Scratch> scratch;
  void Initialize() {}
  void operator()(vtkIdType b, vtkIdType e)
  {
    FlushDenormals flush;
    renderer->RenderRows(static_cast<int>(b), static_cast<int>(e), rgba, scratch.Local());
  }
  void Reduce() {}
};
}

struct vtkSlitLightVolumeMapper::Internals
{
  slitlight::Prepared source;   // the input, normalized
  slitlight::Prepared resliced; // the input rotated into the camera's frame
  std::array<double, 9> reslicedOrientation{};
  std::array<double, 16> reslicedSourceMatrix{};
  vtkMTimeType reslicedFrom = 0;
  bool reslicedNearest = false; // resliced with nearest-neighbour values
  vtkDataArray* scalarsUsed = nullptr;
  vtkImageData* inputUsed = nullptr;
  vtkAlgorithm* failedSource = nullptr; // the input's source whose last update failed
  vtkMTimeType failedOutputTime = 0;    // its output's time then
  std::string sourceProblem;
  int componentUsed = 0;
  double windowUsed[2] = { 0.0, 0.0 };
  bool gradientsWanted = false;
  slitlight::Tables tables;
  std::array<double, 10> tablesKey{}; // what the tables were built from
  vtkVolumeProperty* tablesProperty = nullptr;
  slitlight::FrameTables frameTables;
  unsigned long tablesGeneration = 0; // counts the rebuilds of tables
  // Counts the rebuilds of tables that change which densities are empty
  // (Tables::empty, or the window and size that index it): a rebuild for a
  // new step alone, as a turn of the view brings by rounding, keeps the
  // empty-space maps.
  unsigned long emptyGeneration = 0;
  // Empty-space skipping, per 2x2 block: the distance to a non-empty one
  // under the tables, and its least over slabs of slices; kept while the
  // volume and the tables' empty densities stand.
  std::vector<unsigned char> emptyRadius, slabRadius, nearRadius;
  std::array<unsigned long, 3> skipKey{}; // the volume, its generation, emptyGeneration
  std::vector<unsigned char> runAhead;    // RunAhead for the last view's direction
  std::array<unsigned long, 5> runKey{};  // skipKey, the axis and the direction + 1
  vtkNew<vtkFloatArray> rgba;          // the output image's pixels
  std::vector<unsigned char> texture; // what Render() draws
  std::vector<float> coarse;          // the computed pixels at an image sample distance > 1
  slitlight::ResampleColumns resampleColumns; // how the full-size image reads them
  std::vector<float> depth;           // the depth buffer at the computed pixels
  std::vector<float> gradientOpacity; // the gradient opacity function's table
  std::array<double, 5> colourKey{};  // what source.colour was built from (UpdateColours)
  slitlight::ComponentPrep components; // several weighted components (UpdateComponents)
  // Streaming: the one slab alive (densities, Sobel's gradients, empty-space
  // maps), the range pass's result and what it was found from.
  slitlight::Prepared slab;
  std::vector<unsigned char> slabEmpty, slabRun;
  int slabLo = 0, slabHi = -1; // the slices slab.density holds (a streamed reslice keeps its overlap)
  std::vector<float> brick;    // a streamed reslice's box of the input, normalized
  std::array<double, 4> rangeKey{};
  double streamedRange[2] = { 0.0, 0.0 };

};

vtkSlitLightVolumeMapper::vtkSlitLightVolumeMapper()
  : Impl(new Internals)
{
  this->Image = vtkImageData::New();
}

vtkSlitLightVolumeMapper::~vtkSlitLightVolumeMapper()
{
  this->SetScatteringFunction(nullptr);
  this->Image->Delete();
  if (this->DisplayHelper)
  {
    this->DisplayHelper->Delete();
  }
}

void vtkSlitLightVolumeMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  if (this->DisplayHelper)
  {
    this->DisplayHelper->ReleaseGraphicsResources(win);
  }
}

namespace
{
/// Tuples [first, first + n) of the scalars (n < 0: all) normalized into out.
template <typename T>
void Normalize(vtkDataArray* scalars, int component, const double window[2], int threads,
  std::vector<float>& out, vtkIdType first = 0, vtkIdType n = -1)
{
  n = n < 0 ? scalars->GetNumberOfTuples() - first : n;
  const T* p = static_cast<const T*>(scalars->GetVoidPointer(0)) + component +
    first * scalars->GetNumberOfComponents();
  const int stride = scalars->GetNumberOfComponents();
  out.resize(n);
  slitlight::ParallelFor(threads, 0, n, 65536, [&](vtkIdType b, vtkIdType e) {
    slitlight::NormalizeDensity(p, n, stride, window[0], window[1], out.data(), b, e);
  });
}

/// The voxels of extent `box` of scalars that cover extent `ext`, normalized
/// as Normalize does, x fastest.
template <typename T>
void NormalizeBox(vtkDataArray* scalars, int component, const double window[2], const int ext[6],
  const int box[6], int threads, std::vector<float>& out)
{
  const int stride = scalars->GetNumberOfComponents();
  const T* p = static_cast<const T*>(scalars->GetVoidPointer(0)) + component;
  const std::ptrdiff_t ex = ext[1] - ext[0] + 1, ey = ext[3] - ext[2] + 1;
  const std::ptrdiff_t nx = box[1] - box[0] + 1, ny = box[3] - box[2] + 1, nz = box[5] - box[4] + 1;
  out.resize(nx * ny * nz);
  slitlight::ParallelFor(threads, 0, ny * nz, 64, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType line = b; line < e; ++line)
    {
      const std::ptrdiff_t y = box[2] + line % ny, z = box[4] + line / ny;
      const std::ptrdiff_t at = ((z - ext[4]) * ey + (y - ext[2])) * ex + (box[0] - ext[0]);
      slitlight::NormalizeDensity(p + at * stride, nx, stride, window[0], window[1], out.data() + line * nx, 0, nx);
    }
  });
}
}

namespace
{
/// Dependent components' colour, 3 floats a voxel and a float of padding
/// (SliceLookup reads four): component c's value v gives
/// clamp((v - lo[c]) * scale[c], 0, 1) for c < 3 (NaN: 0).
template <typename T>
void ColoursOfComponents(vtkDataArray* scalars, const double lo[3], const double scale[3], int threads,
  std::vector<float>& out)
{
  const vtkIdType n = scalars->GetNumberOfTuples();
  const T* p = static_cast<const T*>(scalars->GetVoidPointer(0));
  const int stride = scalars->GetNumberOfComponents();
  out.resize(3 * n + 1);
  out[3 * n] = 0.0f;
  slitlight::ParallelFor(threads, 0, n, 65536, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType i = b; i < e; ++i)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double v = (static_cast<double>(p[i * stride + c]) - lo[c]) * scale[c];
        out[3 * i + c] = v > 0.0 ? static_cast<float>(std::min(v, 1.0)) : 0.0f;
      }
    }
  });
}

/// Two dependent components: component 0 through the colour table of
/// `size` rgb entries over [lo, lo + (size - 1) / scale] (nearest entry).
template <typename T>
void ColoursOfFunction(vtkDataArray* scalars, const std::vector<float>& table, double lo, double scale,
  int threads, std::vector<float>& out)
{
  const vtkIdType n = scalars->GetNumberOfTuples();
  const T* p = static_cast<const T*>(scalars->GetVoidPointer(0));
  const int size = static_cast<int>(table.size() / 3);
  out.resize(3 * n + 1);
  out[3 * n] = 0.0f;
  slitlight::ParallelFor(threads, 0, n, 65536, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType i = b; i < e; ++i)
    {
      const double x = (static_cast<double>(p[2 * i]) - lo) * scale + 0.5;
      const int at = x > 0.0 ? static_cast<int>(std::min(x, size - 1.0)) : 0; // (NaN: 0)
      std::copy(&table[3 * at], &table[3 * at] + 3, &out[3 * i]);
    }
  });
}

/// Component 0's colour function (grey or rgb) at `size` scalars over
/// [lo, hi], clamped to [0, 1].
std::vector<float> ColourTable(vtkVolumeProperty* property, double lo, double hi, int size)
{
  std::vector<double> rgb(3 * static_cast<size_t>(size));
  if (property->GetColorChannels(0) == 1)
  {
    std::vector<double> grey(size);
    property->GetGrayTransferFunction(0)->GetTable(lo, hi, size, grey.data());
    for (int i = 0; i < size; ++i)
    {
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = grey[i];
    }
  }
  else
  {
    property->GetRGBTransferFunction(0)->GetTable(lo, hi, size, rgb.data());
  }
  std::vector<float> table(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i)
  {
    table[i] = rgb[i] > 0.0 ? static_cast<float>(std::min(rgb[i], 1.0)) : 0.0f; // (NaN: 0)
  }
  return table;
}
}

namespace
{
/// The independent components (of the first VTK_MAX_VRCOMP of n) whose
/// weight is above 0 (NaN or negative: 0), into out; how many.
int WeightedComponents(vtkVolumeProperty* property, int n, int out[slitlight::Components::Max])
{
  int count = 0;
  for (int c = 0; c < n && c < VTK_MAX_VRCOMP && c < slitlight::Components::Max; ++c)
  {
    const double weight = property->GetComponentWeight(c);
    if (weight > 0.0 && std::isfinite(weight))
    {
      out[count++] = c;
    }
  }
  return count;
}

/// The finest world spacing of a volume's x and y index axes.
double InPlaneSpacing(const slitlight::Prepared& v)
{
  double spacing = VTK_DOUBLE_MAX;
  for (int a = 0; a < 2; ++a)
  {
    const double* m = v.indexToWorld;
    const double len = std::sqrt(m[a] * m[a] + m[4 + a] * m[4 + a] + m[8 + a] * m[8 + a]);
    if (v.dims[a] > 1 && len > 0.0)
    {
      spacing = std::min(spacing, len);
    }
  }
  return spacing == VTK_DOUBLE_MAX ? 1.0 : spacing;
}
}

vtkImageData* vtkSlitLightVolumeMapper::RenderToImage(vtkRenderer* ren, vtkVolume* vol)
{
  return this->RenderImageOrError(ren, vol, nullptr);
}

vtkImageData* vtkSlitLightVolumeMapper::RenderImageOrError(
  vtkRenderer* ren, vtkVolume* vol, const float* depth)
{
  try
  {
    return this->RenderImage(ren, vol, depth);
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorMacro("Out of memory: the volume, the image or the samples per ray are too large.");
    return nullptr;
  }
  catch (const std::length_error&)
  {
    vtkErrorMacro("Out of memory: the volume, the image or the samples per ray are too large.");
    return nullptr;
  }
}

/// What one render works out, stage by stage (RenderImage).
struct vtkSlitLightVolumeMapper::FrameState
{
  vtkRenderer* ren = nullptr;
  vtkVolume* vol = nullptr;
  const float* depth = nullptr; // the depth buffer at the renderer's pixels, or null
  vtkImageData* input = nullptr;
  vtkVolumeProperty* property = nullptr;
  vtkDataArray* scalars = nullptr;
  int component = 0; // the rendered (dependent: the opacity's) component
  int dependent = 0; // dependent components (2 or 4); 0: one component
  int sampleDims[3] = { 0, 0, 0 };
  bool cells = false;
  int width = 0, height = 0; // the renderer's size in pixels
  slitlight::Blend blend = slitlight::Blend::Composite;
  double window[2] = { 0.0, 0.0 };
  bool shade = false;
  int tfComponent = 0; // whose transfer functions and material the property gives
  int weighted[slitlight::Components::Max] = { 0 }; // the weighted independent components
  int weightedCount = 0; // several: combined (SlitLightComponents.h)
  slitlight::Components comps; // the kernel's, with several
  glm::dvec3 ambientLight{ 0.0 }; // the lights' ambient sum (SetUpFillLights)
  double weight = 1.0; // the component's weight
  bool needGradients = false; // shading or gradient opacity
  vtkCamera* cam = nullptr;
  vtkNew<vtkCamera> parallel; // the parallel view that orients the slice planes
  bool perspective = false;
  vtkNew<vtkMatrix4x4> sampleToPhysical, indexToWorld;
  double minSpacing = 1.0, step = 1.0, imageStep = 1.0;
  // World units per data unit along the view direction: the volume matrix's
  // scale along it (ScaleAlong). VTK's CPU and GPU mappers take
  // SampleDistance and ScalarOpacityUnitDistance in data units. (The light
  // rays' extinction takes it too: exact for a headlight, an approximation
  // for other lights under an anisotropic scale.)
  double dataToWorld = 1.0;
  slitlight::ImageFrame pixels, frame;
  slitlight::ImageGrid grid;
  vtkLight* light = nullptr; // the slit light (null: a headlight)
  std::vector<vtkLight*> fills; // the other switched-on lights
  bool farLight = false;     // a positional light taken as directional
  glm::dvec3 farTravel{ 0.0 };
  slitlight::Renderer kernel;
  slitlight::View view;
  bool tilted = false;
  slitlight::Prepared* volume = nullptr; // the source or its reslice
  slitlight::Volume kv;
  // Streaming: the producer, its whole extent and what its information says.
  bool streaming = false;
  vtkAlgorithm* source = nullptr;
  int port = 0;
  int whole[6] = { 0, -1, 0, -1, 0, -1 }; // the input's whole extent (in core: its extent)
  slitlight::InputInfo info;
  bool failed = false; // a slab could not be read (reported)
  std::string infoProblem; // the producer's information update failed (UpdateInput reports it)
};

vtkImageData* vtkSlitLightVolumeMapper::RenderImage(
  vtkRenderer* ren, vtkVolume* vol, const float* depth)
{
  // The stages of vtkFixedPointVolumeRayCastMapper::Render, each false on an
  // error it has reported.
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  FrameState f;
  f.ren = ren;
  f.vol = vol;
  f.depth = depth;
  if (!this->PerImageInitialization(f) || !this->PerVolumeInitialization(f) ||
    !this->PerSubVolumeInitialization(f))
  {
    return nullptr;
  }
  this->RenderSubVolume(f);
  timer->StopTimer();
  if (f.failed)
  {
    return nullptr;
  }
  this->LastRenderTime = timer->GetElapsedTime();
  return this->Image;
}

bool vtkSlitLightVolumeMapper::PerImageInitialization(FrameState& f)
{
  return this->CheckInput(f) && this->SelectBlend(f) && this->SelectWindow(f) &&
    (f.weightedCount > 1 ? this->UpdateComponents(f) : this->UpdateDensities(f)) &&
    this->UpdateColours(f) && this->SetUpCamera(f) && this->CheckScene(f);
}

bool vtkSlitLightVolumeMapper::CheckInput(FrameState& f)
{
  if (!f.ren || !f.vol)
  {
    vtkErrorMacro("RenderToImage needs a renderer and a volume.");
    return false;
  }
  if (this->GetNumberOfInputConnections(0) < 1 || !this->GetInputAlgorithm())
  {
    vtkErrorMacro("No input: connect a vtkImageData to the mapper.");
    return false;
  }
  if (!this->ChooseStreaming(f) || !(f.streaming ? this->UpdateFirstSlab(f) : this->UpdateInput(f.infoProblem)))
  {
    return false;
  }
  f.input = vtkImageData::SafeDownCast(this->GetInput());
  if (!f.input)
  {
    vtkDataSet* ds = this->GetInput();
    vtkErrorMacro("The input must be a vtkImageData, not "
      << (ds ? ds->GetClassName() : "nothing") << ".");
    return false;
  }
  int dims[3];
  f.input->GetDimensions(dims);
  if (!f.streaming)
  {
    f.input->GetExtent(f.whole);
  }
  dims[2] = f.streaming ? f.whole[5] - f.whole[4] + 1 : dims[2];
  if (static_cast<double>(dims[0]) * dims[1] * dims[2] > kMaxPoints)
  {
    vtkErrorMacro("The input's dimensions " << dims[0] << " x " << dims[1] << " x " << dims[2]
                                            << " are too large to address.");
    return false;
  }
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1 || f.input->GetNumberOfPoints() < 1)
  {
    vtkErrorMacro("The input image is empty.");
    return false;
  }
  f.property = f.vol->GetProperty();
  f.scalars =
    this->SelectScalars(f.input, f.property, f.component, f.dependent, f.sampleDims, f.cells);
  if (!f.scalars || (f.streaming && !this->CheckStreamable(f)))
  {
    return false;
  }
  if (f.streaming)
  {
    // The whole extent's slices, not the first slab's (cell data is refused
    // by CheckStreamable: these are point slices).
    f.sampleDims[2] = dims[2];
  }
  // The renderer's size in pixels, as VTK computes it (window size x viewport).
  const int* renSize = f.ren->GetVTKWindow() ? f.ren->GetSize() : nullptr;
  f.width = renSize ? renSize[0] : 0;
  f.height = renSize ? renSize[1] : 0;
  const std::string sizeProblem = slitlight::RendererSizeProblem(f.ren, f.width, f.height);
  if (!sizeProblem.empty())
  {
    vtkErrorMacro(<< sizeProblem);
    return false;
  }
  // The property's functions and material: the selected independent
  // component's, or component 0's for dependent components (as VTK).
  if (f.scalars->GetNumberOfComponents() > 1 && !f.dependent)
  {
    f.weightedCount = WeightedComponents(f.property, f.scalars->GetNumberOfComponents(), f.weighted);
  }
  // (several: component 0's Shade decides, as in FP)
  f.tfComponent = f.dependent || f.weightedCount > 1 ? 0 : f.component;
  f.shade = f.property->GetShade(f.tfComponent) != 0;
  // An independent component's weight scales its opacity (VTK's weighted components).
  f.weight = f.scalars->GetNumberOfComponents() > 1 && !f.dependent
    ? f.property->GetComponentWeight(f.component)
    : 1.0;
  return true;
}

bool vtkSlitLightVolumeMapper::SelectBlend(FrameState& f)
{
  if (f.dependent && (this->BlendMode == vtkVolumeMapper::AVERAGE_INTENSITY_BLEND ||
                       this->BlendMode == vtkVolumeMapper::ADDITIVE_BLEND))
  {
    vtkErrorMacro("Dependent components (IndependentComponents off) are rendered with the composite, "
                  "maximum and minimum intensity blend modes only, not blend mode "
      << this->BlendMode << ".");
    return false;
  }
  switch (this->BlendMode)
  {
    case vtkVolumeMapper::COMPOSITE_BLEND:
      f.blend = slitlight::Blend::Composite;
      return true;
    case vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND:
      f.blend = slitlight::Blend::Maximum;
      return true;
    case vtkVolumeMapper::MINIMUM_INTENSITY_BLEND:
      f.blend = slitlight::Blend::Minimum;
      return true;
    case vtkVolumeMapper::AVERAGE_INTENSITY_BLEND:
      f.blend = slitlight::Blend::Average;
      return true;
    case vtkVolumeMapper::ADDITIVE_BLEND:
      f.blend = slitlight::Blend::Additive;
      return true;
    default:
      vtkErrorMacro("Blend mode " << this->BlendMode
                                  << " is not supported: use composite (0), maximum (1), minimum (2), "
                                     "average (3) or additive (4).");
      return false;
  }
}

bool vtkSlitLightVolumeMapper::SelectWindow(FrameState& f)
{
  // Section 3.1: densities mapped linearly onto [0, 1] over the window.
  f.window[0] = this->DensityWindow[0];
  f.window[1] = this->DensityWindow[1];
  if (!std::isfinite(f.window[0]) || !std::isfinite(f.window[1]))
  {
    vtkErrorMacro("The density window (" << f.window[0] << ", " << f.window[1] << ") is not finite.");
    return false;
  }
  if (f.window[1] < f.window[0])
  {
    vtkErrorMacro("The density window (" << f.window[0] << ", " << f.window[1]
                                         << ") is inverted: give lo < hi, or (0, 0) for the scalars' range.");
    return false;
  }
  if (!(f.window[1] > f.window[0]))
  {
    // NaN and Inf voxels count as the window's minimum: the window is the finite range.
    if (!this->FiniteRange(f, f.window))
    {
      return false;
    }
    if (!(f.window[0] <= f.window[1]))
    {
      vtkErrorMacro("The scalars have no finite value (their range is NaN): set a density window.");
      return false;
    }
  }
  if (!std::isfinite(f.window[1] - f.window[0]))
  {
    vtkErrorMacro("The density window (" << f.window[0] << ", " << f.window[1]
                                         << ") is wider than the largest double: set a narrower one.");
    return false;
  }
  return true;
}

bool vtkSlitLightVolumeMapper::UpdateDensities(FrameState& f)
{
  // The normalized densities are kept while the scalars, the component and
  // the window stand.
  Internals& impl = *this->Impl;
  vtkDataArray* scalars = f.scalars;
  if (f.streaming)
  {
    // No volume in memory: only its shape; the slabs are normalized as they come.
    std::vector<float>().swap(impl.source.density);
    std::vector<float>().swap(impl.source.gradient);
    std::vector<unsigned char>().swap(impl.emptyRadius);
    std::vector<unsigned char>().swap(impl.slabRadius);
    std::vector<unsigned char>().swap(impl.nearRadius);
    std::vector<unsigned char>().swap(impl.runAhead);
    impl.skipKey = {};
    impl.runKey = {};
    ++impl.source.generation;
    std::copy(f.sampleDims, f.sampleDims + 3, impl.source.dims);
    impl.source.builtFrom = 0;
    impl.scalarsUsed = nullptr;
    impl.reslicedFrom = 0;
    return true;
  }
  // (keyed on the input too: two images may share one scalars array)
  if (impl.scalarsUsed == scalars && impl.inputUsed == f.input && impl.componentUsed == f.component &&
    std::equal(f.sampleDims, f.sampleDims + 3, impl.source.dims) &&
    impl.windowUsed[0] == f.window[0] && impl.windowUsed[1] == f.window[1] &&
    impl.source.builtFrom >= scalars->GetMTime() && impl.source.builtFrom >= f.input->GetMTime())
  {
    return true;
  }
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(
      Normalize<VTK_TT>(scalars, f.component, f.window, this->NumberOfThreads, impl.source.density));
    default:
      vtkErrorMacro("Unsupported scalar type " << scalars->GetDataTypeAsString() << ".");
      return false;
  }
  impl.source.gradient.clear();
  ++impl.source.generation;
  std::copy(f.sampleDims, f.sampleDims + 3, impl.source.dims);
  impl.source.builtFrom = std::max(scalars->GetMTime(), f.input->GetMTime());
  impl.scalarsUsed = scalars;
  impl.inputUsed = f.input;
  impl.componentUsed = f.component;
  impl.windowUsed[0] = f.window[0];
  impl.windowUsed[1] = f.window[1];
  impl.reslicedFrom = 0;
  return true;
}

bool vtkSlitLightVolumeMapper::UpdateColours(FrameState& f)
{
  // Dependent components: each voxel's colour, kept while the scalars and
  // (two components) the colour function stand.
  Internals& impl = *this->Impl;
  std::vector<float>& colour = impl.source.colour;
  vtkObject* function = nullptr;
  if (f.dependent == 2)
  {
    function = f.property->GetColorChannels(0) == 1
      ? static_cast<vtkObject*>(f.property->GetGrayTransferFunction(0))
      : static_cast<vtkObject*>(f.property->GetRGBTransferFunction(0));
  }
  const std::array<double, 5> key = { static_cast<double>(reinterpret_cast<uintptr_t>(f.scalars)),
    static_cast<double>(impl.source.builtFrom), static_cast<double>(f.dependent),
    static_cast<double>(reinterpret_cast<uintptr_t>(function)),
    function ? static_cast<double>(function->GetMTime()) : 0.0 };
  if (!f.dependent || key == impl.colourKey)
  {
    if (!f.dependent && !colour.empty())
    {
      colour.clear();
      impl.colourKey = {};
      impl.reslicedFrom = 0;
    }
    return true;
  }
  if (f.dependent == 4)
  {
    this->RGBColours(f);
  }
  else
  {
    this->FunctionColours(f);
  }
  impl.colourKey = key;
  impl.reslicedFrom = 0;
  return true;
}

void vtkSlitLightVolumeMapper::RGBColours(FrameState& f)
{
  // Four components: 0..2 as colour; unsigned char as value / 255 (FP:
  // (value - min) / 256), other types over each component's finite range
  // (FP: (value - min) / 256 for narrow integer ranges, saturating beyond).
  double lo[3] = { 0.0, 0.0, 0.0 }, scale[3] = { 1.0 / 255.0, 1.0 / 255.0, 1.0 / 255.0 };
  if (f.scalars->GetDataType() != VTK_UNSIGNED_CHAR)
  {
    for (int c = 0; c < 3; ++c)
    {
      double range[2];
      f.scalars->GetFiniteRange(range, c);
      lo[c] = range[0];
      scale[c] = range[1] > range[0] ? 1.0 / (range[1] - range[0]) : 0.0;
    }
  }
  switch (f.scalars->GetDataType())
  {
    vtkTemplateMacro(
      ColoursOfComponents<VTK_TT>(f.scalars, lo, scale, this->NumberOfThreads, this->Impl->source.colour));
  }
}

void vtkSlitLightVolumeMapper::FunctionColours(FrameState& f)
{
  // Two components: component 0's colour function of component 0, per
  // voxel (FP interpolates component 0 first, then looks it up). One entry
  // per integer over a narrow integer range (exact), else 32768 as FP.
  double range[2];
  f.scalars->GetFiniteRange(range, 0);
  if (!(range[0] <= range[1]))
  {
    range[0] = range[1] = 0.0;
  }
  const int type = f.scalars->GetDataType();
  const bool integers = type != VTK_FLOAT && type != VTK_DOUBLE && range[1] - range[0] < 32768.0;
  const int size = integers ? static_cast<int>(range[1] - range[0]) + 1 : 32768;
  const double scale = range[1] > range[0] ? (size - 1) / (range[1] - range[0]) : 0.0;
  const std::vector<float> table = ColourTable(f.property, range[0], range[1], size);
  switch (type)
  {
    vtkTemplateMacro(ColoursOfFunction<VTK_TT>(
      f.scalars, table, range[0], scale, this->NumberOfThreads, this->Impl->source.colour));
  }
}

namespace
{
/// The cube root of the volume matrix's 3x3 determinant: its scale (exact
/// for a uniform one; the mean length change for others). 1 when singular.
double VolumeScale(vtkMatrix4x4* m)
{
  double a[3][3];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      a[r][c] = m->GetElement(r, c);
    }
  }
  const double s = std::cbrt(std::abs(vtkMath::Determinant3x3(a)));
  return std::isfinite(s) && s > 0.0 ? s : 1.0;
}

/// The world length of one data unit along world direction d (unit): 1 /
/// |A^-1 d| for the volume matrix's 3x3 A. A step of SampleDistance data
/// units along the view, as vtkFixedPointVolumeRayCastMapper casts its rays
/// in the data's coordinates (an anisotropic scale: per direction, not the
/// mean). VolumeScale when singular.
double ScaleAlong(vtkMatrix4x4* m, const double d[3])
{
  double a[3][3], inv[3][3];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      a[r][c] = m->GetElement(r, c);
    }
  }
  const double det = vtkMath::Determinant3x3(a);
  if (!(std::abs(det) > 0.0) || !std::isfinite(det))
  {
    return VolumeScale(m);
  }
  vtkMath::Invert3x3(a, inv);
  double e[3];
  vtkMath::Multiply3x3(inv, d, e);
  const double s = 1.0 / vtkMath::Norm(e);
  return std::isfinite(s) && s > 0.0 ? s : VolumeScale(m);
}
}

bool vtkSlitLightVolumeMapper::SetUpCamera(FrameState& f)
{
  // A perspective camera is rendered exactly, in every blend mode (each
  // row's rays fan out from the eye, SlitLightPerspective.h); `parallel` is
  // the parallel view of the same height at the focal point, which decides
  // the slice planes' orientation.
  f.cam = f.ren->GetActiveCamera();
  f.perspective = !f.cam->GetParallelProjection();
  f.parallel->DeepCopy(f.cam);
  if (f.perspective)
  {
    f.parallel->SetParallelProjection(1);
    f.parallel->SetParallelScale(
      f.cam->GetDistance() * std::tan(vtkMath::RadiansFromDegrees(f.cam->GetViewAngle()) / 2.0));
  }
  // Sample index -> physical: the image's origin, spacing and direction,
  // applied to the structured index, which starts at the extent's start.
  const int* extent = f.whole; // (streaming: the whole extent's, not the slab's)
  vtkNew<vtkMatrix4x4> offset;
  for (int a = 0; a < 3; ++a)
  {
    // Cell scalars are samples at the cell centres: half a voxel in.
    const double half = f.cells && extent[2 * a + 1] > extent[2 * a] ? 0.5 : 0.0;
    offset->SetElement(a, 3, extent[2 * a] + half);
  }
  vtkMatrix4x4::Multiply4x4(f.input->GetIndexToPhysicalMatrix(), offset, f.sampleToPhysical);
  // Index -> world: the volume's matrix times that.
  vtkMatrix4x4::Multiply4x4(f.vol->GetMatrix(), f.sampleToPhysical, f.indexToWorld);
  // (a perspective camera: along its centre ray)
  f.dataToWorld = ScaleAlong(f.vol->GetMatrix(), f.parallel->GetDirectionOfProjection());
  Internals& impl = *this->Impl;
  std::copy(&f.indexToWorld->Element[0][0], &f.indexToWorld->Element[0][0] + 16, impl.source.indexToWorld);
  f.minSpacing = VTK_DOUBLE_MAX;
  for (int a = 0; a < 3; ++a)
  {
    const double len = std::sqrt(f.indexToWorld->GetElement(0, a) * f.indexToWorld->GetElement(0, a) +
      f.indexToWorld->GetElement(1, a) * f.indexToWorld->GetElement(1, a) +
      f.indexToWorld->GetElement(2, a) * f.indexToWorld->GetElement(2, a));
    if (f.sampleDims[a] > 1 && len > 0.0)
    {
      f.minSpacing = std::min(f.minSpacing, len);
    }
  }
  if (f.minSpacing == VTK_DOUBLE_MAX)
  {
    f.minSpacing = 1.0;
  }
  this->SetUpLevelOfDetail(f);
  f.pixels = slitlight::CameraFrame(f.parallel, f.width, f.height);
  f.grid = slitlight::UniformGrid(f.width, f.height, f.imageStep);
  f.frame = slitlight::GridFrame(f.pixels, f.grid);
  return true;
}

void vtkSlitLightVolumeMapper::SetUpLevelOfDetail(FrameState& f)
{
  // As vtkFixedPointVolumeRayCastMapper: with AutoAdjustSampleDistances on,
  // an interactive render (allocated time below a second) takes
  // InteractiveSampleDistance and adapts the pixel spacing to the allocated
  // time, and a still render is full quality; with it off, every render
  // takes SampleDistance and ImageSampleDistance.
  const double allocated = f.vol->GetAllocatedRenderTime();
  const bool interactive = allocated < 1.0 && this->AutoAdjustSampleDistances;
  if (this->LockSampleDistanceToInputSpacing)
  {
    // As the fixed-point mapper: the ivars themselves (no Modified()).
    double spacing[3];
    f.input->GetSpacing(spacing);
    this->SampleDistance = this->SpacingAdjustedSampleDistance(spacing, f.whole);
    this->InteractiveSampleDistance = 2.0 * this->SampleDistance;
  }
  double step = this->SampleDistance > 0.0 ? this->SampleDistance * f.dataToWorld
                                           : f.minSpacing / this->SamplesPerVoxel;
  double imageStep = this->ImageSampleDistance;
  if (interactive)
  {
    step = this->InteractiveSampleDistance > 0.0 ? this->InteractiveSampleDistance * f.dataToWorld
                                                 : 2.0 * step;
    // Scale the pixel spacing by the root of the time ratio of the last frame.
    const double previous = this->LastInteractive ? this->LastImageSampleDistance : 2.0;
    const double ratio = this->LastInteractive && allocated > 0.0 && this->LastRenderTime > 0.0
      ? std::sqrt(this->LastRenderTime / allocated)
      : 1.0;
    imageStep = previous * ratio;
  }
  else if (this->AutoAdjustSampleDistances)
  {
    imageStep = this->MinimumImageSampleDistance;
  }
  if (this->AutoAdjustSampleDistances)
  {
    imageStep = std::min(std::max(imageStep, this->MinimumImageSampleDistance),
      this->MaximumImageSampleDistance);
  }
  imageStep = std::max(imageStep, 1.0);
  this->LastInteractive = interactive;
  this->LastImageSampleDistance = imageStep;
  this->LastSampleDistance = step;
  f.step = step;
  f.imageStep = imageStep;
}

bool vtkSlitLightVolumeMapper::PerVolumeInitialization(FrameState& f)
{
  this->SelectLight(f);
  slitlight::Renderer& kernel = f.kernel;
  kernel.opt.blend = f.blend;
  kernel.opt.shadows = this->Shadows != 0;
  kernel.opt.shade = f.shade;
  kernel.opt.termination = static_cast<float>(this->TerminationThreshold);
  kernel.opt.doubleAccumulation = this->DoubleAccumulation || this->DoublePrecision;
  kernel.opt.exactPow = this->DoublePrecision != 0;
  kernel.opt.lightRaySpacing = this->LightRaySpacing;
  this->SetUpAverageRange(f);
  f.view.width = f.grid.width;
  f.view.height = f.grid.height;
  f.view.dt = f.step;
  if (f.perspective)
  {
    kernel.view = f.view;
    slitlight::SetUpPerspective(f.cam, static_cast<double>(f.grid.width) / f.grid.height,
      this->Impl->source.indexToWorld, this->Impl->source.dims, f.light, kernel.view.persp);
    if (f.farLight)
    {
      kernel.view.persp.positional = false;
      kernel.view.persp.travel = f.farTravel;
    }
  }
  return this->ChoosePlanes(f) && this->CheckSamplesPerRay(f);
}

void vtkSlitLightVolumeMapper::SetUpAverageRange(FrameState& f)
{
  // The range in scalar units, through the density window's linear map
  // (densities are not clamped before their look-up: any scalar compares).
  const double lo = std::min(this->AverageIPScalarRange[0], this->AverageIPScalarRange[1]);
  const double hi = std::max(this->AverageIPScalarRange[0], this->AverageIPScalarRange[1]);
  const double width = f.window[1] > f.window[0] ? f.window[1] - f.window[0] : 1.0;
  f.kernel.opt.averageRange[0] = (lo - f.window[0]) / width;
  f.kernel.opt.averageRange[1] = (hi - f.window[0]) / width;
}

namespace
{
/// vtkFixedPointVolumeRayCastMapper's rule: a gradient opacity function
/// counts unless it is disabled or constant 1 (VTK's mappers store such a
/// function in every property they render: HasGradientOpacity is then true).
bool UsesGradientOpacity(vtkVolumeProperty* property, int component)
{
  if (!property->HasGradientOpacity(component) || property->GetDisableGradientOpacity(component))
  {
    return false;
  }
  vtkPiecewiseFunction* g = property->GetStoredGradientOpacity(component);
  return g && (std::string(g->GetType()) != "Constant" || g->GetValue(0.0) != 1.0);
}
}

void vtkSlitLightVolumeMapper::SelectLight(FrameState& f)
{
  // Every switched-on light shades the volume, as in VTK; one of them is the
  // slit light, which casts shadows (SlitLightIndex).
  f.ren->UpdateLightsGeometryToFollowCamera();
  std::vector<vtkLight*> on;
  vtkLightCollection* lights = f.ren->GetLights();
  lights->InitTraversal();
  for (vtkLight* l = lights->GetNextItem(); l; l = lights->GetNextItem())
  {
    const std::string problem = l->GetSwitch() ? slitlight::LightProblem(l) : std::string();
    if (!problem.empty())
    {
      if (!this->WarnedLightPosition)
      {
        vtkWarningMacro("A " << (l->GetPositional() ? "positional" : "directional") << " light is not used: "
                             << problem << ".");
        this->WarnedLightPosition = true;
      }
      continue;
    }
    if (l->GetSwitch())
    {
      on.push_back(l);
    }
  }
  const int slit = this->ChooseSlitLight(on);
  for (int k = 0; k < static_cast<int>(on.size()); ++k)
  {
    if (k == slit)
    {
      f.light = on[k];
    }
    else
    {
      f.fills.push_back(on[k]);
    }
  }
  if (static_cast<int>(f.fills.size()) > slitlight::FillLights::Max && !this->WarnedLights)
  {
    vtkWarningMacro("Only " << slitlight::FillLights::Max + 1 << " of the renderer's " << on.size()
                            << " switched-on lights are used.");
    this->WarnedLights = true;
  }
  // A positional light very far away (more than 1e6 volume diagonals) is
  // the directional light from where it is: its rays are parallel to 1e-6,
  // and the diverging rays' arithmetic would lose its digits (no shadow at 1e20).
  if (f.light && f.light->GetPositional())
  {
    double p[3];
    f.light->GetTransformedPosition(p);
    glm::dvec3 lo(VTK_DOUBLE_MAX), hi(-VTK_DOUBLE_MAX);
    for (int c = 0; c < 8; ++c)
    {
      double idx[4] = { (c & 1) ? f.sampleDims[0] - 1.0 : 0.0, (c & 2) ? f.sampleDims[1] - 1.0 : 0.0,
        (c & 4) ? f.sampleDims[2] - 1.0 : 0.0, 1.0 };
      double w[4];
      f.indexToWorld->MultiplyPoint(idx, w);
      lo = glm::min(lo, glm::dvec3(w[0], w[1], w[2]));
      hi = glm::max(hi, glm::dvec3(w[0], w[1], w[2]));
    }
    // (scaled first: the length of (1e300, 1e300, 0) overflows)
    const glm::dvec3 travel = 0.5 * (lo + hi) - glm::dvec3(p[0], p[1], p[2]);
    const double big = std::max(std::abs(travel.x), std::max(std::abs(travel.y), std::abs(travel.z)));
    const glm::dvec3 unit = big > 0.0 ? travel / big : glm::dvec3(0.0, 1.0, 0.0);
    f.farLight = !(glm::length(unit) * (big / 1e6) <= std::max(glm::length(hi - lo), f.minSpacing));
    f.farTravel = f.farLight ? glm::normalize(unit) : travel;
  }
}

bool vtkSlitLightVolumeMapper::ChoosePlanes(FrameState& f)
{
  Internals& impl = *this->Impl;
  f.volume = &impl.source;
  this->LastRenderWasDirect =
    f.perspective || slitlight::PlaneView(f.frame, impl.source.indexToWorld, impl.source.dims, f.step, f.view);
  if (f.streaming && f.perspective)
  {
    vtkErrorMacro("Streaming renders parallel views only; this view is perspective: turn "
                  "ParallelProjection on, or render in core (StreamingMode Off, or a larger MemoryBudget).");
    return false;
  }
  // An oblique view is resliced (the paper's remedy; streamed: slab by slab
  // of the resliced grid), or its tilted planes are sampled in place where
  // one front-to-back pass is exact for the light.
  if (!this->LastRenderWasDirect && !f.streaming && !this->ResliceObliqueViews &&
    f.blend == slitlight::Blend::Composite && f.weightedCount < 2)
  {
    bool offPlane = false;
    const slitlight::Light l =
      f.light ? slitlight::PlaneLight(f.frame, f.light, offPlane) : slitlight::Headlight();
    f.tilted = !this->Shadows || (!l.positional && l.direction.y >= std::abs(l.direction.x));
    this->LastRenderWasDirect = f.tilted;
  }
  if (!this->LastRenderWasDirect)
  {
    if (!(f.streaming ? this->StreamedResliceGrid(f) : this->UpdateReslice(f)))
    {
      return false;
    }
    f.volume = &impl.resliced;
    slitlight::PlaneView(f.frame, f.volume->indexToWorld, f.volume->dims, f.step, f.view);
  }
  if (f.tilted && this->PlaneSampling == SLICE_PLANES)
  {
    // No slices to follow: a grid at the data's resolution.
    f.grid = slitlight::UniformGrid(f.width, f.height, std::max(f.imageStep, f.minSpacing / f.pixels.du));
    f.frame = slitlight::GridFrame(f.pixels, f.grid);
    slitlight::PlaneView(f.frame, f.volume->indexToWorld, f.volume->dims, f.step, f.view);
  }
  else if (!f.perspective && this->PlaneSampling == SLICE_PLANES)
  {
    // The paper's one plane per slice, one column per voxel.
    slitlight::View pixelView;
    pixelView.width = f.width;
    pixelView.height = f.height;
    slitlight::PlaneView(f.pixels, f.volume->indexToWorld, f.volume->dims, f.step, pixelView);
    f.grid = slitlight::SliceGrid(
      pixelView, f.volume->dims[2], InPlaneSpacing(*f.volume) / f.pixels.du, f.imageStep);
    f.frame = slitlight::GridFrame(f.pixels, f.grid);
    f.view.width = f.grid.width;
    f.view.height = f.grid.height;
    slitlight::PlaneView(f.frame, f.volume->indexToWorld, f.volume->dims, f.step, f.view);
  }
  return true;
}

bool vtkSlitLightVolumeMapper::UpdateReslice(FrameState& f)
{
  // The paper's remedy for other views: rotate the volume first, kept while
  // the orientation, the volume's matrix and the data stand.
  Internals& impl = *this->Impl;
  const slitlight::ImageFrame& frame = f.frame;
  const std::array<double, 9> orientation = { frame.right.x, frame.right.y, frame.right.z,
    frame.dop.x, frame.dop.y, frame.dop.z, frame.up.x, frame.up.y, frame.up.z };
  std::array<double, 16> sourceMatrix;
  std::copy(impl.source.indexToWorld, impl.source.indexToWorld + 16, sourceMatrix.begin());
  // The frame is recomputed from the camera every frame: pans and zooms
  // move its axes by rounding only (about 1e-14), which must not reslice.
  auto same = [](const double* a, const double* b, int n) {
    for (int i = 0; i < n; ++i)
    {
      if (!(std::abs(a[i] - b[i]) <= 1e-9 * (1.0 + std::abs(b[i]))))
      {
        return false;
      }
    }
    return true;
  };
  const bool nearest = f.property->GetInterpolationType() == VTK_NEAREST_INTERPOLATION;
  if (impl.reslicedFrom == impl.source.builtFrom && same(orientation.data(), impl.reslicedOrientation.data(), 9) &&
    same(sourceMatrix.data(), impl.reslicedSourceMatrix.data(), 16) && impl.reslicedNearest == nearest)
  {
    return true;
  }
  double voxels = 0.0;
  impl.reslicedFrom = 0; // (the old grid is freed before the new one is made: never two alive)
  if (!slitlight::Reslice(frame, f.minSpacing, nearest, this->NumberOfThreads, kMaxReslicedVoxels(impl.source),
        impl.source, impl.resliced, voxels))
  {
    vtkErrorMacro("This view reslices the volume onto "
      << voxels << " voxels of its smallest spacing " << f.minSpacing
      << ": too many (extreme aspect ratio?). View it along the slice axis or resample it.");
    return false;
  }
  impl.reslicedOrientation = orientation;
  impl.reslicedSourceMatrix = sourceMatrix;
  impl.reslicedNearest = nearest;
  impl.reslicedFrom = impl.source.builtFrom;
  return true;
}

bool vtkSlitLightVolumeMapper::StreamedResliceGrid(FrameState& f)
{
  // Streaming an oblique view: the resliced grid's geometry only; its slabs
  // are resampled from boxes of the input as the rows need them.
  Internals& impl = *this->Impl;
  impl.resliced = slitlight::Prepared();
  impl.reslicedFrom = 0;
  double voxels = 0.0;
  const double n = static_cast<double>(impl.source.dims[0]) * impl.source.dims[1] * impl.source.dims[2];
  if (!slitlight::ResliceGrid(f.frame, f.minSpacing, std::min(kMaxPoints, std::max(134217728.0, 64.0 * n)),
        impl.source.dims, impl.source.indexToWorld, impl.resliced, voxels))
  {
    vtkErrorMacro("This view reslices the volume onto "
      << voxels << " voxels of its smallest spacing " << f.minSpacing
      << ": too many (extreme aspect ratio?). View it along the slice axis or resample it.");
    return false;
  }
  return true;
}

bool vtkSlitLightVolumeMapper::CheckSamplesPerRay(FrameState& f)
{
  // No ray through the volume is longer than its diagonal: bound the
  // samples per ray (and per row, which the light sweeps store) first.
  double diagonal = 0.0;
  for (int r = 0; r < 3; ++r)
  {
    double e = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      e += std::abs(f.indexToWorld->GetElement(r, a)) * (f.sampleDims[a] - 1);
    }
    diagonal += e * e;
  }
  const double perRay = std::sqrt(diagonal) / f.step + 2.0;
  if (!(perRay <= kMaxSamplesPerRay && perRay * f.grid.width <= kMaxSamplesPerRow))
  {
    vtkErrorMacro("The sample distance " << f.step << " gives up to " << perRay
                                         << " samples per ray across the volume: too many; "
                                            "raise SampleDistance.");
    return false;
  }
  return true;
}

bool vtkSlitLightVolumeMapper::PerSubVolumeInitialization(FrameState& f)
{
  this->SetUpKernelLight(f);
  this->SetUpGradientOpacity(f);
  if (f.weightedCount > 1)
  {
    f.needGradients = false; // (the components' own: SetUpComponents)
    f.kernel.go = slitlight::GradientOpacity();
  }
  // Central differences are computed by the kernel from the densities as
  // it samples (no gradient volume: 12 bytes a voxel); the Sobel operator's
  // 27 voxels are stored.
  const bool sobel = this->GradientEstimator == SOBEL;
  if (f.streaming)
  {
    // (Sobel's gradients are built per slab: LoadSlab)
  }
  else if (f.needGradients && sobel && (f.volume->gradient.empty() || !f.volume->sobel))
  {
    slitlight::ComputeGradients(*f.volume, sobel, this->NumberOfThreads);
  }
  else if (!sobel && !f.volume->gradient.empty())
  {
    std::vector<float>().swap(f.volume->gradient);
  }
  this->UpdateTables(f);
  if (f.weightedCount > 1)
  {
    this->UpdateComponentTables(f);
  }
  if (!this->SetUpVolume(f))
  {
    return false;
  }
  slitlight::Renderer& kernel = f.kernel;
  kernel.tab = &this->Impl->tables;
  const slitlight::View::Perspective persp = kernel.view.persp;
  kernel.view = f.view;
  kernel.view.persp = persp;
  kernel.view.persp.enabled = f.perspective;
  kernel.view.tilted = f.tilted;
  f.cam->GetClippingRange(kernel.view.clipNear, kernel.view.clipFar);
  this->SetUpDepth(f);
  kernel.refl.diffuse = static_cast<float>(f.property->GetDiffuse(f.tfComponent));
  kernel.refl.specular = static_cast<float>(f.property->GetSpecular(f.tfComponent));
  kernel.refl.power = static_cast<float>(f.property->GetSpecularPower(f.tfComponent));
  kernel.PrepareFrame(this->Impl->frameTables);
  return f.weightedCount < 2 || this->SetUpComponents(f);
}

int vtkSlitLightVolumeMapper::ChooseSlitLight(const std::vector<vtkLight*>& on) const
{
  const int n = static_cast<int>(on.size());
  if (this->SlitLightIndex >= 0)
  {
    return std::min(this->SlitLightIndex, n - 1);
  }
  // A headlight's shadows are hidden behind what casts them: prefer a
  // positional light, then a scene light, then a camera light.
  for (auto wanted : { 0, 1, 2 })
  {
    for (int k = 0; k < n; ++k)
    {
      vtkLight* l = on[k];
      if ((wanted == 0 && l->GetPositional()) || (wanted == 1 && l->LightTypeIsSceneLight()) ||
        (wanted == 2 && l->LightTypeIsCameraLight()))
      {
        return k;
      }
    }
  }
  return n > 0 ? 0 : -1;
}

void vtkSlitLightVolumeMapper::SetUpKernelLight(FrameState& f)
{
  slitlight::Renderer& kernel = f.kernel;
  if (f.light)
  {
    bool offPlane = false;
    kernel.light = slitlight::PlaneLight(f.frame, f.light, offPlane);
    if (offPlane && this->Shadows && !this->WarnedDirectionalOffPlane)
    {
      vtkWarningMacro("The shadow-casting light (" << f.light->GetClassName()
                                                   << ") is not perpendicular to the camera's view-up: "
                                                      "it shades along its own direction but casts its "
                                                      "shadows along its projection onto the image rows "
                                                      "(the slit light is parallel to the view-up). For "
                                                      "exact shadows, turn the view-up perpendicular to it.");
      this->WarnedDirectionalOffPlane = true;
    }
  }
  else
  {
    kernel.light = slitlight::Headlight();
  }
  this->SetUpFillLights(f);
  if (!f.shade && !this->ScatteringFunction)
  {
    // VTK's unshaded opacity x colour: lit by the slit light's transmittance
    // alone, so that with shadows off it is VTK's image.
    kernel.light.color = glm::vec3(1.0f);
  }
  if (f.farLight)
  {
    // (see SelectLight)
    kernel.light.positional = false;
    const glm::dvec2 inPlane(glm::dot(f.farTravel, f.frame.right), glm::dot(f.farTravel, f.frame.dop));
    kernel.light.direction =
      glm::length(inPlane) > 0.0 ? inPlane / glm::length(inPlane) : glm::dvec2(0.0, 1.0);
    // shaded along its own direction, as any directional light
    kernel.light.toLight = -glm::vec3(glm::dot(f.farTravel, f.frame.right), glm::dot(f.farTravel, f.frame.dop),
      glm::dot(f.farTravel, f.frame.up));
  }
}

void vtkSlitLightVolumeMapper::SetUpFillLights(FrameState& f)
{
  // As vtkEncodedGradientShader: the ambient term is Ambient x each light's
  // intensity x ambient colour (vtkLight's default ambient colour is black),
  // and every other light is directional, from its position to its focal point.
  slitlight::Renderer& kernel = f.kernel;
  glm::dvec3 ambient(0.0);
  std::vector<vtkLight*> all(f.fills);
  if (f.light)
  {
    all.push_back(f.light);
  }
  for (vtkLight* l : all)
  {
    double rgb[3];
    l->GetAmbientColor(rgb);
    ambient += slitlight::LightColor(rgb, l->GetIntensity());
  }
  f.ambientLight = ambient;
  kernel.light.ambient = f.shade ? glm::vec3(ambient * f.property->GetAmbient(f.tfComponent)) : glm::vec3(0.0f);
  slitlight::FillLights& fill = kernel.fill;
  fill.count = 0;
  for (vtkLight* l : f.fills)
  {
    if (!f.shade || fill.count == slitlight::FillLights::Max)
    {
      break;
    }
    slitlight::FillLightOf(f.frame, l, fill);
  }
}

void vtkSlitLightVolumeMapper::SetUpGradientOpacity(FrameState& f)
{
  // As vtkFixedPointVolumeRayCastMapper: the function over [0, a quarter of
  // the scalar range] in 256 entries, read at the gradient's magnitude in
  // scalar units per average voxel spacing (the density window is the range).
  slitlight::GradientOpacity& go = f.kernel.go;
  go = slitlight::GradientOpacity();
  f.needGradients = f.shade;
  if (!UsesGradientOpacity(f.property, f.tfComponent) || f.blend != slitlight::Blend::Composite)
  {
    return;
  }
  // The table spans a quarter of the data's range (not the window's); a
  // constant volume has no gradient: the function's value at 0 everywhere.
  double range[2];
  this->FiniteRange(f, range); // (streaming: found by SelectWindow or cached)
  const double width = range[1] - range[0];
  const int size = width > 0.0 ? 256 : 1;
  std::vector<float>& table = this->Impl->gradientOpacity;
  table.resize(size);
  f.property->GetGradientOpacity(f.tfComponent)->GetTable(0.0, 0.25 * std::max(width, 0.0), size, table.data());
  for (float& v : table)
  {
    v = v > 0.0f ? std::min(v, 1.0f) : 0.0f; // (NaN: 0)
  }
  const double* spacing = f.input->GetSpacing();
  const double average = (std::abs(spacing[0]) + std::abs(spacing[1]) + std::abs(spacing[2])) / 3.0;
  go.table = table.data();
  go.size = size;
  // |grad density| (world) x the window's width = scalar units per world
  // unit; x the average spacing, per voxel; / (a quarter of the range) x 255.
  const double windowWidth = f.window[1] - f.window[0];
  go.scale = width > 0.0 ? static_cast<float>(std::min(255.0 * average * windowWidth / (0.25 * width), 1e30)) : 0.0f;
  f.needGradients = true;
}

void vtkSlitLightVolumeMapper::UpdateTables(FrameState& f)
{
  // The tables change only with the property (its transfer functions
  // included in its MTime), the scattering function, the window, the step,
  // the table size and shadows.
  Internals& impl = *this->Impl;
  const std::array<double, 10> tablesKey = { static_cast<double>(f.property->GetMTime()),
    this->ScatteringFunction ? static_cast<double>(this->ScatteringFunction->GetMTime()) : -1.0,
    f.window[0], f.window[1], f.step, f.dataToWorld, static_cast<double>(this->LookupTableSize),
    static_cast<double>(this->Shadows != 0) + 2.0 * f.shade + 4.0 * f.tfComponent + 64.0 * f.weight,
    static_cast<double>(reinterpret_cast<uintptr_t>(this->ScatteringFunction)),
    static_cast<double>(f.dependent) };
  if (tablesKey != impl.tablesKey || impl.tablesProperty != f.property)
  {
    const std::vector<unsigned char> wasEmpty = impl.tables.empty;
    const bool sameIndex = impl.tablesGeneration > 0 && tablesKey[2] == impl.tablesKey[2] &&
      tablesKey[3] == impl.tablesKey[3] && tablesKey[6] == impl.tablesKey[6];
    slitlight::BuildTables(f.property, f.tfComponent, f.weight, this->ScatteringFunction, f.window[0],
      f.window[1], this->LookupTableSize, f.step, this->Shadows != 0, f.shade, f.dependent != 0, f.dataToWorld, impl.tables);
    impl.tablesKey = tablesKey;
    impl.tablesProperty = f.property;
    ++impl.tablesGeneration;
    if (!sameIndex || impl.tables.empty != wasEmpty)
    {
      ++impl.emptyGeneration;
    }
  }
}

bool vtkSlitLightVolumeMapper::SetUpVolume(FrameState& f)
{
  Internals& impl = *this->Impl;
  slitlight::Volume& kv = f.kv;
  slitlight::Prepared* volume = f.volume;
  if (!this->SetUpRegion(&f.sampleToPhysical->Element[0][0], volume->toSource, kv.region))
  {
    return false;
  }
  const bool zeroEmpty = f.weightedCount > 1 ? slitlight::EmptyAtZero(impl.components, f.weightedCount)
                                             : impl.tables.empty[impl.tables.Index(0.0f)] != 0;
  if (volume != &impl.source && !zeroEmpty)
  {
    // The reslice's padding would show (density 0 is not empty): only the
    // source's box is there. (Else the padding is empty anyway, for free.)
    kv.region.active = true;
    kv.region.box = true;
    for (int a = 0; a < 3; ++a)
    {
      const double half = slitlight::detail::LoneHalf(impl.source.dims[a]) + 1e-6;
      kv.region.boxLo[a] = -half;
      kv.region.boxHi[a] = impl.source.dims[a] - 1 + half;
    }
  }
  kv.density = volume->density.data();
  kv.nearest = f.property->GetInterpolationType() == VTK_NEAREST_INTERPOLATION;
  kv.gradient = f.needGradients && !volume->gradient.empty() ? volume->gradient.data() : nullptr;
  kv.colour = volume->colour.empty() ? nullptr : volume->colour.data();
  if (this->EmptySpaceSkipping && f.streaming)
  {
    // (built per slab: LoadSlab; tilted planes' slab maps are not read)
    kv.blocks[0] = slitlight::BlockCount(volume->dims[0]);
    kv.blocks[1] = slitlight::BlockCount(volume->dims[1]);
    kv.runAxis = std::abs(f.view.depthStep.x) > std::abs(f.view.depthStep.y) ? 0 : 1;
    kv.runSign = f.view.depthStep[kv.runAxis] < 0.0 ? -1 : 1;
  }
  else if (this->EmptySpaceSkipping)
  {
    this->UpdateEmptySpace(*volume);
    kv.blocks[0] = slitlight::BlockCount(volume->dims[0]);
    kv.blocks[1] = slitlight::BlockCount(volume->dims[1]);
    kv.emptyRadius = impl.emptyRadius.data();
    kv.slabRadius = impl.slabRadius.data();
    kv.nearRadius = impl.nearRadius.data();
    if (!f.tilted)
    {
      // A plane's view rays all run (nearly) one way: the strips ahead of them.
      kv.runAxis = std::abs(f.view.depthStep.x) > std::abs(f.view.depthStep.y) ? 0 : 1;
      kv.runSign = f.view.depthStep[kv.runAxis] < 0.0 ? -1 : 1;
      this->UpdateRunAhead(*volume, kv.runAxis, kv.runSign);
      kv.runAhead = impl.runAhead.data();
    }
  }
  std::copy(volume->dims, volume->dims + 3, kv.dims);
  f.kernel.vol = &kv;
  return true;
}

void vtkSlitLightVolumeMapper::SetUpDepth(FrameState& f)
{
  // View rays stop at the depth buffer's value at each computed pixel's
  // centre (the nearest pixel's).
  this->LastRenderIntermixed = false;
  if (!f.depth)
  {
    return;
  }
  Internals& impl = *this->Impl;
  const int cw = f.grid.width, ch = f.grid.height;
  impl.depth.resize(static_cast<size_t>(cw) * ch);
  for (int j = 0; j < ch; ++j)
  {
    const int y =
      std::min(f.height - 1, std::max(0, static_cast<int>(std::floor(f.grid.y0 + j * f.grid.sy + 0.5))));
    for (int i = 0; i < cw; ++i)
    {
      const int x =
        std::min(f.width - 1, std::max(0, static_cast<int>(std::floor(f.grid.x0 + i * f.grid.sx + 0.5))));
      impl.depth[static_cast<size_t>(j) * cw + i] = f.depth[static_cast<size_t>(y) * f.width + x];
    }
  }
  this->LastRenderIntermixed = true;
  f.kernel.view.stopDepth = impl.depth.data();
  f.kernel.view.depthLength = f.frame.depthLength;
  f.cam->GetClippingRange(f.kernel.view.clipNear, f.kernel.view.clipFar);
}

void vtkSlitLightVolumeMapper::RenderSubVolume(FrameState& f)
{
  // The image: one float RGBA array, row 0 at the bottom (the same array
  // from frame to frame: no allocation per frame).
  Internals& impl = *this->Impl;
  const int width = f.width, height = f.height, cw = f.grid.width, ch = f.grid.height;
  this->Image->Initialize();
  this->Image->SetDimensions(width, height, 1);
  vtkFloatArray* rgba = impl.rgba;
  rgba->SetName("RGBA");
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  rgba->Modified();
  this->Image->GetPointData()->SetScalars(rgba);

  // Rows in chunks, so that progress is reported and an abort is seen
  // between them (VTK's events are raised from this thread only).
  const bool fullSize = f.grid.FullSize(width, height);
  impl.coarse.resize(fullSize ? 0 : 4 * static_cast<size_t>(cw) * ch);
  RowFunctor rows;
  rows.renderer = &f.kernel;
  rows.rgba = fullSize ? rgba->GetPointer(0) : impl.coarse.data();
  this->InvokeEvent(vtkCommand::StartEvent, nullptr);
  const int chunks = std::min(ch, 8); // few barriers: rows differ in cost
  vtkRenderWindow* renWin = f.ren->GetRenderWindow();
  this->LastRenderAborted = false;
  int done = 0; // rows rendered (each row clears its own pixels first)
  if (f.streaming)
  {
    this->RenderStreamed(f, rows.rgba, done);
  }
  for (int c = 0; c < chunks && !this->LastRenderAborted && !f.streaming; ++c)
  {
    const int last = static_cast<int>(static_cast<long long>(ch) * (c + 1) / chunks);
    slitlight::ParallelFor(this->NumberOfThreads, done, last, 1, rows);
    done = last;
    double progress = static_cast<double>(last) / ch;
    this->UpdateProgress(progress);
    this->LastRenderAborted = renWin && c + 1 < chunks && renWin->CheckAbortStatus();
  }
  // An aborted render leaves the rows it did not reach empty (streamed: cleared first).
  std::fill(rows.rgba + 4 * static_cast<size_t>(cw) * done, rows.rgba + 4 * static_cast<size_t>(cw) * ch, 0.0f);
  this->FinishImage(f);
  this->InvokeEvent(vtkCommand::EndEvent, nullptr);
}

void vtkSlitLightVolumeMapper::FinishImage(FrameState& f)
{
  // The computed pixels onto the full-size image; no output ever holds NaN
  // or Inf (slitlight::Finite).
  Internals& impl = *this->Impl;
  const int width = f.width, height = f.height;
  float* out = impl.rgba->GetPointer(0);
  if (f.grid.FullSize(width, height))
  {
    slitlight::ParallelFor(this->NumberOfThreads, 0, 4 * static_cast<vtkIdType>(width) * height, 65536,
      [&](vtkIdType b, vtkIdType e) { slitlight::MakeFinite(out, b, e); });
  }
  else
  {
    impl.resampleColumns.SetUp(f.grid, width);
    slitlight::ParallelFor(this->NumberOfThreads, 0, height, 16, [&](vtkIdType b, vtkIdType e) {
      slitlight::Resample(impl.coarse.data(), f.grid, impl.resampleColumns, out, width, static_cast<int>(b),
        static_cast<int>(e));
    });
  }
  this->ApplyFinalColorWindowLevel(f);
}

void vtkSlitLightVolumeMapper::ApplyFinalColorWindowLevel(FrameState& f)
{
  // vtkFixedPointVolumeRayCastMapper::ApplyFinalColorWindowLevel on its
  // premultiplied colours: c * scale + bias * alpha, clamped to [0, 1].
  if (this->FinalColorWindow == 1.0f && this->FinalColorLevel == 0.5f)
  {
    return;
  }
  if (!(std::isfinite(this->FinalColorWindow) && this->FinalColorWindow != 0.0f &&
        std::isfinite(this->FinalColorLevel)))
  {
    vtkErrorMacro("FinalColorWindow " << this->FinalColorWindow << " / FinalColorLevel "
                                      << this->FinalColorLevel
                                      << ": the window must be finite and not 0, the level finite; "
                                         "the image is left as rendered.");
    return;
  }
  const float scale = 1.0f / this->FinalColorWindow;
  const float bias = 0.5f - this->FinalColorLevel / this->FinalColorWindow;
  float* out = this->Impl->rgba->GetPointer(0);
  slitlight::ParallelFor(this->NumberOfThreads, 0, static_cast<vtkIdType>(f.width) * f.height, 65536,
    [&](vtkIdType b, vtkIdType e) {
      for (vtkIdType p = b; p < e; ++p)
      {
        float* px = out + 4 * p;
        for (int c = 0; c < 3; ++c)
        {
          const float v = px[c] * scale + bias * px[3];
          px[c] = v > 0.0f ? std::min(v, 1.0f) : 0.0f; // (1e30 x 1e-30 rounding: NaN is 0)
        }
      }
    });
}

vtkDataArray* vtkSlitLightVolumeMapper::SelectScalars(vtkImageData* input,
  vtkVolumeProperty* property, int& component, int& dependent, int sampleDims[3], bool& cells)
{
  int cellFlag = 0;
  vtkDataArray* scalars = this->GetScalars(
    input, this->ScalarMode, this->ArrayAccessMode, this->ArrayId, this->ArrayName, cellFlag);
  if (!scalars)
  {
    vtkErrorMacro("The input has no scalars to render.");
    return nullptr;
  }
  int dims[3];
  input->GetDimensions(dims);
  cells = cellFlag == 1;
  vtkIdType expected = 1;
  for (int a = 0; a < 3; ++a)
  {
    sampleDims[a] = cells ? std::max(dims[a] - 1, 1) : dims[a];
    expected *= sampleDims[a];
  }
  if (cellFlag > 1 || scalars->GetNumberOfTuples() != expected)
  {
    vtkErrorMacro("The scalars (" << scalars->GetNumberOfTuples()
                                  << " tuples) do not match the image's points or cells.");
    return nullptr;
  }
  const int n = scalars->GetNumberOfComponents();
  component = 0;
  dependent = 0;
  if (n > 1 && !property->GetIndependentComponents())
  {
    // Dependent components, as vtkFixedPointVolumeRayCastMapper: the last
    // gives the opacity (and the gradients), the others the colour.
    if (n != 2 && n != 4)
    {
      vtkErrorMacro("The scalars have " << n
                                        << " dependent components (IndependentComponents off): only 2 "
                                           "(colour, opacity) or 4 (RGB, opacity) are supported.");
      return nullptr;
    }
    component = n - 1;
    dependent = n;
  }
  else if (n > 1)
  {
    // Independent components: those of non-zero weight are rendered, as
    // VTK renders weighted components (one alone: its own tables).
    int weighted[slitlight::Components::Max];
    if (WeightedComponents(property, n, weighted) == 0)
    {
      vtkErrorMacro("The scalars have " << n
                                        << " independent components, all of weight 0 (or NaN): give "
                                           "at least one a weight above 0.");
      return nullptr;
    }
    component = weighted[0];
  }
  return scalars;
}

void vtkSlitLightVolumeMapper::UpdateEmptySpace(slitlight::Prepared& volume)
{
  Internals& impl = *this->Impl;
  const std::array<unsigned long, 3> key = { static_cast<unsigned long>(reinterpret_cast<uintptr_t>(&volume)),
    volume.generation, impl.emptyGeneration };
  if (key == impl.skipKey)
  {
    return;
  }
  const size_t perSlice =
    static_cast<size_t>(slitlight::BlockCount(volume.dims[0])) * slitlight::BlockCount(volume.dims[1]);
  impl.emptyRadius.resize(perSlice * volume.dims[2]);
  slitlight::ParallelFor(this->NumberOfThreads, 0, volume.dims[2], 4, [&](vtkIdType b, vtkIdType e) {
    slitlight::EmptyRadius(impl.tables, volume.density.data(), volume.dims, static_cast<int>(b),
      static_cast<int>(e), impl.emptyRadius.data());
  });
  // (a second pass: a slab reads the slices around it)
  impl.slabRadius.resize(impl.emptyRadius.size());
  impl.nearRadius.resize(impl.emptyRadius.size());
  slitlight::ParallelFor(this->NumberOfThreads, 0, volume.dims[2], 4, [&](vtkIdType b, vtkIdType e) {
    const int nz = volume.dims[2];
    slitlight::SlabRadius(impl.emptyRadius.data(), perSlice, nz, slitlight::SlabHalf, static_cast<int>(b),
      static_cast<int>(e), impl.slabRadius.data());
    slitlight::SlabRadius(impl.emptyRadius.data(), perSlice, nz, slitlight::NearHalf, static_cast<int>(b),
      static_cast<int>(e), impl.nearRadius.data());
  });
  impl.skipKey = key;
}

void vtkSlitLightVolumeMapper::UpdateRunAhead(slitlight::Prepared& volume, int axis, int sign)
{
  Internals& impl = *this->Impl;
  const std::array<unsigned long, 5> key = { impl.skipKey[0], impl.skipKey[1], impl.skipKey[2],
    static_cast<unsigned long>(axis), static_cast<unsigned long>(sign + 1) };
  if (key == impl.runKey)
  {
    return;
  }
  const int bx = slitlight::BlockCount(volume.dims[0]), by = slitlight::BlockCount(volume.dims[1]);
  impl.runAhead.resize(impl.emptyRadius.size());
  slitlight::ParallelFor(this->NumberOfThreads, 0, volume.dims[2], 4, [&](vtkIdType b, vtkIdType e) {
    slitlight::RunAhead(impl.emptyRadius.data(), bx, by, axis, sign, static_cast<int>(b),
      static_cast<int>(e), impl.runAhead.data());
  });
  impl.runKey = key;
}

bool vtkSlitLightVolumeMapper::SetUpRegion(
  const double sampleToPhysical[16], const double toSource[16], slitlight::Region& region)
{
  vtkPlaneCollection* planes = this->ClippingPlanes;
  const int clipCount = planes ? planes->GetNumberOfItems() : 0;
  if (clipCount > 6)
  {
    vtkErrorMacro("At most 6 clipping planes are supported, not " << clipCount << ".");
    return false;
  }
  region = slitlight::Region();
  region.active = this->Cropping || clipCount > 0;
  auto affine = [](const double m[16], glm::dmat3& linear, glm::dvec3& offset) {
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        linear[c][r] = m[4 * r + c];
      }
      offset[r] = m[4 * r + 3];
    }
  };
  affine(toSource, region.toSource, region.toSourceOffset);
  if (this->Cropping)
  {
    // Cropping planes are x, y, z = const in the data's physical
    // coordinates (origin, spacing and direction, before the volume's
    // matrix), as VTK 9.1's vtkVolumeMapper converts them for
    // vtkFixedPointVolumeRayCastMapper (docs/features.md).
    region.cropping = true;
    region.flags = this->CroppingRegionFlags;
    affine(sampleToPhysical, region.toPhysical, region.toPhysicalOffset);
    for (int a = 0; a < 3; ++a)
    {
      const double lo = this->CroppingRegionPlanes[2 * a], hi = this->CroppingRegionPlanes[2 * a + 1];
      region.planes[2 * a] = std::min(lo, hi);
      region.planes[2 * a + 1] = std::max(lo, hi);
    }
  }
  // Clipping planes are in world coordinates: keep n.(x - o) >= 0, written
  // in the input's index coordinates q (x = M q + t).
  const double* m = this->Impl->source.indexToWorld;
  for (int c = 0; c < clipCount; ++c)
  {
    vtkPlane* plane = planes->GetItem(c);
    double n[3], o[3];
    plane->GetNormal(n);
    plane->GetOrigin(o);
    glm::dvec4& eq = region.clip[c];
    for (int a = 0; a < 3; ++a)
    {
      eq[a] = n[0] * m[a] + n[1] * m[4 + a] + n[2] * m[8 + a];
    }
    eq.w = n[0] * (m[3] - o[0]) + n[1] * (m[7] - o[1]) + n[2] * (m[11] - o[2]);
  }
  region.clipCount = clipCount;
  return true;
}

void vtkSlitLightVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  // Opaque geometry is drawn before volumes: its depth stops the view rays,
  // so the image holds only what lies in front of it and goes on top.
  std::vector<float> depth;
  vtkRenderWindow* renWin = ren->GetRenderWindow();
  const bool intermix = this->IntermixIntersectingGeometry && renWin;
  if (intermix)
  {
    const int* size = ren->GetSize();
    const int* origin = ren->GetOrigin();
    if (size[0] > 0 && size[1] > 0)
    {
      depth.resize(static_cast<size_t>(size[0]) * size[1]);
      renWin->GetZbufferData(
        origin[0], origin[1], origin[0] + size[0] - 1, origin[1] + size[1] - 1, depth.data());
    }
  }
  vtkImageData* image = this->RenderImageOrError(ren, vol, depth.empty() ? nullptr : depth.data());
  if (!image || this->LastRenderAborted)
  {
    return;
  }
  if (!this->DisplayHelper)
  {
    this->DisplayHelper = vtkRayCastImageDisplayHelper::New();
    if (!this->DisplayHelper)
    {
      vtkErrorMacro("No vtkRayCastImageDisplayHelper: load VTK::RenderingVolumeOpenGL2.");
      return;
    }
    this->DisplayHelper->PreMultipliedColorsOn();
  }
  int dims[3];
  image->GetDimensions(dims);
  const float* src = static_cast<float*>(image->GetPointData()->GetScalars()->GetVoidPointer(0));
  // The helper stretches its texture so that the first and last texel
  // centres land on the viewport's edges. A texture of 2n + 1 texels per
  // axis with pixel k in texel 2k + 1 puts every pixel centre exactly on a
  // texel centre, so the window shows the image's own pixels, unfiltered.
  const int tw = 2 * dims[0] + 1, th = 2 * dims[1] + 1;
  this->Impl->texture.assign(4 * static_cast<size_t>(tw) * th, 0);
  unsigned char* tex = this->Impl->texture.data();
  for (int y = 0; y < th; ++y)
  {
    const int j = std::min(std::max((y - 1) / 2, 0), dims[1] - 1);
    for (int x = 0; x < tw; ++x)
    {
      const int i = std::min(std::max((x - 1) / 2, 0), dims[0] - 1);
      const float* px = src + 4 * (static_cast<size_t>(j) * dims[0] + i);
      unsigned char* out = tex + 4 * (static_cast<size_t>(y) * tw + x);
      for (int c = 0; c < 4; ++c)
      {
        out[c] = static_cast<unsigned char>(std::lround(std::min(std::max(px[c], 0.0f), 1.0f) * 255.0f));
      }
    }
  }
  int size[2] = { tw, th };
  int origin[2] = { 0, 0 };
  // With intermixing the image goes in front of everything (depth just
  // past the near plane); otherwise at the volume's centre, as VTK does.
  const float requestedDepth = this->LastRenderIntermixed ? 1e-6f : -1.0f;
  this->DisplayHelper->RenderTexture(vol, ren, size, size, size, origin, requestedDepth, tex);
}

void vtkSlitLightVolumeMapper::SetPreset(int preset)
{
  // Chosen from bench/accuracy.py's measurements (docs/accuracy.md). No
  // preset reslices oblique views where it need not: sampling the tilted
  // planes in place matched the planar image at a 0.001 degree tilt to RMS
  // 2.6e-4, the resliced one differed by 0.04 (the second interpolation).
  struct Values
  {
    double samplesPerVoxel;
    int planes;
    double imageStep, termination;
    int table;
    double lightRays;
    int precision;
    int reslice;
  };
  static const Values presets[] = {
    { 0.5, SLICE_PLANES, 1.0, 0.02, 1024, 1.0, 0, 0 },    // fast
    { 1.0, SLICE_PLANES, 1.0, 0.002, 4096, 1.0, 0, 0 },   // balanced
    { 2.0, PIXEL_PLANES, 1.0, 0.0005, 16384, 1.0, 0, 0 }, // accurate
    { 32.0, PIXEL_PLANES, 1.0, 0.0, 65536, 0.25, 1, 0 },  // reference (CThead: 32 -> 64 changes 2.0e-4 RMS)
  };
  if (preset < PRESET_FAST || preset > PRESET_REFERENCE)
  {
    vtkErrorMacro("Unknown preset " << preset << ": use 0 (fast), 1 (balanced), 2 (accurate) or 3 (reference).");
    return;
  }
  const Values& v = presets[preset];
  this->SetSampleDistance(0.0);
  this->SetSamplesPerVoxel(v.samplesPerVoxel);
  this->SetPlaneSampling(v.planes);
  this->SetImageSampleDistance(v.imageStep);
  this->SetMinimumImageSampleDistance(v.imageStep);
  this->SetTerminationThreshold(v.termination);
  this->SetLookupTableSize(v.table);
  this->SetLightRaySpacing(v.lightRays);
  this->SetGradientEstimator(CENTRAL_DIFFERENCES);
  this->SetDoublePrecision(v.precision);
  this->SetResliceObliqueViews(v.reslice);
  if (preset == PRESET_REFERENCE)
  {
    this->SetAutoAdjustSampleDistances(0);
  }
}

void vtkSlitLightVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Shadows: " << (this->Shadows ? "On" : "Off") << "\n";
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "TerminationThreshold: " << this->TerminationThreshold << "\n";
  os << indent << "LookupTableSize: " << this->LookupTableSize << "\n";
  os << indent << "SamplesPerVoxel: " << this->SamplesPerVoxel << "\n";
  os << indent << "PlaneSampling: " << (this->PlaneSampling == SLICE_PLANES ? "slices" : "pixels") << "\n";
  os << indent << "GradientEstimator: "
     << (this->GradientEstimator == SOBEL ? "Sobel" : "central differences") << "\n";
  os << indent << "LightRaySpacing: " << this->LightRaySpacing << "\n";
  os << indent << "DoubleAccumulation: " << this->DoubleAccumulation << "\n";
  os << indent << "DoublePrecision: " << this->DoublePrecision << "\n";
  os << indent << "EmptySpaceSkipping: " << this->EmptySpaceSkipping << "\n";
  os << indent << "ResliceObliqueViews: " << this->ResliceObliqueViews << "\n";
  os << indent << "DensityWindow: " << this->DensityWindow[0] << ", " << this->DensityWindow[1]
     << "\n";
  os << indent << "ScatteringFunction: " << this->ScatteringFunction << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "IntermixIntersectingGeometry: " << this->IntermixIntersectingGeometry << "\n";
  os << indent << "LastRenderWasDirect: " << this->LastRenderWasDirect << "\n";
  os << indent << "LastRenderTime: " << this->LastRenderTime << "\n";
  os << indent << "LastRenderAborted: " << this->LastRenderAborted << "\n";
  os << indent << "InteractiveSampleDistance: " << this->InteractiveSampleDistance << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent << "MinimumImageSampleDistance: " << this->MinimumImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "AutoAdjustSampleDistances: " << this->AutoAdjustSampleDistances << "\n";
  os << indent << "LockSampleDistanceToInputSpacing: " << this->LockSampleDistanceToInputSpacing << "\n";
  os << indent << "FinalColorWindow: " << this->FinalColorWindow << "\n";
  os << indent << "FinalColorLevel: " << this->FinalColorLevel << "\n";
  os << indent << "StreamingMode: "
     << (this->StreamingMode == STREAMING_ON ? "On" : this->StreamingMode == STREAMING_OFF ? "Off" : "Auto") << "\n";
  os << indent << "MemoryBudget: " << this->MemoryBudget << "\n";
  os << indent << "LastRenderStreamed: " << this->LastRenderStreamed << "\n";
  os << indent << "LastSlabCount: " << this->LastSlabCount << "\n";
}

bool vtkSlitLightVolumeMapper::UpdateInput(const std::string& earlier)
{
  // A source that fails (a reader without its file) keeps an old or empty
  // output: an error, never a black image, also while it is not re-run.
  Internals& impl = *this->Impl;
  int port = 0;
  vtkAlgorithm* source = this->GetInputAlgorithm(0, 0, port);
  // The whole extent, always: this or another mapper (or a refused
  // streamed render) may have left the producer's request at a slab.
  slitlight::RequestWholeExtent(source, port);
  // (after a failed information update too: the executive's state is then the in-core one's)
  std::string problem = slitlight::UpdateSource(source, port);
  problem = earlier.empty() ? problem : earlier;
  vtkDataObject* output = source->GetOutputDataObject(port);
  const vtkMTimeType outputTime = output ? output->GetMTime() : 0;
  if (problem.empty() && impl.failedSource == source && impl.failedOutputTime == outputTime)
  {
    problem = impl.sourceProblem;
  }
  impl.failedSource = problem.empty() ? nullptr : source;
  impl.failedOutputTime = outputTime;
  impl.sourceProblem = problem;
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }
  return true;
}

bool vtkSlitLightVolumeMapper::CheckScene(FrameState& f)
{
  // Hostile input where it enters (docs/stability.md): without these the
  // frame's arithmetic gives a black image, a misleading error or a crash.
  const double* m = &f.indexToWorld->Element[0][0];
  std::string problem = slitlight::IndexToWorldProblem(m, f.sampleDims);
  double centre[3], diagonal = 0.0;
  for (int r = 0; r < 3 && problem.empty(); ++r)
  {
    double e = 0.0;
    centre[r] = m[4 * r + 3];
    for (int a = 0; a < 3; ++a)
    {
      e += std::abs(m[4 * r + a]) * (f.sampleDims[a] - 1);
      centre[r] += m[4 * r + a] * 0.5 * (f.sampleDims[a] - 1);
    }
    diagonal += e * e;
  }
  diagonal = std::sqrt(diagonal) + f.minSpacing; // (a lone sample is a voxel thick)
  if (problem.empty())
  {
    problem = slitlight::CameraProblem(f.cam, centre, diagonal);
  }
  if (problem.empty())
  {
    problem = slitlight::PropertyProblem(
      f.property, f.tfComponent, UsesGradientOpacity(f.property, f.tfComponent));
  }
  if (problem.empty())
  {
    std::vector<std::pair<const char*, double>> settings = { { "SampleDistance", this->SampleDistance },
      { "InteractiveSampleDistance", this->InteractiveSampleDistance },
      { "SamplesPerVoxel", this->SamplesPerVoxel }, { "TerminationThreshold", this->TerminationThreshold },
      { "LightRaySpacing", this->LightRaySpacing }, { "ImageSampleDistance", this->ImageSampleDistance },
      { "MinimumImageSampleDistance", this->MinimumImageSampleDistance },
      { "MaximumImageSampleDistance", this->MaximumImageSampleDistance },
      { "AverageIPScalarRange", this->AverageIPScalarRange[0] },
      { "AverageIPScalarRange", this->AverageIPScalarRange[1] } };
    for (int k = 0; k < 6 && this->Cropping; ++k)
    {
      settings.emplace_back("A cropping region plane", this->CroppingRegionPlanes[k]);
    }
    problem = slitlight::SettingProblem(settings);
  }
  if (problem.empty())
  {
    problem = slitlight::ClippingProblem(this->ClippingPlanes);
  }
  if (problem.empty() && !(f.step <= diagonal))
  {
    std::ostringstream s;
    s << "The sample distance " << f.step << " is longer than the volume's diagonal " << diagonal
      << ": its rays would take one sample or none; lower SampleDistance.";
    problem = s.str();
  }
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }
  return true;
}

// Several weighted independent components (SlitLightComponents.h).

bool vtkSlitLightVolumeMapper::UpdateComponents(FrameState& f)
{
  // Each weighted component normalized over its own window (the density
  // window, else its finite range), kept while the scalars and windows
  // stand; then the voxels' combined opacity into source.density, which the
  // slit light crosses, kept while the property stands too.
  Internals& impl = *this->Impl;
  slitlight::ComponentPrep& cp = impl.components;
  if (f.blend != slitlight::Blend::Composite)
  {
    vtkErrorMacro("Several weighted independent components are rendered with the composite blend "
                  "mode only: give one component a weight above 0 and the others 0 for blend mode "
      << this->BlendMode << ".");
    return false;
  }
  std::array<double, 15> key{};
  key[0] = static_cast<double>(reinterpret_cast<uintptr_t>(f.scalars));
  key[1] = static_cast<double>(std::max(f.scalars->GetMTime(), f.input->GetMTime()));
  key[2] = f.weightedCount;
  double windows[slitlight::ComponentPrep::Max][2];
  for (int n = 0; n < f.weightedCount; ++n)
  {
    const int c = f.weighted[n];
    if (UsesGradientOpacity(f.property, c))
    {
      vtkErrorMacro("Component " << c << " has a gradient opacity function: with several weighted "
                                         "components gradient opacity is not supported yet (disable it).");
      return false;
    }
    windows[n][0] = this->DensityWindow[0];
    windows[n][1] = this->DensityWindow[1];
    if (!(windows[n][1] > windows[n][0]))
    {
      f.scalars->GetFiniteRange(windows[n], c);
      if (!(windows[n][0] <= windows[n][1]))
      {
        vtkErrorMacro("Component " << c << " has no finite value (its range is NaN): set a density window.");
        return false;
      }
    }
    key[3 + 3 * n] = c;
    key[4 + 3 * n] = windows[n][0];
    key[5 + 3 * n] = windows[n][1];
  }
  if (key != cp.densityKey)
  {
    for (int n = 0; n < f.weightedCount; ++n)
    {
      switch (f.scalars->GetDataType())
      {
        vtkTemplateMacro(Normalize<VTK_TT>(
          f.scalars, f.weighted[n], windows[n], this->NumberOfThreads, cp.source[n].density));
        default:
          vtkErrorMacro("Unsupported scalar type " << f.scalars->GetDataTypeAsString() << ".");
          return false;
      }
      cp.source[n].gradient.clear();
      ++cp.source[n].generation;
      cp.tablesKey = {};
    }
    cp.densityKey = key;
    ++cp.densityGeneration;
  }
  this->UpdateLightDensity(f, windows);
  return true;
}

void vtkSlitLightVolumeMapper::UpdateLightDensity(FrameState& f, const double windows[][2])
{
  // The voxels' combined opacity per component 0's unit distance (the
  // light's tables read it as the opacity), in place of the one
  // component's densities (whose caches are told).
  Internals& impl = *this->Impl;
  slitlight::ComponentPrep& cp = impl.components;
  const std::array<double, 6> key = { static_cast<double>(cp.densityGeneration),
    static_cast<double>(reinterpret_cast<uintptr_t>(f.property)), static_cast<double>(f.property->GetMTime()),
    static_cast<double>(this->LookupTableSize), static_cast<double>(f.weightedCount), f.dataToWorld };
  if (key == cp.lightKey && impl.source.generation == cp.lightGeneration)
  {
    return;
  }
  double unit = f.property->GetScalarOpacityUnitDistance(0);
  unit = unit > 0.0 ? unit : 1.0;
  slitlight::Tables tabs[slitlight::ComponentPrep::Max];
  const float* d[slitlight::ComponentPrep::Max];
  for (int n = 0; n < f.weightedCount; ++n)
  {
    const int c = f.weighted[n];
    slitlight::BuildTables(f.property, c, f.property->GetComponentWeight(c), nullptr, windows[n][0],
      windows[n][1], this->LookupTableSize, 1.0, false, false, false, 1.0, tabs[n]);
    d[n] = cp.source[n].density.data();
  }
  slitlight::Prepared& source = impl.source;
  const vtkIdType voxels = static_cast<vtkIdType>(cp.source[0].density.size());
  source.density.resize(voxels);
  slitlight::ParallelFor(this->NumberOfThreads, 0, voxels, 65536, [&](vtkIdType b, vtkIdType e) {
    slitlight::LightDensity(d, tabs, f.weightedCount, unit, b, e, source.density.data());
  });
  // The density is an opacity per data unit; the light's paths are in world units.
  slitlight::LightTables(this->LookupTableSize, unit * f.dataToWorld, cp.light);
  source.gradient.clear();
  ++source.generation;
  std::copy(f.sampleDims, f.sampleDims + 3, source.dims);
  source.builtFrom = std::max(f.scalars->GetMTime(), f.input->GetMTime());
  impl.scalarsUsed = nullptr; // (UpdateDensities rebuilds the one component's)
  impl.reslicedFrom = 0;
  cp.lightKey = key;
  cp.lightGeneration = source.generation;
}

bool vtkSlitLightVolumeMapper::SetUpComponents(FrameState& f)
{
  // Per frame: the components' reslices (as the volume's), gradients and
  // tables, and the kernel's Components; the kernel's own volume and tables
  // are the light's (LightDensity), without empty-space skipping (the
  // combined voxels do not bound the samples between them).
  Internals& impl = *this->Impl;
  slitlight::ComponentPrep& cp = impl.components;
  if (f.perspective)
  {
    vtkErrorMacro("Several weighted independent components are rendered with a parallel camera only "
                  "(not yet in perspective): turn on the camera's ParallelProjection, or give one "
                  "component a weight above 0 and the others 0.");
    return false;
  }
  const bool resliced = f.volume == &impl.resliced;
  slitlight::Prepared* vols = resliced ? cp.resliced : cp.source;
  for (int n = 0; n < f.weightedCount; ++n)
  {
    const std::array<unsigned long, 2> key = { impl.resliced.generation, cp.source[n].generation };
    if (resliced && cp.reslicedKey[n] != key)
    {
      std::copy(impl.source.dims, impl.source.dims + 3, cp.source[n].dims);
      std::copy(impl.source.indexToWorld, impl.source.indexToWorld + 16, cp.source[n].indexToWorld);
      double voxels = 0.0;
      slitlight::Reslice(f.frame, f.minSpacing,
        f.property->GetInterpolationType() == VTK_NEAREST_INTERPOLATION, this->NumberOfThreads,
        kMaxReslicedVoxels(impl.source), cp.source[n], cp.resliced[n], voxels); // (the volume's own reslice fitted: this one does)
      cp.reslicedKey[n] = key;
    }
    const bool sobel = this->GradientEstimator == SOBEL;
    if (f.shade && (vols[n].gradient.empty() || vols[n].sobel != sobel))
    {
      std::copy(f.volume->dims, f.volume->dims + 3, vols[n].dims);
      slitlight::ComputeGradients(vols[n], sobel, this->NumberOfThreads);
    }
  }
  slitlight::Components& comps = f.comps;
  comps.count = f.weightedCount;
  for (int n = 0; n < f.weightedCount; ++n)
  {
    const int c = f.weighted[n];
    slitlight::Component& k = comps.c[n];
    k.vol = slitlight::Volume();
    k.vol.density = vols[n].density.data();
    k.vol.gradient = f.shade ? vols[n].gradient.data() : nullptr;
    std::copy(f.kv.dims, f.kv.dims + 3, k.vol.dims);
    k.vol.region = f.kv.region;
    k.vol.nearest = f.kv.nearest;
    k.tab = &cp.tables[n];
    k.light = f.kernel.light;
    k.light.ambient = f.shade ? glm::vec3(f.ambientLight * f.property->GetAmbient(c)) : glm::vec3(0.0f);
    k.refl.diffuse = static_cast<float>(f.property->GetDiffuse(c));
    k.refl.specular = static_cast<float>(f.property->GetSpecular(c));
    k.refl.power = static_cast<float>(f.property->GetSpecularPower(c));
  }
  f.kv.emptyRadius = f.kv.slabRadius = f.kv.nearRadius = f.kv.runAhead = nullptr;
  f.kernel.tab = &cp.light;
  f.kernel.comps = &comps;
  return true;
}

void vtkSlitLightVolumeMapper::UpdateComponentTables(FrameState& f)
{
  // Each component's tables from its own functions, weight and window
  // (its opacity times its weight, as the one weighted component's).
  slitlight::ComponentPrep& cp = this->Impl->components;
  const std::array<double, 10> key = { static_cast<double>(f.property->GetMTime()),
    static_cast<double>(reinterpret_cast<uintptr_t>(f.property)),
    this->ScatteringFunction ? static_cast<double>(this->ScatteringFunction->GetMTime()) : -1.0,
    static_cast<double>(reinterpret_cast<uintptr_t>(this->ScatteringFunction)), f.step, f.dataToWorld,
    static_cast<double>(this->LookupTableSize), static_cast<double>(this->Shadows != 0) + 2.0 * f.shade,
    static_cast<double>(cp.densityGeneration), static_cast<double>(f.weightedCount) };
  if (key == cp.tablesKey)
  {
    return;
  }
  for (int n = 0; n < f.weightedCount; ++n)
  {
    const int c = f.weighted[n];
    double window[2] = { this->DensityWindow[0], this->DensityWindow[1] };
    if (!(window[1] > window[0]))
    {
      f.scalars->GetFiniteRange(window, c);
    }
    slitlight::BuildTables(f.property, c, f.property->GetComponentWeight(c), this->ScatteringFunction,
      window[0], window[1], this->LookupTableSize, f.step, this->Shadows != 0, f.shade, false, f.dataToWorld, cp.tables[n]);
  }
  cp.tablesKey = key;
}

// Streaming (docs/streaming.md, SlitLightStreaming.h).

namespace
{
/// MemoryBudget, or a quarter of what the process may still allocate (the
/// rest for the first frame's threads, the pipeline's copies and the image:
/// half failed under a 52 MB address-space allowance, the threads' stacks).
double StreamingBudget(vtkTypeInt64 budget)
{
  return budget > 0 ? static_cast<double>(budget) : 0.25 * slitlight::AvailableMemory();
}
}

bool vtkSlitLightVolumeMapper::ChooseStreaming(FrameState& f)
{
  // From the producer's information alone (nothing read yet): AUTO streams
  // when the in-core preparation would not fit the budget.
  f.streaming = false;
  this->LastRenderStreamed = false;
  this->LastSlabCount = 0;
  if (this->StreamingMode == STREAMING_OFF)
  {
    return true;
  }
  f.source = this->GetInputAlgorithm(0, 0, f.port);
  f.infoProblem = slitlight::UpdateSource(f.source, f.port, true);
  f.info = f.infoProblem.empty() ? slitlight::ProducerInformation(f.source, f.port) : slitlight::InputInfo();
  if (!f.info.known)
  {
    return true; // (UpdateInput reports a producer that fails)
  }
  std::copy(f.info.whole, f.info.whole + 6, f.whole);
  const double voxels = (f.whole[1] - f.whole[0] + 1.0) * (f.whole[3] - f.whole[2] + 1.0) *
    (f.whole[5] - f.whole[4] + 1.0);
  const double need =
    voxels * slitlight::BytesPerVoxel(f.info.scalarType, f.info.components, this->GradientEstimator == SOBEL);
  f.streaming = this->StreamingMode == STREAMING_ON || need > StreamingBudget(this->MemoryBudget);
  const std::string unable = f.streaming ? slitlight::SourceWithoutSubExtents(f.source, f.port) : "";
  if (!unable.empty() && this->StreamingMode == STREAMING_ON)
  {
    vtkErrorMacro("Streaming needs sources that read sub-extents; " << unable
                                                                   << " cannot (it would read the whole volume into a slab): render in core (StreamingMode Auto or Off).");
    return false;
  }
  if (!unable.empty())
  {
    vtkWarningMacro("The input would not fit the memory budget, but " << unable
                                                                      << " cannot read sub-extents to stream it: rendering in core.");
    f.streaming = false;
  }
  this->LastRenderStreamed = f.streaming;
  return true;
}

bool vtkSlitLightVolumeMapper::UpdateFirstSlab(FrameState& f)
{
  // The first slice stands for the input in the checks (type, components,
  // spacing, origin, direction); the geometry is the whole extent's.
  // A producer still holding every slice (an in-core render before) is not
  // re-run for a slab: its output is released, so that only slabs stay in
  // memory (not data set as input: that is the caller's).
  vtkImageData* held = vtkImageData::SafeDownCast(f.source->GetOutputDataObject(f.port));
  if (held && !f.source->IsA("vtkTrivialProducer") && f.whole[5] > f.whole[4] &&
    held->GetExtent()[4] <= f.whole[4] && held->GetExtent()[5] >= f.whole[5])
  {
    held->ReleaseData();
  }
  const std::string problem = slitlight::UpdateSlices(f.source, f.port, f.whole, 0, 0);
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return false;
  }
  return true;
}

vtkDataArray* vtkSlitLightVolumeMapper::SlabScalars()
{
  int cellFlag = 0;
  vtkImageData* slab = vtkImageData::SafeDownCast(this->GetInput());
  return slab ? this->GetScalars(slab, this->ScalarMode, this->ArrayAccessMode, this->ArrayId, this->ArrayName,
                  cellFlag)
              : nullptr;
}

bool vtkSlitLightVolumeMapper::CheckStreamable(FrameState& f)
{
  // What a slab of slices renders on its own: one component's point scalars.
  int extent[6];
  f.input->GetExtent(extent);
  std::string problem;
  if (f.cells)
  {
    problem = "cell scalars";
  }
  else if (f.dependent)
  {
    problem = "dependent components";
  }
  else if (f.scalars->GetNumberOfComponents() > 1 &&
    WeightedComponents(f.property, f.scalars->GetNumberOfComponents(), f.weighted) > 1)
  {
    problem = "several weighted components";
  }
  else if (extent[0] != f.whole[0] || extent[1] != f.whole[1] || extent[2] != f.whole[2] ||
    extent[3] != f.whole[3])
  {
    problem = "a producer that does not give the whole x and y extent for a slab";
  }
  if (problem.empty())
  {
    return true;
  }
  vtkErrorMacro("Streaming renders one component's point scalars, not " << problem
                                                                       << ": render in core (StreamingMode Off, or a larger MemoryBudget).");
  return false;
}

bool vtkSlitLightVolumeMapper::FiniteRange(FrameState& f, double range[2])
{
  if (!f.streaming)
  {
    f.scalars->GetFiniteRange(range, f.component);
    return true;
  }
  return this->StreamedRange(f, range);
}

int vtkSlitLightVolumeMapper::SlabSlices(FrameState& f) const
{
  // As many slices as the budget holds (at least a row's four). A streamed
  // reslice's slab takes three quarters of it, the box of the input it is
  // resampled from the rest (BrickVoxels).
  // (The input's slices before the planes are chosen: the range pass.)
  const bool sobel = this->GradientEstimator == SOBEL;
  const bool resliced = f.volume && f.volume == &this->Impl->resliced;
  const int* dims = resliced ? f.volume->dims : f.sampleDims;
  const double perSlice = static_cast<double>(dims[0]) * dims[1] *
    (resliced ? slitlight::SlabBytesPerVoxel(sobel)
              : slitlight::BytesPerVoxel(f.scalars->GetDataType(), f.scalars->GetNumberOfComponents(), sobel));
  const double slices = std::floor((resliced ? 0.75 : 1.0) * StreamingBudget(this->MemoryBudget) / perSlice);
  return static_cast<int>(std::min(std::max(slices, 4.0), dims[2] + 0.0));
}

double vtkSlitLightVolumeMapper::BrickVoxels(FrameState& f) const
{
  // A quarter of the budget for a box of the input and its normalized floats.
  const double perVoxel = f.scalars->GetDataTypeSize() * f.scalars->GetNumberOfComponents() + 4.0;
  return std::max(1.0, 0.25 * StreamingBudget(this->MemoryBudget) / perVoxel);
}

bool vtkSlitLightVolumeMapper::StreamedRange(FrameState& f, double range[2])
{
  // The scalars' finite range over every slab, kept while the producer stands.
  Internals& impl = *this->Impl;
  const std::array<double, 4> key = { static_cast<double>(reinterpret_cast<uintptr_t>(f.source)),
    static_cast<double>(slitlight::PipelineMTime(f.source)), static_cast<double>(f.component),
    static_cast<double>(f.sampleDims[2]) };
  if (key != impl.rangeKey)
  {
    double lo = VTK_DOUBLE_MAX, hi = -VTK_DOUBLE_MAX;
    for (const slitlight::Slab& s : slitlight::TileSlices(f.sampleDims[2], this->SlabSlices(f)))
    {
      const std::string problem = slitlight::UpdateSlices(f.source, f.port, f.whole, s.kLo, s.kHi);
      vtkDataArray* scalars = problem.empty() ? this->SlabScalars() : nullptr;
      if (!scalars)
      {
        vtkErrorMacro(<< (problem.empty() ? std::string("The input lost its scalars while streaming.") : problem));
        return false;
      }
      double r[2];
      scalars->GetFiniteRange(r, f.component);
      if (r[0] <= r[1])
      {
        lo = std::min(lo, r[0]);
        hi = std::max(hi, r[1]);
      }
    }
    impl.streamedRange[0] = lo;
    impl.streamedRange[1] = hi;
    impl.rangeKey = key;
    f.scalars = this->SlabScalars(); // (the first slab's array is gone)
  }
  range[0] = impl.streamedRange[0];
  range[1] = impl.streamedRange[1];
  return true;
}

bool vtkSlitLightVolumeMapper::LoadSlab(FrameState& f, int kLo, int kHi)
{
  // Slices [kLo, kHi], normalized: read from the producer, or (an oblique
  // view) resampled from boxes of the input; then their Sobel gradients and
  // empty-space maps.
  if (!(f.volume == &this->Impl->resliced ? this->ResliceSlab(f, kLo, kHi) : this->ReadSlab(f, kLo, kHi)))
  {
    return false;
  }
  this->PrepareSlab(f, kLo, kHi);
  return true;
}

bool vtkSlitLightVolumeMapper::ReadSlab(FrameState& f, int kLo, int kHi)
{
  Internals& impl = *this->Impl;
  const std::string problem = slitlight::UpdateSlices(f.source, f.port, f.whole, kLo, kHi);
  vtkImageData* slab = vtkImageData::SafeDownCast(this->GetInput());
  vtkDataArray* scalars = problem.empty() ? this->SlabScalars() : nullptr;
  int ext[6] = { 0, -1, 0, -1, 0, -1 };
  if (slab)
  {
    slab->GetExtent(ext);
  }
  const vtkIdType slice = static_cast<vtkIdType>(f.sampleDims[0]) * f.sampleDims[1];
  if (!scalars || ext[0] != f.whole[0] || ext[1] != f.whole[1] || ext[2] != f.whole[2] ||
    ext[3] != f.whole[3] || ext[4] > f.whole[4] + kLo || ext[5] < f.whole[4] + kHi ||
    scalars->GetNumberOfTuples() != slice * (ext[5] - ext[4] + 1))
  {
    vtkErrorMacro(<< (problem.empty() ? "The input's producer did not give the slices asked for while "
                                        "streaming: render in core (StreamingMode Off)."
                                      : problem));
    return false;
  }
  const vtkIdType first = (f.whole[4] + kLo - ext[4]) * slice, n = (kHi - kLo + 1) * slice;
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(Normalize<VTK_TT>(
      scalars, f.component, f.window, this->NumberOfThreads, impl.slab.density, first, n));
  }
  impl.slabLo = kLo;
  impl.slabHi = kHi;
  return true;
}

bool vtkSlitLightVolumeMapper::ResliceSlab(FrameState& f, int kLo, int kHi)
{
  // Slices [kLo, kHi] of the resliced grid: those the last slab held are
  // kept, the others resampled brick by brick from boxes of the input.
  Internals& impl = *this->Impl;
  const slitlight::Prepared& grid = impl.resliced;
  const size_t slice = static_cast<size_t>(grid.dims[0]) * grid.dims[1];
  std::vector<float>& d = impl.slab.density;
  int first = kLo;
  if (impl.slabLo <= kLo && kLo <= impl.slabHi)
  {
    const int keep = std::min(impl.slabHi, kHi) - kLo + 1;
    std::memmove(d.data(), d.data() + (kLo - impl.slabLo) * slice, keep * slice * sizeof(float));
    first = kLo + keep;
  }
  d.resize((kHi - kLo + 1) * slice);
  std::fill(d.begin() + (first - kLo) * slice, d.end(), 0.0f);
  const bool nearest = f.property->GetInterpolationType() == VTK_NEAREST_INTERPOLATION;
  impl.slabLo = kLo;
  impl.slabHi = -1; // (until every brick is in)
  for (const slitlight::Brick& b :
    first <= kHi ? slitlight::PlanBricks(grid, impl.source.dims, first, kHi, this->BrickVoxels(f))
                 : std::vector<slitlight::Brick>())
  {
    if (!this->ReadBox(f, b.inLo, b.inHi))
    {
      return false;
    }
    slitlight::InputBox in;
    in.data = impl.brick.data();
    for (int r = 0; r < 3; ++r)
    {
      in.lo[r] = b.inLo[r];
      in.dims[r] = b.inHi[r] - b.inLo[r] + 1;
    }
    slitlight::ResampleBox(in, impl.source.dims, grid, b.outLo, b.outHi, kLo, nearest, this->NumberOfThreads, d.data());
  }
  impl.slabHi = kHi;
  return true;
}

bool vtkSlitLightVolumeMapper::ReadBox(FrameState& f, const int lo[3], const int hi[3])
{
  // Input voxels [lo, hi] (from the whole extent's start), normalized into impl.brick.
  int extent[6];
  for (int r = 0; r < 3; ++r)
  {
    extent[2 * r] = f.whole[2 * r] + lo[r];
    extent[2 * r + 1] = f.whole[2 * r] + hi[r];
  }
  const std::string problem = slitlight::UpdateExtent(f.source, f.port, extent);
  vtkImageData* box = vtkImageData::SafeDownCast(this->GetInput());
  vtkDataArray* scalars = problem.empty() ? this->SlabScalars() : nullptr;
  int ext[6] = { 0, -1, 0, -1, 0, -1 };
  if (box)
  {
    box->GetExtent(ext);
  }
  bool covers = scalars != nullptr;
  for (int r = 0; r < 3; ++r)
  {
    covers = covers && ext[2 * r] <= extent[2 * r] && ext[2 * r + 1] >= extent[2 * r + 1];
  }
  if (!covers ||
    scalars->GetNumberOfTuples() != (ext[1] - ext[0] + 1.0) * (ext[3] - ext[2] + 1.0) * (ext[5] - ext[4] + 1.0))
  {
    vtkErrorMacro(<< (problem.empty() ? "The input's producer did not give the voxels asked for while "
                                        "streaming: render in core (StreamingMode Off)."
                                      : problem));
    return false;
  }
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(NormalizeBox<VTK_TT>(
      scalars, f.component, f.window, ext, extent, this->NumberOfThreads, this->Impl->brick));
  }
  return true;
}

void vtkSlitLightVolumeMapper::PrepareSlab(FrameState& f, int kLo, int kHi)
{
  // The kernel's pointers put slice k at k * slice from the slab's start
  // (the kernel indexes the whole volume's slices).
  Internals& impl = *this->Impl;
  const int* dims = f.volume->dims;
  const vtkIdType slice = static_cast<vtkIdType>(dims[0]) * dims[1], n = (kHi - kLo + 1) * slice;
  const float* base = impl.slab.density.data() - kLo * slice;
  f.kv.density = base;
  f.kv.gradient = nullptr;
  if (f.needGradients && this->GradientEstimator == SOBEL)
  {
    impl.slab.gradient.resize(3 * n + 1);
    float* grad = impl.slab.gradient.data() - 3 * kLo * slice;
    // (a slab's end slices lack a neighbour: no row reads their gradients)
    const int kb = kLo + (kLo > 0 ? 1 : 0), ke = kHi + (kHi < dims[2] - 1 ? 0 : 1);
    slitlight::ParallelFor(this->NumberOfThreads, kb, ke, 1, [&](vtkIdType b, vtkIdType e) {
      slitlight::SobelGradient(base, dims, grad, static_cast<int>(b), static_cast<int>(e));
    });
    f.kv.gradient = grad;
  }
  if (this->EmptySpaceSkipping)
  {
    const int bx = f.kv.blocks[0], by = f.kv.blocks[1];
    const vtkIdType perSlice = static_cast<vtkIdType>(bx) * by;
    impl.slabEmpty.resize(perSlice * (kHi - kLo + 1));
    impl.slabRun.resize(impl.slabEmpty.size());
    unsigned char* empty = impl.slabEmpty.data() - kLo * perSlice;
    unsigned char* run = impl.slabRun.data() - kLo * perSlice;
    slitlight::ParallelFor(this->NumberOfThreads, kLo, kHi + 1, 4, [&](vtkIdType b, vtkIdType e) {
      slitlight::EmptyRadius(impl.tables, base, dims, static_cast<int>(b), static_cast<int>(e), empty);
      slitlight::RunAhead(empty, bx, by, f.kv.runAxis, f.kv.runSign, static_cast<int>(b), static_cast<int>(e), run);
    });
    f.kv.emptyRadius = empty;
    f.kv.runAhead = run;
    f.kv.slabRadius = f.kv.nearRadius = nullptr; // (tilted planes' only)
  }
}

void vtkSlitLightVolumeMapper::RenderStreamed(FrameState& f, float* rgba, int& done)
{
  // Rows in slabs of the slices they read, in increasing z, one slab alive;
  // progress after each slab, an abort seen between them.
  Internals& impl = *this->Impl;
  const int cw = f.grid.width, ch = f.grid.height;
  std::fill(rgba, rgba + 4 * static_cast<size_t>(cw) * ch, 0.0f);
  std::vector<std::array<int, 2>> reads(ch, std::array<int, 2>{ { 1, 0 } });
  for (int j = 0; j < ch; ++j)
  {
    f.kernel.RowSlices(j, reads[j][0], reads[j][1]);
  }
  const std::vector<slitlight::Slab> slabs = slitlight::PlanSlabs(reads, this->SlabSlices(f));
  impl.slabLo = 0;
  impl.slabHi = -1;
  this->LastSlabCount = static_cast<int>(slabs.size());
  RowListFunctor rows;
  rows.renderer = &f.kernel;
  rows.rgba = rgba;
  vtkRenderWindow* renWin = f.ren->GetRenderWindow();
  size_t rendered = 0;
  for (size_t s = 0; s < slabs.size() && !this->LastRenderAborted; ++s)
  {
    const slitlight::Slab& slab = slabs[s];
    if (slab.kLo <= slab.kHi && !this->LoadSlab(f, slab.kLo, slab.kHi))
    {
      f.failed = true;
      break;
    }
    rows.rows = &slab.rows;
    slitlight::ParallelFor(this->NumberOfThreads, 0, static_cast<vtkIdType>(slab.rows.size()), 1, rows);
    rendered += slab.rows.size();
    double progress = static_cast<double>(rendered) / std::max(ch, 1);
    this->UpdateProgress(progress);
    this->LastRenderAborted = renWin && s + 1 < slabs.size() && renWin->CheckAbortStatus();
  }
  done = ch; // (rows not reached stay cleared)
  impl.slab = slitlight::Prepared(); // only the producer's last slab stays
  std::vector<float>().swap(impl.brick);
  impl.slabLo = 0;
  impl.slabHi = -1;
  std::vector<unsigned char>().swap(impl.slabEmpty);
  std::vector<unsigned char>().swap(impl.slabRun);
  f.kv.density = nullptr;
  f.kv.gradient = nullptr;
  f.kv.emptyRadius = f.kv.runAhead = nullptr;
}
