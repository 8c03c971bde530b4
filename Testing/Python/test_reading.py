"""scenes.read_volume: the one reading path of the command line, the
examples and the bench. Every failure is a ValueError of one line that
names the problem, and neither VTK nor MetaIO prints anything."""
import hashlib
import os
import warnings

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkMetaImageWriter

from slhelpers import volume_from_array
from slitlight import reading, scenes

DIMS = (7, 5, 4)  # x, y, z
SPACING = (0.5, 1.0, 2.5)


def voxels():
    """Distinct unsigned 16-bit values, indexed [z, y, x]."""
    x, y, z = DIMS
    return (np.arange(x * y * z, dtype=np.uint16) * 37 + 3).reshape(z, y, x)


def write_metaimage(tmp_path, name, compress=False):
    """Writes voxels() with vtkMetaImageWriter; returns (header, data file)."""
    header = tmp_path / name
    writer = vtkMetaImageWriter()
    writer.SetFileName(str(header))
    writer.SetCompression(bool(compress))
    writer.SetInputData(volume_from_array(voxels(), spacing=SPACING))
    writer.Write()
    if header.suffix == ".mha":
        return header, header
    data = header.with_suffix(".zraw" if compress else ".raw")
    assert data.is_file()
    return header, data


def truncate(path, keep=0.5):
    with open(path, "r+b") as f:
        f.truncate(int(os.path.getsize(path) * keep))


def read_error(path):
    """The message of the ValueError read_volume raises on path."""
    with pytest.raises(ValueError) as failure:
        scenes.read_volume(path)
    message = str(failure.value)
    assert message and "\n" not in message, repr(message)
    assert message.startswith(f"cannot read volume {path}: "), message
    assert "ERROR: In" not in message and ".cxx" not in message, message
    return message


@pytest.fixture
def quiet(capfd):
    """Asserts that nothing reached file descriptors 1 and 2."""
    yield
    out, err = capfd.readouterr()
    assert out == "" and err == "", f"printed:\n{out}{err}"


# --- good files --------------------------------------------------------------


@pytest.mark.parametrize("name, compress", [("good.mhd", False), ("good.mhd", True), ("good.mha", False)],
                         ids=["raw", "zraw", "mha"])
def test_metaimage_written_by_vtk_reads_back(tmp_path, quiet, name, compress):
    header, _ = write_metaimage(tmp_path, name, compress)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        image = scenes.read_volume(header)
    assert image.GetDimensions() == DIMS
    assert image.GetSpacing() == pytest.approx(SPACING)
    values = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(DIMS[::-1])
    assert values.dtype == np.uint16
    assert np.array_equal(values, voxels())


def test_path_may_be_a_string(tmp_path, quiet):
    header, _ = write_metaimage(tmp_path, "good.mhd")
    assert scenes.read_volume(str(header)).GetDimensions() == DIMS


def test_shared_cthead_reads_its_voxels(quiet):
    path = scenes.data_file("cthead_128x128x113.mhd")
    if path is None:
        pytest.skip(f"cthead_128x128x113.mhd is not in the shared data folder ({scenes.DATA_DIR or 'unset'})")
    image = scenes.read_volume(path)
    assert image.GetDimensions() == (128, 128, 113)
    data = vtk_to_numpy(image.GetPointData().GetScalars()).astype("<u2").tobytes()
    assert hashlib.sha256(data).hexdigest() == \
        "9af34607fa360eee6b11c549c9660c8fcd65f9ba9fcb71faf655f074a354bc65"


# --- truncated and missing voxel data ----------------------------------------


@pytest.mark.parametrize("compress", [False, True], ids=["raw", "zraw"])
def test_truncated_metaimage_pair(tmp_path, quiet, compress):
    header, data = write_metaimage(tmp_path, "half.mhd", compress)
    truncate(data)
    message = read_error(header)
    assert f"{data.name} is truncated" in message, message


def test_truncated_local_metaimage(tmp_path, quiet):
    header, _ = write_metaimage(tmp_path, "half.mha")
    truncate(header, 0.8)
    assert "half.mha is truncated" in read_error(header)


def test_metaimage_whose_data_file_is_missing(tmp_path, quiet):
    header, data = write_metaimage(tmp_path, "lost.mhd", compress=True)
    data.unlink()
    assert f"its data file {data.name} does not exist" in read_error(header)


