"""TLS and the token against a real reach-server started with --tls-cert/--tls-key and
--token-file (docs/remote.md), with a throwaway CA made by the openssl command line."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_server_answers

import reach_env
from reach_env import ReachEnv

pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="no openssl command line (scripts/install-deps.sh)")

TOKEN = "f3a1c9e07b5d4e2a8c6b1d0e9f7a5c3b"
EC = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]


def _openssl(*args: str, cwd: Path) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=60)


def _ca(d: Path, name: str) -> None:
    _openssl("req", "-x509", *EC, "-days", "2", "-keyout", f"{name}.key", "-out", f"{name}.pem",
             "-subj", f"/CN={name}", "-addext", "basicConstraints=critical,CA:TRUE",
             "-addext", "keyUsage=critical,keyCertSign,cRLSign", cwd=d)


@pytest.fixture(scope="module")
def pki(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("pki")
    _ca(d, "ca")
    _ca(d, "other-ca")
    _openssl("req", "-new", *EC, "-keyout", "server.key", "-out", "server.csr", "-subj", "/CN=localhost", cwd=d)
    (d / "server.ext").write_text(
        "basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\n"
        "extendedKeyUsage=serverAuth\nsubjectAltName=DNS:localhost,IP:127.0.0.1\n"
    )
    _openssl("x509", "-req", "-in", "server.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-set_serial", "1",
             "-days", "2", "-extfile", "server.ext", "-out", "server.pem", cwd=d)
    (d / "token").write_text(TOKEN + "\n")
    (d / "wrong-token").write_text("0" * 32 + "\n")
    return d


@pytest.fixture(scope="module")
def tls_server(pki: Path):
    args = ["--log-level", "warn", "--tls-cert", str(pki / "server.pem"), "--tls-key", str(pki / "server.key"),
            "--token-file", str(pki / "token")]
    with reach_env.LocalServer(args=args, threads=1) as s:
        yield s


def test_right_ca_and_token_work(tls_server: reach_env.LocalServer, pki: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for auth in ({"token_file": pki / "token"}, {"token": TOKEN}):
        env = ReachEnv(tls_server.address, tls_ca=pki / "ca.pem", action_space="A1", **auth)
        try:
            obs, _ = env.reset(seed=0)
            _, reward, terminated, _, _ = env.step(np.zeros(3))
            assert terminated and reward in (0.0, 1.0)
        finally:
            env.close()
    # REACH_TOKEN stands in for token=.
    monkeypatch.setenv("REACH_TOKEN", TOKEN)
    ReachEnv(tls_server.address, tls_ca=pki / "ca.pem").close()


def test_no_token_is_unauthenticated_naming_the_token(tls_server: reach_env.LocalServer, pki: Path) -> None:
    with pytest.raises(reach_env.ReachUnauthenticated, match=r"UNAUTHENTICATED: .*token.*pass token= or token_file=") as e:
        ReachEnv(tls_server.address, tls_ca=pki / "ca.pem")
    assert isinstance(e.value, PermissionError)


def test_wrong_token_is_unauthenticated(tls_server: reach_env.LocalServer, pki: Path) -> None:
    with pytest.raises(reach_env.ReachUnauthenticated, match="not this server's"):
        ReachEnv(tls_server.address, tls_ca=pki / "ca.pem", token_file=pki / "wrong-token")


def test_wrong_ca_is_unavailable(tls_server: reach_env.LocalServer, pki: Path) -> None:
    with pytest.raises(reach_env.ReachUnavailable, match="UNAVAILABLE.*check tls_ca"):
        ReachEnv(tls_server.address, tls_ca=pki / "other-ca.pem", token=TOKEN, create_deadline_s=5.0)


def test_plaintext_client_against_tls_is_unavailable(tls_server: reach_env.LocalServer) -> None:
    with pytest.raises(reach_env.ReachUnavailable):
        ReachEnv(tls_server.address, token=TOKEN, create_deadline_s=5.0)


def test_server_name_override(tls_server: reach_env.LocalServer, pki: Path) -> None:
    # The certificate names localhost and 127.0.0.1; another verified name fails, the right one works.
    with pytest.raises(reach_env.ReachUnavailable):
        ReachEnv(tls_server.address, tls_ca=pki / "ca.pem", token=TOKEN, tls_server_name="sim1.example.org",
                 create_deadline_s=5.0)
    ReachEnv(tls_server.address, tls_ca=pki / "ca.pem", token=TOKEN, tls_server_name="localhost").close()


def test_tls_server_still_answers_after_the_refusals(tls_server: reach_env.LocalServer, pki: Path, address: str) -> None:
    env = ReachEnv(tls_server.address, tls_ca=pki / "ca.pem", token=TOKEN)
    try:
        env.reset(seed=2)
        env.step(np.zeros(6))
    finally:
        env.close()
    assert_server_answers(address)
