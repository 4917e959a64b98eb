"""Runs from Python write what the command line writes, stop on Ctrl-C and resume to the same bytes."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import burstcoast as bc

# Timing fields differ between any two runs.
WALL = {"wall_time_s", "ns_per_cell_step"}


def cylinder(cells=(48, 24), end_time=3.0, checkpoint_interval=20):
    """A cylinder at Re 100 in a slip channel: the example case at a resolution sized for tests."""
    return {
        "dimension": 2,
        "end_time": end_time,
        "fluid": {"density": 1000.0, "viscosity": 1.2e-5},
        "grid": {"cells": list(cells), "cell_size": 0.288 / cells[0]},
        "boundaries": {
            "x_low": {"type": "inflow", "velocity": [0.05, 0.0]},
            "x_high": {"type": "outflow"},
            "y_low": {"type": "slip"},
            "y_high": {"type": "slip"},
        },
        "bodies": [{"shape": "circle", "centre": [0.072, 0.0725], "radius": 0.012}],
        "output": {"field_interval": end_time / 2, "checkpoint_interval": checkpoint_interval},
        "reference": {"velocity": 0.05, "length": 0.024, "average_from": end_time / 2},
    }


def summary_without_wall(path):
    data = json.loads(path.read_text())
    return {k: v for k, v in data.items() if k not in WALL and k != "case"}


def test_flow_run_from_a_dict_is_the_command_line_run(cli, tmp_path):
    result = bc.run(cylinder(), tmp_path / "py")
    cli("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "forces.csv").read_bytes() == (tmp_path / "cli" / "forces.csv").read_bytes()
    assert summary_without_wall(tmp_path / "py" / "summary.json") == summary_without_wall(tmp_path / "cli" / "summary.json")
    assert result.kind == "flow"
    back = bc.load_run(tmp_path / "cli")
    assert set(back.columns) == set(result.columns)
    for name, column in result.columns.items():
        np.testing.assert_array_equal(column, back[name])
    assert result["step"][-1] == result.summary["steps"]
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    drop = WALL | {"case"}
    assert {k: v for k, v in result.summary.items() if k not in drop} == {
        k: v for k, v in cli_summary.items() if k not in drop
    }


def test_swimming_run_from_a_file_is_the_command_line_run(cli, root, tmp_path):
    case = tmp_path / "coast.toml"
    case.write_text((root / "examples" / "coast.toml").read_text().replace("duration = 1.5", "duration = 0.03"))
    result = bc.run(case, tmp_path / "py")
    cli("run", case, "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "samples.csv").read_bytes() == (tmp_path / "cli" / "samples.csv").read_bytes()
    assert result.kind == "swim"
    assert result.comment.startswith("burstcoast swimming run")
    assert result["time_s"][-1] == pytest.approx(result.summary["time_s"], rel=1e-9)
    assert np.all(np.diff(result["time_s"]) > 0)


@pytest.fixture
def ctrl_c_raises():
    """SIGINT raising KeyboardInterrupt, as in an interactive session (Python leaves it ignored when
    it starts ignored, as in a background job)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


# A run that outlasts the interruptions below by a wide margin (about 6 s on one core of the
# project's machine; 12 s of simulated time took 1.2 s, too close to the 1.5 s timer).
LONG = {"cells": (144, 72), "end_time": 60.0, "checkpoint_interval": 100}