def test_metaimage_header_without_a_volume(tmp_path, quiet):
    header = tmp_path / "notes.mhd"
    header.write_text("just some notes\n")
    assert "MetaImage" in read_error(header)


# --- no volume at all ---------------------------------------------------------


def test_missing_file(tmp_path, quiet):
    assert "no such file" in read_error(tmp_path / "nothing.mhd")


def test_unknown_extension(tmp_path, quiet):
    other = tmp_path / "volume.vtk"
    other.write_text("# vtk DataFile\n")
    assert "unknown format" in read_error(other)


def test_folder_without_files(tmp_path, quiet):
    folder = tmp_path / "empty"
    folder.mkdir()
    (folder / "series").mkdir()
    assert "DICOM" in read_error(folder)


def test_folder_without_dicom_files(tmp_path, quiet):
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "readme.txt").write_text("not a DICOM file\n")
    (folder / "slice.dcm").write_bytes(b"\0" * 300)
    # the reader's own message, not the pipeline's echo
    message = read_error(folder)
    assert "DICOM" in message and "returned failure" not in message, message


def test_bad_nifti_gives_the_readers_message(tmp_path, quiet):
    bad = tmp_path / "bad.nii"
    bad.write_bytes(b"this is no NIfTI header" * 20)
    assert "Bad NIfTI header" in read_error(bad)


# --- VTK's messages -------------------------------------------------------------


def test_caught_messages_sorts_an_objects_messages_and_lets_go_of_it(capfd):
    from vtkmodules.vtkCommonCore import vtkCommand, vtkObject

    obj = vtkObject()
    with reading.caught_messages(obj) as messages:
        obj.InvokeEvent(vtkCommand.WarningEvent, "Warning: In x.cxx, line 1\nvtkObject (0x1): careful")
        obj.InvokeEvent(vtkCommand.ErrorEvent, "ERROR: In x.cxx, line 2\nvtkObject (0x1): broken")
    assert messages == [("warning", "careful"), ("error", "broken")]
    assert reading.best_error(messages) == "broken"
    assert reading.warnings_of(messages) == ["careful"]
    assert not obj.HasObserver(vtkCommand.ErrorEvent) and not obj.HasObserver(vtkCommand.WarningEvent)
    assert capfd.readouterr() == ("", "")


# --- hostile headers and files (issue 14) -------------------------------------


def local_mha(path, header, data=b"\0" * 64):
    path.write_bytes(("ObjectType = Image\n" + header + "ElementDataFile = LOCAL\n").encode() + data)
    return path


@pytest.mark.parametrize("header, expected", [
    ("NDims = 3\nDimSize = -5 4 4\nElementType = MET_UCHAR\n", "not 3 positive sizes"),  # (abort)
    ("NDims = 3\nDimSize = 4 4\nElementType = MET_UCHAR\n", "not 3 positive sizes"),
    ("NDims = 9\nDimSize = 2 2 2 2 2 2 2 2 2\nElementType = MET_UCHAR\n", "1 to 3 dimensions"),  # (abort)
    ("NDims = -3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n", "1 to 3 dimensions"),  # (hang)
    ("NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\nCompressedData = True\n"
     "CompressedDataSize = 64\n", "memory available"),  # (abort in std::bad_alloc)
    ("NDims = 3\nDimSize = 4 4 4\nElementType = MET_FLOAT_ARRAY\n", "not one vtkMetaImageReader reads"),  # (crash)
], ids=["negative DimSize", "too few sizes", "NDims 9", "NDims -3", "compressed 10^15 voxels", "MET_FLOAT_ARRAY"])
def test_metaimage_header_the_reader_aborts_or_hangs_on(tmp_path, quiet, header, expected):
    assert expected in read_error(local_mha(tmp_path / "v.mha", header))


