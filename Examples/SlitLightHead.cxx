// A slit-light rendering of a head beside opaque polygons, in an interactive window.
//
//   SlitLightHead [volume.mhd] [--frames N]     (no file: the embedded phantom)
//
// The head stands on a plate with a sphere beside it (ordinary VTK actors);
// the camera is parallel (the mapper intermixes opaque geometry in either
// projection). Drag to rotate; the arrow keys move the positional slit
// light left/right and farther/nearer in the camera's frame, so the shadows
// on the head move. 'q' quits. --frames N renders N frames, moving the light
// one step to the right each frame, and exits by itself (for tests).
#include "vtkSlitLightHeadPhantom.h"
#include "vtkSlitLightVolumeMapper.h"

#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCubeSource.h"
#include "vtkImageData.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkLight.h"
#include "vtkMath.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace
{
const char* const Usage = "usage: SlitLightHead [volume.mhd] [--frames N]\n";

const char* const KeyHelp = "SlitLightHead: a slit-light head beside opaque polygons (parallel camera).\n"
                            "  Left / Right   move the light left / right\n"
                            "  Up / Down      move the light farther / nearer\n"
                            "  mouse drag     rotate (shift: pan, wheel or right drag: zoom)\n"
                            "  q              quit\n";

struct App
{
  vtkLight* light = nullptr;
  vtkCamera* camera = nullptr;
  vtkRenderWindow* window = nullptr;
  vtkRenderWindowInteractor* interactor = nullptr;
  vtkSlitLightVolumeMapper* mapper = nullptr;
  double step = 1.0;
  int framesLeft = 0;
  int frame = 0;
};

/// Moves the light by `right` along the camera's right and `farther` along
/// its direction of projection: the slit stays parallel to the view-up.
void MoveLight(App& app, double right, double farther)
{
  double dop[3], up[3], r[3], p[3];
  app.camera->GetDirectionOfProjection(dop);
  app.camera->GetViewUp(up);
  vtkMath::Cross(dop, up, r);
  vtkMath::Normalize(r);
  app.light->GetPosition(p);
  for (int a = 0; a < 3; ++a)
  {
    p[a] += right * r[a] + farther * dop[a];
  }
  app.light->SetPosition(p);
}

void Rendered(const App& app, const char* what)
{
  const double* p = app.light->GetPosition();
  std::printf("%s: light at (%.1f, %.1f, %.1f), volume %.3f s\n", what, p[0], p[1], p[2],
    app.mapper->GetLastRenderTime());
  std::fflush(stdout);
}

void OnKey(vtkObject*, unsigned long, void* clientData, void*)
{
  auto& app = *static_cast<App*>(clientData);
  const std::string key = app.interactor->GetKeySym() ? app.interactor->GetKeySym() : "";
  if (key == "Left")
    MoveLight(app, -app.step, 0.0);
  else if (key == "Right")
    MoveLight(app, app.step, 0.0);
  else if (key == "Up")
    MoveLight(app, 0.0, app.step);
  else if (key == "Down")
    MoveLight(app, 0.0, -app.step);
  else
    return;
  app.window->Render();
  Rendered(app, key.c_str());
}

void OnTimer(vtkObject*, unsigned long, void* clientData, void*)
{
  auto& app = *static_cast<App*>(clientData);
  if (app.framesLeft <= 0)
  {
    return;
  }
  MoveLight(app, app.step, 0.0);
  app.window->Render();
  const std::string what = "frame " + std::to_string(++app.frame);
  Rendered(app, what.c_str());
  if (--app.framesLeft == 0)
  {
    app.interactor->TerminateApp();
  }
}

/// An opaque actor of a polygonal source.
template <typename Source>
vtkSmartPointer<vtkActor> MakeActor(Source* source, double r, double g, double b)
{
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetAmbient(0.25);
  actor->GetProperty()->SetDiffuse(0.8);
  actor->GetProperty()->SetSpecular(0.2);
  return actor;
}
}

