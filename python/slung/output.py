"""Safe output files: every command that writes files writes them through an
:class:`OutputDir`.

The rules (docs/reliability.md):
- the directory is checked before any run: it must be a directory we can write to (it is
  created if missing), and a non-empty directory we did not create is refused unless
  ``force`` is given;
- names derived from user input (scenario names) are sanitised and must stay inside the
  directory; symbolic links are never followed or overwritten;
- every file is written to a temporary name in the same directory and renamed into place
  when complete, so a file on disk is always whole; the files of one command are renamed
  into place together when it completes (:meth:`OutputDir.all_or_nothing`), so an
  interrupted command leaves the directory as it was; a file written while a run goes on
  (streaming) is renamed into place on every exit path.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterable, Iterator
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
        self.written: list[Path] = []
        """The files written so far, in order (what an interrupted command kept)."""
        self._staged: list[tuple[Path, Path]] | None = None

    def check(self, names: Iterable[str] = ()) -> OutputDir:
        """Creates the directory if missing; refuses a file, a symbolic link, an
        unwritable directory, a non-empty directory slung did not create (unless
        ``force``), and output files ``names`` (those the command will write) that are
        symbolic links. Call it before any run."""
        try:
            self._check()
            for name in names:
                self.file(name)
        except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
            if isinstance(exc, OutputError):
                raise
            raise OutputError(f"{self.path}: {getattr(exc, 'strerror', None) or exc}") from None
        return self

    def _check(self) -> None:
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

    @contextlib.contextmanager
    def all_or_nothing(self) -> Iterator[OutputDir]:
        """Files written inside the block are renamed into place together when it
        completes; if it fails or is interrupted, none is, and the directory keeps the
        files it had (no new figures beside an old report that looks complete)."""
        self._staged = []
        try:
            yield self
        except BaseException:
            for temp, _ in self._staged:
                temp.unlink(missing_ok=True)
            raise
        else:
            for temp, target in self._staged:
                self._rename(temp, target)
        finally:
            self._staged = None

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

    @contextlib.contextmanager
    def writing(self, name: str) -> Iterator[Path]:
        """A temporary path (with the suffix of ``name``) for any writer to write ``name``
        into: it is renamed into place when the block completes and removed if the block
        fails, so ``name`` on disk is always whole."""
        with self._temporary(self.file(name)) as temp:
            yield temp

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
    def streaming(self, name: str) -> Iterator[Path]:
        """A temporary path to write ``name`` into while a run goes on; it is renamed
        into place however the block ends (done, failed or interrupted), so what is on
        disk is always a complete file of what was written."""
        target = self.file(name)
        with self._temporary(target, streamed=True) as temp:
            yield temp

    @contextlib.contextmanager
    def _temporary(self, target: Path, streamed: bool = False) -> Iterator[Path]:
        """A temporary file beside ``target``, renamed into place when the block completes
        (or staged, inside :meth:`all_or_nothing`), removed if it fails; a ``streamed``
        one is renamed into place however the block ends, and never staged."""
        try:
            fd, name = tempfile.mkstemp(
                prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent
            )
        except OSError as exc:
            raise OutputError(f"{target}: cannot write ({exc.strerror})") from None
        os.close(fd)
        temp = Path(name)
        try:
            yield temp
        except BaseException as exc:
            if streamed and temp.exists():
                os.replace(temp, target)
                self.written.append(target)
            else:
                temp.unlink(missing_ok=True)
            if isinstance(exc, OSError) and not isinstance(exc, OutputError):
                raise OutputError(f"{target}: cannot write ({exc.strerror or exc})") from None
            raise
        if self._staged is not None and not streamed and target.name != _MARKER:
            self._staged.append((temp, target))
        else:
            self._rename(temp, target)

    def _rename(self, temp: Path, target: Path) -> None:
        try:
            os.replace(temp, target)
        except OSError as exc:
            temp.unlink(missing_ok=True)
            raise OutputError(f"{target}: cannot write ({exc.strerror})") from None
        if target.name != _MARKER:
            self.written.append(target)
