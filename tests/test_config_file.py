"""The run's TOML file: ``qp-psdapf config``, ``--config``, precedence, the copy and run.json."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from qp_psdapf.cli import build_parser, main
from qp_psdapf.cli.config_file import ConfigFileError, RunFile, load_run_file, parse_run_file
from qp_psdapf.cli.config_render import render_markdown, render_toml
from qp_psdapf.cli.config_schema import (
    EXCLUDED,
    OWNERS,
    entries,
    file_keys,
    table_class,
    table_entries,
)
from qp_psdapf.cli.sim_args import (
    apply_config_file,
    controller_config,
    scenario_options,
    sim_config,
)
from qp_psdapf.core.exceptions import ConfigError, InputFileError
from qp_psdapf.human.tracking import TrackerConfig
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.config import SimConfig
from qp_psdapf.sim.scenarios import ScenarioOptions

SHORT = ["--methods", "qp_psdapf", "--duration", "1", "--no-figures"]


def write(tmp_path: Path, text: str, name: str = "run.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_printed_defaults_read_back_as_exactly_the_defaults(capsys, tmp_path) -> None:
    assert main(["config"]) == 0
    text = capsys.readouterr().out
    run = load_run_file(write(tmp_path, text))
    assert run == RunFile()
    assert run.controller == ControllerConfig()
    assert run.sim == SimConfig()
    assert run.options == ScenarioOptions()
    assert (run.scenario, run.seed, run.methods, run.oracle) == (None, 0, None, True)
    # every default with its unit, as a TOML comment
    assert "d_min = 0.05  # [m]" in text
    assert "latency = 0.033  # [s]" in text
    assert "[controller.separation]" in text and "[perception]" in text


def test_a_changed_configuration_round_trips(tmp_path) -> None:
    face = write(tmp_path, "x", "face.csv")
    base = ControllerConfig()
    run = RunFile(
        controller=dataclasses.replace(
            base,
            psych="paper",
            tracker=None,
            separation=dataclasses.replace(base.separation, d_min=0.07),
            solver=dataclasses.replace(base.solver, osqp_options={"rho": 0.2, "verbose": False}),
        ),
        sim=SimConfig(latency=0.05, dropout=0.3, dropout_start=1.5, physics=False),
        options=ScenarioOptions(face_csv=face, hand_speed=1.2, direction="left", duration=2.0),
        scenario="strike",
        seed=7,
        methods=("qp_psdapf", "mink_ca"),
        oracle=False,
    )
    text = render_toml(run)
    assert "tracker = false" in text
    assert parse_run_file(text, tmp_path / "again.toml") == run


def test_every_field_is_a_key_with_a_description() -> None:
    keys = {(e.table, e.name) for e in entries()}
    assert ("controller", "method") not in keys  # the methods come from `methods`
    assert ("controller.separation", "d_min") in keys
    assert ("perception", "outlier_rate") in keys and ("person", "hand_speed") in keys
    for entry in entries():
        assert entry.description, entry
    tables = table_entries()
    for owner, cls in OWNERS.items():  # every field a key (or a sub-table), once
        found = [e.name for e in entries() if e.owner == owner and not e.path]
        nested = [t.split(".")[1] for t in tables if owner == "controller" and t.count(".") == 1]
        assert sorted(found + nested) == sorted(file_keys(cls)), owner
    for table in tables:
        if table.startswith("controller."):
            names = {e.name for e in tables[table]} | {
                t.rpartition(".")[2] for t in tables if t.rpartition(".")[0] == table
            }
            assert names == set(file_keys(table_class(table))), table
    assert (TrackerConfig, "max_speed") not in EXCLUDED


def test_config_out_and_markdown(tmp_path, capsys) -> None:
    out = tmp_path / "defaults.toml"
    assert main(["config", "--out", str(out)]) == 0
    assert load_run_file(out) == RunFile()
    assert main(["config", "--markdown"]) == 0
    markdown = capsys.readouterr().out
    assert markdown == render_markdown()
    assert "| `d_min` | `0.05` | m |" in markdown


def test_config_check_prints_the_complete_configuration(tmp_path, capsys) -> None:
    path = write(tmp_path, "[controller.separation]\nd_min = 0.08\n")
    assert main(["config", "--check", str(path)]) == 0
    text = capsys.readouterr().out
    assert "d_min = 0.08" in text and "latency = 0.033" in text
    assert parse_run_file(text).controller.separation.d_min == 0.08


def test_an_unknown_key_names_the_key_its_table_and_the_valid_ones(tmp_path) -> None:
    path = write(tmp_path, "seed = 1\n\n[controller]\ndt = 0.01\ndtt = 0.02\n")
    with pytest.raises(ConfigFileError) as caught:
        load_run_file(path)
    message = str(caught.value)
    assert message.startswith(f"{path}:5: [controller] dtt: unknown key")
    assert "did you mean 'dt'?" in message and "valid keys: dt, damper_gain" in message
    assert isinstance(caught.value, ConfigError) and isinstance(caught.value, InputFileError)
    with pytest.raises(ConfigError, match=r"top level controler: .*did you mean 'controller'"):
        parse_run_file("[controler]\ndt = 1\n")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[perception]\nlatency = "fast"\n', "[perception] latency: must be a number"),
        ("[perception]\nlatency = -1\n", "[perception] latency: --latency must be >= 0"),
        ("[controller]\nmax_separation_rows = 1.5\n", "max_separation_rows: must be an integer"),
        ('[controller]\npsych = "papr"\n', "psych: must be one of 'distance', 'paper'"),
        ("[controller]\ntracker = 1\n", "tracker: must be a table ([controller.tracker]) or"),
        ("[controller.psdapf]\np_min = 0.35\n", "[controller.psdapf] p_min: PsdapfConfig: need"),
        ("[controller.human_frame]\nleft = [1.0, 0.0]\n", "left: must be an array of 3"),
        ("[simulation]\nphysics = 1\n", "[simulation] physics: must be true or false"),
        ("seed = -1\n", "top level seed: must be >= 0"),
        ('methods = ["qp"]\n', "top level methods: unknown method(s) qp"),
        ('[scenario]\ndirection = "lft"\n', "[scenario] direction: --direction must be one of"),
        ('[person]\nface_csv = "nowhere.csv"\n', "[person] face_csv: --face-csv"),
        ('scenario = "head_turn"\n', 'the scenario is named in it: [scenario] name = "..."'),
    ],
)
def test_a_wrong_type_or_a_refused_value_names_the_key(text, message) -> None:
    with pytest.raises(ConfigError) as caught:
        parse_run_file(text, "run.toml")
    assert message in str(caught.value)


def test_values_refused_together_name_the_table() -> None:
    text = "[controller.psdapf]\np_min = 0.35\np_max = 0.4\np_d = 0.2\n"
    with pytest.raises(ConfigError, match=r"run.toml:1: \[controller.psdapf\]: .*p_d must be"):
        parse_run_file(text, "run.toml")


def test_bad_toml_and_a_missing_file_are_input_file_errors(tmp_path) -> None:
    with pytest.raises(ConfigFileError) as caught:
        parse_run_file("seed = 0\n[controller\n", "run.toml")
    assert caught.value.line == 2 and "not valid TOML" in str(caught.value)
    with pytest.raises(InputFileError, match="no such file"):
        load_run_file(tmp_path / "absent.toml")


def test_relative_paths_are_relative_to_the_file(tmp_path) -> None:
    (tmp_path / "data").mkdir()
    write(tmp_path / "data", "x", "face.csv")
    run = load_run_file(write(tmp_path, '[person]\nface_csv = "data/face.csv"\n'))
    assert run.options.face_csv == tmp_path / "data" / "face.csv"


FILE = """\
seed = 5
methods = ["qp_psdapf", "mink_ca"]
oracle = false
[scenario]
name = "head_turn"
direction = "left"
[person]
hand_speed = 0.8
[perception]
latency = 0.05
outlier_rate = 0.1
[controller]
psych = "paper"
[controller.separation]
d_min = 0.06
"""


def _resolved(argv: list[str]) -> tuple:
    args = build_parser().parse_args(argv)
    apply_config_file(args, ("facial", "head_turn", "strike"))
    return args, sim_config(args), controller_config(args), scenario_options(args)


def test_the_file_fills_in_what_the_flags_leave_out(tmp_path) -> None:
    args, sim, config, options = _resolved(["compare", "--config", str(write(tmp_path, FILE))])
    assert (args.scenario, args.seed, args.methods) == ("head_turn", 5, "qp_psdapf,mink_ca")
    assert args.no_oracle
    assert (sim.latency, sim.outlier_rate, sim.position_noise) == (0.05, 0.1, 0.003)
    assert config.psych == "paper" and config.separation.d_min == 0.06
    assert (options.hand_speed, options.direction, options.aim) == (0.8, "left", "gripper")


def test_explicit_flags_win_over_the_file(tmp_path) -> None:
    flags = ["--scenario", "strike", "--seed", "2", "--methods", "apf", "--latency", "0.07"]
    flags += ["--psych", "distance", "--hand-speed", "1.5", "--direction", "above"]
    args, sim, config, options = _resolved(
        ["compare", "--config", str(write(tmp_path, FILE)), *flags]
    )
    assert (args.scenario, args.seed, args.methods) == ("strike", 2, "apf")
    assert sim.latency == 0.07 and sim.outlier_rate == 0.1  # the flag, and the file elsewhere
    assert config.psych == "distance" and config.separation.d_min == 0.06
    assert (options.hand_speed, options.direction) == (1.5, "above")


def test_without_a_file_the_defaults_hold() -> None:
    args, sim, config, options = _resolved(["compare", "--scenario", "facial"])
    assert (args.seed, args.methods, args.no_oracle) == (0, None, False)
    assert sim == SimConfig() and config == ControllerConfig() and options == ScenarioOptions()


def test_compare_copies_the_file_and_run_json_records_the_run(tmp_path) -> None:
    config = write(tmp_path, FILE.replace('methods = ["qp_psdapf", "mink_ca"]\n', ""))
    out = tmp_path / "out"
    assert main(["compare", "--config", str(config), *SHORT, "--out", str(out)]) == 0
    assert (out / "config.toml").read_text() == config.read_text()
    record = json.loads((out / "run.json").read_text())
    assert record["scenario"] == "head_turn" and record["seed"] == 5
    assert record["config_file"] == str(config.resolve())
    assert record["config"]["psych"] == "paper"
    assert record["config"]["separation"]["d_min"] == 0.06
    assert record["sim"]["latency"] == 0.05 and record["sim"]["outlier_rate"] == 0.1
    assert record["options"]["hand_speed"] == 0.8 and record["options"]["direction"] == "left"
    assert record["packages"]["mujoco"] and "commit" in record
    # the copy is a run's configuration again, in place ...
    again = ["compare", "--config", str(out / "config.toml"), *SHORT, "--out", str(out)]
    assert main(again) == 0
    assert (out / "config.toml").read_text() == config.read_text()
    # ... and a run without a file leaves none behind
    assert main(["compare", "--scenario", "facial", *SHORT, "--out", str(out)]) == 0
    assert not (out / "config.toml").exists()
    assert json.loads((out / "run.json").read_text())["config_file"] is None


def test_montecarlo_copies_the_file(tmp_path) -> None:
    config = write(tmp_path, '[controller]\npsych = "paper"\n[perception]\nlatency = 0.04\n')
    out = tmp_path / "mc"
    argv = ["montecarlo", "--episodes", "1", "--jobs", "1", "--methods", "mink_ca"]
    argv += ["--duration", "3", "--no-oracle", "--config", str(config), "--out", str(out)]
    assert main(argv) == 0
    assert (out / "config.toml").read_text() == config.read_text()
    record = json.loads((out / "run.json").read_text())
    assert record["scenario"] == "random" and record["first_seed"] == 0
    assert record["config"]["psych"] == "paper" and record["sim"]["latency"] == 0.04
    assert record["config_file"] == str(config.resolve())


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[controller]\ndtt = 1\n", "[controller] dtt: unknown key"),
        ("seed = \n", "not valid TOML"),
        (None, "no such file"),
        ("seed = 1\n", "compare needs a scenario"),
        ('[scenario]\nname = "hed_turn"\n', "[scenario] name: must be one of facial"),
    ],
)
def test_a_bad_config_is_exit_2_and_one_line(text, message, tmp_path, capsys) -> None:
    path = tmp_path / "run.toml" if text is None else write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["compare", "--config", str(path), *SHORT, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()  # refused before anything is written


def test_montecarlo_refuses_a_scenario_it_does_not_run(tmp_path, capsys) -> None:
    path = write(tmp_path, '[scenario]\nname = "head_turn"\n')
    argv = ["montecarlo", "--episodes", "1", "--config", str(path), "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "must be one of random, strike for montecarlo" in capsys.readouterr().err


def test_the_documented_keys_are_the_printed_ones() -> None:
    doc = (Path(__file__).resolve().parents[1] / "docs" / "configuration.md").read_text()
    section = doc.split("<!-- keys: qp-psdapf config --markdown -->\n", 1)[1]
    section = section.split("<!-- end of keys -->", 1)[0]
    assert section.strip() == render_markdown().strip(), (
        "docs/configuration.md is out of date: regenerate its keys section with "
        "`qp-psdapf config --markdown`"
    )
