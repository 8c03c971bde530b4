"""Streaming (issue 16): time per frame of a raw volume on disk, in core against
streamed slab by slab, beside the disk's read rate, in one run.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \\
        /usr/bin/python3 bench/streaming.py [--dims 512 512 512] [--dir /tmp] [--frames 2] [--no-in-core]
                                            [--elevation 0 30]

The volume (Testing/Python/stream_render.py's shell and blobs, uint16) is
written to --dir and removed afterwards. Each mode renders in its own
process (stream_render.py: vtkImageReader2 on the file, a directional light
beside the view, shadows on, the mapper's defaults). Printed per mode:
seconds per frame (median), bytes read from the disk per frame (the page
cache is dropped before each mode when allowed: root), peak address space,
and the time the whole file takes at the disk's read rate (measured by
reading it once, cold when allowed, else from the cache: then it says so).
vtkImageReader2 reads row by row: through read() it moves 16x the bytes of
a 512-byte row (libstdc++'s 8 KiB buffer), from the page cache. --no-in-core skips the in-core render (a
file larger than memory). Each --elevation is a view: 0 about the slice axis,
others off it (resliced: in core all at once, streamed slab by slab from
boxes of the input; "input read" counts the voxels of every box the reader
answered, over the volume's).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
RENDER = os.path.join(HERE, "..", "Testing", "Python", "stream_render.py")
sys.path.insert(0, os.path.dirname(RENDER))


def drop_caches():
    """True when the page cache could be dropped (root), so that a read is from the disk."""
    try:
        os.sync()
        with open("/proc/sys/vm/drop_caches", "w") as f:
            f.write("3\n")
        return True
    except OSError:
        return False


def read_rate(path):
    """(bytes per second reading the file sequentially, cold)."""
    cold = drop_caches()
    t0 = time.perf_counter()
    with open(path, "rb", buffering=0) as f:
        while f.read(64 << 20):
            pass
    return os.path.getsize(path) / (time.perf_counter() - t0), cold


def run(path, dims, mode, frames, cold, budget=0, elevation=0.0):
    if cold:
        drop_caches()
    cmd = [sys.executable, RENDER, path, *map(str, dims), os.path.join(os.path.dirname(path), "_stream_bench.npy"),
           "--mode", mode, "--frames", str(frames), "--size", "512", "512", "--budget", str(budget),
           "--elevation", str(elevation)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    lines = [l for l in out.stdout.splitlines() if l.startswith("{")]
    if out.returncode != 0 or not lines:
        return {"error": (out.stdout + out.stderr).strip().splitlines()[-1:]}
    return json.loads(lines[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dims", nargs=3, type=int, default=(512, 512, 512))
    ap.add_argument("--dir", default="/tmp")
    ap.add_argument("--frames", type=int, default=2)
    ap.add_argument("--no-in-core", action="store_true")
    ap.add_argument("--elevation", nargs="+", type=float, default=(0.0, 30.0))
    args = ap.parse_args()
    from stream_render import write_volume

    path = os.path.join(args.dir, "slitlight_stream_bench_%dx%dx%d.raw" % tuple(args.dims))
    t0 = time.perf_counter()
    write_volume(path, args.dims)
    written = time.perf_counter() - t0
    try:
        size = os.path.getsize(path)
        rate, cold = read_rate(path)
        print(f"# {' '.join(sys.argv)}")
        print(f"# {os.cpu_count()} cores; {args.dims[0]}x{args.dims[1]}x{args.dims[2]} uint16, "
              f"{size / 2**20:.0f} MiB (written in {written:.0f} s); 512x512, directional light beside the view, "
              f"defaults; disk read {rate / 2**20:.0f} MiB/s ({'cold: page cache dropped' if cold else 'page cache warm'})")
        print("\n| elevation | mode | s / frame | from disk / frame MiB | the file at disk rate s | "
              "peak address space MiB | slabs | input read / volume |")
        print("|---:|---|---:|---:|---:|---:|---:|---:|")
        for elevation in args.elevation:
            for mode in (["off"] if not args.no_in_core else []) + ["on"]:
                # (streamed: a budget of an eighth of the file, so that it streams in slabs)
                r = run(path, args.dims, mode, args.frames, cold, 0 if mode == "off" else size // 8, elevation)
                name = "in core" if mode == "off" else "streamed"
                if "error" in r:
                    print(f"| {elevation:g} | {name} | failed: {r['error']} | | | | | |")
                    continue
                # (the first frame reads the file; later streamed frames read it again)
                s = statistics.median(r["seconds"])
                disk = r["disk_bytes"]
                print(f"| {elevation:g} | {name} | {s:.2f} | {disk / 2**20:.0f} | {size / rate:.2f} | "
                      f"{r['peak_address_space'] / 2**20:.0f} | {r['slabs']} | {r['voxels_read']:.2f} |", flush=True)
    finally:
        os.remove(path)


if __name__ == "__main__":
    main()