def test_ctrl_c_stops_the_run_and_resume_finishes_it_to_the_same_bytes(cli, tmp_path, ctrl_c_raises):
    case = cylinder(**LONG)
    started = time.monotonic()
    timer = threading.Timer(1.5, os.kill, args=(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt), pytest.warns(RuntimeWarning, match="resume=True"):
        bc.run(case, tmp_path / "py")
    timer.join()
    assert time.monotonic() - started < 30, "the run did not stop soon after Ctrl-C"
    assert not (tmp_path / "py" / "summary.json").exists()
    assert any((tmp_path / "py" / "checkpoints").iterdir())
    with pytest.raises(bc.InvalidInput, match="already holds a run"):
        bc.run(case, tmp_path / "py")
    bc.run(case, tmp_path / "py", resume=True)
    cli("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "forces.csv").read_bytes() == (tmp_path / "cli" / "forces.csv").read_bytes()


def test_a_run_in_another_thread_stops_on_its_cancel_event(cli, tmp_path):
    case = cylinder(**LONG)
    cancel = threading.Event()
    raised = []

    def work():
        try:
            bc.run(case, tmp_path / "py", cancel=cancel)
        except BaseException as e:  # noqa: BLE001 - the test inspects whatever the thread raised
            raised.append(e)

    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(1.0)
    assert worker.is_alive(), "the run finished before it could be cancelled"
    cancel.set()
    worker.join(timeout=30)
    assert not worker.is_alive(), "the run did not stop after its cancel event was set"
    assert len(raised) == 1 and isinstance(raised[0], bc.Cancelled), raised
    assert "resume=True" in str(raised[0])
    finished = bc.run(case, tmp_path / "py", resume=True)
    cli("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "forces.csv").read_bytes() == (tmp_path / "cli" / "forces.csv").read_bytes()
    assert finished.summary["steps"] == finished["step"][-1]


def test_bad_arguments_are_refused_before_anything_is_written(tmp_path):
    with pytest.raises(bc.InvalidInput, match="stop_after"):
        bc.run(cylinder(), tmp_path / "a", stop_after=0)
    with pytest.raises(bc.CaseError, match="fluid.viscosity: None"):
        bc.run({**cylinder(), "fluid": {"density": 1000.0, "viscosity": None}}, tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_stop_after_leaves_a_resumable_run(tmp_path):
    assert bc.run(cylinder(), tmp_path, stop_after=5) is None
    with pytest.raises(bc.DataError):
        bc.load_run(tmp_path)
    finished = bc.run(cylinder(), tmp_path, resume=True)
    assert finished.summary["steps"] == finished["step"][-1]


def test_case_errors_carry_the_command_line_message(cli, tmp_path):
    case = cylinder()
    case["fluid"]["viscosity"] = -1.0
    with pytest.raises(bc.CaseError) as raised:
        bc.run(case, tmp_path / "py")
    message = cli.error("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")
    assert str(raised.value) == message
    assert "viscosity" in message


def test_a_grid_too_large_for_the_machine_is_refused(cli, tmp_path):
    case = cylinder()
    case.update(dimension=3)
    case["grid"] = {"cells": [6400, 3200, 3200], "cell_size": 0.001}
    case["boundaries"].update(z_low={"type": "slip"}, z_high={"type": "slip"})
    case["boundaries"]["x_low"]["velocity"] = [0.05, 0.0, 0.0]
    case["bodies"] = [{"shape": "sphere", "centre": [1.0, 1.0, 1.0], "radius": 0.1}]
    with pytest.raises(bc.CaseError) as raised:
        bc.run(case, tmp_path / "py")
    assert "GiB of memory" in str(raised.value) and "available" in str(raised.value)
    assert str(raised.value) == cli.error("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")


def test_a_different_case_in_the_folder_is_refused(tmp_path):
    bc.run(cylinder(), tmp_path, stop_after=2)
    other = cylinder()
    other["end_time"] = 4.0
    with pytest.raises(bc.InvalidInput, match="another case"):
        bc.run(other, tmp_path, resume=True)


def test_load_run_of_a_folder_without_a_run():
    with pytest.raises(bc.DataError, match="holds no finished run"):
        bc.load_run("/nonexistent/run")


def test_a_gait_run_loads_its_bouts(cli, root, tmp_path):
    case = {
        "fish": {"length": 0.02},
        "kinematics": {"frequency": 10.0, "alpha": 0.11},
        "window": {"cells_per_length": 50, "ahead": 0.5, "behind": 1.5, "half_height": 0.75},
        "run": {"duration": 4.0, "checkpoint_interval": 0.1, "picture_interval": 0.05},
        "gait": {"upper": 0.016, "lower": 0.012, "bouts": 1},
    }
    result = bc.run(case, tmp_path / "py")
    assert result.bouts is not None and len(result.bouts["bout"]) == 1
    assert result.summary["gait"]["bouts_swum"] == 1
    b = {k: v[0] for k, v in result.bouts.items()}
    assert b["start_s"] < b["coast_start_s"] < b["end_s"]
    assert b["estimate_max_m_s"] >= 0.016 and b["estimate_min_m_s"] <= 0.012
    cli("run", tmp_path / "py" / "case.toml", "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "bouts.csv").read_bytes() == (tmp_path / "cli" / "bouts.csv").read_bytes()
