"""The Dask backend (issue 25, items 4 and 7): a handshake with a timeout before any work,
one line on Ctrl-C or SIGTERM, worker start failures retried, no scratch left in $TMPDIR.

The peers that are not Dask schedulers run in threads of the test; the commands that
would hang before the fix run in subprocesses under a timeout.
"""

import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

import rimless
from rimless import ParameterError
from rimless.hybrid.cluster import CLUSTER_TRIES, BackendError, local_cluster
from rimless.hybrid.scheduler import check_scheduler

pytest.importorskip("distributed")
SRC = str(Path(rimless.__file__).resolve().parents[1])
SWEEP = [sys.executable, "-m", "rimless", "sweep", "--model", "rigid", "--slope", "0.1,0.2",
         "--t-end", "1"]


def _env(tmp_path):
    return dict(os.environ, PYTHONPATH=SRC, TMPDIR=str(tmp_path), NUMBA_NUM_THREADS="1")


@pytest.fixture
def http_server():
    class Quiet(BaseHTTPRequestHandler):
        def log_message(self, *a):
            pass

    srv = ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    yield f"tcp://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


@pytest.fixture
def garbage_server():
    """Sends 8 bytes that read as a frame length of ~1.8e19 bytes, then waits."""
    lsock = socket.create_server(("127.0.0.1", 0))
    conns = []

    def serve():
        while True:
            try:
                c, _ = lsock.accept()
            except OSError:
                return
            conns.append(c)
            c.sendall(b"\xff" * 8 + b"HTTP/1.1 400 Bad Request\r\n")

    threading.Thread(target=serve, daemon=True).start()
    yield f"tcp://127.0.0.1:{lsock.getsockname()[1]}"
    lsock.close()
    for c in conns:
        c.close()


def test_http_server_as_scheduler_refused_without_hanging(http_server, tmp_path):
    """It hung ``sweep`` and ``basins`` until killed: Dask's client waits for a handshake
    an HTTP server never sends."""
    for cmd in (SWEEP, [sys.executable, "-m", "rimless", "basins", "--model", "rigid",
                        "--axis", "thdot=0.5,1"]):
        r = subprocess.run([*cmd, "--scheduler", http_server], capture_output=True, text=True,
                           timeout=90, env=_env(tmp_path))
        assert r.returncode == 2, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and "no Dask handshake" in r.stderr


def test_garbage_frame_length_refused(garbage_server, tmp_path):
    """It ended "out of memory (a bug)": the first 8 bytes taken as a frame length."""
    r = subprocess.run([*SWEEP, "--scheduler", garbage_server], capture_output=True,
                       text=True, timeout=90, env=_env(tmp_path))
    assert r.returncode == 2 and "does not speak Dask's protocol" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "memory" not in r.stderr


def test_handshake_in_the_api_too(http_server, garbage_server):
    t0 = time.monotonic()
    with pytest.raises(ParameterError, match="no Dask handshake within 0.5 s"):
        check_scheduler(http_server, timeout=0.5)
    assert time.monotonic() - t0 < 5
    with pytest.raises(ParameterError, match="frame length"):
        check_scheduler(garbage_server)
    for bad in ("", "   ", None, 5, "http://x:1", "tcp://host"):
        with pytest.raises(ParameterError, match="scheduler: expected an address"):
            check_scheduler(bad)


def test_a_real_scheduler_passes_the_handshake():
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=False, dashboard_address="127.0.0.1:0",
                      scheduler_kwargs={"protocol": "tcp"}) as cluster:
        assert check_scheduler(cluster.scheduler_address) == cluster.scheduler_address


def test_cluster_start_retried(monkeypatch, tmp_path):
    """A worker killed while the cluster starts aborted the sweep ("Nanny failed to start
    (a bug)"): the start is tried CLUSTER_TRIES times, then a BackendError in one line."""
    import distributed

    calls = []

    class Flaky:
        def __init__(self, **kw):
            calls.append(kw)
            if len(calls) < 2:
                raise RuntimeError("Nanny failed to start.")

    monkeypatch.setattr(distributed, "LocalCluster", Flaky)
    assert isinstance(local_cluster(2, str(tmp_path)), Flaky) and len(calls) == 2

    class Dead:
        def __init__(self, **kw):
            raise RuntimeError("Nanny failed to start.")

    monkeypatch.setattr(distributed, "LocalCluster", Dead)
    with pytest.raises(BackendError, match=f"did not start in {CLUSTER_TRIES}"):
        local_cluster(2, str(tmp_path))


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_in_a_dask_sweep_is_one_line(tmp_path, sig):
    """Ctrl-C (SIGINT to the whole process group, workers included) or SIGTERM during a
    Dask sweep printed 31 to 1,171 lines of tracebacks, and ``dask-scratch-space`` was left
    in $TMPDIR. Now: exit 130 / 143, the one line "interrupted; ...", nothing left."""
    p = subprocess.Popen(
        [sys.executable, "-m", "rimless", "sweep", "--model", "rigid", "--slope",
         "0.05:0.3:0.0001", "--chunk-points", "16", "--dask-workers", "2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        # stderr is a pipe: the plain progress lines, here one every 0.2 s (10 s by default)
        env=dict(_env(tmp_path), RIMLESS_PROGRESS_INTERVAL="0.2"), start_new_session=True)
    err = b""
    deadline = time.monotonic() + 180

    def started(text):  # two blocks of 16 done, and not the whole sweep
        done = [int(n) for n in re.findall(rb"(\d+)/2501", text)]
        return any(32 <= n < 2501 for n in done)

    os.set_blocking(p.stderr.fileno(), False)
    try:
        while time.monotonic() < deadline and not started(err) and p.poll() is None:
            time.sleep(0.2)
            err += p.stderr.read() or b""
        assert started(err), err[-500:]
    except BaseException:
        os.killpg(p.pid, signal.SIGKILL)  # never leave the sweep and its workers running
        p.communicate()
        raise
    if sig == signal.SIGINT:
        os.killpg(p.pid, sig)
    else:
        os.kill(p.pid, sig)
    os.set_blocking(p.stderr.fileno(), True)
    rest, _ = p.communicate(timeout=120)[1], None
    err = (err + rest).decode()
    assert p.returncode == 128 + sig
    lines = [ln for ln in err.replace("\r", "\n").splitlines()
             if ln.strip() and not ln.startswith("sweep:")]
    assert lines == ["interrupted; run the same command again to resume (with --store to "
                     "keep the results)"], lines[:20]
    assert not [q for q in tmp_path.iterdir() if "dask" in q.name], list(tmp_path.iterdir())
