"""Reliability with real processes (issue 10): two ``sgim run`` into one directory, SIGTERM to
``sgim reproduce``."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from sgim.sweep.records import LOCK_FILE


def _sgim(*args: str) -> list[str]:
    return [sys.executable, "-m", "sgim.cli", *args]


def test_two_runs_into_one_directory_exactly_one_runs(tmp_path: Path) -> None:
    a = ["run", "--env", "arm", "--learner", "sagg-riac", "--movements", "3000"]
    b = ["run", "--env", "arm", "--learner", "random", "--movements", "20000"]
    common = ["--out", "r", "--quiet", "--eval-every", "500"]  # each runs for a few seconds
    procs = [
        subprocess.Popen(
            _sgim(*args, *common, "--seed", str(seed)),
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for seed, args in ((1, a), (2, b))
    ]
    outs = [p.communicate(timeout=180) for p in procs]
    codes = [p.returncode for p in procs]
    assert sorted(codes) == [0, 2], (codes, outs)
    winner = codes.index(0)
    err = outs[1 - winner][1]
    assert ".run.lock is held by another sgim run" in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1
    config = json.loads((tmp_path / "r" / "config.json").read_text())["config"]
    movements = (3000, 20000)[winner]
    assert config["movements"] == movements and config["seed"] == (1, 2)[winner]
    with np.load(tmp_path / "r" / "trace.npz") as t:
        assert t["actions"].shape[0] == movements
    result = json.loads((tmp_path / "r" / "result.json").read_text())
    assert result["movements"] == movements
    assert not (tmp_path / "r" / ".run.lock").exists()


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_sigterm_to_reproduce_ends_its_workers_and_its_lock(tmp_path: Path) -> None:
    out = tmp_path / "s"
    cmd = _sgim(
        "reproduce", "--out", str(out), "--env", "arm3", "--seeds", "2", "--workers", "2",
        "--movements", "200000", "--eval-every", "500", "--learners", "random,sagg-riac",
        "--task-spaces", "small", "--no-report", "--quiet",
    )  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list(out.glob("runs/*/seed-*/checkpoint.npz"))) >= 2:
                break
            time.sleep(0.05)
        workers = _children(proc.pid)
        assert proc.poll() is None and len(workers) >= 2, workers
        assert (out / LOCK_FILE).exists()
        proc.send_signal(signal.SIGTERM)  # the main process only, as `kill PID` does
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 143, err
    assert "terminated; rerun the same command" in err and "Traceback" not in err, err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)]
    assert not (out / LOCK_FILE).exists()
    runs = json.loads((out / "sweep.json").read_text())["runs"]
    assert {r["status"] for r in runs.values()} <= {"cancelled", "failed", "pending"}
    assert os.path.isdir(out / "runs")


def test_a_read_only_directory_is_a_one_line_error(tmp_path: Path) -> None:
    """As a user who cannot write there (root writes anywhere: then as ``nobody``)."""
    import shutil
    import tempfile

    prefix: list[str] = []
    base = tmp_path
    if os.geteuid() == 0:
        if shutil.which("setpriv") is None:
            import pytest

            pytest.skip("running as root without setpriv")
        prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
        base = Path(tempfile.mkdtemp(dir="/tmp"))
        base.chmod(0o777)
    try:
        (base / "ro").mkdir()
        (base / "ro").chmod(0o555)
        for out in ("ro", "ro/run"):
            res = subprocess.run(
                [*prefix, *_sgim("run", "--env", "arm3", "--movements", "10", "--out", out)],
                cwd=base,
                capture_output=True,
                text=True,
                timeout=120,
            )
            assert res.returncode == 2, res.stderr
            assert res.stderr.startswith("error: out: ") and "is not writable" in res.stderr
            assert len(res.stderr.strip().splitlines()) == 1
        assert not list((base / "ro").iterdir())
    finally:
        if base != tmp_path:
            shutil.rmtree(base, ignore_errors=True)
