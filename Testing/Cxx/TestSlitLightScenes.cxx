// Baseline tests of whole scenes: the paper's Figure 4 settings on CThead
// 128x128x113 (soft tissue and bone, front and side) and the embedded phantom.
//
// Each scene is checked twice: the headless float image against a stored
// float reference (strict RMSE and maximum bounds), and the window image
// against a VTK baseline with vtkRegressionTestImage.
//
// Usage: TestSlitLightScenes SCENE -D DATA_DIR -R REFERENCE_DIR -V BASELINE.png -T TMP [--regenerate]
#include "vtkSlitLightHeadPhantom.h"
#include "vtkSlitLightVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkLight.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <sys/stat.h>

namespace
{
const int kSkip = 125; // ctest SKIP_RETURN_CODE

struct Scene
{
  std::string file; // in the data folder; empty: the phantom
  double window[2];
  double azimuth;
};

bool SceneByName(const std::string& name, Scene& s)
{
  // CThead windows (CT units) for soft tissue and bone, as in Figure 4.
  if (name == "cthead_soft_front")
  {
    s = { "cthead_128x128x113.mhd", { 600.0, 1400.0 }, 0.0 };
  }
  else if (name == "cthead_soft_side")
  {
    s = { "cthead_128x128x113.mhd", { 600.0, 1400.0 }, 90.0 };
  }
  else if (name == "cthead_bone_front")
  {
    s = { "cthead_128x128x113.mhd", { 1400.0, 2600.0 }, 0.0 };
  }
  else if (name == "cthead_bone_side")
  {
    s = { "cthead_128x128x113.mhd", { 1400.0, 2600.0 }, 90.0 };
  }
  else if (name == "phantom")
  {
    s = { "", { 700.0, 1300.0 }, 30.0 };
  }
  else
  {
    return false;
  }
  return true;
}

const char* Arg(int argc, char* argv[], const char* flag)
{
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (!std::strcmp(argv[i], flag))
    {
      return argv[i + 1];
    }
  }
  return nullptr;
}

bool Exists(const std::string& path)
{
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}
}

