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
    assert meta["size"] == (800, 450) and len(frames) == 21  # 0, 0.1, ..., 2.0 s
    assert np.abs(frames[0].astype(int) - frames[10].astype(int)).mean() > 0.05  # the load swings
    assert not list(tmp_path.glob("*.part*"))


def test_a_gif_too_and_the_errors_are_one_line(saved, tmp_path, monkeypatch):
    out = animate(slung.load_result(saved), tmp_path / "f.gif", fps=5, follow=True)
    with Image.open(out) as im:
        assert im.n_frames == 11 and im.size == (480, 270)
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


def _frames(path):
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")).astype(int))
    return out


def test_speed_size_and_no_progress_bar_off_a_terminal(saved, tmp_path):
    out = tmp_path / "s.gif"
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(out), "--fps", "10", "--speed", "2",
                                   "--size", "320x180"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert res.output.count("\n") == 1 and res.output.startswith("wrote")  # no bar when not a terminal
    with Image.open(out) as im:
        assert im.n_frames == 11 and im.size == (320, 180)  # 2 s at 2x: 1 s of GIF at 10 fps
    frames = _frames(out)
    assert np.abs(frames[0] - frames[5]).mean() > 0.05  # the load swings
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(out), "--size", "big"])
    assert res.exit_code == 2 and "--size" in res.output and res.output.count("\n") == 1
    res = CliRunner().invoke(app, ["animate", str(saved), "--out", str(out), "--size", "10x10"])
    assert res.exit_code == 2 and "160 to 3840" in res.output


def test_the_dashboard_marks_a_failed_rotor_in_red(tmp_path):
    """Frames of a rotor failure: red (the dead rotor's marker and thrust trace) appears in the
    frames after the failure and not before it."""
    r = slung.simulate(variant("fault-midflight", duration=33.0))
    out = animate(r, tmp_path / "f.gif", fps=2, start=28.0, end=33.0)
    frames = _frames(out)

    def red(f):
        return int(((f[..., 0] > 200) & (f[..., 1] < 60) & (f[..., 2] < 60)).sum())

    before, after = red(frames[0]), red(frames[-1])
    assert after > before + 25, (before, after)


def test_a_report_gif_is_reused_when_its_flight_did_not_change(saved, tmp_path, monkeypatch):
    from slung.interface import report_animations as ra

    monkeypatch.setattr(ra, "ANIMATIONS", {"hover": ((0.0, 1.0), "a hover")})
    run = {"hover": slung.load_result(saved)}
    first = ra.Animations(run, tmp_path / "one")
    assert first.process is not None and first.reused == []
    first.wait()
    second = ra.Animations(run, tmp_path / "two", previous=tmp_path / "one")
    assert second.process is None and second.reused == ["hover"]  # nothing rendered again
    gif = "animations/hover.gif"
    assert (tmp_path / "two" / gif).read_bytes() == (tmp_path / "one" / gif).read_bytes()
    other = {"hover": slung.simulate(variant("hover", duration=2.0))}  # another flight: rendered
    third = ra.Animations(other, tmp_path / "three", previous=tmp_path / "one")
    assert third.process is not None and third.reused == []
    third.stop()
