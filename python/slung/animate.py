"""Animation of runs: the vehicle (arms, tilted rotors), the cable and the payload in 3D,
with the reference, a trail and a time stamp.

:func:`animate` writes a GIF (with Pillow, the encoder of matplotlib's PillowWriter; always
available) or, where ffmpeg is installed, an MP4. Several runs (``{"robust": r1,
"adaptive": r2}``) are drawn side by side, one 3D panel each, on the same axes limits.
:class:`Scene` draws single frames; the gymnasium environment (:mod:`slung.gym`) renders
through it.

Frames: ``round(duration * fps / speed)``, frame k at simulated time ``t0 + k speed / fps``
(the latest logged sample at or before it: a run logged every step has a sample within
1 ms of each frame). A frame takes about 0.1 s to draw (docs/performance.md), so a 20 s
run at 30 fps takes about a minute to write.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import numpy as np

from .errors import parameter_error
from .params import Plant
from .result import Result

__all__ = ["Scene", "VehiclePose", "animate", "ffmpeg_available", "frame_times"]

Runs = Union[Result, Mapping[str, Result]]

_DISK_POINTS = 17
_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def rotation_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body-to-world rotation of ZYX Euler angles [rad]: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def rotation_from_quat(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """Body-to-world rotation of a quaternion (w, x, y, z) (normalised here)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotor_axes(alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """The thrust axes R_i e3 of the n rotors in the body frame, (n, 3): rotor i at
    azimuth 2 pi i / n from body x, R_i = Rz(azimuth_i) Rx(alpha_i) Ry(beta_i) (docs/model.md;
    the core's ``Rotors::axis``)."""
    n = len(alpha)
    azimuth = 2 * np.pi * np.arange(n) / n
    local = np.stack(
        [np.sin(beta), -np.sin(alpha) * np.cos(beta), np.cos(alpha) * np.cos(beta)], axis=1
    )
    c, s = np.cos(azimuth), np.sin(azimuth)
    return np.stack(
        [c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1], local[:, 2]],
        axis=1,
    )


@dataclass
class VehiclePose:
    """What one frame shows of one run (world frame, SI units).

    Attributes:
        t: time [s].
        position: vehicle position (3,) [m].
        rotation: body-to-world rotation (3, 3).
        alpha, beta: rotor tilts (n,) [rad].
        payload: payload position (3,) [m].
        reference: the reference position (3,) [m], or None.
        trail: recent payload positions (k, 3) [m] (oldest first), or None.
        vehicle_trail: recent vehicle positions (k, 3) [m], or None.
    """

    t: float
    position: np.ndarray
    rotation: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    payload: np.ndarray
    reference: np.ndarray | None = None
    trail: np.ndarray | None = None
    vehicle_trail: np.ndarray | None = None


