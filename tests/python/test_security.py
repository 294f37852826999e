"""TLS, mutual TLS and bearer tokens through the Python client, against real servers.

Certificates are made in the test with the openssl command (as tests/security does); none are
committed.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

import slithers
from conftest import required_program

SERVER_EXT = ("basicConstraints = CA:FALSE\nkeyUsage = critical,digitalSignature,keyEncipherment\n"
              "extendedKeyUsage = serverAuth\nsubjectAltName = IP:127.0.0.1,DNS:localhost\n")
CLIENT_EXT = "basicConstraints = CA:FALSE\nkeyUsage = critical,digitalSignature\nextendedKeyUsage = clientAuth\n"
EC = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]


def openssl(*args: str) -> None:
    r = subprocess.run([required_program("SLITHERS_OPENSSL"), *args], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, f"openssl {' '.join(args)} exited {r.returncode}: {r.stderr}"


def make_ca(d: Path, stem: str, cn: str) -> None:
    (d / f"{stem}.cnf").write_text(
        f"[req]\ndistinguished_name = dn\nprompt = no\nx509_extensions = v3_ca\n[dn]\nCN = {cn}\n"
        "[v3_ca]\nbasicConstraints = critical,CA:TRUE\nkeyUsage = critical,keyCertSign,cRLSign\n"
        "subjectKeyIdentifier = hash\n")
    openssl("req", "-x509", "-new", *EC, "-keyout", str(d / f"{stem}.key"), "-out", str(d / f"{stem}.crt"),
            "-days", "3", "-config", str(d / f"{stem}.cnf"))


def make_leaf(d: Path, stem: str, ca: str, cn: str, ext: str, serial: int) -> None:
    (d / f"{stem}.cnf").write_text(f"[req]\ndistinguished_name = dn\nprompt = no\n[dn]\nCN = {cn}\n")
    (d / f"{stem}.ext").write_text(ext)
    openssl("req", "-new", *EC, "-keyout", str(d / f"{stem}.key"), "-out", str(d / f"{stem}.csr"), "-config",
            str(d / f"{stem}.cnf"))
    openssl("x509", "-req", "-in", str(d / f"{stem}.csr"), "-CA", str(d / f"{ca}.crt"), "-CAkey",
            str(d / f"{ca}.key"), "-set_serial", str(serial), "-days", "3", "-out", str(d / f"{stem}.crt"),
            "-extfile", str(d / f"{stem}.ext"))


@dataclass
class Pki:
    d: Path

    def __getattr__(self, stem: str) -> Path:  # pki.ca_crt -> d/ca.crt
        name, _, ext = stem.rpartition("_")
        return self.d / f"{name}.{ext}"


@pytest.fixture(scope="module")
def pki(tmp_path_factory: pytest.TempPathFactory) -> Pki:
    d = tmp_path_factory.mktemp("pki")
    make_ca(d, "ca", "slithers python test CA")
    make_leaf(d, "server", "ca", "localhost", SERVER_EXT, 2)
    make_leaf(d, "client", "ca", "slithers python test client", CLIENT_EXT, 3)
    make_ca(d, "other_ca", "unrelated test CA")
    make_leaf(d, "other_client", "other_ca", "unrelated client", CLIENT_EXT, 4)
    return Pki(d)


def husky_copy(c: slithers.Client, name: str) -> dict:
    m = c.get_robot("husky_ur5e")
    m["name"] = name
    return m


def test_tls(start_server, pki: Pki) -> None:
    srv = start_server("--tls-cert", str(pki.server_crt), "--tls-key", str(pki.server_key))
    with slithers.Client(srv.target, ca=pki.ca_crt, timeout=30.0) as c:
        assert c.health() == "SERVING"
        assert len(c.plan("husky_ur5e", "sine", duration=1.0)) == 10
    # CA as PEM bytes, and the name checked instead of the IP.
    with slithers.Client(f"localhost:{srv.port}", ca=pki.ca_crt.read_bytes(), server_name="localhost") as c:
        assert c.robots()
    # A wrong CA, a name not in the certificate, and a plaintext client all fail with UNAVAILABLE.
    for kwargs in ({"ca": pki.other_ca_crt}, {"ca": pki.ca_crt, "server_name": "not-the-server"}, {}):
        with slithers.Client(srv.target, timeout=10.0, **kwargs) as c:
            with pytest.raises(slithers.Unavailable):
                c.robots()


def test_mutual_tls(start_server, pki: Pki) -> None:
    srv = start_server("--tls-cert", str(pki.server_crt), "--tls-key", str(pki.server_key), "--tls-client-ca",
                       str(pki.ca_crt))
    with slithers.Client(srv.target, ca=pki.ca_crt, cert=pki.client_crt, key=pki.client_key) as c:
        assert c.health() == "SERVING"
        with c.track("husky_ur5e") as s:
            s.step(0.1, [1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0])
    for kwargs in ({}, {"cert": pki.other_client_crt, "key": pki.other_client_key}):
        with slithers.Client(srv.target, ca=pki.ca_crt, timeout=10.0, **kwargs) as c:
            with pytest.raises(slithers.Unavailable):
                c.robots()


def test_tls_options_are_checked(pki: Pki, tmp_path: Path) -> None:
    with pytest.raises(slithers.InvalidArgument, match="cert and key"):
        slithers.Client("127.0.0.1:1", ca=pki.ca_crt, cert=pki.client_crt)
    with pytest.raises(slithers.InvalidArgument, match="ca"):
        slithers.Client("127.0.0.1:1", ca=tmp_path / "missing.crt")
    (tmp_path / "junk.crt").write_text("not a certificate\n")
    with pytest.raises(slithers.InvalidArgument, match="PEM"):
        slithers.Client("127.0.0.1:1", ca=tmp_path / "junk.crt")


def test_tokens(start_server, tmp_path: Path) -> None:
    tokens = tmp_path / "tokens"
    tokens.write_text("# tokens of the test\nwrite-token-0123456789 write\nread-token-0123456789 read\n")
    tokens.chmod(0o600)
    srv = start_server("--auth-token-file", str(tokens), "--model-dir", str(tmp_path / "models"))
    with slithers.Client(srv.target) as anonymous:
        assert anonymous.robots()  # reads are open under --auth-scope writes
        model = husky_copy(anonymous, "py_secure")
        with pytest.raises(slithers.Unauthenticated) as e:
            anonymous.put_robot(model)
    with slithers.Client(srv.target, token="read-token-0123456789") as reader:
        with pytest.raises(slithers.PermissionDenied):
            reader.put_robot(model)
    with slithers.Client(srv.target, token="unknown-token-0123456789") as stranger:
        with pytest.raises(slithers.Unauthenticated) as e:
            stranger.put_robot(model)
        assert "0123456789" not in e.value.message  # no message prints a token
    # The token file form: first non-comment line, first field.
    with slithers.Client(srv.target, token_file=tokens) as writer:
        assert writer.put_robot(model).created
        writer.delete_robot("py_secure")
    with pytest.raises(slithers.InvalidArgument):
        slithers.Client(srv.target, token="has a space")
    # The C++ rule (convert/protocol.hpp): printable ASCII 0x21-0x7e only, so no accented letter.
    with pytest.raises(slithers.InvalidArgument):
        slithers.Client(srv.target, token="caf\u00e9-token-0123456789")


def test_tokens_scope_all_over_tls(start_server, pki: Pki, tmp_path: Path) -> None:
    tokens = tmp_path / "tokens"
    tokens.write_text("all-token-0123456789\n")
    tokens.chmod(0o600)
    srv = start_server("--tls-cert", str(pki.server_crt), "--tls-key", str(pki.server_key), "--auth-token-file",
                       str(tokens), "--auth-scope", "all")
    with slithers.Client(srv.target, ca=pki.ca_crt) as c:
        with pytest.raises(slithers.Unauthenticated):
            c.robots()
        with pytest.raises(slithers.Unauthenticated):
            c.plan(husky_fixed_model(), "sine", duration=1.0)
        assert c.health() == "SERVING"  # the health service stays open
    with slithers.Client(srv.target, ca=pki.ca_crt, token="all-token-0123456789") as c:
        assert len(c.plan("husky_ur5e", "sine", duration=1.0)) == 10
        with c.track("husky_ur5e") as s:
            assert s.step(0.1, [1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0]).step == 0


def husky_fixed_model() -> dict:
    return {
        "name": "one_joint", "base_kind": "BASE_KIND_FIXED",
        "variables": [{"name": "j", "position": {"lower": -3, "upper": 3},
                       "velocity": {"lower": -2, "upper": 2}}],
        "joints": [{"type": "JOINT_TYPE_REVOLUTE", "screw": {"omega": {"z": 1}, "v": {}}}],
        "home": {"position": {"x": 1}, "orientation": {"w": 1}},
    }
