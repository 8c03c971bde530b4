"""Checks and VTK's messages for scenes.read_volume (and the command line).

VTK's readers do not always fail when they should: vtkMetaImageReader
returns a full volume of garbage for truncated voxel data (MetaIO reports it
on std::cerr only), and what VTK prints starts with the source line that
printed it rather than the problem. So a file is checked before it is read,
and everything VTK or MetaIO write while it is read is caught, never
printed, and sorted into errors and warnings.

Nothing here imports VTK at module level.
"""
import contextlib
import math
import os
import re
import sys
import tempfile


class VolumeWarning(UserWarning):
    """A warning a reader gave about a volume it did read."""


# ---------------------------------------------------------------------------
# VTK's messages


@contextlib.contextmanager
def captured_stderr():
    """Sends everything written to file descriptor 2 (VTK's logger, MetaIO's
    std::cerr, Python's stderr) to a buffer; yields a list that holds the
    text once the block is left."""
    text = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield text
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text.append(sink.read().decode("utf-8", "replace"))


_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_LOGURU = re.compile(r"\b(ERR|WARN|FATL)\|\s*(.*)$")
_SOURCE = re.compile(r"^vtk\w+ \(0x[0-9a-fA-F]+\): ")


def clean_message(message):
    """A VTK message without its 'vtkClass (0x...): ' prefix, on one line."""
    return " ".join(_SOURCE.sub("", message.strip()).split())


def vtk_messages(text):
    """[(level, message)] with level 'error' or 'warning', from VTK's logger
    lines, its output window's blocks ('ERROR: In file, line N' then the
    message) and MetaIO's own lines."""
    found = []
    lines = [_ANSI.sub("", line).rstrip() for line in text.splitlines()]
    pending = None
    for line in lines:
        if pending and line.strip():
            found.append((pending, clean_message(line)))
            pending = None
            continue
        match = _LOGURU.search(line)
        if match:
            found.append(("warning" if match.group(1) == "WARN" else "error", clean_message(match.group(2))))
        elif line.startswith(("ERROR: In ", "Generic Warning: In ")):
            pending = "error"
        elif line.startswith("Warning: In "):
            pending = "warning"
        elif line.startswith(("MetaImage:", "MetaObject:")):
            found.append(("error", clean_message(line)))
    return found


def best_error(messages):
    """The most telling error of [(level, message)]: the last one that is not
    the pipeline's echo; None when there is no error."""
    errors = [m for level, m in messages if level == "error"]
    specific = [m for m in errors if "returned failure for request" not in m]
    return (specific or errors or [None])[-1]


def warnings_of(messages):
    """The distinct warnings of [(level, message)], in order."""
    return list(dict.fromkeys(m for level, m in messages if level == "warning"))


class MessageObserver:
    """Collects the ErrorEvent and WarningEvent messages of a VTK object, so
    that VTK does not print them, until remove() is called."""

    def __init__(self, obj):
        from vtkmodules.vtkCommonCore import vtkCommand

        self.errors, self.warnings = [], []
        self._obj = obj
        self._tags = [obj.AddObserver(vtkCommand.ErrorEvent, self._on_error),
                      obj.AddObserver(vtkCommand.WarningEvent, self._on_warning)]

    def remove(self):
        for tag in self._tags:
            self._obj.RemoveObserver(tag)
        self._tags = []

    @staticmethod
    def _text(data):
        lines = [line for line in str(data or "").splitlines() if line.strip()]
        body = [line for line in lines if not line.startswith(("ERROR: In ", "Warning: In "))]
        return clean_message(" ".join(body or lines))

    def _on_error(self, obj, event, data=None):
        self.errors.append(self._text(data))

    def _on_warning(self, obj, event, data=None):
        self.warnings.append(self._text(data))

    _on_error.CallDataType = "string0"
    _on_warning.CallDataType = "string0"


