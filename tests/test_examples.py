"""Each script of examples/ runs for a few hundred steps, as a user would start it."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {
    "sb3_dqn.py": ["--steps", "300"],
    "sb3_ppo_subproc.py": ["--steps", "256", "--envs", "2"],
    "maskable_ppo.py": ["--steps", "256"],
    "record_video.py": ["--episodes", "1", "--seconds", "10"],
}
PYTEST_EXAMPLES = ["test_my_driver.py"]  # a user's own test file: run by pytest, as a user would


def test_every_example_is_tested():
    assert {p.name for p in (ROOT / "examples").glob("*.py")} == set(EXAMPLES) | set(PYTEST_EXAMPLES)


@pytest.mark.parametrize("name", PYTEST_EXAMPLES)
def test_pytest_example_passes(name, tmp_path):
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(ROOT / "examples" / name)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert " passed" in done.stdout


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_runs(name, tmp_path):
    args = [*EXAMPLES[name]] + (["--out", str(tmp_path / "out")] if name in ("sb3_dqn.py", "record_video.py") else [])
    done = subprocess.run([sys.executable, str(ROOT / "examples" / name), *args], capture_output=True, text=True,
                          cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    if name == "record_video.py":
        assert list((tmp_path / "out").glob("*.mp4"))
