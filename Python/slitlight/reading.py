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
import stat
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


def not_regular(path):
    """What a path is when it exists but is no regular file ("a FIFO", "a
    folder", ...), or None: reading a FIFO or a device blocks or never ends."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, kind in ((stat.S_ISREG, None), (stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a regular file"


def check_regular_file(path):
    """Raises ValueError when path exists and is no regular file."""
    kind = not_regular(path)
    if kind:
        raise ValueError(f"cannot read volume {path}: it is {kind}, not a regular file")


def available_memory():
    """Bytes this process may still allocate: the system's available memory
    and what its address-space limit (RLIMIT_AS) leaves, the smaller."""
    import resource

    limits = []
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith(("MemAvailable:", "SwapFree:")):
                    limits.append(int(line.split()[1]) * 1024)
        limits = [sum(limits)] if limits else []
    except (OSError, ValueError):
        limits = []
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        used = 0
        try:
            with open("/proc/self/status") as f:
                used = next((int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize:")), 0)
        except (OSError, ValueError):
            pass
        limits.append(max(0, soft - used))
    return min(limits) if limits else float("inf")


_RAW_TYPES = {"uint8": "UnsignedChar", "int8": "SignedChar", "uint16": "UnsignedShort", "int16": "Short",
              "uint32": "UnsignedInt", "int32": "Int", "float32": "Float", "float64": "Double"}


def raw_reader(path, dims, dtype="uint16", spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0),
               big_endian=False):
    """A vtkImageReader2 on a headerless raw volume of dims (x, y, z) voxels of
    dtype, x fastest. It reads only the slices the pipeline asks for, so the
    mapper can stream a file larger than memory (docs/streaming.md)."""
    from vtkmodules.vtkIOImage import vtkImageReader2

    if dtype not in _RAW_TYPES:
        raise ValueError(f"raw volume {path}: unknown voxel type {dtype} (one of {', '.join(_RAW_TYPES)})")
    check_regular_file(path)
    reader = vtkImageReader2()
    reader.SetFileName(str(path))
    getattr(reader, f"SetDataScalarTypeTo{_RAW_TYPES[dtype]}")()
    reader.SetDataByteOrderToBigEndian() if big_endian else reader.SetDataByteOrderToLittleEndian()
    reader.SetFileDimensionality(3)
    reader.FileLowerLeftOn()  # (row y = 0 first, as written: vtkImageReader2 flips y by default)
    reader.SetNumberOfScalarComponents(1)
    reader.SetDataExtent(0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1)
    reader.SetDataSpacing(*spacing)
    reader.SetDataOrigin(*origin)
    reader.SetHeaderSize(0)
    return reader


def check_allocation(path, dims, nbytes):
    """Raises ValueError when the reader would need more memory than there is
    (it aborts in std::bad_alloc instead of failing)."""
    have = available_memory()
    if nbytes > have:
        shape = " x ".join(str(d) for d in dims)
        raise ValueError(f"cannot read volume {path}: its header claims {shape} voxels ({nbytes} bytes), "
                         f"more than the {int(have)} bytes of memory available")


def _metaimage_header(path):
    """(fields, offset where a LOCAL file's data starts) of a MetaImage
    header (its first 64 KiB); OSError when it cannot be read."""
    with open(path, "rb") as f:
        return _metaimage_fields(f.read(1 << 16))


def _metaimage_compressed(fields):
    return fields.get("CompressedData", "False").lower() == "true"


def _metaimage_data(path, fields, header_end):
    """(ElementDataFile, its path, where the voxels start before HeaderSize),
    or None when the voxels are not in one file (no header, LIST, a pattern)."""
    data_file = fields.get("ElementDataFile")
    if not data_file or data_file.upper() == "LIST" or "%" in data_file or " " in data_file:
        return None
    if data_file.upper() == "LOCAL":
        return data_file, path, header_end
    return data_file, os.path.join(os.path.dirname(path), data_file), 0


def metaimage_voxel_bytes(path):
    """The bytes of a MetaImage's voxels as its header says, and whether they
    are compressed (None when the header does not say)."""
    try:
        fields, _ = _metaimage_header(path)
    except OSError:
        return None
    shape = _metaimage_shape(path, fields)
    if shape is None:
        return None
    return shape[1], _metaimage_compressed(fields)


_MET_TYPES = {"MET_CHAR": "int8", "MET_UCHAR": "uint8", "MET_SHORT": "int16", "MET_USHORT": "uint16",
              "MET_INT": "int32", "MET_UINT": "uint32", "MET_FLOAT": "float32", "MET_DOUBLE": "float64"}


def metaimage_raw_reader(path):
    """A vtkImageReader2 on a MetaImage's uncompressed voxels, which reads only
    the slices the pipeline asks for (VTK 9.1's vtkMetaImageReader reads the
    whole file whatever is asked: the mapper does not stream it); raises
    ValueError, saying why, for a header it cannot follow."""
    fields, header_end = _metaimage_header(path)

    def refuse(why):
        raise ValueError(f"cannot stream {path}: {why}")

    shape = _metaimage_shape(path, fields)
    dims = shape[0] if shape else None
    if not dims or len(dims) != 3 or int(fields.get("ElementNumberOfChannels", "1")) != 1:
        refuse("streaming reads one-component 3D volumes")
    if _metaimage_compressed(fields):
        refuse("its voxels are compressed")
    dtype = _MET_TYPES.get(fields.get("ElementType", ""))
    if dtype is None:
        refuse(f"voxel type {fields.get('ElementType')} is not one it reads")
    matrix = fields.get("TransformMatrix", "1 0 0 0 1 0 0 0 1").split()
    if [float(v) for v in matrix] != [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]:
        refuse("its TransformMatrix is not the identity")
    data = _metaimage_data(path, fields, header_end)
    if data is None:
        refuse("its voxels are not in one raw file")
    _, data_path, start = data
    header_size = int(fields.get("HeaderSize", "0"))
    if header_size < 0:  # (-1: the data is at the file's end)
        start = os.path.getsize(data_path) - shape[1]
    else:
        start += header_size
    numbers = lambda key, default: [float(v) for v in fields.get(key, default).split()]
    spacing = numbers("ElementSpacing", fields.get("ElementSize", "1 1 1"))
    origin = numbers("Offset", fields.get("Position", fields.get("Origin", "0 0 0")))
    msb = fields.get("BinaryDataByteOrderMSB", fields.get("ElementByteOrderMSB", "False")).lower() == "true"
    reader = raw_reader(data_path, dims, dtype, spacing, origin, big_endian=msb)
    reader.SetHeaderSize(start)
    return reader


def check_decompressed(path, data_path, start, length, want, gzip_format=False):
    """Raises ValueError unless the compressed stream at start (length bytes,
    or to the end of the file) inflates to at least `want` bytes without a
    zlib error (corrupt or truncated data would be rendered as garbage or
    zeros). At most want + 1 MiB is inflated, in chunks, and none of it kept."""
    import zlib

    inflater = zlib.decompressobj(31 if gzip_format else 47)  # (47: zlib or gzip header)
    name = os.path.basename(data_path)
    out = 0
    with open(data_path, "rb") as f:
        f.seek(start)
        left = length if length is not None else float("inf")
        while left > 0 and not inflater.eof and out <= want + (1 << 20):
            chunk = f.read(int(min(left, 1 << 20)))
            if not chunk:
                break
            left -= len(chunk)
            try:
                out += len(inflater.decompress(chunk, (1 << 22)))
                while inflater.unconsumed_tail and out <= want + (1 << 20):
                    out += len(inflater.decompress(inflater.unconsumed_tail, (1 << 22)))
            except zlib.error as e:
                raise ValueError(f"cannot read volume {path}: the compressed data in {name} is corrupt "
                                 f"(zlib: {e})") from None
    if out < want:
        raise ValueError(f"cannot read volume {path}: the compressed data in {name} inflates to {out} of "
                         f"the {want} bytes its header claims (truncated or corrupt)")


def _metaimage_fields(head):
    """The header's fields and the offset where a LOCAL file's data starts."""
    fields, offset = {}, 0
    for raw in head.splitlines(keepends=True):
        offset += len(raw)
        key, sep, value = raw.decode("latin-1").partition("=")
        if sep:
            fields[key.strip()] = value.strip()
            if key.strip() == "ElementDataFile":
                return fields, offset
    return fields, None


def _metaimage_shape(path, fields):
    """(dims, bytes of voxel data) the header claims, or None when it gives
    no full shape (left to the reader's own message); raises ValueError for
    one the reader would abort or hang on."""
    ndims, dims = fields.get("NDims"), fields.get("DimSize")
    if ndims is None or dims is None:
        return None
    try:
        ndims, dims = int(ndims), [int(v) for v in dims.split()]
        channels = int(fields.get("ElementNumberOfChannels", "1"))
    except ValueError:
        return None
    if not 1 <= ndims <= 3:
        raise ValueError(f"cannot read volume {path}: NDims = {ndims}, but a volume has 1 to 3 dimensions")
    if len(dims) != ndims or min(dims) < 1 or channels < 1:
        raise ValueError(f"cannot read volume {path}: DimSize = {fields['DimSize']} is not {ndims} positive "
                         f"sizes, or ElementNumberOfChannels = {channels} is not positive")
    etype = fields.get("ElementType", "")
    if etype not in _ELEMENT_BYTES and etype not in ("MET_LONG", "MET_ULONG"):
        # (MET_FLOAT_ARRAY and the like crash vtkMetaImageReader)
        raise ValueError(f"cannot read volume {path}: ElementType = {etype} is not one vtkMetaImageReader reads "
                         f"({', '.join(_ELEMENT_BYTES)})")
    size = _ELEMENT_BYTES.get(etype)
    return (dims, size * channels * math.prod(dims)) if size else None


def check_metaimage(path, streamed=False):
    """Raises ValueError when a MetaImage header's voxels cannot be read as it
    says: a shape the reader aborts or hangs on, more voxels than memory
    (unless streamed: read slab by slab),
    its data file missing or no regular file, raw data shorter than the
    header says (vtkMetaImageReader reads a truncated file without failing),
    or compressed data that is corrupt or inflates short."""
    try:
        fields, header_end = _metaimage_header(path)
    except OSError as e:
        raise _unreadable(path, e) from None
    shape = _metaimage_shape(path, fields)
    if shape and not streamed:
        check_allocation(path, *shape)
    data = _metaimage_data(path, fields, header_end)
    if data is None:
        return  # no header, or data in several files: left to the reader
    data_file, data_path, start = data
    name = os.path.basename(path)
    if data_file.upper() != "LOCAL":
        if not os.path.exists(data_path):
            raise ValueError(f"cannot read volume {path}: its data file {data_file} does not exist")
        kind = not_regular(data_path)
        if kind:
            raise ValueError(f"cannot read volume {path}: its data file {data_file} is {kind}, not a regular file")
        if os.path.samefile(data_path, path):
            raise ValueError(f"cannot read volume {path}: its data file {data_file} is the header itself")
    try:
        header_size = int(fields.get("HeaderSize", "0"))
    except ValueError:
        return
    have = os.path.getsize(data_path) - start
    compressed = _metaimage_compressed(fields)
    if compressed:
        want = fields.get("CompressedDataSize")
        if want is None or not want.isdigit():
            return  # the reader's own message tells
        want = int(want)
    else:
        if shape is None or header_size < 0:
            return
        want = header_size + shape[1]
    if have < want:
        where = data_file if data_file.upper() != "LOCAL" else name
        raise ValueError(f"cannot read volume {path}: {where} is truncated ({have} of {want} bytes)")
    if compressed and shape is not None:
        check_decompressed(path, data_path, start, want, shape[1])


#: Bytes per voxel of the NIfTI datatypes.
_NIFTI_BYTES = {2: 1, 4: 2, 8: 4, 16: 4, 32: 8, 64: 8, 128: 3, 256: 1, 512: 2, 768: 4, 1024: 8,
                1280: 8, 1536: 16, 1792: 16, 2048: 32, 2304: 4}


def _nifti_header(head):
    """(dims, datatype, vox_offset, one file) of a NIfTI-1 or -2 header, or None."""
    import struct

    for order in "<>":
        if len(head) >= 348 and struct.unpack(order + "i", head[:4])[0] == 348:
            dim = struct.unpack(order + "8h", head[40:56])
            datatype = struct.unpack(order + "h", head[70:72])[0]
            offset = struct.unpack(order + "f", head[108:112])[0]
            return dim, datatype, offset, head[344:347] == b"n+1"
        if len(head) >= 540 and struct.unpack(order + "i", head[:4])[0] == 540:
            dim = struct.unpack(order + "8q", head[16:80])
            datatype = struct.unpack(order + "h", head[12:14])[0]
            offset = struct.unpack(order + "q", head[168:176])[0]
            return dim, datatype, offset, head[4:8] == b"n+2\0"
    return None


def check_nifti(path):
    """Raises ValueError when a NIfTI header's voxels cannot be read as it
    says: an unknown datatype, more voxels than memory (vtkNIFTIImageReader
    aborts in std::bad_alloc), or (.nii.gz) a stream that is corrupt or
    inflates short. Anything else is left to the reader's own messages."""
    import gzip
    import zlib

    gz = path.lower().endswith(".gz")
    try:
        with (gzip.open if gz else open)(path, "rb") as f:
            head = f.read(540)
    except (OSError, EOFError, zlib.error):
        return  # the reader's message tells
    header = _nifti_header(head)
    if header is None:
        return
    dim, datatype, offset, one_file = header
    if not 1 <= dim[0] <= 7:
        return  # (its message tells)
    if min(dim[1:dim[0] + 1]) < 1:  # (zero: vtkNIFTIImageReader hung on a .nii.gz)
        raise ValueError(f"cannot read volume {path}: its NIfTI dimensions {list(dim[1:dim[0] + 1])} "
                         "are not all positive")
    if datatype not in _NIFTI_BYTES:
        raise ValueError(f"cannot read volume {path}: NIfTI datatype {datatype} is not one VTK reads")
    dims = dim[1:dim[0] + 1]
    voxel_bytes = _NIFTI_BYTES[datatype] * math.prod(dims)
    check_allocation(path, dims, voxel_bytes)
    if not one_file or not math.isfinite(offset) or offset < 0:
        return
    want = int(offset) + voxel_bytes
    if gz:
        check_decompressed(path, path, 0, None, want, gzip_format=True)
    elif os.path.getsize(path) < want:
        raise ValueError(f"cannot read volume {path}: it is truncated ({os.path.getsize(path)} of {want} bytes)")


def dicom_message(detail):
    """vtkDICOMImageReader's messages for a folder with no image it reads, said plainly."""
    if "No memory allocated for image data" in detail or "does not contain any DICOM images" in detail:
        return "the folder has no DICOM image VTK can read (its files are not DICOM, or corrupt)"
    return detail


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
