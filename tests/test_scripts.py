"""The benchmark and analysis scripts still run against the current API (tiny sizes: behaviour, not speed)."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


@pytest.mark.parametrize("script,args", [
    ("bench/bench_env.py", ["--seconds", "1", "--highway-env-seconds", "1"]),
    ("bench/bench_cli.py", ["--rounds", "1"]),
    ("bench/start_braking.py", ["--seeds", "2"]),
    ("bench/bench_fcd.py", ["--seconds", "5", "--vehicles-per-lane", "2"]),
    ("bench/bench_train.py", ["--frames", "300", "--episodes", "3"]),
    ("guards/env_fingerprint.py", ["--episodes", "1", "--configs", "paper", "scenario_cut_in"]),
    ("bench/soak.py", ["--resets", "4", "--every", "2"]),
    ("bench/bench_rollout.py", ["--episodes", "2", "--episode-s", "3"]),
    ("bench/bench_rollout.py", ["--scenarios", "--samples", "1", "--family", "cut_in", "--family", "stopped_vehicle"]),
    ("bench/peak_memory.py", ["--every", "0.1", "--", sys.executable, "-c", "import time; time.sleep(0.5)"]),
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
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "critical_table.py"), "--row", f"best={run}", "--episodes", "2",
                           "--samples", "1", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    families = pd.read_csv(out / "families.csv")
    assert set(families["row"]) == {"reference", "best"} and len(families) == 14
    assert pd.read_csv(out / "paper.csv")["episodes"].tolist() == [2, 2]
    assert (run / "evaluation_development" / "episodes.csv").exists() and "## Critical scenarios" in proc.stdout


def test_an_ablation_manifest_trains_what_is_missing_then_tabulates(agent_yaml, tmp_path):
    config = agent_yaml()
    manifest = tmp_path / "round.yaml"
    manifest.write_text(f"runs: {tmp_path / 'runs'}\ntest_episodes: 2\nrows:\n"
                        f"  - label: smoke\n    config: {config.name}\n    seeds: [3]\n")
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "ablation.py"), "--manifest", str(manifest)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "runs" / "smoke_seed3" / "train_summary.json").exists()
    table = (tmp_path / "ablation_table.md").read_text()
    assert "| reference |" in table and "| smoke | 3 |" in table
    again = subprocess.run([sys.executable, str(SCRIPTS / "results" / "ablation.py"), "--manifest", str(manifest)],
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "training smoke" not in again.stdout  # finished runs are reused
    manifest.write_text("rows: []\n")
    bad = subprocess.run([sys.executable, str(SCRIPTS / "results" / "ablation.py"), "--manifest", str(manifest)],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "non-empty list of rows" in bad.stderr and "Traceback" not in bad.stderr


def test_every_shipped_ablation_manifest_names_configs_that_load():
    from highway_sumo.config import load_agent_config, load_yaml

    manifests = sorted((SCRIPTS.parent / "docs" / "results" / "ablation").glob("round_*.yaml"))
    assert manifests
    for manifest in manifests:
        for row in load_yaml(manifest)["rows"]:
            load_agent_config(manifest.parent / row["config"])


def test_bench_recipe_times_each_stage(agent_yaml, tmp_path):
    config = agent_yaml(training={"validation": {"episodes": 2, "every_episodes": 3, "check_episodes": 1,
                                                 "workers": 2}})
    proc = subprocess.run([sys.executable, str(SCRIPTS / "bench" / "bench_recipe.py"), "--config", str(config), "--seed", "3",
                           "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "training" in proc.stdout and "model selection" in proc.stdout and "peak RSS" in proc.stdout
    assert (tmp_path / "run" / "model_validation.json").exists()


def test_network_table(tmp_path):
    import pandas as pd

    out = tmp_path / "networks"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "network_table.py"), "--policy", "reference", "--network", "exit",
                           "--episodes", "2", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    table = pd.read_csv(out / "networks.csv")
    assert table[["policy", "network", "episodes", "arrived"]].values.tolist() == [["reference", "exit", 2, 2]]
    assert (out / "reference" / "exit" / "episodes.csv").exists() and "| reference | exit |" in proc.stdout


def test_the_confirmatory_bars_fail_a_driver_that_brakes(tmp_path):
    """scripts/results/confirmatory_bars.py: a degenerate 'run' (the brake driver) fails the bars it can be judged on."""
    from highway_sumo.evaluation.evaluate import evaluate
    from highway_sumo.evaluation.scenarios import run_scenarios

    short = {"simulation.episode_s": 8.0}
    folders = {name: evaluate(name, episodes=3, out_dir=tmp_path / name, env_overrides=short)[1]
               for name in ("brake", "reference", "tuned_reference")}
    _, samples = run_scenarios(["brake", "reference", "tuned_reference"], scenarios=["queue_end", "cut_in"],
                               samples=2, out_dir=tmp_path / "scenarios")
    # the brake driver stands in for training seed 7: its evaluation names the policy "brake"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "confirmatory_bars.py"), "--run", f"7={folders['brake']}",
                           "--baseline", f"reference={folders['reference']}",
                           "--baseline", f"tuned_reference={folders['tuned_reference']}",
                           "--samples", str(tmp_path / "scenarios" / "samples.csv"), "--seeds-expected", "1",
                           "--out", str(tmp_path / "bars")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    bars = {line.split("|")[1].strip(): line.split("|")[4].strip() for line in proc.stdout.splitlines()
            if line.startswith("| ") and line.split("|")[1].strip()[:1].isdigit()}
    assert bars["2. families"] == "fails" and bars["5. spread"] == "fails"
    assert (tmp_path / "bars" / "seed7" / "episodes.csv").exists() and (tmp_path / "bars" / "samples.csv").exists()


def test_how_close_holds_degenerate_and_reckless_drivers_to_the_bars(tmp_path):
    """The committed development tables: IDLE on the layer misses progress, models/best (weaving) the families,
    and the tuned reference against itself would be no gain."""
    driver = SCRIPTS.parent / "docs" / "results" / "driver"
    base = driver / "development_round4" / "baselines"
    frontier = SCRIPTS.parent / "docs" / "results" / "frontier" / "lookahead_rss"
    out = tmp_path / "how_close.md"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "how_close.py"), "--out", str(out),
                           "--baseline", f"tuned_reference={base / 'tuned_reference' / 'episodes.csv'},"
                                         f"{base / 'samples.csv'},tuned_reference",
                           "--frontier", f"lookahead={frontier / 'episodes.csv'},{frontier / 'samples.csv'}",
                           "--row", f"idle={driver / 'development_idle_layer' / 'caution_false' / 'episodes.csv'}",
                           "--row", f"best={base / 'models_best' / 'episodes.csv'},{base / 'samples.csv'},models/best"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = {line.split(" | ")[0].strip("| "): line for line in out.read_text().splitlines()[2:]}
    assert "progress" in rows["idle"].split(" | ")[-1] and "families: not run" in rows["idle"]
    assert "cut_in" in rows["best"].split(" | ")[-1] and "lane changes" in rows["best"]
    assert "+25 [+10, +40]" in rows["lookahead"]  # the frontier against the baseline, seed by seed


def test_ring_waves_tabulates_the_human_ring_and_follower_stopper(tmp_path):
    """scripts/results/ring_waves.py on one seed of a shorter ring: its rows, measures and pictures."""
    ring = (SCRIPTS.parent / "configs" / "env" / "ring.yaml").read_text()
    short = tmp_path / "short_ring.yaml"
    short.write_text(ring.replace("warmup_s: 400.0", "warmup_s: 300.0").replace("episode_s: 300.0", "episode_s: 60.0"))
    out = tmp_path / "ring"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "ring_waves.py"), "--config", str(short), "--seeds", "1",
                           "--out", str(out), "--no-progress"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    import pandas as pd

    per_seed = pd.read_csv(out / "per_seed.csv").set_index("driver")
    assert list(per_seed.index) == ["human", "follower_stopper_U4"]
    assert per_seed.loc["follower_stopper_U4", "stop_and_go"] < per_seed.loc["human", "stop_and_go"]
    assert (out / "ring_human.png").exists() and (out / "ring_follower_stopper_U4.png").exists()
    assert "| follower_stopper_U4 | 1 | 0 |" in (out / "table.md").read_text()


def test_merge_share_tabulates_the_shares_against_the_human_merge(tmp_path):
    """scripts/results/merge_share.py on one seed of a shorter merge: its rows, and crawl's verdict."""
    merge = (SCRIPTS.parent / "configs" / "env" / "merge.yaml").read_text()
    short = tmp_path / "short_merge.yaml"
    short.write_text(merge.replace("warmup_s: 60.0", "warmup_s: 40.0") + "simulation:\n  episode_s: 30.0\n")
    out = tmp_path / "merge"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "merge_share.py"), "--config", str(short),
                           "--seeds", "1", "--shares", "0.3", "--out", str(out), "--no-progress"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    import pandas as pd

    per_seed = pd.read_csv(out / "per_seed.csv").set_index("driver")
    assert list(per_seed.index) == ["human", "hold", "crawl"]
    assert per_seed.loc["crawl", "mean_speed"] < per_seed.loc["human", "mean_speed"]
    table = (out / "table.md").read_text()
    assert "| human | 0 | 1 | 0 | 0.0 |" in table
    assert table.splitlines()[-1].startswith("| crawl | 0.3 | 1 |") and table.rstrip().endswith("| 0/1 |")