class Scene:
    """A figure of 3D views, one per title, that draws :class:`VehiclePose` frames.

    ``bounds`` is ((x0, y0, z0), (x1, y1, z1)) [m], the same for every panel (a cube
    around it is shown, so that lengths look alike on every axis); ``size`` the frame in
    pixels (width, height), text and lines in proportion (as on a 640 x 480 panel);
    ``arm_length`` [m] the vehicle's arm (rotor disks are drawn with 0.4 of it as
    radius)."""

    def __init__(
        self,
        *,
        bounds: tuple[Sequence[float] | np.ndarray, Sequence[float] | np.ndarray],
        arm_length: float,
        n_rotors: int,
        titles: Sequence[str] = ("",),
        size: tuple[int, int] = (640, 480),
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        width, height = size
        if width < 16 or height < 16:
            raise parameter_error("size", size, "(width, height) of at least 16 x 16 pixels")
        self.size = (int(width), int(height))
        # Text and lines scale with the frame: 100 dpi for a 640 x 480 panel, less for a
        # smaller or narrower one, so that every size keeps its labels inside the frame.
        dpi = 100.0 * min(height / 480.0, width / len(titles) / 640.0)
        self.figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        self.canvas: Any = FigureCanvasAgg(self.figure)
        self.arm_length = arm_length
        self.n_rotors = n_rotors
        lo, hi = np.asarray(bounds[0], float), np.asarray(bounds[1], float)
        centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 2 * arm_length, 0.5)
        self._panels: list[dict[str, Any]] = []
        self._axes: list[Any] = []
        self._background: Any = None
        count = len(titles)
        for k, title in enumerate(titles):
            ax = self.figure.add_subplot(1, count, k + 1, projection="3d")
            ax.set_xlim(centre[0] - half, centre[0] + half)
            ax.set_ylim(centre[1] - half, centre[1] + half)
            ax.set_zlim(centre[2] - half, centre[2] + half)
            ax.set_box_aspect((1, 1, 1), zoom=0.85)  # room for the tick and axis labels
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_zlabel("z [m]")
            ax.tick_params(labelsize=7)
            if title:
                ax.set_title(title, fontsize=10)
            color = _COLORS[k % len(_COLORS)]

            def line(*fmt: Any, ax: Any = ax, **style: Any) -> Any:
                return ax.plot([], [], [], *fmt, **style)[0]

            self._panels.append(
                {
                    "arms": line("-", color="0.2", lw=1.5),
                    "disks": [line("-", color=color, lw=1.0) for _ in range(n_rotors)],
                    "axes": line("-", color="tab:red", lw=0.8),
                    "cable": line("-", color="0.4", lw=0.8),
                    "payload": line("o", color="k", ms=5),
                    "reference": line("x", color="tab:green", ms=8, mew=2),
                    "trail": line("-", color=color, lw=0.8, alpha=0.6),
                    "vehicle_trail": line(":", color="0.5", lw=0.8),
                    "time": ax.text2D(0.02, 0.95, "", transform=ax.transAxes, fontsize=9),
                }
            )
            for artist in _artists(self._panels[-1]):
                artist.set_animated(True)
            self._axes.append(ax)
        self.figure.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.95, wspace=0.0)

    def draw(self, poses: Sequence[VehiclePose]) -> None:
        """Updates every panel to its pose (one per panel)."""
        for artists, pose in zip(self._panels, poses):
            _draw_pose(artists, pose, self.arm_length)

    def rgb(self) -> np.ndarray:
        """The current frame as an (height, width, 3) uint8 array.

        The axes, ticks and grid do not move, so they are drawn once and kept (two thirds
        of a full 3D draw); each frame restores them and draws only the moving artists."""
        if self._background is None:
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        else:
            self.canvas.restore_region(self._background)
        for ax, artists in zip(self._axes, self._panels):
            for artist in _artists(artists):
                ax.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()


def _artists(artists: dict[str, Any]) -> list[Any]:
    return [
        a for value in artists.values() for a in (value if isinstance(value, list) else [value])
    ]


def _set(line: Any, points: np.ndarray) -> None:
    line.set_data_3d(points[:, 0], points[:, 1], points[:, 2])


def _draw_pose(artists: dict[str, Any], pose: VehiclePose, arm: float) -> None:
    n = len(pose.alpha)
    azimuth = 2 * np.pi * np.arange(n) / n
    hubs_body = arm * np.stack([np.cos(azimuth), np.sin(azimuth), np.zeros(n)], axis=1)
    hubs = pose.position + hubs_body @ pose.rotation.T
    arms = np.full((3 * n, 3), np.nan)
    arms[0::3], arms[1::3] = pose.position, hubs
    _set(artists["arms"], arms)
    thrust = rotor_axes(pose.alpha, pose.beta) @ pose.rotation.T
    phi = np.linspace(0, 2 * np.pi, _DISK_POINTS)
    thrust_lines = np.full((3 * n, 3), np.nan)
    for i in range(n):
        a = thrust[i]
        u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        w = np.cross(a, u)
        disk = hubs[i] + 0.4 * arm * (np.outer(np.cos(phi), u) + np.outer(np.sin(phi), w))
        _set(artists["disks"][i], disk)
        thrust_lines[3 * i], thrust_lines[3 * i + 1] = hubs[i], hubs[i] + 0.5 * arm * a
    _set(artists["axes"], thrust_lines)
    _set(artists["cable"], np.stack([pose.position, pose.payload]))
    _set(artists["payload"], pose.payload[None, :])
    ref = pose.reference
    _set(artists["reference"], np.empty((0, 3)) if ref is None else ref[None, :])
    for key in ("trail", "vehicle_trail"):
        trail = getattr(pose, key)
        _set(artists[key], np.empty((0, 3)) if trail is None else trail)
    artists["time"].set_text(f"t = {pose.t:5.2f} s")