@contextlib.contextmanager
def caught_messages(*objects):
    """Runs the block with VTK's messages caught instead of printed: the
    ErrorEvent and WarningEvent of each of `objects` and everything written to
    file descriptor 2. Yields a list that holds [(level, message)] once the
    block is left, the objects' own messages last (they are the most telling)."""
    from vtkmodules.vtkCommonCore import vtkObject

    messages = []
    observers = [MessageObserver(obj) for obj in objects]
    display = vtkObject.GetGlobalWarningDisplay()
    vtkObject.GlobalWarningDisplayOn()  # else errors pass unseen
    text = []
    try:
        with captured_stderr() as text:
            yield messages
    finally:
        vtkObject.SetGlobalWarningDisplay(display)
        for observer in observers:
            observer.remove()
        messages.extend(vtk_messages(text[0]) if text else ())
        for observer in observers:
            messages.extend([("warning", m) for m in observer.warnings] + [("error", m) for m in observer.errors])


# ---------------------------------------------------------------------------
# Checks before reading


_ELEMENT_BYTES = {"MET_CHAR": 1, "MET_UCHAR": 1, "MET_SHORT": 2, "MET_USHORT": 2, "MET_INT": 4,
                  "MET_UINT": 4, "MET_FLOAT": 4, "MET_DOUBLE": 8, "MET_LONG_LONG": 8,
                  "MET_ULONG_LONG": 8}


def _unreadable(path, error):
    return ValueError(f"cannot read volume {path}: {error.strerror or error}")


def check_metaimage(path):
    """Raises ValueError when the voxel data a MetaImage header names is
    missing or shorter than the header says (vtkMetaImageReader reads a
    truncated file without failing)."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
    except OSError as e:
        raise _unreadable(path, e) from None
    fields, header_end = {}, None
    offset = 0
    for raw in head.splitlines(keepends=True):
        offset += len(raw)
        key, sep, value = raw.decode("latin-1").partition("=")
        if sep:
            fields[key.strip()] = value.strip()
            if key.strip() == "ElementDataFile":
                header_end = offset
                break
    data_file = fields.get("ElementDataFile")
    if not data_file or data_file.upper() == "LIST" or "%" in data_file or " " in data_file:
        return  # no header, or data in several files: left to the reader
    name = os.path.basename(path)
    if data_file.upper() == "LOCAL":
        data_path, start = path, header_end
    else:
        data_path = os.path.join(os.path.dirname(path), data_file)
        start = 0
        if not os.path.isfile(data_path):
            raise ValueError(f"cannot read volume {path}: its data file {data_file} does not exist")
    try:
        header_size = int(fields.get("HeaderSize", "0"))
    except ValueError:
        return
    have = os.path.getsize(data_path) - start
    if fields.get("CompressedData", "False").lower() == "true":
        want = fields.get("CompressedDataSize")
        if want is None or not want.isdigit():
            return  # the reader's own message tells
        want = int(want)
    else:
        try:
            dims = [int(v) for v in fields.get("DimSize", "").split()]
            channels = int(fields.get("ElementNumberOfChannels", "1"))
        except ValueError:
            return
        size = _ELEMENT_BYTES.get(fields.get("ElementType", ""))
        if not dims or size is None or header_size < 0:
            return
        want = header_size + size * channels * math.prod(dims)
    if have < want:
        where = data_file if data_file.upper() != "LOCAL" else name
        raise ValueError(f"cannot read volume {path}: {where} is truncated ({have} of {want} bytes)")


def check_dicom_folder(path):
    """Raises ValueError when a folder to read as DICOM has no files at all."""
    try:
        names = os.listdir(path)
    except OSError as e:
        raise _unreadable(path, e) from None
    if not any(os.path.isfile(os.path.join(path, n)) for n in names):
        raise ValueError(f"cannot read volume {path}: the folder has no files (expected DICOM files)")


def voxel_problem(image):
    """Why a reader's output is no volume, or None when it is one."""
    scalars = image.GetPointData().GetScalars() if image is not None else None
    dims = image.GetDimensions() if image is not None else (0, 0, 0)
    if scalars is None or min(dims) < 1 or scalars.GetNumberOfTuples() != dims[0] * dims[1] * dims[2]:
        return "no voxels read"
    return None