TINY_TASK = """description: a short paper highway for the scripts
env: paper
episode_s: 6.0
frontier: {horizon_s: 2.0, lane_change_times_s: [0.0], replan_every_s: 2.0}
tuned_reference: {}
"""


def test_benchmark_rows_measure_every_driver_and_the_headroom(tmp_path):
    import pandas as pd

    task = tmp_path / "tiny.yaml"
    task.write_text(TINY_TASK)
    out = tmp_path / "rows"
    command = [sys.executable, str(SCRIPTS / "results" / "benchmark_rows.py"), "--out", str(out), "--tasks", str(task),
               "--episodes", "2", "--runs", str(tmp_path / "runs")]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = pd.read_csv(out / "rows.csv")
    assert set(rows["driver"]) == {"idle_layer", "timer_layer", "crawl", "reference", "tuned_reference", "frontier"}
    headroom = pd.read_csv(out / "headroom.csv")
    assert list(headroom["task"]) == ["tiny"] and {"headroom_pct_low", "flat"} <= set(headroom.columns)
    assert (out / "episodes" / "tiny" / "frontier.csv").exists() and (out / "headroom.png").exists()
    again = subprocess.run([*command, "--tables-only"], capture_output=True, text=True, timeout=300)  # no episode
    assert again.returncode == 0, again.stderr[-2000:]
    pd.testing.assert_frame_equal(pd.read_csv(out / "rows.csv"), rows)


