#ifndef SlitLightStreaming_h
#define SlitLightStreaming_h
/**
 * Streaming (docs/streaming.md): the slabs of slices a native view's rows
 * read, planned to fit a memory budget, and the pipeline requests that
 * bring one slab at a time from the input's producer (UPDATE_EXTENT, as
 * vtkImageDataStreamer asks its input), so that readers of sub-extents read
 * only those slices.
 */
#include "vtkType.h" // vtkMTimeType

#include <array>
#include <string>
#include <vector>

class vtkAlgorithm;

namespace slitlight
{
/// What the producer's pipeline information says of its output before it
/// runs: the whole extent and the point scalars' type and components.
struct InputInfo
{
  int whole[6] = { 0, -1, 0, -1, 0, -1 };
  int scalarType = -1; // VTK type, -1: not said
  int components = 1;
  bool known = false; // a whole extent was given
};

/// Reads InputInfo from the producer's information (updated first).
InputInfo ProducerInformation(vtkAlgorithm* source, int port);

/// Bytes this process may still allocate: the system's MemAvailable +
/// SwapFree and what RLIMIT_AS leaves of the address space, the smaller
/// (reading.available_memory in Python).
double AvailableMemory();

/// Bytes a slice costs while it is in memory, in core or streamed: the
/// input's scalars, the float densities, the empty-space maps (about a
/// byte a voxel for the four) and Sobel's stored gradients.
double BytesPerVoxel(int scalarType, int components, bool sobel);

/// Bytes a slice of a slab costs beside the input's scalars: the float
/// densities, the empty-space maps and Sobel's stored gradients.
double SlabBytesPerVoxel(bool sobel);

/// A batch of image rows and the slices [kLo, kHi] they read.
struct Slab
{
  int kLo = 0, kHi = -1;
  std::vector<int> rows;
};

/// Groups rows (reads[j]: the slices row j reads, lo > hi for none) into
/// slabs of at most maxSlices slices, in increasing z; rows that read
/// nothing join the first slab. maxSlices is raised to the widest row's.
std::vector<Slab> PlanSlabs(const std::vector<std::array<int, 2>>& reads, int maxSlices);

/// The slabs [kLo, kHi] of at most maxSlices slices that tile [0, nz).
std::vector<Slab> TileSlices(int nz, int maxSlices);

/// Updates the producer for slices [kLo, kHi] (sample indices from the
/// whole extent's start) of its whole extent; its failure, or "".
std::string UpdateSlices(vtkAlgorithm* source, int port, const int whole[6], int kLo, int kHi);

/// Updates the producer for the given extent; its failure, or "".
std::string UpdateExtent(vtkAlgorithm* source, int port, const int extent[6]);

/// The class of the first source upstream of the producer's port that
/// cannot produce a sub-extent (no CAN_PRODUCE_SUB_EXTENT: VTK 9.1's
/// vtkMetaImageReader reads its whole file into a slab's buffer, past its
/// end), or "" when all can; filters pass the request on to their inputs.
std::string SourceWithoutSubExtents(vtkAlgorithm* source, int port);

/// The newest modified time of the algorithms up to the producer (a
/// reader's file name changed behind a filter).
vtkMTimeType PipelineMTime(vtkAlgorithm* source);

/// Sets the producer's update extent back to its whole extent (after
/// streaming, so that an in-core render reads everything again).
void RequestWholeExtent(vtkAlgorithm* source, int port);
}

#endif
