"""The gait functions give the command line's results for the same inputs, with the same errors."""

import csv
import json
import shutil

import numpy as np
import pytest

import burstcoast as bc

DB64 = "data/2d-64"


@pytest.mark.parametrize("method", ["scan", "fast"])
def test_optimize_is_the_command_line_result(cli, method):
    db = bc.Database.paper()
    found = bc.optimize(db, [1, 3, 5], method=method)
    expected = cli.json("gait", "optimize", "--database", "paper", "--speeds", "1,3,5", "--method", method, "--json")
    assert found.data == expected
    for i, s in enumerate(expected["speeds"]):
        assert found.target[i] == s["target"]
        assert found.burst_coast["cot"][i] == s["burst_coast"]["cot"]
        assert found.continuous["f"][i] == s["continuous"]["f"]
        assert found.worst["delta"][i] == s["worst"]["delta"]


def test_optimize_with_cost_model_and_limits_is_the_command_line_result(cli, root):
    db = bc.Database.load(root / DB64)
    found = bc.optimize(
        db, [2, 3], basal=2e-5, depth=0.001031, muscle_efficiency=0.25, max_frequency=12, min_burst=0.05
    )
    expected = cli.json(
        "gait", "optimize", "--database", DB64, "--speeds", "2,3", "--basal", "2e-5", "--depth", "0.001031",
        "--muscle-efficiency", "0.25", "--max-frequency", "12", "--min-burst", "0.05", "--json",
    )
    assert found.data == expected
    assert "metabolic_cot" in found.burst_coast
    assert np.all(found.burst_coast["f"] <= 12)
    assert found.note


def test_continuous_is_the_command_line_result(cli):
    found = bc.continuous(bc.Database.paper(), [1, 2.5, 4])
    expected = cli.json("gait", "continuous", "--database", "paper", "--speeds", "1,2.5,4", "--json")
    assert found.data == expected
    assert list(found.f) == [s["continuous"]["f"] for s in expected["speeds"]]


def test_assemble_is_the_command_line_gait_and_series(cli, tmp_path):
    gait = bc.assemble("paper", 7.4, 0.32, 4.16, 1.99)
    cli("gait", "assemble", "--database", "paper", "--frequency", "7.4", "--amplitude", "0.32",
        "--upper", "4.16", "--lower", "1.99", "--out", tmp_path)
    assert gait.summary == json.loads((tmp_path / "gait.json").read_text())
    with (tmp_path / "series.csv").open() as f:
        rows = list(csv.reader(f))[1:]
    assert len(rows) == len(gait.series["time"])
    for key, i in (("time", 0), ("velocity", 1), ("distance", 2), ("power", 3)):
        assert list(gait.series[key]) == [float(r[i]) for r in rows]
    assert list(gait.series["bursting"]) == [r[4] == "burst" for r in rows]
    # The burst accelerates, the coast decelerates.
    v, burst = gait.series["velocity"], gait.series["bursting"]
    dv = np.diff(v)
    assert np.all(dv[burst[:-1] & burst[1:]] > 0) and np.all(dv[~burst[:-1] & ~burst[1:]] < 0)


def test_speed_is_the_command_line_scan(cli, tmp_path):
    scan = bc.speed("paper", basal=6.36e-5, muscle_efficiency=0.25, out=tmp_path)
    expected = cli.json("gait", "speed", "--database", "paper", "--basal", "6.36e-5", "--muscle-efficiency", "0.25", "--json")
    assert scan.data == expected
    assert json.loads((tmp_path / "speed.json").read_text()) == expected


def test_fit_is_the_command_line_fit(cli, root, tmp_path):
    laws = bc.fit(bc.Database.load(root / DB64))
    expected = json.loads(cli("database", "fit", DB64, "--out", tmp_path).stdout)
    del expected["out"]
    assert laws == expected
    assert 0 < laws["r_squared"] <= 1


def test_fit_of_a_build_not_assembled_yet_is_the_command_line_fit(cli, root, tmp_path):
    # Three finished bursts of the 3D build, as a build still running holds them.
    build = tmp_path / "build"
    (build / "cases").mkdir(parents=True)
    shutil.copy(root / "data/3d-50/sweep.toml", build / "sweep.toml")
    for entry in ("burst-f10-a0.22", "burst-f14-a0.18", "burst-f2-a0.18"):
        shutil.copytree(root / "data/3d-50/cases" / entry, build / "cases" / entry)
    with pytest.warns(RuntimeWarning, match="fitting the 3 of its 40 bursts"):
        laws = bc.fit(build)
    expected = json.loads(cli("database", "fit", build, "--out", tmp_path / "fit").stdout)
    del expected["out"]
    assert laws == expected
    assert (laws["bursts"], laws["grid_bursts"], laws["dimension"]) == (3, 40, 3)


