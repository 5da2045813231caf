"""Videos of saved episodes: ``compare --video``, ``view``, the frame count, the GL choice."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from qp_psdapf.analysis.video import (
    INSTALL_HINT,
    LogScene,
    VideoSettings,
    default_video_path,
    frame_count,
    frame_rows,
    gl_backend,
    imageio_module,
    write_videos,
)
from qp_psdapf.cli import main
from qp_psdapf.core.exceptions import ConfigError, MissingDependencyError
from qp_psdapf.safety.meter import SEPARATION_CAP
from qp_psdapf.sim.log import EpisodeLog

imageio = pytest.importorskip("imageio.v2")
pytest.importorskip("imageio_ffmpeg")

DURATION = 1.0  # [s]: 100 ticks at 100 Hz, 30 frames at 30 fps


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real ``compare --video`` run: one method, a short head turn."""
    out = tmp_path_factory.mktemp("compare")
    argv = ["compare", "--scenario", "head_turn", "--methods", "qp_psdapf"]
    argv += ["--duration", str(DURATION), "--video", "--no-figures", "--out", str(out)]
    assert main(argv) == 0
    return out


def _frames(path: Path) -> list[np.ndarray]:
    with imageio.get_reader(path) as reader:
        return [np.asarray(frame) for frame in reader]


def test_compare_writes_one_video_per_method_with_a_frame_per_30th_of_a_second(run):
    log = EpisodeLog.load(run / "logs" / "qp_psdapf.npz")
    video = run / "videos" / "qp_psdapf.mp4"
    frames = _frames(video)
    assert len(log) == 100 and log.t[-1] == pytest.approx(0.99)
    # floor((t[-1] - t[0]) * fps) + 1 = floor(0.99 * 30) + 1
    assert len(frames) == frame_count(log.t, 30.0) == 30
    assert frames[0].shape == (480, 640, 3)
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 0.5
    assert len({frame.tobytes() for frame in frames}) > len(frames) // 2
    assert not list((run / "videos").glob(".*"))  # no temporary file left behind


def test_the_markers_separation_is_the_logged_one(run):
    log = EpisodeLog.load(run / "logs" / "qp_psdapf.npz")
    scene = LogScene(log)
    near = [k for k in range(len(log)) if log.separation[k] < SEPARATION_CAP]
    assert near, "the hand never came within the meter's cap"
    for k in range(0, len(log), 5):
        scene.show(k)
        pair = scene.closest()
        if log.separation[k] < SEPARATION_CAP:
            assert pair is not None
            assert pair[0] == pytest.approx(log.separation[k], abs=1e-6)
            assert np.linalg.norm(pair[2] - pair[1]) == pytest.approx(pair[0], abs=1e-3)
        else:
            assert pair is None


