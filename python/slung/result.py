"""The result of a run: named arrays with units and component labels, as the core
recorded them, held in memory (numpy) or in the HDF5 file the run was streamed to (h5py
datasets, read when sliced). Export: :meth:`Result.to_dataframe` (pandas),
:meth:`Result.save` (``.npz`` or ``.h5``, read back by :func:`slung.load`)."""

from __future__ import annotations

import enum
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

BLOCK_ROWS = 1 << 16
"""Rows read at a time by the reductions of :meth:`Result.summary` (a file-backed
result's arrays are never read whole there)."""


class Status(str, enum.Enum):
    """How a run ended; compares equal to its name (``status == "ok"``)."""

    OK = "ok"
    """Completed, nothing went wrong."""
    DIVERGED = "diverged"
    """A state became non-finite or left its bounds, or the swing reached its singularity."""
    LOST = "lost"
    """The vehicle stayed far from its reference without getting any closer to it."""
    SLACK_CABLE = "slack_cable"
    """The rigid cable's tension went negative: the model was invalid from then on (a
    cable that can go slack, ``Payload(cable="slack")``, does so with status OK)."""
    INTERRUPTED = "interrupted"
    """Stopped from outside (a progress callback, Ctrl-C)."""

    __str__ = str.__str__


@dataclass(frozen=True)
class CableEvent:
    """A change of a slack-capable cable's state: at ``time`` [s] the cable became taut
    (``taut``) or slack; ``energy_lost`` [J] is the kinetic energy the re-tension impulse
    took out (0 going slack)."""

    time: float
    taut: bool
    energy_lost: float


