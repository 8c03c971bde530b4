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
