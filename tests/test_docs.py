"""Every command block of the README and docs/ is checked: a user copies them.

- ``highway-sumo ...`` lines are parsed by the command line's own parser (placeholders such as
  ``[--seed S]`` are dropped and ``a|b`` alternatives take the first), and the shipped config names
  they use must exist;
- ``python scripts/X.py`` lines name a script that exists and flags its ``--help`` lists (those after a
  ``--`` belong to the command the script wraps);
- the install-and-test line is the one CI runs (``.ci/run``);
- the fcdReplay lines find SUMO's script where they say;
- Python blocks run, in a fresh process in an empty folder (a block that defines test functions
  has them called).
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from highway_sumo.cli import build_parser
from highway_sumo.config import config_path

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def blocks(language: str) -> list[tuple[str, str]]:
    """(page, text) of every fenced block of ``language``."""
    found = []
    for page in PAGES:
        for text in re.findall(rf"```{language}\n(.*?)```", page.read_text(), flags=re.S):
            found.append((page.relative_to(REPO).as_posix(), text))
    return found


def commands() -> list[tuple[str, str]]:
    """Lines of the bash blocks, and commands quoted inline (`highway-sumo ...`, `python scripts/...`)."""
    out = []
    for page in PAGES:
        prose = re.sub(r"```.*?```", "", page.read_text(), flags=re.S).replace("\n", " ")
        for span in re.findall(r"`((?:highway-sumo|python scripts/)[^`]*)`", prose):
            out.append((page.relative_to(REPO).as_posix(), span.strip()))
    for page, text in blocks("bash"):
        for line in text.replace("\\\n", " ").splitlines():
            line = re.sub(r"(^|\s)#.*$", "", line).strip()  # a trailing comment
            if line:
                out.append((page, line))
    return out


def _as_invoked(line: str) -> list[str]:
    """A documented command line as a user would type it, placeholders dropped."""
    line = re.sub(r"\[[^\]]*\]", " ", line)
    return [word.split("|")[0] for word in shlex.split(line)]


CLI_LINES = [(p, c) for p, c in commands() if c.startswith("highway-sumo ")]
SCRIPT_LINES = [(p, c) for p, c in commands() if c.startswith("python scripts/")]


def test_the_pages_have_commands():
    assert len(CLI_LINES) >= 15 and SCRIPT_LINES


@pytest.mark.parametrize("page, line", CLI_LINES)
def test_cli_lines_parse(page, line):
    words = _as_invoked(line)
    if len(words) == 2:  # a command named in prose ("see `highway-sumo replay`"): it must exist
        assert words[1] in build_parser()._subparsers._group_actions[0].choices, f"{page}: {line}"
        return
    args = build_parser().parse_args(words[1:])  # argparse exits on a flag it does not know
    if args.command in ("train",) and not Path(args.config).suffix:
        config_path(args.config, "agent")
    if args.command == "experiment":
        config_path(args.config, "experiments")
    for name in getattr(args, "family", None) or []:
        config_path(name, "scenarios")


def test_script_lines_name_scripts_and_flags_that_exist():
    for page, line in SCRIPT_LINES:
        words = _as_invoked(line)
        script = REPO / words[1]
        assert script.exists(), f"{page}: {words[1]} does not exist"
        own = words[2:words.index("--")] if "--" in words else words[2:]  # after "--": a wrapped command's
        flags = [w for w in own if w.startswith("--")]
        if flags:
            helped = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True,
                                    timeout=120, cwd=REPO)
            for flag in flags:
                assert flag in helped.stdout, f"{page}: {words[1]} has no flag {flag}"


def test_the_readme_test_command_is_what_ci_runs():
    readme_tests = [c for p, c in commands() if p == "README.md" and "pytest" in c]
    command = ("python3 -m venv .venv && .venv/bin/pip install -e '.[test]' && "
               ".venv/bin/pytest -q -n auto --dist worksteal")
    assert readme_tests == [command]
    assert command in (REPO / ".ci" / "run").read_text()


def test_the_fcdreplay_lines_find_sumo_tools():
    lines = [c for p, c in commands() if "SUMO_HOME" in c]
    assert any(c.startswith("export SUMO_HOME=") for c in lines)
    home = subprocess.run([sys.executable, "-c", "import sumo; print(sumo.SUMO_HOME)"], capture_output=True,
                          text=True, check=True).stdout.strip()
    script = Path(home) / "tools" / "fcdReplay.py"
    helped = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=60,
                            env={"SUMO_HOME": home, "PATH": "/usr/bin:/bin"})
    assert helped.returncode == 0 and "--fcd-files" in helped.stdout


@pytest.mark.parametrize("page, code", blocks("python"))
def test_python_blocks_run(page, code, tmp_path):
    if "runs/my_run" in code:
        pytest.skip("names a user's own run folder; the same helper runs in examples/test_my_driver.py")
    calls = "".join(f"\n{name}()" for name in re.findall(r"^def (test_\w+)\(", code, flags=re.M))
    proc = subprocess.run([sys.executable, "-c", code + calls], capture_output=True, text=True, cwd=tmp_path,
                          timeout=300)
    assert proc.returncode == 0, f"{page}:\n{proc.stderr[-2000:]}"
