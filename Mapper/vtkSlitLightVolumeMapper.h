/**
 * @class   vtkSlitLightVolumeMapper
 * @brief   CPU volume mapper with the slit-light model of Li, Xie and Attikiouzel (ICIP 1994)
 *
 * The volume is lit by a slit light parallel to the slice axis (the camera's
 * view-up), so every slice plane is one image row and is rendered on its own:
 * light is absorbed on its way in (real shadows), scattered isotropically and
 * reflected (Phong, gradient normals), and composited front to back to the
 * viewer. Traversal is object order with the paper's two arrays, adaptive
 * termination and look-up tables; rows run in parallel with vtkSMPTools and
 * the image is the same bit for bit for any number of threads.
 *
 * Transfer functions are vtkVolumeProperty's, in scalar units as usual in
 * VTK. The density window (default: the input's scalar range) is the paper's
 * preprocessing: scalars are mapped linearly onto [0, 1] over it and clamped,
 * and the look-up tables span it.
 *
 * - Absorption f_a: the scalar opacity, corrected for the step length with
 *   ScalarOpacityUnitDistance. It shadows the light and attenuates view rays.
 * - Scattering f_s: none by default, as in VTK: a shaded sample returns the
 *   light by reflection only, an unshaded one its opacity x colour (lit by
 *   the slit light's transmittance alone, so that with Shadows off the image
 *   is VTK's). An explicit ScatteringFunction (scalar units -> [0, 1], grey:
 *   the paper's f_s) adds isotropic scattering of the slit light; it is
 *   scaled by SampleDistance / ScalarOpacityUnitDistance so that refining the
 *   step converges.
 * - Reflection, with the property's Shade on, as vtkFixedPointVolumeRayCastMapper
 *   shades: opacity x (colour x (Ambient x the lights' ambient colours +
 *   Diffuse x light diffuse colour x max(N.L, 0)) + Specular x light specular
 *   colour x (N.H)^SpecularPower) (Blinn's half vector, where N.L > 0), summed
 *   over every switched-on light, each times its intensity. With Shadows on
 *   the slit light's diffuse and specular terms (and f_s) are attenuated by
 *   its transmittance; ambient and the other lights' terms are unshadowed.
 *   The paper's model is an explicit f_s with Ambient 0.
 * - Lights: every switched-on vtkLight, or a directional headlight when there
 *   is none; one of them is the slit light (SlitLightIndex). A positional slit
 *   light is a slit through its position; a directional one casts its shadows
 *   along its direction projected onto the slice planes but shades with its
 *   own direction. The other lights are directional, as in VTK's CPU mappers.
 *
 * RenderToImage() renders without any OpenGL context; Render() draws the
 * same image into the render window. Both raise StartEvent, ProgressEvent
 * (call data: the fraction done, a double) and EndEvent, and stop early when
 * the render window's CheckAbortStatus() says so.
 *
 * Blend modes: composite (the paper's model), maximum, minimum and average
 * intensity (the density along the ray mapped through the transfer
 * functions, unlit; the average takes only the samples whose interpolated
 * scalar lies in vtkVolumeMapper's AverageIPScalarRange, and a ray with none
 * stays empty, as VTK's GPU mapper) and additive (the sum of opacity x colour, unlit);
 * the others are refused with an error. Every mode is exact for parallel
 * and perspective cameras.
 *
 * Cropping: the CroppingRegionPlanes are x, y, z = const in the input's
 * physical coordinates (origin, spacing and direction matrix, before the
 * vtkVolume's matrix); clipping planes are in world coordinates.
 *
 * @sa vtkFixedPointVolumeRayCastMapper vtkImageReslice
 */
#ifndef vtkSlitLightVolumeMapper_h
#define vtkSlitLightVolumeMapper_h

#include "vtkSlitLightModule.h" // For export macro
#include "vtkVolumeMapper.h"

#include <memory> // For std::unique_ptr
#include <vector> // For std::vector