def frame_times(t0: float, t1: float, fps: float, speed: float) -> np.ndarray:
    """Simulated times [s] of the frames of an animation of [t0, t1]:
    ``round((t1 - t0) fps / speed)`` frames (at least one), ``speed / fps`` apart."""
    count = max(1, int(round((t1 - t0) * fps / speed)))
    return t0 + np.arange(count) * (speed / fps)


def ffmpeg_available() -> bool:
    """Whether matplotlib's animation finds ffmpeg (``animation.ffmpeg_path``), needed
    for MP4."""
    from matplotlib import animation

    return bool(animation.writers.is_available("ffmpeg"))


# The frames go to the encoders directly rather than through matplotlib's writers, which
# redraw the whole figure for every frame (the 3D axes are two thirds of the drawing, see
# Scene.rgb) and, for GIF, keep every frame as RGBA in memory (1.2 MB per 640 x 480 frame).


def _write_gif(path: Path, frames: Iterator[np.ndarray], fps: float) -> None:
    """An endlessly looping GIF with Pillow (the encoder of matplotlib's PillowWriter);
    Pillow keeps each frame only as its palette-indexed change from the previous one."""
    from PIL import Image

    images = (Image.fromarray(f) for f in frames)
    first = next(images)
    first.save(path, save_all=True, append_images=images, duration=1000.0 / fps, loop=0, disposal=1)


def _write_mp4(path: Path, frames: Iterator[np.ndarray], fps: float, size: tuple[int, int]) -> None:
    """An H.264 MP4 through ffmpeg (matplotlib's ``animation.ffmpeg_path``), frames piped
    as raw RGB."""
    import subprocess

    from matplotlib import rcParams

    width, height = size
    command = [
        rcParams["animation.ffmpeg_path"],
        "-y",
        "-loglevel",
        "error",
        "-f",
        "rawvideo",
        "-pix_fmt",
        "rgb24",
        "-s",
        f"{width}x{height}",
        "-r",
        f"{fps:g}",
        "-i",
        "-",
        "-c:v",
        "libx264",
        "-pix_fmt",
        "yuv420p",
        "-f",
        "mp4",
        str(path),
    ]
    with subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        assert proc.stdin is not None
        try:
            for frame in frames:
                proc.stdin.write(frame.tobytes())
        finally:
            proc.stdin.close()
        error = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        if proc.wait() != 0:
            raise OSError(f"ffmpeg failed writing {path}: {error.strip()}")


def _runs(runs: Runs) -> dict[str, Result]:
    if isinstance(runs, Result):
        return {"": runs}
    if isinstance(runs, Mapping) and runs and all(isinstance(r, Result) for r in runs.values()):
        return dict(runs)
    raise parameter_error("result", runs, "a slung.Result or a non-empty {label: Result}")