@dataclass
class Result:
    """What a run recorded, one row per logged sample.

    Arrays (``result.position``, ``result.arrays["position"]``): ``time`` (N,) [s],
    ``position``/``velocity``/``payload_position`` (N, 3), ``euler`` (N, 3),
    ``body_rate`` (N, 3), ``swing``/``swing_rate`` (N, 2), ``tension`` (N,),
    ``actuators``/``u``/``saturated`` (N, 3n); a run with a reference adds ``reference``
    (N, 3); the FT-MSSC adds ``sliding`` (N, 6, 3), ``z2d``, ``z3d``, ``w`` (N, 6),
    ``u_requested``, ``allocation_scale``, ``adaptive_gain`` (N, 6, 3) and
    ``adaptive_switching_gain`` (N, 6); a run with wind adds ``wind`` (N, 3); a cable that
    can go slack adds ``cable_taut`` (N,) (flags), ``payload_velocity`` and
    ``payload_acceleration`` (N, 3), and ``cable_events`` lists where it went slack and
    taut again. ``units`` gives each array's unit, ``labels`` the
    names of its components (``x``, ``theta_y``, ``omega_3``, ``x_1``) and ``fields`` all
    that the core says of it. A run with ``settings.channels`` has only those arrays (and
    ``time``).

    A result streamed to a file (``simulate(..., output="run.h5")``, :func:`slung.load`)
    holds h5py datasets instead of numpy arrays: slice them (``r.position[:1000]``,
    ``r.t[-1]``) to read part of one, ``np.asarray(r.position)`` or :meth:`in_memory` to
    read it whole; ``source`` is the file, :meth:`close` (or ``with``) closes it.
    ``config`` is the run configuration (plain data) when known.
    """

    arrays: Mapping[str, Any]
    fields: dict[str, dict[str, Any]]
    status: Status = Status.OK
    error: BaseException | None = None
    slack_time: float | None = None
    min_tension: float = float("nan")
    steps: int = 0
    final_state: np.ndarray = field(default_factory=lambda: np.zeros(0))
    config: dict[str, Any] | None = field(default=None, repr=False)
    source: Path | None = None
    cable_events: list[CableEvent] = field(default_factory=list)

    @classmethod
    def from_core(cls, raw: dict[str, Any], config: dict[str, Any] | None = None) -> Result:
        """A result from the core's outcome dict (``config``: the run's configuration)."""
        return cls(
            arrays=dict(raw["fields"]),
            fields=dict(raw["schema"]),
            status=Status(raw["status"]),
            error=raw["error"],
            slack_time=raw["slack_time"],
            min_tension=raw["min_tension"],
            steps=raw["steps"],
            final_state=raw["final_state"],
            config=config,
            cable_events=[CableEvent(**e) for e in raw["cable_events"]],
        )

    def keeping(self, names: Sequence[str]) -> Result:
        """A copy with only the arrays ``names`` (those it has)."""
        return replace(
            self,
            arrays={k: v for k, v in self.arrays.items() if k in names},
            fields={k: v for k, v in self.fields.items() if k in names},
        )

    def in_memory(self, names: Sequence[str] | None = None) -> Result:
        """A copy whose arrays (``names``, default all) are numpy arrays in memory: a
        file-backed result read whole (the file may then be closed)."""
        keep = list(self.arrays) if names is None else [k for k in names if k in self.arrays]
        return replace(
            self,
            arrays={k: np.asarray(self.arrays[k]) for k in keep},
            fields={k: self.fields[k] for k in keep},
            source=None,
        )

    def close(self) -> None:
        """Closes the file a file-backed result reads from (nothing for one in memory)."""
        close = getattr(self.arrays, "close", None)
        if close is not None:
            close()

    def __enter__(self) -> Result:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]  # type: ignore[no-any-return]
        raise AttributeError(f"Result has no array {name!r}; it has {', '.join(arrays)}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.arrays))

    @property
    def units(self) -> dict[str, str]:
        """The unit of each array, by name."""
        return {name: f["unit"] for name, f in self.fields.items()}

    @property
    def labels(self) -> dict[str, list[str]]:
        """The names of each array's components (row-major for multi-dimensional ones)."""
        return {name: list(f["labels"]) for name, f in self.fields.items()}

    @property
    def failure(self) -> dict[str, Any] | None:
        """Why the run stopped early: ``kind`` (the exception class name), ``message``,
        ``time`` [s], ``state`` and ``value``; None when it did not."""
        if self.error is None:
            return None
        return {
            "kind": type(self.error).__name__,
            "message": str(self.error),
            **{key: getattr(self.error, key, None) for key in ("time", "state", "value")},
        }

    @property
    def n_rotors(self) -> int:
        return int(self.arrays["actuators"].shape[1] // 3)

    @property
    def t(self) -> Any:
        """Sample times [s] (a numpy array; an h5py dataset for a file-backed result)."""
        return self.arrays["time"]

    @property
    def alpha(self) -> np.ndarray:
        """Tilt angles alpha_i [rad], (N, n)."""
        return np.asarray(self.arrays["actuators"][:, : self.n_rotors])

    @property
    def beta(self) -> np.ndarray:
        """Tilt angles beta_i [rad], (N, n)."""
        return np.asarray(self.arrays["actuators"][:, self.n_rotors : 2 * self.n_rotors])

    @property
    def rotor_speed(self) -> np.ndarray:
        """Rotor speeds omega_i [rad/s], (N, n)."""
        return np.asarray(self.arrays["actuators"][:, 2 * self.n_rotors :])

    def summary(self) -> str:
        """A few lines on how the run went (print it). It reads only the arrays it
        reports on, a block of rows at a time, so it is cheap on a file-backed result."""
        if len(self.t) == 0:
            return f"status {self.status}: no samples"
        lines = [
            f"status {self.status}: {self.steps} steps, {len(self.t)} samples to "
            f"t = {float(self.t[-1]):.3f} s"
        ]
        if "position" in self.arrays:
            final = np.asarray(self.position[-1])
            lines.append("final position [m]: " + ", ".join(f"{v:.4f}" for v in final))
        if "swing" in self.arrays:
            peak = np.zeros(2)
            for block in _blocks(self.arrays["swing"]):
                peak = np.fmax(peak, np.abs(block).max(axis=0))
            swing = np.degrees(peak)
            lines.append(f"peak swing [deg]: theta_x {swing[0]:.2f}, theta_y {swing[1]:.2f}")
        lines.append(f"min cable tension [N]: {self.min_tension:.3f}")
        if "saturated" in self.arrays:
            count = sum(int(b.any(axis=1).sum()) for b in _blocks(self.arrays["saturated"]))
            lines.append(f"saturated samples: {100 * count / len(self.t):.1f} %")
        if self.error is not None:
            lines.append(f"failure: {self.error}")
        if self.cable_events:
            slack = sum(not e.taut for e in self.cable_events)
            lost = sum(e.energy_lost for e in self.cable_events)
            lines.append(
                f"cable went slack {slack} time(s), first at t = {self.slack_time:.4f} s; "
                f"re-tensions took out {lost:.3f} J"
            )
        elif self.slack_time is not None:
            lines.append(f"cable slack from t = {self.slack_time:.4f} s")
        return "\n".join(lines)

    def columns(self, name: str) -> list[str]:
        """The table columns of array ``name``: its name for a scalar (``tension``),
        ``<name>_<label>`` per component otherwise (``position_x``, ``swing_theta_y``,
        ``sliding_x_1``, ``actuators_omega_3``), row-major."""
        if not self.fields[name]["shape"]:
            return [name]
        return [f"{name}_{label}" for label in self.fields[name]["labels"]]

    def to_dataframe(self, names: Sequence[str] | None = None) -> pd.DataFrame:
        """The arrays ``names`` (default all) as a pandas DataFrame: one column per
        component (see :meth:`columns`), flags as booleans, ``time`` [s] as the index;
        ``df.attrs["units"]`` gives each column's unit and ``df.attrs["status"]`` the
        run's status. Needs pandas (``pip install "slung[io]"``)."""
        from ._optional import need

        pd = need("pandas", "io")
        chosen = [n for n in (names or self.arrays) if n != "time"]
        missing = [n for n in chosen if n not in self.arrays]
        if missing:
            from .errors import parameter_error

            raise parameter_error(
                "names", missing, "names of arrays of this result: " + ", ".join(self.arrays)
            )
        data: dict[str, np.ndarray] = {}
        units: dict[str, str] = {}
        for name in chosen:
            values = np.asarray(self.arrays[name])
            flat = values.reshape(len(values), -1)
            for j, column in enumerate(self.columns(name)):
                data[column] = flat[:, j]
                units[column] = self.fields[name]["unit"]
        index = pd.Index(np.asarray(self.t), name="time") if "time" in self.arrays else None
        frame = pd.DataFrame(data, index=index)
        frame.attrs["units"] = {"time": "s", **units}
        frame.attrs["status"] = str(self.status)
        return frame

    def save(self, path: str | Path) -> Path:
        """Writes the result to ``path``: ``.npz`` (numpy) or ``.h5``/``.hdf5`` (HDF5,
        one dataset per array, needs h5py), written to a temporary name and renamed into
        place. :func:`slung.load` reads it back, equal in every array, field and figure.
        Returns the path."""
        from .store import save

        return save(self, path)

    def __repr__(self) -> str:
        shapes = ", ".join(f"{k}{tuple(v.shape)}" for k, v in self.arrays.items())
        where = f", source={str(self.source)!r}" if self.source is not None else ""
        return f"Result(status={self.status.value!r}, {shapes}{where})"


def _blocks(array: Any, rows: int = BLOCK_ROWS) -> Iterator[np.ndarray]:
    """The rows of an array (numpy or h5py) as numpy blocks of at most ``rows`` rows."""
    for start in range(0, len(array), rows):
        yield np.asarray(array[start : start + rows])