class vtkDataArray;
class vtkLight;
class vtkImageData;
class vtkVolumeProperty;
class vtkPiecewiseFunction;
class vtkRayCastImageDisplayHelper;
namespace slitlight
{
struct Prepared;
struct Region;
}

class VTKSLITLIGHT_EXPORT vtkSlitLightVolumeMapper : public vtkVolumeMapper
{
public:
  static vtkSlitLightVolumeMapper* New();
  vtkTypeMacro(vtkSlitLightVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Render into the renderer's window, as VTK's CPU mappers do.
   */
  void Render(vtkRenderer* ren, vtkVolume* vol) override;

  /**
   * Render without a window: returns an image of the renderer's size in
   * pixels with one float RGBA point array ("RGBA") of linear intensity
   * composited over black, row 0 at the bottom. The image is owned by the
   * mapper and valid until the next call. Returns nullptr on bad input.
   */
  vtkImageData* RenderToImage(vtkRenderer* ren, vtkVolume* vol);

  ///@{
  /**
   * Absorption of the incident light, i.e. real shadows (default on). Off,
   * every sample receives the full light.
   */
  vtkSetMacro(Shadows, vtkTypeBool);
  vtkGetMacro(Shadows, vtkTypeBool);
  vtkBooleanMacro(Shadows, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Which of the renderer's switched-on lights is the slit light, the one
   * that casts shadows: its index among them, or -1 (the default): the
   * first positional light, else the first scene light, else the first
   * camera light, else the first (a headlight's shadows are hidden behind
   * what casts them). Every other switched-on light shades the volume too,
   * unshadowed, as VTK's mappers do.
   */
  vtkSetClampMacro(SlitLightIndex, int, -1, VTK_INT_MAX);
  vtkGetMacro(SlitLightIndex, int);
  ///@}

  ///@{
  /**
   * Distance between samples along the view rays, in data units (the
   * input's coordinates: the vtkVolume's scale along the view direction
   * multiplies it, as it does the property's ScalarOpacityUnitDistance, as
   * in VTK's mappers). 0 (the
   * default) means the smallest voxel spacing over SamplesPerVoxel.
   */
  vtkSetClampMacro(SampleDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SampleDistance, double);
  ///@}

  ///@{
  /**
   * Adaptive termination: a view ray stops once its transmittance falls
   * below this, and a plane stops when all its columns have (default 0.002).
   * 0 turns termination off.
   */
  vtkSetClampMacro(TerminationThreshold, double, 0.0, 1.0);
  vtkGetMacro(TerminationThreshold, double);
  ///@}

  ///@{
  /**
   * Number of entries in the transfer-function look-up tables (default 4096).
   */
  vtkSetClampMacro(LookupTableSize, int, 2, 65536);
  vtkGetMacro(LookupTableSize, int);
  ///@}

  ///@{
  /**
   * Samples per voxel along the view rays when SampleDistance is 0: the
   * step is the smallest voxel spacing divided by this (default 1).
   */
  vtkSetClampMacro(SamplesPerVoxel, double, 0.01, 1024.0);
  vtkGetMacro(SamplesPerVoxel, double);
  ///@}

  /// Where the slice planes lie (see SetPlaneSampling).
  enum PlaneSamplingMode
  {
    PIXEL_PLANES = 0,
    SLICE_PLANES = 1
  };

  ///@{
  /**
   * PIXEL_PLANES: one slice plane per image row (every
   * ImageSampleDistance-th row), interpolated between the volume's slices.
   * SLICE_PLANES (the default): the paper's one plane per slice and one image column per
   * voxel (never closer than ImageSampleDistance pixels), resampled onto the
   * pixels afterwards; much less work where a voxel covers several pixels,
   * at the cost of bilinear image interpolation. Perspective views always
   * use pixel planes.
   */
  vtkSetClampMacro(PlaneSampling, int, PIXEL_PLANES, SLICE_PLANES);
  vtkGetMacro(PlaneSampling, int);
  void SetPlaneSamplingToPixels() { this->SetPlaneSampling(PIXEL_PLANES); }
  void SetPlaneSamplingToSlices() { this->SetPlaneSampling(SLICE_PLANES); }
  ///@}

  /// How the surface normal is estimated.
  enum GradientEstimatorType
  {
    CENTRAL_DIFFERENCES = 0,
    SOBEL = 1
  };

  ///@{
  /**
   * The gradient estimator for shading: CENTRAL_DIFFERENCES (the default)
   * or SOBEL (3x3x3, smoother on noisy data).
   */
  vtkSetClampMacro(GradientEstimator, int, CENTRAL_DIFFERENCES, SOBEL);
  vtkGetMacro(GradientEstimator, int);
  void SetGradientEstimatorToCentralDifferences() { this->SetGradientEstimator(CENTRAL_DIFFERENCES); }
  void SetGradientEstimatorToSobel() { this->SetGradientEstimator(SOBEL); }
  ///@}

  ///@{
  /**
   * Spacing of the light rays (ABSORP_PATH1's resolution) in image columns
   * (or depth samples) on the farthest line they reach (default 1).
   */
  vtkSetClampMacro(LightRaySpacing, double, 0.0625, 16.0);
  vtkGetMacro(LightRaySpacing, double);
  ///@}

  ///@{
  /**
   * Accumulate the view rays (ABSORP_PATH2: transmittance and colour) in
   * double (default on). Off: float, which loses tiny opacities (1e-7 per
   * sample over 10,000 samples comes out 19% high); double cost about 2%
   * more instructions a frame (callgrind, CThead, Balanced).
   */
  vtkSetClampMacro(DoubleAccumulation, vtkTypeBool, 0, 1);
  vtkGetMacro(DoubleAccumulation, vtkTypeBool);
  vtkBooleanMacro(DoubleAccumulation, vtkTypeBool);
  ///@}

  ///@{
  /**
   * The reference's arithmetic: double accumulation whatever
   * DoubleAccumulation says, and the specular power evaluated exactly
   * (default off: a 16384-entry table).
   */
  vtkSetClampMacro(DoublePrecision, vtkTypeBool, 0, 1);
  vtkGetMacro(DoublePrecision, vtkTypeBool);
  vtkBooleanMacro(DoublePrecision, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Skip blocks of 8x8 cells of a slice whose densities are all empty under
   * the transfer functions (default on). Exact: such blocks neither absorb
   * nor return light. Off only to measure what it saves.
   */
  vtkSetClampMacro(EmptySpaceSkipping, vtkTypeBool, 0, 1);
  vtkGetMacro(EmptySpaceSkipping, vtkTypeBool);
  vtkBooleanMacro(EmptySpaceSkipping, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Oblique views (the slice planes are not the volume's): resample the
   * volume into the camera's frame with vtkImageReslice first (on: the
   * paper's remedy, reused while the orientation stands), or sample the
   * tilted planes in place with trilinear interpolation (off, the default:
   * no resampling per new orientation). Off applies to composite rendering
   * with shadows off or a directional light within 45 degrees of the view
   * (one front-to-back pass); other lights and blend modes are resliced.
   */
  vtkSetClampMacro(ResliceObliqueViews, vtkTypeBool, 0, 1);
  vtkGetMacro(ResliceObliqueViews, vtkTypeBool);
  vtkBooleanMacro(ResliceObliqueViews, vtkTypeBool);
  ///@}

  /// Speed-and-accuracy presets (docs/accuracy.md gives their time and error).
  enum PresetType
  {
    PRESET_FAST = 0,
    PRESET_BALANCED = 1,
    PRESET_ACCURATE = 2,
    PRESET_REFERENCE = 3
  };

  /**
   * Sets SampleDistance (0), SamplesPerVoxel, PlaneSampling,
   * ImageSampleDistance (and its minimum), TerminationThreshold,
   * LookupTableSize, LightRaySpacing, GradientEstimator (central
   * differences), DoublePrecision and ResliceObliqueViews (off: in place
   * is faster and, without a second interpolation, closer to the data) to a
   * preset.
   * REFERENCE is the converged reference the presets are measured against
   * (it also turns AutoAdjustSampleDistances off, so that interaction never
   * coarsens it). Interpolation stays the volume property's.
   * A new mapper's settings are BALANCED's (the measured good trade).
   */
  void SetPreset(int preset);
  void SetPresetToFast() { this->SetPreset(PRESET_FAST); }
  void SetPresetToBalanced() { this->SetPreset(PRESET_BALANCED); }
  void SetPresetToAccurate() { this->SetPreset(PRESET_ACCURATE); }
  void SetPresetToReference() { this->SetPreset(PRESET_REFERENCE); }

  ///@{
  /**
   * The density window: scalars in [lo, hi] map linearly to densities in
   * [0, 1], others are clamped. hi <= lo (the default 0, 0) means the
   * input's scalar range.
   */
  vtkSetVector2Macro(DensityWindow, double);
  vtkGetVector2Macro(DensityWindow, double);
  ///@}

  ///@{
  /**
   * An explicit scattering function f_s (scalar units -> [0, 1], grey),
   * overriding the default opacity x colour. nullptr restores the default.
   */
  virtual void SetScatteringFunction(vtkPiecewiseFunction* f);
  vtkGetObjectMacro(ScatteringFunction, vtkPiecewiseFunction);
  ///@}

  ///@{
  /**
   * Level of detail, as vtkFixedPointVolumeRayCastMapper. With
   * AutoAdjustSampleDistances on (the default), a render whose vtkVolume has
   * an allocated render time below 1 s (an interactive render) samples the
   * view rays at InteractiveSampleDistance (0, the default: twice the still
   * distance) and computes one pixel per image sample distance along each
   * axis, upsampled to the full image; that distance adapts to the
   * allocated time between MinimumImageSampleDistance and
   * MaximumImageSampleDistance, and still renders use the minimum (full
   * quality). With it off, every render uses SampleDistance and
   * ImageSampleDistance.
   */
  vtkSetClampMacro(InteractiveSampleDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(InteractiveSampleDistance, double);
  vtkSetClampMacro(ImageSampleDistance, double, 1.0, 32.0);
  vtkGetMacro(ImageSampleDistance, double);
  vtkSetClampMacro(MinimumImageSampleDistance, double, 1.0, 32.0);
  vtkGetMacro(MinimumImageSampleDistance, double);
  vtkSetClampMacro(MaximumImageSampleDistance, double, 1.0, 32.0);
  vtkGetMacro(MaximumImageSampleDistance, double);
  vtkSetClampMacro(AutoAdjustSampleDistances, vtkTypeBool, 0, 1);
  vtkGetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkBooleanMacro(AutoAdjustSampleDistances, vtkTypeBool);
  ///@}

  ///@{
  /**
   * As vtkFixedPointVolumeRayCastMapper (default off): each render sets
   * SampleDistance to vtkVolumeMapper::SpacingAdjustedSampleDistance of the
   * input's spacing and extent (half the mean spacing, less below 100^3
   * voxels) and InteractiveSampleDistance to twice that, and samples at
   * SampleDistance (still) or InteractiveSampleDistance (interactive, with
   * AutoAdjustSampleDistances on). GetLastSampleDistance says which.
   */
  vtkSetClampMacro(LockSampleDistanceToInputSpacing, vtkTypeBool, 0, 1);
  vtkGetMacro(LockSampleDistanceToInputSpacing, vtkTypeBool);
  vtkBooleanMacro(LockSampleDistanceToInputSpacing, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Window / level applied to the final colour, as
   * vtkFixedPointVolumeRayCastMapper (defaults 1 and 0.5: unchanged): each
   * premultiplied colour channel c of a pixel of opacity a becomes
   * clamp(c / window + (0.5 - level / window) * a, 0, 1); the opacity stays.
   * A negative window inverts. Applied to RenderToImage()'s image and to
   * what Render() draws.
   */
  vtkSetMacro(FinalColorWindow, float);
  vtkGetMacro(FinalColorWindow, float);
  vtkSetMacro(FinalColorLevel, float);
  vtkGetMacro(FinalColorLevel, float);
  ///@}

  ///@{
  /**
   * The sample distance and image sample distance the last render used.
   */
  vtkGetMacro(LastSampleDistance, double);
  vtkGetMacro(LastImageSampleDistance, double);
  ///@}

  ///@{
  /**
   * Intermix opaque geometry (default on), as vtkFixedPointVolumeRayCastMapper
   * does: in Render(), view rays stop at the surfaces already in the depth
   * buffer, so geometry in front hides the volume and the volume hides
   * geometry behind it. Light rays are not blocked by polygons (no shadows
   * of geometry on the volume), in parallel and perspective and in every
   * blend mode. RenderToImage() has no depth buffer and renders the volume
   * alone.
   */
  vtkSetClampMacro(IntermixIntersectingGeometry, vtkTypeBool, 0, 1);
  vtkGetMacro(IntermixIntersectingGeometry, vtkTypeBool);
  vtkBooleanMacro(IntermixIntersectingGeometry, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Threads for the slice planes; 0 (the default) uses vtkSMPTools' default.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// When the volume is streamed slab by slab (docs/streaming.md).
  enum StreamingModeType
  {
    STREAMING_AUTO = 0,
    STREAMING_ON = 1,
    STREAMING_OFF = 2
  };

  ///@{
  /**
   * Volumes larger than memory. AUTO (the default) streams when the in-core
   * preparation (the input, its float densities and empty-space maps, Sobel's
   * gradients) would exceed MemoryBudget; ON always streams, OFF never.
   * Streaming asks the input's producer for slabs of slices (UPDATE_EXTENT:
   * vtkImageReader2 and vtkXMLImageDataReader read only those), renders the
   * rows they make and keeps one slab at a time; only sources that say they
   * can produce sub-extents are streamed (VTK 9.1's vtkMetaImageReader does
   * not: AUTO renders it in core with a warning, ON refuses). It renders
   * parallel views of one component's point scalars: about the slice axis
   * the image is the in-core image bit for bit; off it, the resliced grid is
   * built slab by slab from boxes of the input, and the image is the in-core
   * image with ResliceObliqueViews on, bit for bit. Perspective views are
   * refused with an error. Without a DensityWindow a first pass over the
   * slabs finds the scalars' range.
   */
  vtkSetClampMacro(StreamingMode, int, STREAMING_AUTO, STREAMING_OFF);
  vtkGetMacro(StreamingMode, int);
  void SetStreamingModeToAuto() { this->SetStreamingMode(STREAMING_AUTO); }
  void SetStreamingModeToOn() { this->SetStreamingMode(STREAMING_ON); }
  void SetStreamingModeToOff() { this->SetStreamingMode(STREAMING_OFF); }
  ///@}

  ///@{
  /**
   * The memory budget in bytes for AUTO streaming and for a slab's size; 0
   * (the default) means a quarter of what the process may still allocate (the
   * system's available memory, and what its address-space limit leaves).
   */
  vtkSetClampMacro(MemoryBudget, vtkTypeInt64, 0, VTK_TYPE_INT64_MAX);
  vtkGetMacro(MemoryBudget, vtkTypeInt64);
  ///@}

  ///@{
  /**
   * Whether the last render streamed, and in how many slabs (the scalar
   * range pass not counted).
   */
  vtkGetMacro(LastRenderStreamed, bool);
  vtkGetMacro(LastSlabCount, int);
  ///@}

  /**
   * True when the last image was rendered straight from the input slices;
   * false when the volume was first resliced into the camera's frame.
   */
  vtkGetMacro(LastRenderWasDirect, bool);

  /**
   * Seconds the last RenderToImage() took.
   */
  vtkGetMacro(LastRenderTime, double);

  /**
   * True when the render window's CheckAbortStatus() stopped the last
   * render; rows not reached are black and Render() draws nothing.
   */
  vtkGetMacro(LastRenderAborted, bool);

  void ReleaseGraphicsResources(vtkWindow*) override;

protected:
  vtkSlitLightVolumeMapper();
  ~vtkSlitLightVolumeMapper() override;

  vtkTypeBool Shadows = 1;
  int SlitLightIndex = -1;
  double SampleDistance = 0.0;
  double TerminationThreshold = 0.002;
  int LookupTableSize = 4096;
  double SamplesPerVoxel = 1.0;
  int PlaneSampling = SLICE_PLANES;
  int GradientEstimator = CENTRAL_DIFFERENCES;
  double LightRaySpacing = 1.0;
  vtkTypeBool DoubleAccumulation = 1;
  vtkTypeBool DoublePrecision = 0;
  vtkTypeBool EmptySpaceSkipping = 1;
  vtkTypeBool ResliceObliqueViews = 0;
  double DensityWindow[2] = { 0.0, 0.0 };
  vtkPiecewiseFunction* ScatteringFunction = nullptr;
  int NumberOfThreads = 0;
  vtkTypeBool IntermixIntersectingGeometry = 1;
  double InteractiveSampleDistance = 0.0;
  double ImageSampleDistance = 1.0;
  double MinimumImageSampleDistance = 1.0;
  double MaximumImageSampleDistance = 10.0;
  vtkTypeBool AutoAdjustSampleDistances = 1;
  vtkTypeBool LockSampleDistanceToInputSpacing = 0;
  float FinalColorWindow = 1.0f;
  float FinalColorLevel = 0.5f;
  double LastSampleDistance = 0.0;
  double LastImageSampleDistance = 1.0;
  bool LastInteractive = false;
  bool LastRenderIntermixed = false; // view rays stopped at the depth buffer
  bool LastRenderWasDirect = true;
  double LastRenderTime = 0.0;
  bool LastRenderAborted = false;
  int StreamingMode = STREAMING_AUTO;
  vtkTypeInt64 MemoryBudget = 0;
  bool LastRenderStreamed = false;
  int LastSlabCount = 0;
  bool WarnedDirectionalOffPlane = false;
  bool WarnedLights = false;
  bool WarnedLightPosition = false;
  bool WarnedGradientOpacity = false;

  /// The image, with view rays stopped at depth (a depth buffer of the
  /// renderer's size, or nullptr): the stages below in turn.
  vtkImageData* RenderImage(vtkRenderer* ren, vtkVolume* vol, const float* depth);

  /// What one render works out, stage by stage.
  struct FrameState;
  ///@{
  /// The stages of a render, as vtkFixedPointVolumeRayCastMapper::Render's;
  /// each returns false on an error it has reported.
  /// Input, blend mode, density window and cache, camera and level of detail:
  bool PerImageInitialization(FrameState& f);
  /// Lights, the slice planes (direct, tilted or resliced) and their budget:
  bool PerVolumeInitialization(FrameState& f);
  /// The kernel's light, gradients, tables, region, empty space and depth:
  bool PerSubVolumeInitialization(FrameState& f);
  /// The image rows, with progress events and aborts, then FinishImage:
  void RenderSubVolume(FrameState& f);
  ///@}
  ///@{
  /// The steps of those stages.
  bool CheckInput(FrameState& f);
  /// Updates the input's pipeline; false (with an error) when it failed
  /// (or when `earlier`, the failure of its information update, is not "").
  bool UpdateInput(const std::string& earlier);
  /// The volume's matrix, the camera, the property, the mapper's numbers
  /// and clipping planes: one error for the first that cannot be rendered.
  bool CheckScene(FrameState& f);
  bool SelectBlend(FrameState& f);
  bool SelectWindow(FrameState& f);
  bool UpdateDensities(FrameState& f);
  /// Dependent components: each voxel's colour (Prepared::colour), cached.
  bool UpdateColours(FrameState& f);
  void RGBColours(FrameState& f);
  void FunctionColours(FrameState& f);
  bool SetUpCamera(FrameState& f);
  void SetUpLevelOfDetail(FrameState& f);
  void SelectLight(FrameState& f);
  bool ChoosePlanes(FrameState& f);
  bool UpdateReslice(FrameState& f);
  bool StreamedResliceGrid(FrameState& f);
  bool CheckSamplesPerRay(FrameState& f);
  void SetUpKernelLight(FrameState& f);
  void SetUpFillLights(FrameState& f);
  void SetUpGradientOpacity(FrameState& f);
  int ChooseSlitLight(const std::vector<vtkLight*>& switchedOn) const;
  void UpdateTables(FrameState& f);
  bool SetUpVolume(FrameState& f);
  void SetUpDepth(FrameState& f);
  void FinishImage(FrameState& f);
  /// FinalColorWindow / FinalColorLevel on the finished image.
  void ApplyFinalColorWindowLevel(FrameState& f);
  /// AverageIPScalarRange in densities (the window's linear map), sorted.
  void SetUpAverageRange(FrameState& f);
  /// Several weighted independent components (SlitLightComponents.h): each
  /// one's normalized densities, and the voxels' combined opacity as the
  /// volume the slit light crosses (cached); per frame their reslices,
  /// gradients and tables, and the kernel's Components.
  bool UpdateComponents(FrameState& f);
  void UpdateLightDensity(FrameState& f, const double windows[][2]);
  bool SetUpComponents(FrameState& f);
  void UpdateComponentTables(FrameState& f);
  ///@}
  ///@{
  /// Streaming (docs/streaming.md, SlitLightStreaming.h): whether to
  /// stream, the first slab in place of the whole input, the scalars'
  /// range over the slabs, the native-view check, and the rows slab by slab.
  bool ChooseStreaming(FrameState& f);
  bool UpdateFirstSlab(FrameState& f);
  bool StreamedRange(FrameState& f, double range[2]);
  bool FiniteRange(FrameState& f, double range[2]);
  bool CheckStreamable(FrameState& f);
  vtkDataArray* SlabScalars();
  int SlabSlices(FrameState& f) const;
  double BrickVoxels(FrameState& f) const;
  bool LoadSlab(FrameState& f, int kLo, int kHi);
  bool ReadSlab(FrameState& f, int kLo, int kHi);
  bool ResliceSlab(FrameState& f, int kLo, int kHi);
  bool ReadBox(FrameState& f, const int lo[3], const int hi[3]);
  void PrepareSlab(FrameState& f, int kLo, int kHi);
  void RenderStreamed(FrameState& f, float* rgba, int& done);
  ///@}
  /// RenderImage, with running out of memory reported as an error.
  vtkImageData* RenderImageOrError(vtkRenderer* ren, vtkVolume* vol, const float* depth);

  /// The scalars to render (with errors for what cannot be), the component
  /// (dependent: the opacity's, the last), the number of dependent
  /// components (0: none), the number of samples per axis and whether they
  /// are cell data.
  vtkDataArray* SelectScalars(vtkImageData* input, vtkVolumeProperty* property, int& component,
    int& dependent, int sampleDims[3], bool& cells);

  /// Cropping and clipping planes for the rendered volume; sampleToPhysical
  /// maps the input's sample index to its physical coordinates, toSource
  /// the rendered index to the input's (row-major 4x4s).
  bool SetUpRegion(
    const double sampleToPhysical[16], const double toSource[16], slitlight::Region& region);

  /// The empty-space skipping distances for volume under the current
  /// tables (rebuilt only when either has changed).
  void UpdateEmptySpace(slitlight::Prepared& volume);
  /// RunAhead for rays along axis (0: x, 1: y) in direction sign, kept while skipKey and they stand.
  void UpdateRunAhead(slitlight::Prepared& volume, int axis, int sign);

  vtkImageData* Image = nullptr;
  vtkRayCastImageDisplayHelper* DisplayHelper = nullptr;

  struct Internals;
  std::unique_ptr<Internals> Impl;

private:
  vtkSlitLightVolumeMapper(const vtkSlitLightVolumeMapper&) = delete;
  void operator=(const vtkSlitLightVolumeMapper&) = delete;
};

#endif