def _poses(res: Result, times: np.ndarray, trail: float) -> list[VehiclePose]:
    t = res.t
    index = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    has_ref = "reference" in res.arrays
    poses = []
    for tk, k in zip(times, index):
        first = int(np.searchsorted(t, t[k] - trail))
        poses.append(
            VehiclePose(
                t=float(tk),
                position=res.position[k],
                rotation=rotation_from_euler(*res.euler[k]),
                alpha=res.alpha[k],
                beta=res.beta[k],
                payload=res.payload_position[k],
                reference=res.reference[k] if has_ref else None,
                trail=res.payload_position[first : k + 1] if trail > 0 else None,
                vehicle_trail=res.position[first : k + 1] if trail > 0 else None,
            )
        )
    return poses


def _bounds(runs: Mapping[str, Result]) -> tuple[np.ndarray, np.ndarray]:
    points = [r.position for r in runs.values()] + [r.payload_position for r in runs.values()]
    points += [r.reference for r in runs.values() if "reference" in r.arrays]
    stacked = np.concatenate(points)
    return stacked.min(axis=0), stacked.max(axis=0)


def animate(
    result: Runs,
    path: str | Path,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    plant: Plant | None = None,
    trail: float = 2.0,
    size: tuple[int, int] | None = None,
    start: float | None = None,
    end: float | None = None,
) -> Path:
    """Write an animation of ``result`` (a :class:`Result`, or ``{label: Result}`` drawn
    side by side) to ``path``.

    Args:
        result: the run(s); each needs ``position``, ``euler``, ``actuators`` and
            ``payload_position`` (every run logs them).
        path: ``*.gif`` (always) or ``*.mp4`` (where ffmpeg exists: :func:`ffmpeg_available`).
            Written to a temporary file beside it and renamed into place when complete.
        fps: frames per second of the animation.
        speed: simulated seconds per second of animation (2 = twice as fast).
        plant: the plant the runs used, for the arm length (default: the default plant's).
        trail: seconds of payload and vehicle trail to draw (0: none).
        size: frame size (width, height) in pixels (default 640 x 480 per panel, at most
            1280 wide).
        start, end: the simulated interval [s] to animate (default: the whole run).

    Returns:
        The path written. Frames: ``round((end - start) fps / speed)``.
    """
    runs = _runs(result)
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise parameter_error("path", str(path), "a file name ending in .gif or .mp4")
    if suffix == ".mp4" and not ffmpeg_available():
        raise parameter_error("path", str(path), "a .gif (MP4 needs ffmpeg, not found here)")
    if suffix == ".mp4" and size is not None and (size[0] % 2 or size[1] % 2):
        raise parameter_error("size", size, "an even width and height for MP4 (H.264)")
    for name, value in (("fps", fps), ("speed", speed)):
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
            raise parameter_error(name, value, "a finite number > 0")
    if not (np.isfinite(trail) and trail >= 0):
        raise parameter_error("trail", trail, "a number of seconds >= 0")
    t_first = max(float(r.t[0]) for r in runs.values())
    t_last = max(float(r.t[-1]) for r in runs.values())
    t0 = t_first if start is None else float(start)
    t1 = t_last if end is None else float(end)
    if not t1 > t0:
        raise parameter_error("end", end, f"a time > start = {t0:g} s")
    times = frame_times(t0, t1, fps, speed)
    plant = Plant() if plant is None else plant
    if size is None:
        size = (min(640 * len(runs), 1280), 480)
    scene = Scene(
        bounds=_bounds(runs),
        arm_length=plant.vehicle.arm_length,
        n_rotors=next(iter(runs.values())).n_rotors,
        titles=list(runs),
        size=size,
    )
    poses = [_poses(r, times, trail) for r in runs.values()]

    def frames() -> Iterator[np.ndarray]:
        for k in range(len(times)):
            scene.draw([p[k] for p in poses])
            yield scene.rgb()

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    temp = Path(name)
    try:
        if suffix == ".gif":
            _write_gif(temp, frames(), fps)
        else:
            _write_mp4(temp, frames(), fps, scene.size)
        os.replace(temp, path)
    finally:
        temp.unlink(missing_ok=True)
    return path
