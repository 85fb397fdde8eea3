"""`--ray ADDRESS`: the same episodes on a Ray cluster give the per-episode results of a local
run. The test starts its own cluster on 127.0.0.1 (a head and a worker node, one CPU each, no
dashboard, no usage statistics) and stops exactly the processes it started."""
import importlib.util
import json
import os
import subprocess
import sys

import pytest
import yaml

from test_bench_resume import write_short

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                                reason="Ray is not installed: pip install '.[cluster]' (the test "
                                       "extra and scripts/bootstrap.sh install it)")


def episodes(path):
    out = {}
    for line in path.read_text().splitlines():
        r = json.loads(line)
        figs = {k: v for k, v in r["figures"].items() if not k.startswith("decision_ms")}
        out[(r["scenario"], r["config"], r["seed"])] = figs
    return out


@pytest.mark.slow
def test_a_suite_on_a_local_ray_cluster_gives_the_local_per_episode_results(tmp_path):
    from orchard_plugins.bench.ray_local import LocalRayCluster

    write_short(tmp_path, name="near", episodes=2, goal=7.0)
    write_short(tmp_path, name="far", episodes=2, goal=9.0)
    suite = tmp_path / "pair.yaml"
    suite.write_text(yaml.safe_dump({"name": "pair", "scenarios": [
        {"file": "near.yaml"}, {"file": "far.yaml", "weight": 2.0}]}))
    cmd = [sys.executable, "-m", "orchard_plugins.cli", "bench", str(suite), "--quiet",
           "--no-plots"]
    with LocalRayCluster(nodes=2) as address:
        env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")   # with the cluster's auth token
        ray = subprocess.run(cmd + ["--ray", address, "--out", str(tmp_path / "ray")],
                             env=env, capture_output=True, text=True, timeout=180)
    assert ray.returncode == 0, ray.stdout + ray.stderr
    assert "on ray 127.0.0.1" in ray.stdout and "(2 CPU)" in ray.stdout
    assert "RAY_AUTH_TOKEN" not in os.environ or os.environ["RAY_AUTH_TOKEN"] != env["RAY_AUTH_TOKEN"]
    local = subprocess.run(cmd + ["--jobs", "2", "--out", str(tmp_path / "local")], env=env,
                           capture_output=True, text=True, timeout=180)
    assert local.returncode == 0, local.stderr
    a, b = episodes(tmp_path / "ray" / "episodes.jsonl"), episodes(tmp_path / "local" / "episodes.jsonl")
    assert len(a) == 2 * 2 * 2 and a == b


def test_ray_address_that_does_not_answer_is_a_one_line_error(tmp_path):
    from test_bench_resume import write_short as ws

    path = ws(tmp_path, episodes=1)
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    r = subprocess.run([sys.executable, "-m", "orchard_plugins.cli", "bench", str(path),
                        "--quiet", "--ray", "127.0.0.1:1", "--out", str(tmp_path / "o")],
                       env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith("orchard-nav: --ray 127.0.0.1:1: cannot")
    assert not (tmp_path / "o" / "episodes.jsonl").exists()
