"""A throw-away Ray cluster on 127.0.0.1 (a head and worker nodes, one CPU each) for the tests
and bench/bench_sweep.py; real clusters are started by hand (docs/benchmarks.md, "On a Ray
cluster").

Every node is a ``ray start --block`` in its own process group, so stopping the cluster ends
exactly the processes it started (never ``ray stop``, which ends every Ray process on the
machine). Dashboard and usage statistics are off; every port is on 127.0.0.1.
"""
from __future__ import annotations

import os
import pathlib
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from typing import List, Optional

__all__ = ["LocalRayCluster", "ray_executable"]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ray_executable() -> Optional[str]:
    """The ``ray`` command beside this Python (the venv's), else on PATH."""
    here = pathlib.Path(sys.executable).parent / "ray"
    return str(here) if here.exists() else shutil.which("ray")


class LocalRayCluster:
    """``with LocalRayCluster(nodes=2) as address:`` a head plus ``nodes - 1`` worker nodes."""

    def __init__(self, nodes: int = 2, cpus_per_node: int = 1, timeout: float = 60.0):
        self.nodes, self.cpus, self.timeout = nodes, cpus_per_node, timeout
        self.procs: List[subprocess.Popen] = []
        self.address = ""
        self.temp = ""

    def _start(self, args, log):
        env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_DISABLE_DOCKER_CPU_WARNING="1")
        proc = subprocess.Popen([ray_executable(), "start", "--block", "--node-ip-address",
                                 "127.0.0.1", "--num-cpus", str(self.cpus),
                                 "--object-store-memory", str(100 * 1024 * 1024),
                                 "--disable-usage-stats"] + args,
                                stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=env, start_new_session=True)
        self.procs.append(proc)

    def __enter__(self) -> str:
        if ray_executable() is None:
            raise RuntimeError("the ray command is not installed (pip install '.[cluster]')")
        self.temp = tempfile.mkdtemp(prefix="orc_ray_")
        # Ray's token authentication: one fresh token for this cluster, handed to its nodes and
        # to every driver started from this process (the environment is restored on exit).
        self._saved_token = os.environ.get("RAY_AUTH_TOKEN")
        os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
        port = _free_port()
        self.address = f"127.0.0.1:{port}"
        self.log = open(pathlib.Path(self.temp) / "nodes.log", "wb")
        self._start(["--head", "--port", str(port), "--include-dashboard", "false",
                     "--temp-dir", self.temp], self.log)
        self._wait_for(1)
        for _ in range(self.nodes - 1):
            self._start(["--address", self.address], self.log)
        self._wait_for(self.nodes)
        return self.address

    def _wait_for(self, nodes: int) -> None:
        """Until the cluster has ``nodes`` live nodes (asked with ``ray status`` style polling
        through the GCS), or the timeout."""
        deadline = time.monotonic() + self.timeout
        code = ("import ray,sys;ray.init(address=sys.argv[1],_node_ip_address='127.0.0.1',"
                "logging_level='ERROR',log_to_driver=False);"
                "print(sum(1 for n in ray.nodes() if n['Alive']))")
        env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
        while time.monotonic() < deadline:
            if any(p.poll() is not None for p in self.procs):
                break
            r = subprocess.run([sys.executable, "-c", code, self.address], capture_output=True,
                               text=True, env=env, timeout=self.timeout)
            if r.returncode == 0 and r.stdout.strip().isdigit() and int(r.stdout) >= nodes:
                return
            time.sleep(0.5)
        self._stop()  # the log stays for the message
        raise RuntimeError(f"the local Ray cluster did not come up with {nodes} node(s) "
                           f"(log: {self.temp}/nodes.log)")

    def _stop(self) -> None:
        """End the node processes this object started (each its own process group)."""
        for proc in reversed(self.procs):
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for proc in self.procs:
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        self.procs = []
        if hasattr(self, "_saved_token"):
            if self._saved_token is None:
                os.environ.pop("RAY_AUTH_TOKEN", None)
            else:
                os.environ["RAY_AUTH_TOKEN"] = self._saved_token
            del self._saved_token
        if getattr(self, "log", None):
            self.log.close()
            self.log = None

    def __exit__(self, *exc) -> None:
        self._stop()
        if self.temp:
            shutil.rmtree(self.temp, ignore_errors=True)