int TestSlitLightScenes(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: TestSlitLightScenes SCENE -D DATA -R REFERENCES -V BASELINE -T TMP\n");
    return 1;
  }
  const std::string name = argv[1];
  Scene scene;
  if (!SceneByName(name, scene))
  {
    std::fprintf(stderr, "unknown scene %s\n", name.c_str());
    return 1;
  }
  const char* dataDir = Arg(argc, argv, "-D");
  const char* refDir = Arg(argc, argv, "-R");
  bool regenerate = false;
  for (int i = 1; i < argc; ++i)
  {
    regenerate = regenerate || !std::strcmp(argv[i], "--regenerate");
  }

  // The volume.
  vtkSmartPointer<vtkImageData> image;
  if (scene.file.empty())
  {
    vtkNew<vtkSlitLightHeadPhantom> phantom;
    phantom->Update();
    image = phantom->GetOutput();
  }
  else
  {
    const std::string path = std::string(dataDir ? dataDir : "") + "/" + scene.file;
    if (!dataDir || !Exists(path))
    {
      std::printf("skipped: %s not found (the shared data folder is absent)\n", path.c_str());
      return kSkip;
    }
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    image = reader->GetOutput();
  }
  double spacing[3];
  image->GetSpacing(spacing);

  // The paper's transfer functions: f_a(d) = d over the window, f_s(d) = a
  // constant inside it; Phong with Ambient 0.
  vtkNew<vtkPiecewiseFunction> absorption;
  absorption->AddPoint(scene.window[0], 0.0);
  absorption->AddPoint(scene.window[1], 1.0);
  vtkNew<vtkColorTransferFunction> colour;
  colour->AddRGBPoint(scene.window[0], 1.0, 1.0, 1.0);
  colour->AddRGBPoint(scene.window[1], 1.0, 1.0, 1.0);
  vtkNew<vtkPiecewiseFunction> scattering;
  const double fs = 0.06;
  scattering->AddPoint(scene.window[0], 0.0);
  // f_s rises over the window's lowest tenth: a jump would draw every
  // sample step of a surface as a ring (as scenes.py does).
  scattering->AddPoint(scene.window[0] + 0.1 * (scene.window[1] - scene.window[0]), fs);
  scattering->AddPoint(scene.window[1], fs);
  vtkNew<vtkVolumeProperty> property;
  property->SetScalarOpacity(absorption);
  property->SetColor(colour);
  property->SetScalarOpacityUnitDistance(spacing[0]); // f_a is per voxel, as in the paper
  property->SetInterpolationTypeToLinear();
  property->ShadeOn();
  property->SetAmbient(0.0);
  property->SetDiffuse(0.7);
  property->SetSpecular(0.3);
  property->SetSpecularPower(20.0);

  vtkNew<vtkSlitLightVolumeMapper> mapper;
  mapper->SetInputData(image);
  mapper->SetDensityWindow(scene.window);
  mapper->SetScatteringFunction(scattering);
  mapper->SetSampleDistance(0.5 * spacing[0]);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(0.0, 0.0, 0.0);
  ren->AddVolume(volume);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(256, 256);
  win->SetMultiSamples(0);
  win->AddRenderer(ren);

  double b[6];
  image->GetBounds(b);
  const double c[3] = { (b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2 };
  const double extent = std::max(b[1] - b[0], std::max(b[3] - b[2], b[5] - b[4]));
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0], c[1] - 4 * extent, c[2]);
  // CThead's z = 0 is the top of the skull: view-up -z shows it upright.
  cam->SetViewUp(0.0, 0.0, scene.file.empty() ? 1.0 : -1.0);
  cam->SetParallelScale(0.55 * extent);
  cam->Azimuth(scene.azimuth);
  cam->SetClippingRange(extent, 8 * extent);

  // A slit light above-left of the viewer, so that shadows show.
  vtkNew<vtkLight> light;
  light->SetLightTypeToSceneLight();
  light->PositionalOn();
  light->SetConeAngle(180.0);
  double pos[3];
  cam->GetPosition(pos);
  double right[3] = { 0, 0, 0 };
  const double* dop = cam->GetDirectionOfProjection();
  const double* up = cam->GetViewUp();
  vtkMath::Cross(dop, up, right);
  for (int a = 0; a < 3; ++a)
  {
    pos[a] = c[a] - 1.2 * extent * dop[a] - 0.6 * extent * right[a];
  }
  light->SetPosition(pos);
  light->SetFocalPoint(c);
  light->SetIntensity(1.0);
  ren->AddLight(light);

  // 1. The headless float image against the stored reference.
  vtkImageData* out = mapper->RenderToImage(ren, volume);
  if (!out)
  {
    std::fprintf(stderr, "RenderToImage failed\n");
    return 1;
  }
  vtkFloatArray* rgba = vtkFloatArray::SafeDownCast(out->GetPointData()->GetScalars());
  const vtkIdType n = rgba->GetNumberOfValues();
  double sum = 0.0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (!std::isfinite(rgba->GetValue(i)))
    {
      std::fprintf(stderr, "non-finite pixel value\n");
      return 1;
    }
    sum += rgba->GetValue(i);
  }
  if (!(sum / n > 0.02))
  {
    std::fprintf(stderr, "image is (nearly) black: mean %g\n", sum / n);
    return 1;
  }
  const std::string refFile = std::string(refDir ? refDir : ".") + "/" + name + ".vti";
  if (regenerate)
  {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetFileName(refFile.c_str());
    writer->SetInputData(out);
    writer->SetCompressorTypeToZLib();
    writer->Write();
    std::printf("wrote %s\n", refFile.c_str());
  }
  else
  {
    if (!Exists(refFile))
    {
      std::fprintf(stderr, "missing reference %s\n", refFile.c_str());
      return 1;
    }
    vtkNew<vtkXMLImageDataReader> reader;
    reader->SetFileName(refFile.c_str());
    reader->Update();
    vtkDataArray* ref = reader->GetOutput()->GetPointData()->GetScalars();
    if (!ref || ref->GetNumberOfValues() != n)
    {
      std::fprintf(stderr, "reference %s has another size\n", refFile.c_str());
      return 1;
    }
    double se = 0.0, maxErr = 0.0;
    for (vtkIdType i = 0; i < n; ++i)
    {
      const double e = std::abs(rgba->GetValue(i) - ref->GetComponent(i / 4, i % 4));
      se += e * e;
      maxErr = std::max(maxErr, e);
    }
    const double rmse = std::sqrt(se / n);
    std::printf("%s: float reference RMSE %.3g, max %.3g\n", name.c_str(), rmse, maxErr);
    // Bounds: the same build reproduces the image to float rounding; a
    // change of the model moves it by far more.
    if (rmse > 1e-5 || maxErr > 1e-3)
    {
      std::fprintf(stderr, "%s differs from its float reference (RMSE %g > 1e-5 or max %g > 1e-3)\n",
        name.c_str(), rmse, maxErr);
      return 1;
    }
  }

  // 2. The window image against the VTK baseline.
  win->Render();
  if (regenerate)
  {
    const char* baseline = Arg(argc, argv, "-V");
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(win);
    grab->ReadFrontBufferOff();
    vtkNew<vtkPNGWriter> png;
    png->SetFileName(baseline);
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    std::printf("wrote %s\n", baseline);
    return 0;
  }
  const int result = vtkRegressionTestImageThreshold(win, 0.05);
  return result == vtkTesting::PASSED ? 0 : 1;
}

int main(int argc, char* argv[])
{
  return TestSlitLightScenes(argc, argv);
}
