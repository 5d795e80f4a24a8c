"""A local ``mlflow server`` on 127.0.0.1, started and stopped cleanly (tests and checks).

The server runs in its own process group, so stopping it also stops the uvicorn worker it
spawns. Its job-execution runner (a dozen idle huey consumers) is switched off with
MLFLOW_SERVER_ENABLE_JOB_EXECUTION=false: it doubles the start-up time.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def healthy(url: str) -> bool:
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # never via a proxy
    try:
        with opener.open(f"{url}/health", timeout=2) as resp:
            return resp.status == 200
    except OSError:
        return False


def group_alive(pgid: int) -> bool:
    """Whether any non-zombie process is left in the process group (Linux /proc)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


def start_server(*, backend_uri: str, folder: Path, artifacts: Path | None = None,
                 timeout_s: float = 90.0) -> tuple[subprocess.Popen, str]:
    """Start a server on a free port, wait for /health; (process, url). Logs to server.log."""
    port = free_port()
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env["MLFLOW_SERVER_ENABLE_JOB_EXECUTION"] = "false"
    cmd = [sys.executable, "-m", "mlflow", "server", "--host", "127.0.0.1", "--port", str(port),
           "--workers", "1", "--backend-store-uri", backend_uri]
    if artifacts is not None:
        cmd += ["--artifacts-destination", str(artifacts)]
    with open(folder / "server.log", "w") as log:
        proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + timeout_s
    while not healthy(url):
        if proc.poll() is not None or time.monotonic() > deadline:
            stop_server(proc)
            raise RuntimeError("mlflow server did not start:\n"
                               + (folder / "server.log").read_text()[-3000:])
        time.sleep(0.3)
    return proc, url


def stop_server(proc: subprocess.Popen) -> None:
    """SIGTERM to the server's process group, SIGKILL if anything lingers."""
    for sig, wait_s in ((signal.SIGTERM, 15.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            if proc.poll() is not None and not group_alive(proc.pid):
                return
            time.sleep(0.1)
