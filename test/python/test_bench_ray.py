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
    assert r.stderr.strip().splitlines()[-1].startswith(
        "orchard-nav: --ray 127.0.0.1:1: nothing listening at 127.0.0.1:1")
    assert not (tmp_path / "o" / "episodes.jsonl").exists()


TOKEN = "0123456789abcdef" * 4


def bench_on_ray(tmp_path, address, auth=None, **kw):
    path = write_short(tmp_path, episodes=1)
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0",
               **(auth if auth is not None else {"RAY_AUTH_TOKEN": TOKEN}))
    return subprocess.Popen([sys.executable, "-m", "orchard_plugins.cli", "bench", str(path),
                             "--quiet", "--ray", address, "--out", str(tmp_path / "o")],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **kw)


@pytest.mark.parametrize("auth", [{"RAY_AUTH_TOKEN": TOKEN},
                                  {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": TOKEN}],
                         ids=["token", "token-mode"])
def test_nothing_listening_with_an_auth_token_set_is_refused_at_once(tmp_path, auth):
    """With a token Ray's own connect retries for minutes; the probe of the GCS port fails
    first (the bound is the subprocess timeout, far below Ray's retry loop)."""
    proc = bench_on_ray(tmp_path, "127.0.0.1:1", auth)
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 2, err
    assert err.strip().splitlines()[-1] == ("orchard-nav: --ray 127.0.0.1:1: nothing listening "
                                            "at 127.0.0.1:1 (is 'ray start --head --port 1' "
                                            "running there?)")
    assert not (tmp_path / "o" / "episodes.jsonl").exists()


def test_ctrl_c_while_ray_tries_a_port_that_is_no_cluster_stops_the_run(tmp_path):
    """A port that accepts connections but is no Ray head: Ray retries inside its own code,
    and Ctrl-C still ends the run with a one-line error."""
    import socket
    import signal
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    port = srv.getsockname()[1]
    probed = threading.Event()
    conns = []

    def accept():
        while True:
            try:
                conn = srv.accept()[0]
            except OSError:
                return
            conns.append(conn)
            if len(conns) == 1:
                conn.settimeout(60)
                conn.recv(1)          # the probe connects and hangs up: Ray's turn next
                probed.set()

    threading.Thread(target=accept, daemon=True).start()
    proc = bench_on_ray(tmp_path, f"127.0.0.1:{port}")
    try:
        assert probed.wait(60), "the run never probed the port"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        srv.close()
        for c in conns:
            c.close()
    assert proc.returncode == 2, err
    assert err.strip().splitlines()[-1] == (f"orchard-nav: --ray 127.0.0.1:{port}: interrupted "
                                            f"while connecting to the cluster")
    assert "Traceback" not in err
