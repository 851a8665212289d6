"""The benchmark and analysis scripts still run against the current API (tiny sizes: behaviour, not speed)."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


@pytest.mark.parametrize("script,args", [
    ("bench_env.py", ["--seconds", "1", "--highway-env-seconds", "1"]),
    ("start_braking.py", ["--seeds", "2"]),
    ("bench_fcd.py", ["--seconds", "5", "--vehicles-per-lane", "2"]),
    ("bench_train.py", ["--frames", "300", "--episodes", "3"]),
    ("soak.py", ["--resets", "4", "--every", "2"]),
])
def test_script_runs(script, args):
    proc = subprocess.run([sys.executable, str(SCRIPTS / script), *args], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip()


def test_critical_table(tmp_path):
    import shutil

    import pandas as pd

    run = tmp_path / "best"
    # the shipped files only: a local evaluation_*/scenarios_* beside them would be reused by the script
    shutil.copytree(SCRIPTS.parent / "models" / "best", run, ignore=shutil.ignore_patterns("evaluation*", "scenarios*"))
    out = tmp_path / "table"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "critical_table.py"), "--row", f"best={run}", "--episodes", "2",
                           "--samples", "1", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    families = pd.read_csv(out / "families.csv")
    assert set(families["row"]) == {"reference", "best"} and len(families) == 14
    assert pd.read_csv(out / "paper.csv")["episodes"].tolist() == [2, 2]
    assert (run / "evaluation_development" / "episodes.csv").exists() and "## Critical scenarios" in proc.stdout
