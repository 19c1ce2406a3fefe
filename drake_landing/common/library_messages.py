"""The native libraries' own lines on stderr (OpenCV's, FFmpeg's, libjpeg's: "Premature end
of JPEG file", "moov atom not found"), kept from the user's terminal unless asked for.

They write to the process's file descriptor 2, not to Python's ``sys.stderr``: while a
:class:`LibraryMessages` is entered, descriptor 2 is a pipe that a thread reads (each line
counted, the first few kept for the summary), and ``sys.stderr``, if it wrote to descriptor 2,
writes to the terminal's own descriptor instead, so that the command's progress bar,
warnings and one-line error still reach the user.
"""
from __future__ import annotations

import os
import sys
import threading

KEPT_LINES = 20


class LibraryMessages:
    """A context in which the libraries' stderr lines are caught (passthrough: left alone,
    a command's ``--verbose``). ``count`` and ``lines`` (the first KEPT_LINES) after exit."""

    def __init__(self, passthrough: bool = False):
        self.passthrough = passthrough
        self.count = 0
        self.lines: list[str] = []
        self._saved_fd: int | None = None
        self._python_stderr = None
        self._reader: threading.Thread | None = None

    def __enter__(self) -> LibraryMessages:
        if self.passthrough:
            return self
        try:
            sys.stderr.flush()
            saved = os.dup(2)
        except (OSError, ValueError):  # no descriptor 2 to take over
            return self
        read_fd, write_fd = os.pipe()
        os.dup2(write_fd, 2)
        os.close(write_fd)
        self._saved_fd = saved
        if _writes_to_fd2(sys.stderr):
            self._python_stderr = sys.stderr
            sys.stderr = os.fdopen(os.dup(saved), "w", buffering=1,
                                   encoding=getattr(sys.stderr, "encoding", None) or "utf-8",
                                   errors="backslashreplace")
        self._reader = threading.Thread(target=self._read, args=(read_fd,),
                                        name="library-messages", daemon=True)
        self._reader.start()
        return self

    def _read(self, fd: int) -> None:
        with os.fdopen(fd, "rb") as pipe:
            for raw in pipe:
                self.count += 1
                if len(self.lines) < KEPT_LINES:
                    self.lines.append(raw.decode("utf-8", "replace").rstrip())

    def __exit__(self, *exc) -> bool:
        if self._saved_fd is None:
            return False
        if self._python_stderr is not None:
            sys.stderr.flush()
            sys.stderr.close()
            sys.stderr = self._python_stderr
        os.dup2(self._saved_fd, 2)  # the pipe's last writer gone: the reader sees its end
        os.close(self._saved_fd)
        self._saved_fd = None
        self._reader.join(timeout=2.0)
        return False

    def summary(self) -> dict:
        """For summary.json: how many lines the libraries wrote, the first few."""
        return {"count": self.count, "first": list(self.lines)}


def _writes_to_fd2(stream) -> bool:
    try:
        return stream.fileno() == 2
    except (AttributeError, OSError, ValueError):
        return False
