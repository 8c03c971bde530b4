"""Seeded hostile inputs for test_fuzz.py (issue 14): files for the command
line and scene specs for the Python API, each with whether it should give a
picture (only benign changes were made) or may end in one clear error."""
import gzip
import json
import os
import struct
import zlib

import numpy as np

NAN, INF = float("nan"), float("inf")


def ball(dims, dtype):
    """A soft ball filling the grid, as dtype (integers over most of their range)."""
    x, y, z = dims
    k, j, i = np.mgrid[0:z, 0:y, 0:x].astype(np.float64)
    r = np.sqrt(((i - (x - 1) / 2) / x) ** 2 + ((j - (y - 1) / 2) / y) ** 2 + ((k - (z - 1) / 2) / z) ** 2)
    a = np.clip(1.4 - 2.6 * r, 0.0, 1.0)
    dt = np.dtype(dtype)
    if dt.kind in "iu":
        lo, hi = (0, np.iinfo(dt).max) if dt.kind == "u" else (-100, min(np.iinfo(dt).max, 30000))
        a = lo + a * (hi - lo)
    return a.astype(dt)


# --- files for the command line ---------------------------------------------------

MET_TYPES = {"MET_UCHAR": "u1", "MET_SHORT": "<i2", "MET_USHORT": "<u2", "MET_FLOAT": "<f4", "MET_DOUBLE": "<f8"}

HOSTILE_FIELDS = {
    "DimSize": ["-5 4 4", "0 4 4", "100000 100000 100000", "4294967296 1 1", "4 4", "4 4 4 4", "abc 4 4",
                "1e3 4 4", "2147483647 2147483647 2"],
    "NDims": ["-3", "0", "9", "2", "4", "x", "1"],
    "ElementType": ["MET_BOGUS", "MET_FLOAT_ARRAY", ""],
    "ElementNumberOfChannels": ["0", "-1", "4", "1000000", "2"],
    "ElementSpacing": ["0 0 0", "-1 1 1", "nan 1 1", "inf 1 1", "1e-30 1 1", "1e-8 1e-8 1e-8", "1e37 1e37 1e37",
                       "1e300 1 1", "1 1", "1e-7 1 1e7"],
    "Offset": ["1e16 0 0", "1e300 0 0", "nan 0 0", "-1e200 0 0", "1e11 1e11 1e11"],
    "TransformMatrix": ["nan 0 0 0 1 0 0 0 1", "0 0 0 0 0 0 0 0 0", "1 0 0 1 0 0 0 0 1", "1e300 0 0 0 1 0 0 0 1"],
    "HeaderSize": ["-100", "100000000000", "-1", "7"],
    "CompressedDataSize": ["0", "x", "999999999", "1"],
}
HOSTILE_DATA = ["truncate", "corrupt", "append", "empty"]
HOSTILE_PATHS = ["data fifo", "data missing", "data is header", "data dev zero", "input fifo", "output fifo",
                 "output dev null", "output no folder", "output is folder"]
HOSTILE_OPTIONS = [
    ["--window", "-1e308", "1e308"], ["--window", "5", "5"], ["--window", "1e300", "1e301"], ["--window", "0", "1e-300"],
    ["--light-position", "1e200", "1e200", "0"], ["--light-position", "0", "0", "0"],
    ["--light-position", "1e6", "-1e7", "3"], ["--light-direction", "0", "0", "0"],
    ["--light-direction", "1e-320", "0", "0"], ["--light-direction", "0", "0", "1"],
    ["--sample-distance", "1e-300"], ["--sample-distance", "1e300"], ["--sample-distance", "0.001"],
    ["--elevation", "90"], ["--azimuth", "1e300"], ["--component", "3"], ["--termination", "1"],
    ["--light-intensity", "1e308"], ["--unit-distance", "1e-300"], ["--unit-distance", "1e300"],
    ["--scattering", "1"], ["--size", "1", "1"], ["--threads", "1024"],
]


