"""A progress bar on the terminal from a VTK algorithm's ProgressEvent (the
command line's long renders): drawn only when the stream is a terminal,
nothing at all otherwise.

The bar writes to a duplicate of the terminal's file descriptor taken before
the render, so that it shows while reading.caught_messages holds descriptor 2.
"""
import contextlib
import os
import sys


class ProgressBar:
    """Draws ``LABEL [#####.....]  42%`` on one line, redrawn as the fraction
    grows, and clears it when closed."""

    def __init__(self, algorithm, stream=None, label="rendering", width=30):
        from vtkmodules.vtkCommonCore import vtkCommand

        stream = sys.stderr if stream is None else stream
        self.fd = None
        try:
            if stream.isatty():
                stream.flush()
                self.fd = os.dup(stream.fileno())
        except (AttributeError, OSError, ValueError):
            self.fd = None
        self.label, self.width, self.shown = label, width, -1
        self._algorithm = algorithm
        self._tag = algorithm.AddObserver(vtkCommand.ProgressEvent, self._on_progress) if self.fd is not None else None

    def line(self, fraction):
        fraction = min(max(fraction, 0.0), 1.0)
        done = int(round(fraction * self.width))
        return f"\r{self.label} [{'#' * done}{'.' * (self.width - done)}] {int(fraction * 100):3d}%"

    def _on_progress(self, obj, event):
        percent = int(obj.GetProgress() * 100)
        if percent != self.shown:
            self.shown = percent
            os.write(self.fd, self.line(obj.GetProgress()).encode())

    def close(self):
        if self._tag is not None:
            self._algorithm.RemoveObserver(self._tag)
            self._tag = None
        if self.fd is not None:
            if self.shown >= 0:
                os.write(self.fd, ("\r" + " " * len(self.line(1.0)) + "\r").encode())
            os.close(self.fd)
            self.fd = None


@contextlib.contextmanager
def progress_bar(algorithm, stream=None, label="rendering"):
    """A ProgressBar for the block's duration."""
    bar = ProgressBar(algorithm, stream, label)
    try:
        yield bar
    finally:
        bar.close()
