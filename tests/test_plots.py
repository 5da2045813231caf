"""Figures (qp_psdapf.analysis.plots): each writes a 1600×1000 PNG atomically from made-up logs."""

from __future__ import annotations

import math
import struct
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from qp_psdapf import analysis as mt
from qp_psdapf.analysis import plots  # imports matplotlib only when a figure is drawn
from qp_psdapf.sim.log import EpisodeLog

pytest.importorskip("matplotlib")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def synthetic_log(method: str, seed: int = 3, n: int = 240, dt: float = 0.02) -> EpisodeLog:
    """A pick-and-place episode with an expression change and a head turn (all made up)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    half = t[n // 2]
    start, pick, place = np.array([[0.45, -0.3, 0.9], [0.7, 0.15, 0.75], [0.6, 0.4, 0.85]])
    s1 = np.clip(t / half, 0.0, 1.0)[:, None]
    s2 = np.clip((t - half) / half, 0.0, 1.0)[:, None]
    first = (t < half)[:, None]
    ee = np.where(first, start + (pick - start) * s1, pick + (place - pick) * s2)
    ee = ee + rng.normal(0.0, 2e-3 if method == "sdapf" else 2e-4, ee.shape)
    goal = np.where(first, pick, place)
    hand = np.column_stack([0.65 + 0.05 * np.sin(t), -0.1 + 0.3 * np.sin(t / 2), 0.78 + 0 * t])
    expression = np.zeros(n, dtype=np.int64)
    expression[(t > 1.0) & (t < 2.0)] = 3
    expression[(t > 3.5) & (t < 4.0)] = 2
    attentive = ~((t > 1.5) & (t < 2.2))
    predicted = np.full((n, 3), np.nan)
    if method != "sdapf":
        predicted[~attentive] = hand[~attentive] + [0.0, 0.1, 0.0]
    return EpisodeLog(
        t=t,
        q=np.zeros((n, 8)),
        ee=ee,
        goal=goal,
        hand=hand,
        hand_measured=hand,
        predicted_hand=predicted,
        head=np.tile([0.9, 0.0, 1.4], (n, 1)),
        separation=np.linalg.norm(ee - hand, axis=1) - 0.08,
        protective=0.06 + 0.05 * np.abs(np.sin(t)),
        face_valid=np.ones(n, dtype=bool),
        expression=expression.copy() if method != "sdapf" else np.full(n, -1, dtype=np.int64),
        true_expression=expression,
        true_attentive=attentive,
        e_x=(expression > 0).astype(np.int64),
        attention=(~attentive).astype(np.int64),
        turn_angle=math.radians(40.0) * np.exp(-(((t - 1.8) / 0.2) ** 2)),
        speed=np.where(expression > 0, 0.08, 0.2),
        velocity_scale=np.ones(n),
        step_size=np.where(expression > 0, 0.02, 0.05),
        slack=np.zeros(n),
        elastic=np.zeros(n, dtype=bool),
        active=np.zeros(n, dtype=np.int64),
        fallback=np.zeros(n, dtype=bool),
        tick_us=rng.normal(60.0, 5.0, n),
        qvel=np.zeros((n, 8)),
        reference=np.zeros((n, 8)),
        elbow=hand + np.array([0.26, 0.0, 0.0]),
        hand_measured_t=t,
        hand_velocity_measured=np.zeros((n, 3)),
        closing_speed=np.zeros(n),
        meta={
            "scenario": "pick_place",
            "seed": seed,
            "method": method,
            "dt": dt,
            "d_min": 0.05,
            "goal_tolerance": 0.01,
        },
    )


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, "not a PNG"
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def check_png(written: Path, expected: Path) -> None:
    assert written == expected
    assert expected.stat().st_size > 20_000  # a drawn figure, not a blank canvas
    assert png_size(expected) == (1600, 1000)
    leftovers = [p.name for p in expected.parent.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []


@pytest.fixture(scope="module")
def logs() -> list[EpisodeLog]:
    return [synthetic_log("sdapf"), synthetic_log("qp_psdapf")]


def test_plot_trajectories_3d(tmp_path: Path, logs: list[EpisodeLog]) -> None:
    path = tmp_path / "figs" / "trajectories_3d.png"
    check_png(plots.plot_trajectories_3d(logs, path), path)
    one = tmp_path / "one.png"
    check_png(plots.plot_trajectories_3d(logs[1:], one), one)
    with pytest.raises(ValueError, match="no episode log"):
        plots.plot_trajectories_3d([], tmp_path / "none.png")


def test_plot_paper_panels(tmp_path: Path, logs: list[EpisodeLog]) -> None:
    path = tmp_path / "panels.png"
    check_png(plots.plot_paper_panels(logs[1], path), path)
    # a method without faces (expression -1) and without a step size (NaN) still plots
    faceless = synthetic_log("mink_ca")
    faceless.expression[:] = -1
    faceless.step_size[:] = np.nan
    other = tmp_path / "panels_mink_ca.png"
    check_png(plots.plot_paper_panels(faceless, other), other)


def test_plot_separation(tmp_path: Path, logs: list[EpisodeLog]) -> None:
    path = tmp_path / "separation.png"
    check_png(plots.plot_separation(logs, path), path)
    before = path.read_bytes()
    # overwriting replaces the file whole
    check_png(plots.plot_separation(logs[:1], path), path)
    assert path.read_bytes() != before


def test_plot_montecarlo(tmp_path: Path) -> None:
    rows: list[dict[str, Any]] = []
    for seed in range(6):
        for method in ("sdapf", "qp_psdapf", "mink_ca"):
            row = mt.episode_metrics(synthetic_log(method, seed=seed, n=60))
            if method == "mink_ca":  # never succeeds: no time-to-goal box, no crash
                row.update(success=False, time_to_goal_s=math.nan)
            rows.append(row)
    path = tmp_path / "montecarlo.png"
    check_png(plots.plot_montecarlo(rows, path, d_min=0.05), path)
    with pytest.raises(ValueError, match="no metrics row"):
        plots.plot_montecarlo([], tmp_path / "none.png")


def test_plot_hand_speed_sweep(tmp_path: Path) -> None:
    rows = [
        {"scenario": sc, "hand_speed": v, "method": m, "min_separation_m": 0.1 - 0.05 * v * k}
        for sc in ("facial", "head_turn")
        for v in (0.5, 1.0)
        for k, m in enumerate(("qp_psdapf", "mink_ca"))
    ]
    path = tmp_path / "sweep.png"
    check_png(plots.plot_hand_speed_sweep(rows, path, d_min=0.05), path)
    with pytest.raises(ValueError, match="no sweep row"):
        plots.plot_hand_speed_sweep([], tmp_path / "none.png")


def test_missing_matplotlib_says_how_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, logs: list[EpisodeLog]
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match=r'pip install "qp-psdapf\[experiments\]"'):
        plots.plot_separation(logs, tmp_path / "x.png")
    assert list(tmp_path.iterdir()) == []


def test_method_colours_never_use_the_hand_colour() -> None:
    colours = [plots.method_colour(m, i) for i, m in enumerate(["a", "b", "c", "d", "e"])]
    assert plots.HAND_COLOUR not in set(plots.METHOD_COLOURS.values()) | set(colours)
    assert plots.method_colour("qp_psdapf") == plots.METHOD_COLOURS["qp_psdapf"]


def test_importing_plots_does_not_import_matplotlib() -> None:
    import subprocess

    code = "import sys, qp_psdapf.analysis; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_separation_legend_has_one_entry_per_method_and_style(
    tmp_path: Path, logs: list[EpisodeLog], monkeypatch
) -> None:
    import matplotlib.axes

    labels: list[str] = []
    real_legend = matplotlib.axes.Axes.legend

    def recording_legend(self, *args, **kwargs):  # a spy on the real method
        legend = real_legend(self, *args, **kwargs)
        labels.extend(t.get_text() for t in legend.get_texts())
        return legend

    monkeypatch.setattr(matplotlib.axes.Axes, "legend", recording_legend)
    plots.plot_separation(logs, tmp_path / "separation.png")
    methods = [str(log.meta["method"]) for log in logs]
    assert labels[: len(methods)] == methods
    assert sum(label.startswith("d_min") for label in labels) == 1
    assert len(labels) == len(methods) + 3  # d_min, and the two line styles
