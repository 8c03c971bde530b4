#include "vtkSlitLightRepresentation.h"

#include "vtkExtentTranslator.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerRequestKey.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkSlitLightVolumeMapper.h"

vtkStandardNewMacro(vtkSlitLightRepresentation);

vtkSlitLightRepresentation::vtkSlitLightRepresentation()
{
  // The base class made a vtkMultiBlockVolumeMapper; its SafeDownCasts to
  // the smart and multi-block mappers then skip the settings ours lacks.
  this->VolumeMapper.TakeReference(vtkSlitLightVolumeMapper::New());
}

vtkSlitLightRepresentation::~vtkSlitLightRepresentation() = default;

vtkSlitLightVolumeMapper* vtkSlitLightRepresentation::SlitLightMapper()
{
  return static_cast<vtkSlitLightVolumeMapper*>(this->VolumeMapper.GetPointer());
}

vtkVolumeMapper* vtkSlitLightRepresentation::GetVolumeMapper()
{
  return this->VolumeMapper;
}

void vtkSlitLightRepresentation::SetShadows(int on)
{
  this->SlitLightMapper()->SetShadows(on != 0);
  this->Modified();
}

void vtkSlitLightRepresentation::SetSlitLightIndex(int index)
{
  this->SlitLightMapper()->SetSlitLightIndex(index);
  this->Modified();
}

void vtkSlitLightRepresentation::SetPreset(int preset)
{
  if (preset < vtkSlitLightVolumeMapper::PRESET_FAST ||
    preset > vtkSlitLightVolumeMapper::PRESET_REFERENCE)
  {
    vtkErrorMacro("Preset " << preset << " is not one of 0 (Fast) to 3 (Reference): kept the current settings.");
    return;
  }
  this->SlitLightMapper()->SetPreset(preset);
  this->Modified();
}

void vtkSlitLightRepresentation::SetNumberOfThreads(int threads)
{
  this->SlitLightMapper()->SetNumberOfThreads(threads);
  this->Modified();
}

void vtkSlitLightRepresentation::SetDensityWindow(double lo, double hi)
{
  this->SlitLightMapper()->SetDensityWindow(lo, hi);
  this->Modified();
}

void vtkSlitLightRepresentation::AddScatteringPoint(double scalar, double value)
{
  this->ScatteringPoints.push_back(scalar);
  this->ScatteringPoints.push_back(value);
  this->ScatteringChanged = true;
  this->Modified();
}

void vtkSlitLightRepresentation::RemoveAllScatteringPoints()
{
  this->ScatteringChanged = this->ScatteringChanged || !this->ScatteringPoints.empty();
  this->ScatteringPoints.clear();
  this->Modified();
}

void vtkSlitLightRepresentation::UpdateMapperParameters()
{
  // Built once the property's repeated commands are all in, not per point.
  if (this->ScatteringChanged)
  {
    vtkSmartPointer<vtkPiecewiseFunction> f;
    if (!this->ScatteringPoints.empty())
    {
      f = vtkSmartPointer<vtkPiecewiseFunction>::New();
      for (size_t i = 0; i + 1 < this->ScatteringPoints.size(); i += 2)
      {
        f->AddPoint(this->ScatteringPoints[i], this->ScatteringPoints[i + 1]);
      }
    }
    this->SlitLightMapper()->SetScatteringFunction(f);
    this->ScatteringChanged = false;
  }
  this->Superclass::UpdateMapperParameters();
}

int vtkSlitLightRepresentation::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (!this->Superclass::RequestUpdateExtent(request, inputVector, outputVector))
  {
    return 0;
  }
  // The input's output information: its executive splits the requested
  // piece into an extent with this mode (vtkStreamingDemandDrivenPipeline).
  for (int i = 0; i < inputVector[0]->GetNumberOfInformationObjects(); ++i)
  {
    inputVector[0]->GetInformationObject(i)->Set(vtkExtentTranslator::UPDATE_SPLIT_MODE(), this->SplitMode);
  }
  return 1;
}

void vtkSlitLightRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SplitMode: " << this->SplitMode << "\n";
  os << indent << "ScatteringPoints: " << this->ScatteringPoints.size() / 2 << "\n";
}