def test_view_without_a_display_writes_the_video(run, tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    (tmp_path / "logs").mkdir()
    log = shutil.copy(run / "logs" / "qp_psdapf.npz", tmp_path / "logs" / "qp_psdapf.npz")
    argv = ["view", str(log), "--fps", "10", "--width", "320", "--height", "240"]
    assert main([*argv, "--no-shadows"]) == 0
    video = tmp_path / "videos" / "qp_psdapf.mp4"
    assert str(video) in capsys.readouterr().out
    frames = _frames(video)
    assert len(frames) == 10  # floor(0.99 * 10) + 1
    assert frames[0].shape == (240, 320, 3)


def test_view_writes_a_still_at_the_time_asked(run, tmp_path, capsys):
    log = run / "logs" / "qp_psdapf.npz"
    png = tmp_path / "still.png"
    assert main(["view", str(log), "--frame", "0.9", "--png", str(png), "--width", "160"]) == 0
    assert "t = 0.90 s" in capsys.readouterr().out
    assert np.asarray(imageio.imread(png)).shape == (480, 160, 3)


def test_view_video_path_can_be_forced(run, tmp_path):
    log = run / "logs" / "qp_psdapf.npz"
    path = tmp_path / "elsewhere" / "clip.mp4"
    argv = ["view", str(log), "--video", str(path), "--fps", "5", "--width", "64"]
    assert main([*argv, "--height", "48", "--no-shadows"]) == 0
    assert len(_frames(path)) == 5


def test_several_videos_share_one_renderer(run, tmp_path):
    log = EpisodeLog.load(run / "logs" / "qp_psdapf.npz")
    jobs = [(log, tmp_path / "a.mp4"), (log, tmp_path / "b.mp4")]
    settings = VideoSettings(fps=5.0, width=64, height=48, shadows=False)
    results = write_videos(jobs, settings)
    assert [r.frames for r in results] == [5, 5]
    assert [len(_frames(r.path)) for r in results] == [5, 5]
    assert np.array_equal(_frames(tmp_path / "a.mp4")[-1], _frames(tmp_path / "b.mp4")[-1])


def test_rendering_works_when_mujoco_was_imported_without_mujoco_gl(run, tmp_path):
    # MuJoCo reads MUJOCO_GL when it is imported: here it is imported first, with no
    # MUJOCO_GL and no display, and the still must render all the same (EGL).
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    env.pop("WAYLAND_DISPLAY", None)
    png = tmp_path / "still.png"
    code = (
        "import sys, mujoco\n"
        "from qp_psdapf.cli import main\n"
        f"sys.exit(main(['view', {str(run / 'logs' / 'qp_psdapf.npz')!r}, '--png', "
        f"{str(png)!r}, '--width', '64', '--height', '48']))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr
    assert np.asarray(imageio.imread(png)).shape == (48, 64, 3)


def _not_a_log(tmp_path: Path) -> Path:
    path = tmp_path / "other.npz"
    np.savez(path, a=np.zeros(3))
    return path


def _text(tmp_path: Path) -> Path:
    path = tmp_path / "text.npz"
    path.write_text("not a log\n", encoding="utf-8")
    return path


def _truncated(tmp_path: Path) -> Path:
    path = tmp_path / "cut.npz"
    path.write_bytes(b"PK\x03\x04cut short")
    return path


@pytest.mark.parametrize(
    "make", [lambda p: p / "missing.npz", lambda p: p, _not_a_log, _text, _truncated]
)
def test_a_bad_log_exits_2_with_a_message(make, tmp_path, capsys):
    path = make(tmp_path)
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("qp-psdapf view: error: ") and str(path) in err
    assert "Traceback" not in err


def test_frame_needs_png_and_cameras_are_the_scenes(run, capsys):
    log = str(run / "logs" / "qp_psdapf.npz")
    assert main(["view", log, "--frame", "0.5"]) == 2
    assert main(["view", log, "--png", "x.png", "--camera", "nowhere"]) == 2
    err = capsys.readouterr().err
    assert "--png" in err and "overview" in err


def _pickled(tmp_path: Path) -> Path:
    path = tmp_path / "objects.npz"
    np.savez(path, q=np.array([{"not": "a log"}], dtype=object))
    return path


def test_a_npz_of_objects_is_not_an_episode_log(tmp_path, capsys):
    path = _pickled(tmp_path)
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err
    assert "not an episode log" in err and "pickle" not in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--frame", "1000", "--png", "{tmp}/x.png"], "outside the episode"),
        (["--frame", "-1", "--png", "{tmp}/x.png"], "outside the episode"),
        (["--png", "/proc/still.png"], "--png /proc/still.png: cannot write in /proc"),
        (["--video", "/proc/v.mp4"], "--video /proc/v.mp4: cannot write in /proc"),
        (["--png", "{tmp}"], "is a folder, not a file"),
    ],
)
def test_view_outputs_are_checked_before_drawing(run, tmp_path, capsys, argv, message):
    log = str(run / "logs" / "qp_psdapf.npz")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(["view", log, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not list(tmp_path.glob("*.png"))


def test_missing_imageio_names_the_extra(run, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "imageio.v2", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'qp-psdapf\[video\]'"):
        imageio_module()
    log = run / "logs" / "qp_psdapf.npz"
    assert main(["view", str(log), "--video", str(tmp_path / "v.mp4")]) == 2
    argv = ["compare", "--scenario", "head_turn", "--methods", "qp_psdapf", "--duration", "0.1"]
    assert main([*argv, "--video", "--no-figures", "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err.count(INSTALL_HINT) == 2
    assert not (tmp_path / "run" / "logs").exists()  # refused before any episode ran


def test_frame_count_and_rows():
    t = np.arange(200) * 0.01  # 2 s at 100 Hz
    assert frame_count(t, 30.0) == 60
    assert frame_count(t[:1], 30.0) == 1
    assert frame_count(t[:0], 30.0) == 0
    assert frame_count(np.arange(201) * 0.01, 30.0) == 61  # the tick at exactly 2 s
    rows = frame_rows(t, 30.0)
    assert rows[0] == 0 and rows[-1] == 196  # 59 / 30 = 1.9667 s
    assert np.all(t[rows] <= np.arange(60) / 30.0 + 1e-9)
    assert np.all(np.diff(rows) > 0)
    with pytest.raises(ConfigError):
        frame_count(t, 0.0)


def test_default_video_path():
    assert default_video_path(Path("r/logs/m.npz")) == Path("r/videos/m.mp4")
    assert default_video_path(Path("somewhere/m.npz")) == Path("somewhere/m.mp4")


def test_the_gl_context_is_chosen_from_mujoco_gl_and_the_display(monkeypatch):
    monkeypatch.setattr(sys, "platform", "linux")
    for name in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)
    assert gl_backend() == "egl"
    monkeypatch.setenv("DISPLAY", ":0")
    assert gl_backend() == "glfw"
    monkeypatch.setenv("MUJOCO_GL", "OSMesa")
    assert gl_backend() == "osmesa"
    monkeypatch.delenv("DISPLAY")
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    with pytest.raises(ConfigError, match="display"):
        gl_backend()
    monkeypatch.setenv("MUJOCO_GL", "disable")
    with pytest.raises(ConfigError, match="renders nothing"):
        gl_backend()
