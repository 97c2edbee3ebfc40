"""Joining a Dask scheduler: an unreachable one is an error after the stated timeout, a ``tls://``
address without a TLS configuration says what is missing, and a campaign runs through a TLS
scheduler with a self-signed certificate on localhost (``--tls-ca/--tls-cert/--tls-key``)."""

from __future__ import annotations

import shutil
import socket
import subprocess
import time
from pathlib import Path

import pytest
from campaign_fakes import fake_run

from master.campaign.backends import BackendError, make_backend, tls_security
from upset.campaign import run_campaign
from upset.cli import main as upset_main

distributed = pytest.importorskip("distributed")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_an_unreachable_scheduler_is_an_error_after_the_stated_timeout():
    start = time.monotonic()
    with pytest.raises(BackendError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1:\d+ "
                                           r"within 2 s"):
        make_backend(scheduler=f"tcp://127.0.0.1:{_free_port()}", timeout=2.0)
    assert time.monotonic() - start < 15


def test_a_tls_address_without_a_tls_configuration_says_what_is_missing(campaign_file, tmp_path, capsys):
    with pytest.raises(BackendError, match="needs a TLS configuration: give --tls-ca"):
        make_backend(scheduler="tls://127.0.0.1:8786")
    code = upset_main(["campaign", str(campaign_file), "--out", str(tmp_path / "o"), "--scheduler",
                       "tls://127.0.0.1:8786", "--tls-ca", str(campaign_file)])
    assert code == 1
    assert "missing --tls-cert, --tls-key" in capsys.readouterr().err


@pytest.fixture()
def openssl():
    if shutil.which("openssl") is None:
        pytest.skip("no openssl to make a self-signed certificate")


def _self_signed(folder: Path) -> tuple[str, str]:
    """A self-signed certificate for localhost / 127.0.0.1 (its own CA) and its key (openssl)."""
    cert_file, key_file = folder / "cert.pem", folder / "key.pem"
    made = subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
                           "ec_paramgen_curve:prime256v1", "-nodes", "-days", "1", "-subj", "/CN=localhost",
                           "-keyout", str(key_file),
                           "-out", str(cert_file), "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
                          capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"openssl cannot make a certificate: {made.stderr.strip()}")
    return str(cert_file), str(key_file)


def test_a_campaign_runs_through_a_tls_scheduler(campaign_file, tmp_path, openssl):
    from distributed import LocalCluster
    from distributed.security import Security

    cert, key = _self_signed(tmp_path)
    server = Security(tls_ca_file=cert, tls_scheduler_cert=cert, tls_scheduler_key=key,
                      tls_worker_cert=cert, tls_worker_key=key, tls_client_cert=cert, tls_client_key=key,
                      require_encryption=True)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://",
                      host="127.0.0.1", security=server, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://")
        with pytest.raises(BackendError):  # plain TCP cannot join it
            make_backend(scheduler=address.replace("tls://", "tcp://"), timeout=2.0)
        security = tls_security(cert, cert, key)
        result = run_campaign(campaign_file, tmp_path / "out", scheduler=address, security=security,
                              run_function=fake_run, progress=False, figures=False)
    assert (result.table["status"] == "ok").all() and len(result.executed) == 9
