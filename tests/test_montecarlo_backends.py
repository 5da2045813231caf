"""Monte Carlo backends: Ray gives the process pool's rows; an interrupted run resumes.

Short for CI: one-second episodes, one local Ray for the module (starting it takes
a few seconds). Every test is killed, with its traceback, if it hangs.
"""

from __future__ import annotations

import csv
import faulthandler
import logging
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from qp_psdapf.analysis.montecarlo import run_montecarlo
from qp_psdapf.analysis.resume import read_finished_rows
from qp_psdapf.cli import main
from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.scenarios import ScenarioOptions

EPISODES = 4
METHODS = ("qp_psdapf", "mink_ca")
SHORT = ScenarioOptions(duration=1.0)
#: The columns that time the tick on the wall clock: the only ones runs may differ in.
WALL_CLOCK = ("tick_median_us", "tick_p99_us")
#: A test still running after this long is stuck: dump its traceback and exit [s].
HANG = 240.0


@pytest.fixture(autouse=True)
def no_hang() -> Iterator[None]:
    faulthandler.dump_traceback_later(HANG, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


def cells(path: Path) -> list[list[str]]:
    """The CSV's cells as written, without the wall-clock columns."""
    with open(path, newline="", encoding="utf-8") as handle:
        table = list(csv.reader(handle))
    keep = [i for i, name in enumerate(table[0]) if name not in WALL_CLOCK]
    return [[line[i] for i in keep] for line in table]


def montecarlo(out: Path, **kwargs: Any) -> tuple[list[dict[str, Any]], Any, Path]:
    settings: dict[str, Any] = {"methods": METHODS, "options": SHORT, "jobs": 2}
    return run_montecarlo(EPISODES, out, **(settings | kwargs))


def interrupt_after(episodes: int) -> Any:
    def progress(done: int, total: int) -> None:
        if done == episodes:
            raise KeyboardInterrupt

    return progress


@pytest.fixture(scope="module")
def full(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole run on the process pool: the reference rows."""
    out = tmp_path_factory.mktemp("full")
    rows, _, metrics = montecarlo(out)
    assert [(r["seed"], r["method"]) for r in rows] == [
        (s, m) for s in range(EPISODES) for m in METHODS
    ]  # sorted by seed, then method in the order asked
    return metrics


@pytest.fixture(scope="module")
def local_ray() -> Iterator[Any]:
    ray = pytest.importorskip("ray")
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        logging_level=logging.ERROR,
        object_store_memory=128 * 1024**2,
    )
    yield ray
    ray.shutdown()


def test_an_interrupted_process_run_resumes_to_the_rows_of_a_whole_run(full, tmp_path) -> None:
    with pytest.raises(KeyboardInterrupt):
        montecarlo(tmp_path, progress=interrupt_after(2))
    kept = read_finished_rows(tmp_path / "metrics.csv")
    assert len({r["seed"] for r in kept}) == 2 and len(kept) == 2 * len(METHODS)
    seen: list[int] = []
    montecarlo(tmp_path, resume=True, progress=lambda done, total: seen.append(done))
    assert seen == [2, 3, 4]  # the kept episodes count, then the two run now
    assert cells(tmp_path / "metrics.csv") == cells(full)


def test_a_resumed_run_drops_a_partial_last_line(full, tmp_path) -> None:
    for name in ("run.json", "metrics.csv"):
        shutil.copy(full.parent / name, tmp_path / name)
    metrics = tmp_path / "metrics.csv"
    text = metrics.read_text(encoding="utf-8")
    metrics.write_text(text[: len(text) - 40], encoding="utf-8")  # killed mid-line
    kept = read_finished_rows(metrics)
    assert len(kept) == EPISODES * len(METHODS) - 1  # (3, mink_ca) is gone
    montecarlo(tmp_path, jobs=1, resume=True)  # runs mink_ca alone on seed 3
    assert cells(metrics) == cells(full)


def test_resume_refuses_a_folder_holding_a_different_run(tmp_path) -> None:
    one = {"methods": ("mink_ca",), "oracle": False, "jobs": 1}
    run_montecarlo(1, tmp_path, options=SHORT, **one)
    differing = [
        ({"config": ControllerConfig(psych="paper")}, "config.psych"),
        ({"first_seed": 3}, "first_seed"),
        ({"options": ScenarioOptions(duration=2.0)}, "options.duration"),
        ({"methods": ("qp_psdapf",), "oracle": False, "jobs": 1}, "methods"),
    ]
    for change, named in differing:
        with pytest.raises(ConfigError, match=named):
            run_montecarlo(1, tmp_path, **({"options": SHORT, **one} | change), resume=True)
    assert len(read_finished_rows(tmp_path / "metrics.csv")) == 1  # left as it was


def test_the_command_starts_a_local_ray_and_shuts_it_down(full, tmp_path, capsys) -> None:
    ray = pytest.importorskip("ray")
    assert not ray.is_initialized()  # (before the module's Ray, below)
    args = ["montecarlo", "--episodes", "2", "--duration", "1", "--jobs", "2", "--backend", "ray"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    assert not ray.is_initialized()
    assert cells(tmp_path / "metrics.csv") == cells(full)[: 1 + 2 * len(METHODS)]
    assert "ray" not in capsys.readouterr().err.lower()  # Ray kept quiet


def test_ray_gives_the_rows_of_the_process_pool(full, local_ray, tmp_path) -> None:
    _, _, metrics = montecarlo(tmp_path, backend="ray")
    assert cells(metrics) == cells(full)
    assert local_ray.is_initialized()  # a Ray the caller started is left running


def test_an_interrupted_ray_run_resumes_to_the_rows_of_a_whole_run(
    full, local_ray, tmp_path, capsys
) -> None:
    with pytest.raises(KeyboardInterrupt):
        montecarlo(tmp_path, backend="ray", progress=interrupt_after(2))
    kept = read_finished_rows(tmp_path / "metrics.csv")
    assert len({r["seed"] for r in kept}) == 2
    args = ["montecarlo", "--episodes", str(EPISODES), "--duration", "1", "--jobs", "2"]
    assert main([*args, "--backend", "ray", "--resume", "--out", str(tmp_path)]) == 0
    assert cells(tmp_path / "metrics.csv") == cells(full)
    capsys.readouterr()


def test_address_without_ray_is_a_usage_error(tmp_path, capsys) -> None:
    out = tmp_path / "mc"
    args = ["montecarlo", "--episodes", "1", "--out", str(out), "--address", "auto"]
    assert main(args) == 2
    assert "--address needs --backend ray" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(ConfigError, match="--backend ray"):
        run_montecarlo(1, out, address="auto")


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("127.0.0.1:1", "cannot reach the Ray cluster at 127.0.0.1:1"),
        ("ray://127.0.0.1:1", "cannot reach the Ray cluster at ray://127.0.0.1:1"),
        ("nowhere", "expected auto, HOST:PORT or ray://HOST:PORT"),
    ],
)
def test_an_address_where_no_cluster_answers_fails_fast(tmp_path, capsys, address, message) -> None:
    pytest.importorskip("ray", reason="the ray backend needs Ray (the cluster extra)")
    out = tmp_path / "mc"
    argv = ["montecarlo", "--episodes", "1", "--backend", "ray", "--address", address]
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()  # refused before anything is written


def test_a_missing_ray_says_how_to_install_it(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray: ImportError
    out = tmp_path / "mc"
    assert main(["montecarlo", "--episodes", "1", "--backend", "ray", "--out", str(out)]) == 2
    assert "pip install 'qp-psdapf[cluster]'" in capsys.readouterr().err
    assert not out.exists()


def test_an_interrupted_command_says_how_to_resume(tmp_path, capsys, monkeypatch) -> None:
    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr("qp_psdapf.cli.montecarlo.run_montecarlo", interrupted)
    assert main(["montecarlo", "--episodes", "3", "--out", str(tmp_path / "mc")]) == 130
    assert "--resume" in capsys.readouterr().err
