"""A sweep on a TLS-only dask scheduler (docs/cluster.md, "Securing the scheduler")."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sgim.config import ConfigError
from sgim.sweep.executors import check_scheduler_address, tls_security

pytest.importorskip("distributed")


def test_scheduler_addresses_are_checked() -> None:
    for ok in ("tcp://login1:8786", "tls://10.0.0.5:8786", "login1:8786", "tls://[::1]:8786"):
        assert check_scheduler_address(ok) == ok
    for bad in ("not a url", "http://x:1", "tcp://x:99999", "tcp://", ""):
        with pytest.raises(ConfigError, match="scheduler: expected an address"):
            check_scheduler_address(bad)
    with pytest.raises(ConfigError, match="together"):
        tls_security("ca.pem", None, None)
    with pytest.raises(ConfigError, match="tls_ca_file: file not found"):
        tls_security("nowhere.pem", "c.pem", "k.pem")


@pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command")
def test_a_sweep_runs_on_a_tls_only_scheduler(tmp_path: Path) -> None:
    import typer
    from distributed import LocalCluster
    from distributed.security import Security

    from sgim.cli.sweep import register

    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(
        [
            "openssl",
            "req",
            "-x509",
            "-newkey",
            "rsa:2048",
            "-nodes",
            "-subj",
            "/CN=sgim-test",
            "-keyout",
            str(key),
            "-out",
            str(cert),
            "-days",
            "1",
        ],
        check=True,
        capture_output=True,
    )
    c, k = str(cert), str(key)
    server = Security(
        tls_ca_file=c,
        tls_scheduler_cert=c,
        tls_scheduler_key=k,
        tls_worker_cert=c,
        tls_worker_key=k,
        tls_client_cert=c,
        tls_client_key=k,
        require_encryption=True,
    )
    app = typer.Typer()
    register(app)
    args = [
        "reproduce",
        "--out",
        str(tmp_path / "s"),
        "--env",
        "arm3",
        "--seeds",
        "1",
        "--movements",
        "50",
        "--eval-every",
        "50",
        "--learners",
        "random",
        "--task-spaces",
        "small",
        "--quiet",
        "--no-report",
    ]
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        protocol="tls://",
        host="127.0.0.1",
        security=server,
        dashboard_address=None,
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        runner = CliRunner()
        plain = runner.invoke(app, [*args, "--scheduler", address.replace("tls://", "tcp://")])
        assert isinstance(plain.exception, ConfigError), plain.output  # no plain-text access
        bare = runner.invoke(app, [*args, "--scheduler", address])
        assert isinstance(bare.exception, ConfigError) and "needs TLS" in str(bare.exception)
        tls = ["--tls-ca-file", c, "--tls-cert", c, "--tls-key", k]
        res = runner.invoke(app, [*args, "--scheduler", address, *tls])
        assert res.exit_code == 0, res.output
    record = json.loads((tmp_path / "s" / "sweep.json").read_text())
    assert [r["status"] for r in record["runs"].values()] == ["done"]
    assert record["sessions"][-1]["executor"] == f"dask {address}"
