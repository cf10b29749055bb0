"""The result of a run: named numpy arrays with units and component labels, as the core
recorded them."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np


class Status(str, enum.Enum):
    """How a run ended; compares equal to its name (``status == "ok"``)."""

    OK = "ok"
    """Completed, nothing went wrong."""
    DIVERGED = "diverged"
    """A state became non-finite or left its bounds, or the swing reached its singularity."""
    LOST = "lost"
    """The vehicle stayed far from its reference without getting any closer to it."""
    SLACK_CABLE = "slack_cable"
    """The cable went slack: the rigid-cable model was invalid from then on."""
    INTERRUPTED = "interrupted"
    """Stopped from outside (a progress callback, Ctrl-C)."""

    __str__ = str.__str__


@dataclass
class Result:
    """What a run recorded, one row per logged sample.

    Arrays (``result.position``, ``result.arrays["position"]``): ``time`` (N,) [s],
    ``position``/``velocity``/``payload_position`` (N, 3), ``euler`` (N, 3),
    ``body_rate`` (N, 3), ``swing``/``swing_rate`` (N, 2), ``tension`` (N,),
    ``actuators``/``u``/``saturated`` (N, 3n); a run with a reference adds ``reference``
    (N, 3); the FT-MSSC adds ``sliding`` (N, 6, 3), ``z2d``, ``z3d``, ``w`` (N, 6),
    ``u_requested``, ``allocation_scale``, ``adaptive_gain`` (N, 6, 3) and
    ``adaptive_switching_gain`` (N, 6). ``units`` gives each array's unit, ``labels`` the
    names of its components (``x``, ``theta_y``, ``omega_3``, ``x_1``) and ``fields`` all
    that the core says of it.
    """

    arrays: dict[str, np.ndarray]
    fields: dict[str, dict[str, Any]]
    status: Status = Status.OK
    error: BaseException | None = None
    slack_time: float | None = None
    min_tension: float = float("nan")
    steps: int = 0
    final_state: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def from_core(cls, raw: dict[str, Any]) -> Result:
        """A result from the core's outcome dict."""
        return cls(
            arrays=dict(raw["fields"]),
            fields=dict(raw["schema"]),
            status=Status(raw["status"]),
            error=raw["error"],
            slack_time=raw["slack_time"],
            min_tension=raw["min_tension"],
            steps=raw["steps"],
            final_state=raw["final_state"],
        )

    def keeping(self, names: tuple[str, ...]) -> Result:
        """A copy with only the arrays ``names`` (those it has)."""
        return replace(
            self,
            arrays={k: v for k, v in self.arrays.items() if k in names},
            fields={k: v for k, v in self.fields.items() if k in names},
        )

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
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self.arrays["time"]

    @property
    def alpha(self) -> np.ndarray:
        """Tilt angles alpha_i [rad], (N, n)."""
        return self.arrays["actuators"][:, : self.n_rotors]

    @property
    def beta(self) -> np.ndarray:
        """Tilt angles beta_i [rad], (N, n)."""
        return self.arrays["actuators"][:, self.n_rotors : 2 * self.n_rotors]

    @property
    def rotor_speed(self) -> np.ndarray:
        """Rotor speeds omega_i [rad/s], (N, n)."""
        return self.arrays["actuators"][:, 2 * self.n_rotors :]

    def summary(self) -> str:
        """A few lines on how the run went (print it)."""
        if len(self.t) == 0:
            return f"status {self.status}: no samples"
        swing = np.degrees(np.abs(self.arrays["swing"])).max(axis=0)
        lines = [
            f"status {self.status}: {self.steps} steps, {len(self.t)} samples to "
            f"t = {self.t[-1]:.3f} s",
            "final position [m]: " + ", ".join(f"{v:.4f}" for v in self.position[-1]),
            f"peak swing [deg]: theta_x {swing[0]:.2f}, theta_y {swing[1]:.2f}",
            f"min cable tension [N]: {self.min_tension:.3f}",
            f"saturated samples: {100 * self.saturated.any(axis=1).mean():.1f} %",
        ]
        if self.error is not None:
            lines.append(f"failure: {self.error}")
        if self.slack_time is not None:
            lines.append(f"cable slack from t = {self.slack_time:.4f} s")
        return "\n".join(lines)

    def __repr__(self) -> str:
        shapes = ", ".join(f"{k}{tuple(v.shape)}" for k, v in self.arrays.items())
        return f"Result(status={self.status.value!r}, {shapes})"
