"""Renders a raw uint16 volume through vtkImageReader2 in its own process and
saves the float image (.npy); prints what it measured as JSON. Used by
test_streaming_memory.py and bench/streaming.py.

  stream_render.py RAW NX NY NZ OUT.npy [--mode off|auto|on] [--budget BYTES]
                   [--cap-fraction F] [--size W H] [--azimuth DEG] [--elevation DEG]
                   [--frames N]

--cap-fraction F sets RLIMIT_AS, once the scene is built, to the address
space then in use plus F x the file's size: --cap-fraction 0.25 allows the
process a quarter of the volume."""
import argparse
import json
import os
import resource
import sys
import time


def proc_field(path, name):
    with open(path) as f:
        for line in f:
            if line.startswith(name):
                return int(line.split()[1]) * (1024 if line.rstrip().endswith("kB") else 1)
    return 0


def write_volume(path, dims, chunk=16):
    """A raw uint16 volume of dims (x, y, z), x fastest, written chunk slices
    at a time (never whole in memory): a shell and two blobs, smooth enough to
    shade, in [0, 1500]."""
    import numpy as np

    nx, ny, nz = dims
    y, x = np.mgrid[0:ny, 0:nx].astype(np.float32)
    cx, cy, r = 0.5 * (nx - 1), 0.5 * (ny - 1), 0.42 * min(nx, ny, nz)
    with open(path, "wb") as f:
        for k0 in range(0, nz, chunk):
            for k in range(k0, min(nz, k0 + chunk)):
                z = np.float32(k - 0.5 * (nz - 1))
                d = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + z * z)
                shell = np.exp(-((d - r) / (0.06 * r)) ** 2)
                blob = np.exp(-(((x - 0.6 * nx) ** 2 + (y - 0.45 * ny) ** 2 + (z + 0.1 * nz) ** 2) / (0.02 * r * r)))
                (1500.0 * np.clip(0.8 * shell + blob, 0.0, 1.0)).astype(np.uint16).tofile(f)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("raw")
    p.add_argument("dims", nargs=3, type=int)
    p.add_argument("out")
    p.add_argument("--mode", choices=("off", "auto", "on"), default="auto")
    p.add_argument("--budget", type=int, default=0)
    p.add_argument("--cap-fraction", type=float, default=None)
    p.add_argument("--size", nargs=2, type=int, default=(192, 176))
    p.add_argument("--azimuth", type=float, default=20.0)
    p.add_argument("--elevation", type=float, default=0.0,
                   help="off the slice axis: in core reslices (ResliceObliqueViews), as streaming does")
    p.add_argument("--frames", type=int, default=1)
    p.add_argument("--window", nargs=2, type=float, default=(200.0, 1200.0))
    a = p.parse_args()

    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkVolume

    from slitlight import reading, scenes
    from slitlight.vtkSlitLight import vtkSlitLightVolumeMapper

    reader = reading.raw_reader(a.raw, a.dims, "uint16")
    reader.UpdateInformation()
    prop, _ = scenes.paper_property(tuple(a.window))
    mapper = vtkSlitLightVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetStreamingMode({"off": 2, "auto": 0, "on": 1}[a.mode])
    mapper.SetMemoryBudget(a.budget)
    mapper.SetDensityWindow(*a.window)
    mapper.SetResliceObliqueViews(1)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren, win = scenes.make_renderer(*a.size)
    # the camera from the whole extent's bounds (nothing read yet)
    from vtkmodules.vtkCommonDataModel import vtkImageData

    shape = vtkImageData()
    shape.SetDimensions(*a.dims)
    scenes.look_at_volume(ren, shape, a.azimuth, a.elevation)
    scenes.add_light(ren, direction=(0.4, 1.0, 0.0))
    result = {"file_bytes": os.path.getsize(a.raw)}
    if a.cap_fraction is not None:
        limit = proc_field("/proc/self/status", "VmSize:") + int(a.cap_fraction * result["file_bytes"])
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        result["rlimit_as"] = limit
        result["allowed_beyond_start"] = int(a.cap_fraction * result["file_bytes"])
    times = []
    voxels_read = []  # the voxels of each request the reader answered
    reader.AddObserver("EndEvent", lambda o, e: voxels_read.append(o.GetOutput().GetNumberOfPoints()))
    read0 = proc_field("/proc/self/io", "rchar:")
    disk0 = proc_field("/proc/self/io", "read_bytes:")
    image = None
    for _ in range(a.frames):
        t0 = time.perf_counter()
        with reading.caught_messages(mapper) as messages:
            image = mapper.RenderToImage(ren, vol)
        times.append(time.perf_counter() - t0)
        if image is None:
            print(json.dumps({"error": reading.best_error(messages)}))
            return 1
    result.update(streamed=bool(mapper.GetLastRenderStreamed()), slabs=mapper.GetLastSlabCount(),
                  seconds=times, read_bytes=(proc_field("/proc/self/io", "rchar:") - read0) / a.frames,
                  disk_bytes=(proc_field("/proc/self/io", "read_bytes:") - disk0) / a.frames,
                  peak_address_space=proc_field("/proc/self/status", "VmPeak:"),
                  requests=len(voxels_read) / a.frames,
                  voxels_read=sum(voxels_read) / a.frames / (a.dims[0] * a.dims[1] * a.dims[2]))
    np.save(a.out, vtk_to_numpy(image.GetPointData().GetScalars()))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