def test_tuning_on_a_task_writes_its_winner_into_the_task_file(tmp_path):
    import yaml

    task = tmp_path / "tiny.yaml"
    task.write_text(TINY_TASK.replace("tuned_reference: {}\n", ""))
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "tune_reference.py"), "--task", str(task),
                           "--candidates", "3", "--quick-episodes", "2", "--finalists", "1", "--episodes", "2",
                           "--workers", "1", "--out", str(tmp_path / "tuning"), "--write-policy"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    written = yaml.safe_load(task.read_text())
    assert isinstance(written["tuned_reference"], dict) and written["description"].startswith("a short")
    assert "# tuned_reference: candidate" in task.read_text() and (tmp_path / "tuning" / "search.csv").exists()


@pytest.fixture(scope="module")
def tiny_baselines(tmp_path_factory):
    """TINY_TASK's file and its baselines' episodes (reference, tuned_reference, frontier) on 2 seeds."""
    folder = tmp_path_factory.mktemp("tiny_baselines")
    task = folder / "tiny.yaml"
    task.write_text(TINY_TASK)
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "benchmark_rows.py"), "--out",
                           str(folder / "rows"), "--tasks", str(task), "--episodes", "2", "--runs", str(folder / "runs"),
                           "--drivers", "reference", "tuned_reference", "frontier"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return task, folder / "rows"


def test_learned_rows_pair_a_run_with_the_committed_baselines_of_its_task(tmp_path, agent_yaml, tiny_baselines):
    import pandas as pd

    from highway_sumo.cli import main

    task, baselines = tiny_baselines
    run = tmp_path / "run"
    assert main(["train", "--config", str(agent_yaml()), "--task", str(task), "--out", str(run), "--no-progress"]) == 0
    command = [sys.executable, str(SCRIPTS / "results" / "learned_rows.py"), "--task", str(task), "--method",
               f"smoke={run}", "--out", str(tmp_path / "learned"), "--baselines", str(baselines / "episodes"),
               "--runs", str(tmp_path / "learned_runs"), "--workers", "1"]
    for _ in range(2):  # a second look replaces the run's row
        proc = subprocess.run(command, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
    table = pd.read_csv(tmp_path / "learned" / "development.csv")
    assert len(table) == 1 and table.loc[0, "method"] == "smoke" and table.loc[0, "episodes"] == 2
    assert {"paired_vs_tuned_low", "paired_vs_tuned_high", "judge_pass_rate", "share_of_headroom"} <= set(table)
    tuned = pd.read_csv(baselines / "episodes" / "tiny" / "tuned_reference.csv")
    own = pd.read_csv(tmp_path / "learned" / "episodes" / "tiny" / f"smoke_seed{table.loc[0, 'training_seed']}.csv")
    assert table.loc[0, "paired_vs_tuned"] == pytest.approx((own["progress"] - tuned["progress"]).mean())


def test_an_sb3_method_trains_on_a_task_with_its_agents_observation_and_is_paired(tmp_path, agent_yaml,
                                                                                  tiny_baselines):
    import pandas as pd

    pytest.importorskip("sb3_contrib")
    task, baselines = tiny_baselines
    agent = agent_yaml(env={"config": None, "overrides": {"observation": {"vehicles": 8}}})  # not the task's 5
    model = tmp_path / "sb3" / "mppo_seed0.zip"
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "train_sb3.py"), "--task", str(task),
                           "--algorithm", "MaskablePPO", "--agent", str(agent), "--steps", "32", "--seed", "0",
                           "--out", str(model)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert model.exists() and model.with_name("mppo_seed0.env.yaml").exists()
    proc = subprocess.run([sys.executable, str(SCRIPTS / "results" / "learned_rows.py"), "--task", str(task),
                           "--method", f"maskable_ppo={model}", "--out", str(tmp_path / "learned"), "--baselines",
                           str(baselines / "episodes"), "--runs", str(tmp_path / "learned_runs"), "--workers", "1"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]  # drove with its 8-car observation on the task
    row = pd.read_csv(tmp_path / "learned" / "development.csv").iloc[0]
    assert row["method"] == "maskable_ppo" and row["training_seed"] == 0 and row["episodes"] == 2