def test_fit_with_out_writes_the_command_line_files(cli, root, tmp_path):
    laws = bc.fit(bc.Database.load(root / DB64), out=tmp_path / "py")
    cli("database", "fit", DB64, "--out", tmp_path / "cli")
    assert laws["out"] == str(tmp_path / "py")
    for name in ("fit_cases.csv", "fit_series.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()


def test_report_writes_the_command_line_page(cli, root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    page = bc.report(bc.Database.load(DB64), tmp_path / "py", speeds=[1, 3])
    cli("report", DB64, "--out", tmp_path / "cli", "--speeds", "1,3")
    assert page == tmp_path / "py" / "index.html"
    ours, theirs = (
        json.loads((tmp_path / d / "report.json").read_text().replace(str(tmp_path / d), "OUT"))
        for d in ("py", "cli")
    )
    assert ours == theirs
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())


def test_database_tables(root):
    db = bc.Database.load(root / DB64)
    assert db.fish["dimension"] == 2
    bursts = db.bursts
    assert len(bursts["frequency"]) == 40
    assert np.all(bursts["terminal_velocity"] > 0)
    assert db.name and db.source.endswith("2d-64")


@pytest.mark.parametrize(
    "call, args, exception",
    [
        (lambda: bc.optimize("paper", [3], max_frequency=-1), ["gait", "optimize", "--database", "paper", "--speeds", "3", "--max-frequency=-1"], bc.InvalidInput),
        (lambda: bc.optimize("paper", [-3]), ["gait", "optimize", "--database", "paper", "--speeds=-3"], bc.InvalidInput),
        (lambda: bc.continuous("no/such/database", [3]), ["gait", "continuous", "--database", "no/such/database", "--speeds", "3"], bc.DataError),
        (lambda: bc.assemble("paper", 7.4, 0.32, 40, 1.99), ["gait", "assemble", "--database", "paper", "--frequency", "7.4", "--amplitude", "0.32", "--upper", "40", "--lower", "1.99"], bc.InvalidInput),
        (lambda: bc.optimize("paper", [3], muscle_efficiency=2), ["gait", "optimize", "--database", "paper", "--speeds", "3", "--muscle-efficiency", "2"], bc.InvalidInput),
        (lambda: bc.speed("paper", basal="bogus"), ["gait", "speed", "--database", "paper", "--basal", "bogus"], bc.InvalidInput),
    ],
)
def test_errors_carry_the_command_line_message(cli, call, args, exception):
    with pytest.raises(exception) as raised:
        call()
    assert str(raised.value) == cli.error(*args)
    assert isinstance(raised.value, bc.BurstcoastError)


def test_empty_and_non_finite_inputs_are_refused():
    with pytest.raises(bc.InvalidInput, match="speeds"):
        bc.continuous("paper", [])
    with pytest.raises(bc.InvalidInput, match="speeds"):
        bc.optimize("paper", [])
    with pytest.raises(bc.InvalidInput, match="max_power: nan"):
        bc.optimize("paper", [3], max_power=float("nan"))
    with pytest.raises(bc.InvalidInput, match="basal: True"):
        bc.optimize("paper", [3], basal=True)


def test_the_assembled_gait_keeps_its_thresholds_as_given():
    gait = bc.assemble("paper", 7.4, 0.32, 4.16, 1.99)
    assert gait.summary["upper"] == 4.16 and gait.summary["lower"] == 1.99


def test_unknown_method_and_option_are_refused():
    with pytest.raises(bc.InvalidInput, match="method"):
        bc.optimize("paper", [3], method="grid")
    with pytest.raises(bc.InvalidInput, match="unknown field `colour`"):
        bc.speed("paper", colour=1.0)


def test_the_example_script_runs(root, tmp_path):
    pytest.importorskip("matplotlib")
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, str(root / "examples" / "gaits.py"), str(tmp_path / "gaits.png")],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "gaits.png").stat().st_size > 10_000
    rows = [line.split() for line in done.stdout.splitlines() if line.strip().endswith("%")]
    assert len(rows) == 9
    assert all(0 < float(r[-1].rstrip("%")) < 100 for r in rows)
