"""A raw volume on disk larger than this machine's RAM, rendered through the
command line (issue 16 item 2): time against the disk's read rate.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \\
        /usr/bin/python3 bench/larger_than_ram.py [--dir /tmp] [--ram-multiple 1.12] [--preset balanced] [--keep]

Writes a uint16 volume (Testing/Python/stream_render.py's shell and blobs,
2600 x 2600 slices, as many as make the file --ram-multiple x MemTotal) and
its MetaImage header to --dir, drops the page cache (root), reads the file
once for the disk's rate, then runs `python3 -m slitlight render` on the
header at 512x512 with --preset (default balanced: the mapper's defaults; the
command line's own default, 4 samples a voxel, costs the light's pass 16x on
a plane of this size) and --stream auto (the command line and the mapper
choose), and prints: the file's size against RAM, the render's wall time, its peak
resident memory, whether it streamed (the CLI's own report), and the time
the file takes at the disk's rate. The files (and the PNG) are removed unless --keep."""
import argparse
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Testing", "Python"))
from streaming import drop_caches, read_rate  # noqa: E402  (bench/streaming.py)


def mem_total():
    return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def write_header(mhd, raw, dims):
    with open(mhd, "w") as f:
        f.write("ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\n" % tuple(dims)
                + "ElementType = MET_USHORT\nElementSpacing = 1 1 1\nElementByteOrderMSB = False\n"
                + "ElementDataFile = %s\n" % os.path.basename(raw))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default="/tmp")
    ap.add_argument("--ram-multiple", type=float, default=1.12)
    ap.add_argument("--preset", default="balanced", choices=("fast", "balanced", "accurate", "reference"))
    ap.add_argument("--keep", action="store_true", help="keep the files (and reuse a kept volume)")
    args = ap.parse_args()
    from stream_render import write_volume

    ram = mem_total()
    nx = ny = 2600
    nz = int(args.ram_multiple * ram / (2 * nx * ny)) + 1
    dims = (nx, ny, nz)
    raw = os.path.join(args.dir, "slitlight_larger_than_ram_%dx%dx%d.raw" % dims)
    mhd = raw[:-4] + ".mhd"
    png = raw[:-4] + ".png"
    t0 = time.perf_counter()
    if not (args.keep and os.path.exists(raw) and os.path.getsize(raw) == 2 * nx * ny * nz):
        write_volume(raw, dims)
    written = time.perf_counter() - t0
    write_header(mhd, raw, dims)
    try:
        size = os.path.getsize(raw)
        rate, cold = read_rate(raw)
        drop_caches()
        cmd = [sys.executable, "-m", "slitlight", "render", mhd, "-o", png, "--size", "512", "512", "--preset", args.preset]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
        print(f"# {' '.join(sys.argv)}")
        print(f"# {os.cpu_count()} cores, RAM {ram / 2**30:.1f} GiB; {nx}x{ny}x{nz} uint16, {size / 2**30:.1f} GiB "
              f"(written in {written:.0f} s); disk read {rate / 2**20:.0f} MiB/s "
              f"({'cold' if cold else 'page cache warm'})")
        print(f"# {' '.join(cmd)}: exit {out.returncode}")
        for line in (out.stdout + out.stderr).strip().splitlines()[-6:]:
            print(f"#   {line}")
        print("\n| file / RAM | render s | the file at disk rate s | peak resident MiB | peak / file |")
        print("|---:|---:|---:|---:|---:|")
        print(f"| {size / ram:.2f} | {seconds:.0f} | {size / rate:.0f} | {peak / 2**20:.0f} | {peak / size:.3f} |")
        return out.returncode
    finally:
        if not args.keep:
            for f in (raw, mhd, png):
                if os.path.exists(f):
                    os.remove(f)


if __name__ == "__main__":
    sys.exit(main())
