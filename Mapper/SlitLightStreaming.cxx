#include "SlitLightStreaming.h"

#include "SlitLightChecks.h"

#include "vtkAlgorithm.h"
#include "vtkAlgorithmOutput.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkExecutive.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <sys/resource.h>

namespace slitlight
{
InputInfo ProducerInformation(vtkAlgorithm* source, int port)
{
  InputInfo info;
  vtkInformation* out = source->GetOutputInformation(port);
  using SDDP = vtkStreamingDemandDrivenPipeline;
  if (!out || !out->Has(SDDP::WHOLE_EXTENT()))
  {
    return info;
  }
  out->Get(SDDP::WHOLE_EXTENT(), info.whole);
  info.known = info.whole[0] <= info.whole[1] && info.whole[2] <= info.whole[3] && info.whole[4] <= info.whole[5];
  vtkInformation* field = vtkDataObject::GetActiveFieldInformation(
    out, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
  if (field && field->Has(vtkDataObject::FIELD_ARRAY_TYPE()))
  {
    info.scalarType = field->Get(vtkDataObject::FIELD_ARRAY_TYPE());
    if (field->Has(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS()))
    {
      info.components = std::max(1, field->Get(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS()));
    }
  }
  return info;
}

namespace
{
/// A field of /proc/<file> in kB, as bytes (-1: absent).
double ProcField(const char* file, const char* name)
{
  std::ifstream in(file);
  std::string line;
  const std::string key = std::string(name) + ":";
  while (std::getline(in, line))
  {
    if (line.compare(0, key.size(), key) == 0)
    {
      std::istringstream s(line.substr(key.size()));
      double kb = -1.0;
      s >> kb;
      return kb >= 0.0 ? kb * 1024.0 : -1.0;
    }
  }
  return -1.0;
}
}

double AvailableMemory()
{
  double have = std::numeric_limits<double>::infinity();
  const double available = ProcField("/proc/meminfo", "MemAvailable");
  if (available >= 0.0)
  {
    have = available + std::max(0.0, ProcField("/proc/meminfo", "SwapFree"));
  }
  struct rlimit limit;
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
  {
    const double used = std::max(0.0, ProcField("/proc/self/status", "VmSize"));
    have = std::min(have, std::max(0.0, static_cast<double>(limit.rlim_cur) - used));
  }
  return have;
}

double BytesPerVoxel(int scalarType, int components, bool sobel)
{
  // (a type the information does not give: taken as float)
  const int size = scalarType >= 0 ? vtkDataArray::GetDataTypeSize(scalarType) : 4;
  return static_cast<double>(std::max(size, 1)) * components + SlabBytesPerVoxel(sobel);
}

double SlabBytesPerVoxel(bool sobel)
{
  return 4.0 + 1.0 + (sobel ? 12.0 : 0.0);
}

std::vector<Slab> PlanSlabs(const std::vector<std::array<int, 2>>& reads, int maxSlices)
{
  std::vector<int> order, none;
  for (int j = 0; j < static_cast<int>(reads.size()); ++j)
  {
    (reads[j][0] <= reads[j][1] ? order : none).push_back(j);
    if (reads[j][0] <= reads[j][1])
    {
      maxSlices = std::max(maxSlices, reads[j][1] - reads[j][0] + 1);
    }
  }
  // In increasing z (rows are monotonic in z at native views: a reversal)
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return reads[a][0] < reads[b][0]; });
  std::vector<Slab> slabs;
  for (int j : order)
  {
    const int lo = reads[j][0], hi = reads[j][1];
    if (slabs.empty() || std::max(slabs.back().kHi, hi) - std::min(slabs.back().kLo, lo) + 1 > maxSlices)
    {
      slabs.emplace_back();
      slabs.back().kLo = lo;
      slabs.back().kHi = hi;
    }
    Slab& s = slabs.back();
    s.kLo = std::min(s.kLo, lo);
    s.kHi = std::max(s.kHi, hi);
    s.rows.push_back(j);
  }
  if (slabs.empty() && !none.empty())
  {
    slabs.emplace_back(); // (no slices: kLo > kHi)
  }
  if (!none.empty())
  {
    slabs.front().rows.insert(slabs.front().rows.end(), none.begin(), none.end());
  }
  return slabs;
}

