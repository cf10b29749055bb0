"""slung.animate: frame count and size of the written file, MP4 where ffmpeg exists, the
drawn geometry against the core (rotor axes, attitude), and its errors."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

import slung
from slung import _core
from slung.animate import (
    Scene,
    ffmpeg_available,
    rotation_from_euler,
    rotation_from_quat,
    rotor_axes,
)


@pytest.fixture(scope="module")
def run():
    return slung.simulate(
        control=slung.Controller(),
        reference=(1.0, 0.5, 0.5),
        initial=slung.paper_initial(),
        settings=slung.Settings(duration=0.6),
    )


@pytest.mark.parametrize("fps, speed, frames", [(10, 1.0, 6), (20, 2.0, 6), (15, 0.5, 18)], ids=str)
def test_gif_has_duration_fps_over_speed_frames(run, tmp_path, fps, speed, frames):
    path = slung.animate(run, tmp_path / "run.gif", fps=fps, speed=speed, size=(320, 240))
    with Image.open(path) as gif:
        assert gif.n_frames == round(0.6 * fps / speed) == frames
        assert gif.size == (320, 240)
        assert gif.info["duration"] == pytest.approx(1000 / fps, abs=10)
        gif.seek(0)
        first = np.asarray(gif.convert("RGB"))
        gif.seek(frames - 1)
        last = np.asarray(gif.convert("RGB"))
    assert np.any(first != last)  # the vehicle moved (and the time stamp changed)
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]  # no temporary left behind


def test_two_runs_side_by_side_at_the_default_size(run, tmp_path):
    path = slung.animate({"a": run, "b": run}, tmp_path / "both.gif", fps=5)
    with Image.open(path) as gif:
        assert gif.size == (1280, 480) and gif.n_frames == 3


@pytest.mark.skipif(not ffmpeg_available(), reason="MP4 needs ffmpeg")
def test_mp4_where_ffmpeg_exists(run, tmp_path):
    path = slung.animate(run, tmp_path / "run.mp4", fps=10, size=(320, 240))
    assert path.stat().st_size > 0
    if shutil.which("ffprobe"):
        probe = subprocess.run(
            [
                "ffprobe",
                "-v",
                "error",
                "-count_frames",
                "-select_streams",
                "v:0",
                "-show_entries",
                "stream=nb_read_frames,width,height",
                "-of",
                "json",
                str(path),
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        stream = json.loads(probe.stdout)["streams"][0]
        assert (stream["width"], stream["height"], int(stream["nb_read_frames"])) == (320, 240, 6)


@pytest.mark.parametrize(
    "titles, size",
    [
        (("",), (640, 480)),
        (("robust", "adaptive"), (1280, 480)),
        (("a",), (320, 240)),
        (("a",), (400, 600)),
        (("a", "b"), (960, 400)),
    ],
    ids=str,
)
def test_frame_labels_inside_the_frame_at_any_size(titles, size):
    scene = Scene(
        bounds=((0, 0, 0), (3, 2, 1)), arm_length=0.25, n_rotors=4, titles=titles, size=size
    )
    assert scene.rgb().shape == (size[1], size[0], 3)
    tight = scene.figure.get_tightbbox(scene.canvas.get_renderer())
    w, h = scene.figure.get_size_inches()
    assert tight.x0 >= 0 and tight.y0 >= 0 and tight.x1 <= w and tight.y1 <= h


def test_rotor_axes_carry_the_cores_body_force():
    # sum_i k_f omega_i^2 (R_i e3) is the core's rotor force in the body frame.
    plant = slung.Plant()
    alpha = np.array([0.1, -0.2, 0.3, 0.05])
    beta = np.array([-0.15, 0.25, 0.0, 0.2])
    omega = np.array([3000.0, 3100.0, 3050.0, 3200.0])
    initial = slung.Initial(actuators=tuple(np.r_[alpha, beta, omega]))
    x = _core.initial_state(plant.to_dict(), initial.to_dict())
    _, derived = _core.plant_derivative(plant.to_dict(), x, np.zeros(12))
    force = (plant.vehicle.k_f * omega**2) @ rotor_axes(alpha, beta)
    np.testing.assert_allclose(force, derived["force_body"], rtol=1e-12, atol=1e-9)


def test_attitude_from_the_logged_euler_angles_is_the_states_quaternion(run):
    r_euler = rotation_from_euler(*run.euler[-1])
    r_quat = rotation_from_quat(run.final_state[6:10])
    np.testing.assert_allclose(r_euler, r_quat, atol=1e-12)


def test_errors_are_parameter_errors(run, tmp_path):
    with pytest.raises(slung.ParameterError, match="gif or .mp4"):
        slung.animate(run, tmp_path / "run.avi")
    with pytest.raises(slung.ParameterError, match="fps"):
        slung.animate(run, tmp_path / "run.gif", fps=0)
    with pytest.raises(slung.ParameterError, match="result"):
        slung.animate({}, tmp_path / "run.gif")
    assert not any(tmp_path.iterdir())
