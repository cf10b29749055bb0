"""Safe output files: every command that writes files writes them through an
:class:`OutputDir`.

The rules (docs/reliability.md):
- the directory is checked before any run: it must be a directory we can write to (it is
  created if missing), and a non-empty directory we did not create is refused unless
  ``force`` is given;
- names derived from user input (scenario names) are sanitised and must stay inside the
  directory; symbolic links are never followed or overwritten;
- every file is written to a temporary name in the same directory and renamed into place
  when complete, so a file on disk is always whole; a file written while a run goes on
  (streaming) is renamed into place on every exit path.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .errors import SlungError

__all__ = ["OutputDir", "OutputError", "safe_name"]

_MARKER = ".slung-output"
"""A file an output directory holds once slung created it (so reruns may write there)."""


class OutputError(SlungError, OSError):
    """An output file or directory cannot be written (the message says which and why)."""


def safe_name(name: str) -> str:
    """``name`` as a file name: letters, digits, ``-``, ``_`` and ``.`` only (others become
    ``_``), no leading dot, at most 100 characters; never empty."""
    cleaned = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")[:100]
    return cleaned or "unnamed"


class OutputDir:
    """The directory a command writes into. ``check()`` before any run."""

    def __init__(self, path: str | Path, *, force: bool = False) -> None:
        self.path = Path(path)
        self.force = force

    def check(self) -> OutputDir:
        """Creates the directory if missing; refuses a file, a symbolic link, an
        unwritable directory, or a non-empty directory slung did not create (unless
        ``force``)."""
        path = self.path
        if path.is_symlink():
            raise OutputError(f"{path}: is a symbolic link; give the directory itself")
        if path.exists() and not path.is_dir():
            raise OutputError(f"{path}: exists and is not a directory")
        created = not path.exists()
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{path}: cannot create the directory ({exc.strerror})") from None
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputError(f"{path}: the directory is not writable")
        marker = path / _MARKER
        if not created and not self.force and not marker.exists() and any(path.iterdir()):
            raise OutputError(
                f"{path}: the directory is not empty and was not made by slung; choose "
                "another directory or pass --force to write into it"
            )
        self._write(marker, b"slung writes its outputs here\n")
        return self

    def file(self, name: str) -> Path:
        """The path of output file ``name`` (sanitised), checked to stay inside the
        directory and not to be a symbolic link."""
        target = self.path / safe_name(name)
        if target.parent.resolve() != self.path.resolve():
            raise OutputError(f"{name!r}: an output name must stay inside {self.path}")
        if target.is_symlink():
            raise OutputError(f"{target}: is a symbolic link; slung does not write through it")
        return target

    def _write(self, target: Path, data: bytes) -> None:
        with self._temporary(target) as temp:
            temp.write_bytes(data)

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Writes ``data`` to ``name`` atomically; returns the path."""
        target = self.file(name)
        self._write(target, data)
        return target

    def write_text(self, name: str, text: str) -> Path:
        """Writes ``text`` (UTF-8) to ``name`` atomically; returns the path."""
        return self.write_bytes(name, text.encode("utf-8"))

    def save_figure(self, figure: Any, name: str, **savefig: Any) -> Path:
        """Saves a matplotlib figure to ``name`` atomically (the format from the name's
        suffix); returns the path."""
        target = self.file(name)
        fmt = target.suffix.lstrip(".") or None
        with self._temporary(target) as temp:
            figure.savefig(temp, format=fmt, **savefig)
        return target

    @contextlib.contextmanager
    def writing(self, name: str) -> Iterator[Path]:
        """A temporary path to write ``name`` into (by a library that wants a path); it
        is renamed into place when the block completes and removed if it fails."""
        with self._temporary(self.file(name)) as temp:
            yield temp

    @contextlib.contextmanager
    def streaming(self, name: str) -> Iterator[Path]:
        """A temporary path to write ``name`` into while a run goes on; it is renamed
        into place however the block ends (done, failed or interrupted), so what is on
        disk is always a complete file of what was written."""
        target = self.file(name)
        with self._temporary(target, keep_on_error=True) as temp:
            yield temp

    @contextlib.contextmanager
    def _temporary(self, target: Path, keep_on_error: bool = False) -> Iterator[Path]:
        try:
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        except OSError as exc:
            raise OutputError(f"{target}: cannot write ({exc.strerror})") from None
        os.close(fd)
        temp = Path(name)
        try:
            yield temp
        except BaseException:
            if keep_on_error and temp.exists():
                os.replace(temp, target)
            else:
                temp.unlink(missing_ok=True)
            raise
        try:
            os.replace(temp, target)
        except OSError as exc:
            temp.unlink(missing_ok=True)
            raise OutputError(f"{target}: cannot write ({exc.strerror})") from None
