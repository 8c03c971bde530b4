// A slit-light rendering of a head in an interactive window.
//
//   SlitLightHead [volume.mhd]     (no file: the embedded phantom)
//
// Drag to rotate; the arrow keys move the slit light left/right and
// closer/farther, so the shadows move. 'q' quits.
#include "vtkSlitLightHeadPhantom.h"
#include "vtkSlitLightVolumeMapper.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkImageData.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkLight.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <string>

namespace
{
struct LightKeys
{
  vtkLight* light;
  vtkRenderWindow* window;
  double step;
};

void OnKey(vtkObject* caller, unsigned long, void* clientData, void*)
{
  auto* keys = static_cast<LightKeys*>(clientData);
  auto* iren = static_cast<vtkRenderWindowInteractor*>(caller);
  const std::string key = iren->GetKeySym() ? iren->GetKeySym() : "";
  double p[3];
  keys->light->GetPosition(p);
  if (key == "Left")
    p[0] -= keys->step;
  else if (key == "Right")
    p[0] += keys->step;
  else if (key == "Up")
    p[1] += keys->step;
  else if (key == "Down")
    p[1] -= keys->step;
  else
    return;
  keys->light->SetPosition(p);
  keys->window->Render();
}
}

int main(int argc, char* argv[])
{
  vtkSmartPointer<vtkImageData> image;
  double window[2] = { 700.0, 1300.0 };
  if (argc > 1)
  {
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(argv[1]);
    reader->Update();
    image = reader->GetOutput();
    window[0] = 600.0;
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
  property->SetScalarOpacityUnitDistance(spacing[0]);
  property->ShadeOn();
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
  ren->AddVolume(volume);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(512, 512);
  win->AddRenderer(ren);
  vtkNew<vtkRenderWindowInteractor> iren;
  iren->SetRenderWindow(win);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  iren->SetInteractorStyle(style);

  double c[3];
  image->GetCenter(c);
  double b[6];
  image->GetBounds(b);
  const double size = std::max(b[1] - b[0], std::max(b[3] - b[2], b[5] - b[4]));
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0], c[1] - 4 * size, c[2]);
  cam->SetViewUp(0.0, 0.0, argc > 1 ? -1.0 : 1.0);
  cam->SetParallelScale(0.55 * size);
  ren->ResetCameraClippingRange();

  vtkNew<vtkLight> light; // the slit: a positional light, parallel to the view-up
  light->SetLightTypeToSceneLight();
  light->PositionalOn();
  light->SetConeAngle(180.0);
  light->SetPosition(c[0] - 0.6 * size, c[1] - 1.5 * size, c[2]);
  light->SetFocalPoint(c);
  ren->AddLight(light);

  LightKeys keys{ light, win, 0.1 * size };
  vtkNew<vtkCallbackCommand> onKey;
  onKey->SetCallback(OnKey);
  onKey->SetClientData(&keys);
  iren->AddObserver(vtkCommand::KeyPressEvent, onKey);

  win->Render();
  iren->Start();
  return 0;
}