int main(int argc, char* argv[])
{
  const char* path = nullptr;
  int frames = 0;
  for (int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    if (arg == "-h" || arg == "--help")
    {
      std::printf("%s%s", Usage, KeyHelp);
      return 0;
    }
    if (arg == "--frames")
    {
      char* end = nullptr;
      const long n = a + 1 < argc ? std::strtol(argv[a + 1], &end, 10) : 0;
      if (a + 1 >= argc || *end != '\0' || n < 1 || n > 1000000)
      {
        std::fprintf(stderr, "SlitLightHead: error: --frames wants a positive whole number\n%s", Usage);
        return 2;
      }
      frames = static_cast<int>(n);
      ++a;
    }
    else if (!arg.empty() && arg[0] == '-')
    {
      std::fprintf(stderr, "SlitLightHead: error: unknown option %s\n%s", arg.c_str(), Usage);
      return 2;
    }
    else if (!path)
    {
      path = argv[a];
    }
    else
    {
      std::fprintf(stderr, "SlitLightHead: error: one volume at most\n%s", Usage);
      return 2;
    }
  }

  vtkSmartPointer<vtkImageData> image;
  double window[2] = { 700.0, 1300.0 }; // the phantom's soft tissue
  if (path)
  {
    vtkNew<vtkMetaImageReader> reader;
    if (!reader->CanReadFile(path))
    {
      std::fprintf(stderr, "SlitLightHead: error: cannot read %s as a MetaImage\n", path);
      return 1;
    }
    reader->SetFileName(path);
    reader->Update();
    image = reader->GetOutput();
    if (image->GetNumberOfPoints() < 1 || !image->GetPointData()->GetScalars())
    {
      std::fprintf(stderr, "SlitLightHead: error: no voxels read from %s\n", path);
      return 1;
    }
    window[0] = 600.0; // CThead's soft tissue (the paper's Figure 4)
    window[1] = 1400.0;
  }
  else
  {
    vtkNew<vtkSlitLightHeadPhantom> phantom;
    phantom->Update();
    image = phantom->GetOutput();
  }
  double spacing[3];
  image->GetSpacing(spacing);

  vtkNew<vtkPiecewiseFunction> absorption; // the paper's f_a(d) = d
  absorption->AddPoint(window[0], 0.0);
  absorption->AddPoint(window[1], 1.0);
  vtkNew<vtkColorTransferFunction> colour;
  colour->AddRGBPoint(window[0], 1.0, 0.85, 0.75);
  colour->AddRGBPoint(window[1], 1.0, 1.0, 1.0);
  vtkNew<vtkVolumeProperty> property;
  property->SetScalarOpacity(absorption);
  property->SetColor(colour);
  property->SetInterpolationTypeToLinear();
  property->SetScalarOpacityUnitDistance(spacing[0]);
  property->ShadeOn();
  property->SetAmbient(0.0);
  property->SetDiffuse(0.8);
  property->SetSpecular(0.3);
  property->SetSpecularPower(20.0);

  vtkNew<vtkSlitLightVolumeMapper> mapper;
  mapper->SetInputData(image);
  mapper->SetDensityWindow(window);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(0.1, 0.1, 0.15);
  ren->AddVolume(volume);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(720, 540);
  win->SetWindowName("SlitLightHead");
  win->AddRenderer(ren);
  vtkNew<vtkRenderWindowInteractor> iren;
  iren->SetRenderWindow(win);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  iren->SetInteractorStyle(style);

  // The camera looks along +y; CThead's z = 0 is the top of the skull.
  double c[3], b[6];
  image->GetCenter(c);
  image->GetBounds(b);
  const double ext[3] = { b[1] - b[0], b[3] - b[2], b[5] - b[4] };
  const double size = std::max(ext[0], std::max(ext[1], ext[2]));
  double up[3] = { 0.0, 0.0, path ? -1.0 : 1.0 };
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn(); // intermixed geometry needs a parallel camera
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0], c[1] - 4 * size, c[2]);
  cam->SetViewUp(up);
  cam->SetParallelScale(0.7 * size);

  // Opaque polygons: a plate under the head and a sphere on it, on the
  // viewer's right of the head and in front of it, so that it hides part of
  // the volume.
  double right[3], dop[3];
  cam->GetDirectionOfProjection(dop);
  vtkMath::Cross(dop, up, right);
  vtkMath::Normalize(right);
  double halfHeight = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    halfHeight += 0.5 * std::abs(up[a]) * ext[a];
  }
  const double thick = 0.06 * size;
  vtkNew<vtkCubeSource> plate; // 1.6 x 1.2 volume sizes across the view-up, thick along it
  plate->SetXLength(std::abs(up[0]) < 0.5 ? 1.6 * size : thick);
  plate->SetYLength(std::abs(up[1]) < 0.5 ? 1.2 * size : thick);
  plate->SetZLength(std::abs(up[2]) < 0.5 ? 1.2 * size : thick);
  const double radius = 0.13 * size;
  vtkNew<vtkSphereSource> ball;
  ball->SetRadius(radius);
  ball->SetThetaResolution(48);
  ball->SetPhiResolution(24);
  double plateCentre[3], ballCentre[3];
  for (int a = 0; a < 3; ++a)
  {
    plateCentre[a] = c[a] - up[a] * (halfHeight + 0.5 * thick);
    ballCentre[a] = c[a] + 0.55 * size * right[a] - 0.3 * size * dop[a] - (halfHeight - radius) * up[a];
  }
  plate->SetCenter(plateCentre);
  ball->SetCenter(ballCentre);
  ren->AddActor(MakeActor(plate.Get(), 0.45, 0.5, 0.6));
  ren->AddActor(MakeActor(ball.Get(), 0.8, 0.25, 0.2));
  ren->ResetCameraClippingRange();

  vtkNew<vtkLight> light; // the slit: a positional light, parallel to the view-up
  light->SetLightTypeToSceneLight();
  light->PositionalOn();
  light->SetConeAngle(180.0);
  light->SetPosition(c);
  light->SetFocalPoint(c);
  ren->AddLight(light);

  App app;
  app.light = light;
  app.camera = cam;
  app.window = win;
  app.interactor = iren;
  app.mapper = mapper;
  app.step = 0.1 * size;
  app.framesLeft = frames;
  MoveLight(app, -0.6 * size, -1.5 * size); // in front, on the viewer's left
  vtkNew<vtkCallbackCommand> onKey;
  onKey->SetCallback(OnKey);
  onKey->SetClientData(&app);
  iren->AddObserver(vtkCommand::KeyPressEvent, onKey);

  std::printf("%s", KeyHelp);
  iren->Initialize();
  win->Render();
  Rendered(app, "first frame");
  vtkNew<vtkCallbackCommand> onTimer;
  if (frames > 0)
  {
    onTimer->SetCallback(OnTimer);
    onTimer->SetClientData(&app);
    iren->AddObserver(vtkCommand::TimerEvent, onTimer);
    iren->CreateRepeatingTimer(10);
  }
  iren->Start();
  return 0;
}