std::vector<Slab> TileSlices(int nz, int maxSlices)
{
  std::vector<Slab> slabs;
  maxSlices = std::max(maxSlices, 1);
  for (int k = 0; k < nz; k += maxSlices)
  {
    Slab s;
    s.kLo = k;
    s.kHi = std::min(nz - 1, k + maxSlices - 1);
    slabs.push_back(s);
  }
  return slabs;
}

std::string UpdateSlices(vtkAlgorithm* source, int port, const int whole[6], int kLo, int kHi)
{
  const int extent[6] = { whole[0], whole[1], whole[2], whole[3], whole[4] + kLo, whole[4] + kHi };
  return UpdateExtent(source, port, extent);
}

std::string UpdateExtent(vtkAlgorithm* source, int port, const int extent[6])
{
  source->GetOutputInformation(port)->Set(
    vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), const_cast<int*>(extent), 6);
  return UpdateSource(source, port);
}

namespace
{
constexpr int kMaxPipelineDepth = 256; // (a guard: pipelines are acyclic)

std::string SourceWithoutSubExtents(vtkAlgorithm* source, int port, int depth)
{
  vtkInformation* out = source && port < source->GetNumberOfOutputPorts() ? source->GetOutputInformation(port) : nullptr;
  if (!out || depth > kMaxPipelineDepth)
  {
    return source ? source->GetClassName() : "no producer";
  }
  if (out->Has(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT()))
  {
    return out->Get(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT()) ? "" : source->GetClassName();
  }
  bool inputs = false;
  for (int p = 0; p < source->GetNumberOfInputPorts(); ++p)
  {
    for (int c = 0; c < source->GetNumberOfInputConnections(p); ++c)
    {
      vtkAlgorithmOutput* in = source->GetInputConnection(p, c);
      inputs = true;
      const std::string problem =
        in ? SourceWithoutSubExtents(in->GetProducer(), in->GetIndex(), depth + 1) : source->GetClassName();
      if (!problem.empty())
      {
        return problem;
      }
    }
  }
  // A source that does not say it can, but for data already in memory
  // (SetInputData): its whole output covers any request.
  return inputs || source->IsA("vtkTrivialProducer") ? "" : source->GetClassName();
}

vtkMTimeType PipelineMTime(vtkAlgorithm* source, int depth)
{
  vtkMTimeType t = source ? source->GetMTime() : 0;
  for (int p = 0; source && depth <= kMaxPipelineDepth && p < source->GetNumberOfInputPorts(); ++p)
  {
    for (int c = 0; c < source->GetNumberOfInputConnections(p); ++c)
    {
      vtkAlgorithmOutput* in = source->GetInputConnection(p, c);
      t = std::max(t, in ? PipelineMTime(in->GetProducer(), depth + 1) : 0);
    }
  }
  return t;
}
}

std::string SourceWithoutSubExtents(vtkAlgorithm* source, int port)
{
  return SourceWithoutSubExtents(source, port, 0);
}

vtkMTimeType PipelineMTime(vtkAlgorithm* source)
{
  return PipelineMTime(source, 0);
}

void RequestWholeExtent(vtkAlgorithm* source, int port)
{
  vtkInformation* out = source ? source->GetOutputInformation(port) : nullptr;
  using SDDP = vtkStreamingDemandDrivenPipeline;
  if (out && out->Has(SDDP::WHOLE_EXTENT()))
  {
    out->Set(SDDP::UPDATE_EXTENT(), out->Get(SDDP::WHOLE_EXTENT()), 6);
  }
}
}
