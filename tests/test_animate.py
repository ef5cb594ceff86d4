"""slung animate: MP4 through the imageio-ffmpeg wheel and GIF through Pillow, frames decoded."""

from __future__ import annotations

import sys

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

import slung
from conftest import variant
from slung.interface.animate import animate
from slung.interface.cli import app


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    r = slung.simulate(
        variant("hover", duration=2.0, initial={"position": [0.0, 0.0, 5.0], "load_angles": [0.3, 0.0]})
    )
    return r.save(tmp_path_factory.mktemp("anim") / "result.nc")


def test_an_mp4_has_a_frame_per_step_of_the_clock_and_shows_the_motion(saved, tmp_path):
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(tmp_path / "f.mp4"), "--fps", "10"])
    assert res.exit_code == 0, res.output
    gen = imageio_ffmpeg.read_frames(str(tmp_path / "f.mp4"))
    meta = next(gen)
    frames = [np.frombuffer(f, np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for f in gen]
    assert meta["size"] == (640, 480) and len(frames) == 21  # 0, 0.1, ..., 2.0 s
    assert np.abs(frames[0].astype(int) - frames[10].astype(int)).mean() > 0.05  # the load swings
    assert not list(tmp_path.glob("*.part*"))


def test_a_gif_too_and_the_errors_are_one_line(saved, tmp_path, monkeypatch):
    out = animate(slung.load_result(saved), tmp_path / "f.gif", fps=5, follow=True)
    with Image.open(out) as im:
        assert im.n_frames == 11 and im.size == (640, 480)
    with pytest.raises(ValueError, match=r"\.mp4 or a \.gif"):
        animate(slung.load_result(saved), tmp_path / "f.avi")
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(tmp_path / "g.mp4")])
    assert res.exit_code == 2 and "pip install 'slung[video]'" in res.output and res.output.count("\n") == 1


def test_a_window_of_the_run_and_a_window_outside_it(saved, tmp_path):
    res = CliRunner().invoke(
        app, ["animate", str(saved), "--out", str(tmp_path / "w.gif"), "--fps", "10", "--start", "0.5",
              "--end", "1.5"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    with Image.open(tmp_path / "w.gif") as im:
        assert im.n_frames == 11  # 0.5, 0.6, ..., 1.5 s
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(tmp_path / "x.gif"), "--start", "3"])
    assert res.exit_code == 2 and "start/end" in res.output and res.output.count("\n") == 1
