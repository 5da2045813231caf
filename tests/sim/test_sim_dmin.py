"""One home for d_min: the run's ProtectiveSeparation reaches every consumer."""

from __future__ import annotations

import matplotlib.axes
import mink
import numpy as np
import pytest

from qp_psdapf.analysis import run_comparison, time_below
from qp_psdapf.qp import ControllerConfig, ProtectiveSeparation
from qp_psdapf.qp.limits import human_geoms
from qp_psdapf.sim.methods import make_method
from qp_psdapf.sim.scenarios import ScenarioOptions, scenario_model

D_MIN = 0.08


def test_a_run_at_d_min_8_cm_is_scored_drawn_and_guarded_at_8_cm(tmp_path, monkeypatch) -> None:
    config = ControllerConfig(separation=ProtectiveSeparation(d_min=D_MIN))
    lines: list[float] = []
    real_axhline = matplotlib.axes.Axes.axhline

    def recording_axhline(self, y=0, *args, **kwargs):  # a spy on the real method
        if str(kwargs.get("label", "")).startswith("d_min"):
            lines.append(float(y))
        return real_axhline(self, y, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "axhline", recording_axhline)
    result = run_comparison(
        "head_turn",
        tmp_path,
        methods=["qp_psdapf", "mink_ca"],
        options=ScenarioOptions(duration=1.0),
        oracle=False,
        config=config,
    )
    for row in result.rows:
        log = result.logs[row["method"]]
        assert log.meta["d_min"] == D_MIN
        dt = float(log.meta["dt"])
        assert row["below_dmin_s"] == pytest.approx(time_below(log.separation, D_MIN, dt))
    assert lines == [D_MIN]  # the separation figure's floor

    model = scenario_model()
    method = make_method(model, "mink_ca", config=config)
    human = set(human_geoms(model))
    limits = [
        lim
        for lim in method.ik.limits
        if isinstance(lim, mink.CollisionAvoidanceLimit)
        and any(g in human for pair in lim.geom_id_pairs for g in pair)
    ]
    assert [lim.minimum_distance_from_collisions for lim in limits] == [D_MIN]
    assert method.separation.d_min == D_MIN


def test_the_default_run_keeps_5_cm() -> None:
    method = make_method(scenario_model(), "qp_psdapf")
    assert method.separation.d_min == 0.05
    assert np.isclose(method.controller.config.separation.d_min, 0.05)