def metaimage_case(rng, folder):
    """(input path, extra options, output path, expect a picture, description)."""
    dims = [int(rng.integers(5, 13)) for _ in range(3)]
    etype = str(rng.choice(list(MET_TYPES)))
    data = ball(dims, MET_TYPES[etype]).tobytes()
    compressed = bool(rng.random() < 0.4)
    local = bool(rng.random() < 0.5)
    fields = {"ObjectType": "Image", "NDims": "3", "DimSize": " ".join(map(str, dims)), "ElementType": etype}
    options, desc = [], [f"{etype} {dims} {'zlib' if compressed else 'raw'} {'LOCAL' if local else 'pair'}"]
    benign = rng.random() < 0.3
    if benign:
        # (a volume under a pixel across can fall between the pixel centres: black, rightly)
        fields["ElementSpacing"] = " ".join(f"{rng.uniform(0.6, 1.6):.3g}" for _ in range(3))
        fields["Offset"] = " ".join(f"{rng.uniform(-100, 100):.3g}" for _ in range(3))
        options += ["--azimuth", f"{rng.uniform(-180, 180):.1f}"]
        if rng.random() < 0.5:
            options += ["--elevation", f"{rng.uniform(-60, 60):.1f}"]
        if rng.random() < 0.5:
            options += ["--preset", str(rng.choice(["fast", "balanced", "accurate"]))]
    mutations = [] if benign else list(rng.choice(["field", "data", "path", "option"], size=int(rng.integers(1, 3))))
    if compressed:
        packed = zlib.compress(data)
        fields["CompressedData"] = "True"
        fields["CompressedDataSize"] = str(len(packed))
        data = packed
    path_mode = None
    for m in mutations:
        if m == "field":
            key = str(rng.choice(list(HOSTILE_FIELDS)))
            fields[key] = str(rng.choice(HOSTILE_FIELDS[key]))
            desc.append(f"{key} = {fields[key]}")
        elif m == "data":
            how = str(rng.choice(HOSTILE_DATA))
            b = bytearray(data)
            if how == "truncate":
                b = b[: int(len(b) * rng.uniform(0.0, 0.95))]
            elif how == "corrupt" and b:
                for i in rng.integers(0, len(b), size=max(1, len(b) // 50)):
                    b[int(i)] ^= int(rng.integers(1, 256))
            elif how == "append":
                b += rng.bytes(int(rng.integers(1, 500)))
            else:
                b = bytearray()
            data = bytes(b)
            desc.append(f"data {how}")
        elif m == "path":
            path_mode = str(rng.choice(HOSTILE_PATHS))
            desc.append(path_mode)
        else:
            opt = HOSTILE_OPTIONS[int(rng.integers(len(HOSTILE_OPTIONS)))]
            options += opt
            desc.append(" ".join(opt))
    name = "v.mha" if local else "v.mhd"
    header = os.path.join(folder, name)
    data_name = "v.zraw" if compressed else "v.raw"
    fields["ElementDataFile"] = "LOCAL" if local else data_name
    if path_mode == "data is header":
        fields["ElementDataFile"] = name
    elif path_mode == "data dev zero":
        fields["ElementDataFile"] = "/dev/zero"
    text = "".join(f"{k} = {v}\n" for k, v in fields.items() if k != "ElementDataFile")
    text += f"ElementDataFile = {fields['ElementDataFile']}\n"
    out = os.path.join(folder, "out.png")
    if path_mode == "input fifo":
        os.mkfifo(header)
    else:
        with open(header, "wb") as f:
            f.write(text.encode() + (data if local else b""))
    if not local and path_mode not in ("data missing", "data is header", "data dev zero"):
        if path_mode == "data fifo":
            os.mkfifo(os.path.join(folder, data_name))
        else:
            with open(os.path.join(folder, data_name), "wb") as f:
                f.write(data)
    if path_mode == "output fifo":
        os.mkfifo(out)
    elif path_mode == "output dev null":
        out = "/dev/null"
    elif path_mode == "output no folder":
        out = os.path.join(folder, "none", "out.png")
    elif path_mode == "output is folder":
        os.mkdir(out)
    return header, options, out, benign, "; ".join(desc)


NIFTI_TYPES = {2: "u1", 4: "<i2", 8: "<i4", 16: "<f4", 64: "<f8", 512: "<u2"}


def nifti_case(rng, folder):
    dims = [int(rng.integers(5, 13)) for _ in range(3)]
    datatype = int(rng.choice(list(NIFTI_TYPES)))
    dtype = np.dtype(NIFTI_TYPES[datatype])
    body = ball(dims, dtype).tobytes()
    pixdim = [1.0, 1.0, 1.0]
    vox_offset, bitpix, ndim = 352.0, dtype.itemsize * 8, 3
    gz = bool(rng.random() < 0.4)
    benign = rng.random() < 0.3
    desc = [f"NIfTI {dims} datatype {datatype}{' gz' if gz else ''}"]
    damage = None
    if benign:
        pixdim = [float(f"{rng.uniform(0.6, 1.6):.3g}") for _ in range(3)]
    else:
        what = str(rng.choice(["dims", "ndim", "datatype", "bitpix", "pixdim", "offset", "truncate", "corrupt",
                               "garbage"]))
        desc.append(what)
        if what == "dims":
            dims = [int(rng.choice([-5, 0, 1, 32767, 20000])) for _ in range(3)]
            desc.append(str(dims))
        elif what == "ndim":
            ndim = int(rng.choice([-1, 0, 8, 100]))
        elif what == "datatype":
            datatype = int(rng.choice([0, 999, 32, 128, 2304, -4]))
        elif what == "bitpix":
            bitpix = int(rng.choice([0, 1, 7, 64, -8]))
        elif what == "pixdim":
            pixdim = [float(rng.choice([0.0, -1.0, NAN, INF, 1e-30, 1e37, 3e38])), 1.0, 1.0]
            desc.append(str(pixdim))
        elif what == "offset":
            vox_offset = float(rng.choice([-1000.0, 0.0, 1e12, NAN, 100.0]))
        else:
            damage = what
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, ndim, *[max(-32768, min(32767, d)) for d in dims], 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, max(-32768, min(32767, datatype)), bitpix)
    struct.pack_into("<8f", h, 76, 1.0, *pixdim, 1.0, 1.0, 1.0, 1.0)
    struct.pack_into("<f", h, 108, vox_offset)
    h[344:348] = b"n+1\0"
    data = bytes(h) + b"\0" * 4 + body
    if gz:
        data = gzip.compress(data)
    b = bytearray(data)
    if damage == "truncate":
        b = b[: int(len(b) * rng.uniform(0.0, 0.95))]
    elif damage == "corrupt":
        start = 0 if gz else 352
        for i in rng.integers(start, len(b), size=max(1, len(b) // 40)):
            b[int(i)] ^= int(rng.integers(1, 256))
    elif damage == "garbage":
        b = bytearray(rng.bytes(int(rng.integers(0, 2000))))
    path = os.path.join(folder, "v.nii.gz" if gz else "v.nii")
    with open(path, "wb") as f:
        f.write(bytes(b))
    return path, [], os.path.join(folder, "out.png"), benign, "; ".join(desc)


def file_case(rng, folder):
    return (metaimage_case if rng.random() < 0.65 else nifti_case)(rng, folder)


# --- scene specs for the Python API ---------------------------------------------

def _hostile_number(rng):
    return float(rng.choice([0.0, -1.0, NAN, INF, -INF, 1e-300, 1e-30, 1e30, 1e300, -1e300, 5e-324]))


def _vector(rng, hostile):
    v = [float(rng.uniform(-50, 50)) for _ in range(3)]
    if hostile:
        v[int(rng.integers(3))] = _hostile_number(rng)
    return v


def api_case(rng):
    """A JSON-able scene spec: a ball volume, a camera and changes [(name, value)]."""
    spec = {"dims": [int(rng.integers(2, 14)) for _ in range(3)],
            "dtype": str(rng.choice(["u1", "i2", "u2", "f4", "f8"])),
            "size": [int(rng.integers(8, 40)), int(rng.integers(8, 40))],
            "perspective": bool(rng.random() < 0.4), "changes": []}
    benign = rng.random() < 0.3
    changes = spec["changes"]
    if benign:
        # (a volume a pixel or two across can fall between the pixel centres: black, rightly)
        spec["dims"] = [int(rng.integers(4, 14)) for _ in range(3)]
        spec["size"] = [int(rng.integers(16, 40))] * 2
        changes.append(["azimuth", float(rng.uniform(-180, 180))])
        if rng.random() < 0.5:
            changes.append(["elevation", float(rng.uniform(-60, 60))])
        if rng.random() < 0.5:
            changes.append(["spacing", [float(rng.uniform(0.5, 2.0)) for _ in range(3)]])
        if rng.random() < 0.5:
            changes.append(["headlight_at", float(rng.uniform(2.0, 20.0))])
        if rng.random() < 0.3:
            changes.append(["mapper", ["SampleDistance", float(rng.uniform(0.3, 1.5))]])
        if rng.random() < 0.3:
            changes.append(["mapper", ["BlendMode", 1]])
        return spec, True
    for _ in range(int(rng.integers(1, 4))):
        kind = str(rng.choice(["spacing", "origin", "direction", "vol_scale", "vol_position", "cam", "light",
                               "prop", "node", "mapper", "clip", "crop", "scalars", "window", "shared",
                               "viewport"]))
        if kind in ("spacing", "origin", "vol_scale", "vol_position"):
            v = [1.0, 1.0, 1.0] if kind in ("spacing", "vol_scale") else [0.0, 0.0, 0.0]
            v[int(rng.integers(3))] = _hostile_number(rng)
            if rng.random() < 0.3:
                v = [v[0]] * 3
            changes.append([kind, v])
        elif kind == "direction":
            m = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
            m[int(rng.integers(9))] = float(rng.choice([NAN, 1.0, 0.0, 1e300]))
            changes.append([kind, m])
        elif kind == "cam":
            what = str(rng.choice(["position", "focal", "viewup", "scale", "clip", "angle", "at_focal",
                                   "up_along_view", "far"]))
            value = {"position": _vector(rng, True), "focal": _vector(rng, True), "viewup": _vector(rng, True),
                     "scale": _hostile_number(rng), "clip": [_hostile_number(rng), float(rng.uniform(0, 100))],
                     "angle": _hostile_number(rng), "at_focal": 0, "up_along_view": 0,
                     "far": float(rng.choice([1e13, 1e100, 1e200, 1e300]))}[what]
            changes.append(["cam_" + what, value])
        elif kind == "light":
            light = {"positional": bool(rng.random() < 0.6), "position": _vector(rng, rng.random() < 0.5),
                     "focal": _vector(rng, rng.random() < 0.2),
                     "intensity": float(rng.choice([1.0, 0.0, -1.0, NAN, INF, 1e39])),
                     "colour": [float(rng.choice([1.0, NAN, -5.0, 1e300])), 1.0, 1.0]}
            if rng.random() < 0.3:  # far, but not 1e5..5e7 diagonals (slow: docs/stability.md)
                light["far"] = float(rng.choice([1e3, 1e4, 1e8, 1e20, 1e200, 1e300]))
            changes.append(["light", light])
        elif kind == "prop":
            name = str(rng.choice(["SpecularPower", "Diffuse", "Specular", "Ambient", "ScalarOpacityUnitDistance"]))
            changes.append(["prop", [name, _hostile_number(rng)]])
        elif kind == "node":
            what = str(rng.choice(["opacity", "colour", "gradient", "scattering"]))
            changes.append(["node_" + what, [float(rng.uniform(0, 1)), _hostile_number(rng)]])
        elif kind == "mapper":
            name = str(rng.choice(["SampleDistance", "TerminationThreshold", "ImageSampleDistance",
                                   "SamplesPerVoxel", "LightRaySpacing", "FinalColorWindow", "FinalColorLevel",
                                   "InteractiveSampleDistance", "MinimumImageSampleDistance"]))
            changes.append(["mapper", [name, _hostile_number(rng)]])
            if rng.random() < 0.3:
                changes.append(["mapper", ["BlendMode", int(rng.integers(0, 6))]])
            if rng.random() < 0.2:
                changes.append(["interactive", 0.01])
        elif kind == "clip":
            changes.append(["clip", [_vector(rng, rng.random() < 0.5), _vector(rng, rng.random() < 0.5)]])
        elif kind == "crop":
            planes = [0.0, 5.0, 0.0, 5.0, 0.0, 5.0]
            planes[int(rng.integers(6))] = _hostile_number(rng)
            changes.append(["crop", planes])
        elif kind == "scalars":
            changes.append(["scalars", str(rng.choice(["some_nan", "some_inf", "constant", "all_nan", "huge",
                                                       "extreme"]))])
        elif kind == "window":
            changes.append(["window", [_hostile_number(rng), _hostile_number(rng)]])
        elif kind == "shared":
            changes.append(["shared", [int(rng.integers(1, 9)) for _ in range(3)]])
        else:
            changes.append(["viewport", [float(rng.choice([0.0, 0.5, NAN, 1.0, -1.0])) for _ in range(4)]])
    return spec, False


def spec_json(spec):
    # (NaN and Inf as JSON's NaN / Infinity: Python reads them back)
    return json.dumps(spec)


def describe(spec):
    return ", ".join(f"{k}={v}" for k, v in spec["changes"]) + \
        f" [{spec['dtype']} {spec['dims']} {'persp' if spec['perspective'] else 'par'}]"