@pytest.mark.parametrize("damage", ["corrupt", "short stream"])
def test_compressed_metaimage_that_inflates_wrong(tmp_path, quiet, damage):
    # (rendered from garbage or zeros before)
    import zlib

    raw = voxels().tobytes()
    if damage == "corrupt":
        packed = bytearray(zlib.compress(raw))
        for i in range(8, len(packed) - 4, 3):
            packed[i] ^= 0x5A
    else:
        packed = zlib.compress(raw[: len(raw) // 4])  # a whole stream of a quarter of the voxels
    header = (f"NDims = 3\nDimSize = {' '.join(map(str, DIMS))}\nElementType = MET_USHORT\n"
              f"CompressedData = True\nCompressedDataSize = {len(packed)}\n")
    message = read_error(local_mha(tmp_path / "v.mha", header, bytes(packed)))
    assert "compressed data in v.mha" in message and ("corrupt" in message or "inflates to" in message), message


@pytest.mark.parametrize("kind", ["fifo", "folder", "device"])
def test_data_file_that_is_no_regular_file(tmp_path, quiet, kind):
    name = {"fifo": "v.raw", "folder": "sub", "device": "/dev/zero"}[kind]
    if kind == "fifo":
        os.mkfifo(tmp_path / name)
    elif kind == "folder":
        (tmp_path / name).mkdir()
    header = tmp_path / "v.mhd"
    header.write_text(f"ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
                      f"ElementDataFile = {name}\n")
    assert "not a regular file" in read_error(header)


def test_input_that_is_no_regular_file(tmp_path, quiet):
    # A FIFO blocked the reader for ever; /dev/zero as a volume
    os.mkfifo(tmp_path / "v.mha")
    assert "is a FIFO, not a regular file" in read_error(tmp_path / "v.mha")
    os.symlink("/dev/zero", tmp_path / "z.nii")
    assert "character device" in read_error(tmp_path / "z.nii")


def nifti_header(dims, datatype=16, bitpix=32, vox_offset=352.0):
    import struct

    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, len(dims), *dims, *([1] * (7 - len(dims))))
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, vox_offset)
    h[344:348] = b"n+1\0"
    return bytes(h) + b"\0" * 4


@pytest.mark.parametrize("gz", [False, True], ids=["nii", "nii.gz"])
def test_nifti_header_claiming_32767_cubed_over_4_kib(tmp_path, quiet, gz):
    # (vtkNIFTIImageReader aborted in std::bad_alloc)
    import gzip

    data = nifti_header((32767, 32767, 32767)) + b"\0" * 4096
    path = tmp_path / ("v.nii.gz" if gz else "v.nii")
    path.write_bytes(gzip.compress(data) if gz else data)
    assert "32767 x 32767 x 32767 voxels" in read_error(path)


def test_nifti_with_an_unknown_datatype_or_truncated(tmp_path, quiet):
    import gzip

    (tmp_path / "t.nii").write_bytes(nifti_header((8, 8, 8), datatype=999) + b"\0" * 2048)
    assert "datatype 999" in read_error(tmp_path / "t.nii")
    (tmp_path / "z.nii.gz").write_bytes(gzip.compress(nifti_header((0, 0, 20000)) + b"\0" * 64))
    assert "not all positive" in read_error(tmp_path / "z.nii.gz")  # (the reader hung)
    body = nifti_header((8, 8, 8)) + np.random.RandomState(0).bytes(2048)  # (incompressible)
    packed = gzip.compress(body)
    (tmp_path / "c.nii.gz").write_bytes(packed[: len(packed) // 2])
    assert "inflates to" in read_error(tmp_path / "c.nii.gz")


def test_corrupt_dicom_folder_says_so(tmp_path, quiet):
    # ("No memory allocated for image data!" before)
    folder = tmp_path / "dcm"
    folder.mkdir()
    for i in range(3):
        (folder / f"im{i}.dcm").write_bytes(b"\0" * 128 + b"DICM" + bytes(range(256)) * 2)
    message = read_error(folder)
    assert "no DICOM image VTK can read" in message, message


@pytest.mark.skipif(bool(os.environ.get("ASAN_OPTIONS")) or "asan" in os.environ.get("LD_PRELOAD", ""),
                    reason="a sanitized process's shadow memory needs more address space than the limit set here")
def test_available_memory_follows_the_address_space_limit():
    import resource
    import subprocess
    import sys

    code = ("import resource; from slitlight import reading; "
            "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30)); print(reading.available_memory())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert 0 < float(out.stdout) < 3 << 30
    assert reading.available_memory() > 1 << 20
