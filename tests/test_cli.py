"""The command line as a user runs it: real processes, one-line errors."""

import json
import subprocess
import sys

import pytest

from highway_sumo.cli import main
from highway_sumo.errors import SumoError


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "highway_sumo.cli", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_episode_of_the_reference_model_prints_a_summary(tmp_path):
    out = tmp_path / "summary.json"
    proc = run_cli("episode", "--policy", "reference", "--episodes", "1", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "mean_speed" in proc.stdout
    row = json.loads(out.read_text())[0]
    assert row["policy"] == "reference" and row["steps"] == 100


def test_bad_config_key_is_one_line_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("traffic:\n  vehicles_per_lan: 3\n")
    proc = run_cli("episode", "--config", str(bad))
    assert proc.returncode == 2
    assert "traffic.vehicles_per_lan: unknown key" in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_missing_libsumo_is_a_clear_error(monkeypatch):
    from highway_sumo.sim import session

    monkeypatch.setitem(sys.modules, "libsumo", None)  # import libsumo now raises ImportError
    with pytest.raises(SumoError, match="libsumo cannot be imported.*pip install"):
        session.SumoSession()


def test_missing_sumo_binary_is_a_clear_error(monkeypatch, tmp_path):
    import sumo

    from highway_sumo.sim import sumo_files

    monkeypatch.setattr(sumo, "SUMO_HOME", str(tmp_path))
    with pytest.raises(SumoError, match="netconvert.*missing"):
        sumo_files.sumo_binary("netconvert")


def test_replay_of_a_truncated_fcd_is_one_line_error(tmp_path):
    cut = tmp_path / "cut.xml"
    cut.write_text('<fcd-export>\n    <timestep time="0.00">\n        <vehicle id="ego" x="1.0" y="2.0"')
    proc = run_cli("replay", str(cut), "--no-animation")
    assert proc.returncode == 2 and "cut.xml: truncated" in proc.stderr and "Traceback" not in proc.stderr


def test_evaluate_set_takes_key_value_pairs(tmp_path):
    proc = run_cli("evaluate", "--policy", "reference", "--set", "traffic.density", "--out", str(tmp_path))
    assert proc.returncode == 2 and "expected KEY=VALUE" in proc.stderr and "Traceback" not in proc.stderr
    proc = run_cli("evaluate", "--policy", "reference", "--episodes", "1", "--set", "traffic.vehicles=3",
                   "--set", "simulation.episode_s=3", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "episodes.csv").read_text().count("\n") == 2


def test_fixed_policies_and_bad_configs_do_not_wait_for_torch(tmp_path):
    """torch and torchrl take seconds to import: evaluating the reference, its bad inputs and a bad
    training config are answered without them (a fresh interpreter, so the suite's own imports do not count)."""
    code = ("import runpy, sys\n"
            "sys.argv = ['highway-sumo'] + sys.argv[1:]\n"
            "try:\n    runpy.run_module('highway_sumo.cli', run_name='__main__')\n"
            "except SystemExit as exit:\n"
            "    print('exit', exit.code, 'torch' in sys.modules, 'torchrl' in sys.modules)\n")
    for args, code_expected in [(["evaluate", "--policy", "reference", "--episodes", "1", "--set", "simulation.episode_s=2",
                                  "--out", str(tmp_path / "ev"), "--no-progress"], 0),
                                (["scenarios", "--family", "no_such_family"], 2),
                                (["train", "--config", str(tmp_path / "missing.yaml")], 2)]:
        proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)
        assert proc.stdout.strip().splitlines()[-1] == f"exit {code_expected} False False", (args, proc.stderr[-2000:])


def test_version():
    proc = run_cli("--version")
    assert proc.returncode == 0 and proc.stdout.startswith("highway-sumo ")


@pytest.mark.parametrize("command", [["episode", "--episodes", "0"], ["episode", "--episodes", "-1"],
                                     ["evaluate", "--policy", "reference", "--episodes", "0"],
                                     ["evaluate", "--policy", "reference", "--episodes", "-1"]])
def test_episode_counts_below_one_are_one_line_errors(command, capsys):
    assert main(command) == 2
    err = capsys.readouterr().err
    assert "at least one episode" in err and "Traceback" not in err


def test_the_shipped_best_model_drives_a_test_episode(tmp_path, capsys):
    """models/best is a run folder this version reads: its config, its network, a held-out episode."""
    from pathlib import Path

    best = Path(__file__).resolve().parents[1] / "models" / "best"
    assert main(["evaluate", "--policy", str(best), "--episodes", "1", "--out", str(tmp_path), "--no-progress"]) == 0
    assert (tmp_path / "episodes.csv").exists()
    # another scenario by its shipped name, as for the reference
    assert main(["evaluate", "--policy", str(best), "--config", "dense", "--episodes", "1", "--out",
                 str(tmp_path / "dense"), "--no-progress"]) == 0
    assert "ddqn_best" in (best / "config.yaml").read_text()


def test_select_and_model_errors_are_one_line(capsys):
    """select on a run that kept no candidates or with no network to average, --model of a file the
    run lacks or of a fixed policy."""
    from pathlib import Path

    best = str(Path(__file__).resolve().parents[1] / "models" / "best")
    for command, message in [(["select", best, "--episodes", "2"], "holds no candidate networks"),
                             (["select", best, "--episodes", "2", "--ensemble", "0"], "at least one network"),
                             (["evaluate", "--policy", best, "--model", "missing.pt"], "missing.pt does not exist"),
                             (["evaluate", "--policy", "reference", "--model", "model.pt"], "not of the reference")]:
        assert main(command) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_scenarios_command_tables_and_replayable_fcd(tmp_path):
    out = tmp_path / "scen"
    proc = run_cli("scenarios", "--policy", "reference", "--policy", "idle", "--family", "stopped_vehicle",
                   "--samples", "2", "--out", str(out), "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert "stopped_vehicle" in proc.stdout and "pass_rate" in proc.stdout
    assert (out / "families.csv").exists() and (out / "samples.csv").exists()
    failed = sorted((out / "fcd" / "idle").glob("*.xml"))  # IDLE runs into the stopped car
    assert [f.name for f in failed] == ["stopped_vehicle_0000.xml", "stopped_vehicle_0001.xml"]
    assert not (out / "fcd" / "reference").exists() or not list((out / "fcd" / "reference").glob("*.xml"))
    replayed = run_cli("replay", str(failed[0]), "--no-animation", "--out", str(tmp_path / "replay"))
    assert replayed.returncode == 0, replayed.stderr
    assert "collision: True" in replayed.stdout


@pytest.mark.parametrize("args, message", [
    (["--family", "nope"], "'nope' is neither a scenario file nor a shipped scenario"),
    (["--samples", "0"], "--samples 0: must be between 1"),
    (["--policy", "no/such/run"], "not a run folder"),
])
def test_scenarios_errors_are_one_line(args, message, tmp_path, capsys):
    assert main(["scenarios", *args, "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_evaluate_gives_each_scenario_its_own_default_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    short = ["--episodes", "1", "--no-progress", "--set", "simulation.episode_s=3", "--set", "traffic.vehicles=4"]
    assert main(["evaluate", "--policy", "reference", *short]) == 0
    assert main(["evaluate", "--policy", "reference", "--config", "dense", *short]) == 0
    folders = sorted(p.name for p in (tmp_path / "runs" / "reference").iterdir())
    assert folders == ["evaluation_dense_simulation.episode_s=3_traffic.vehicles=4",
                       "evaluation_simulation.episode_s=3_traffic.vehicles=4"]
