"""`pip install ./python` works: the wheel is built with stubs generated from proto/ and the
installed package (not the source tree) talks to the server."""
from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parent.parent


def _pip_can_build() -> bool:
    probe = "import setuptools, wheel, pip"  # setuptools first: its distutils shim must load first
    return subprocess.run([sys.executable, "-c", probe], capture_output=True).returncode == 0


@pytest.mark.skipif(not _pip_can_build(), reason="pip, setuptools or wheel missing (apt install python3-pip)")
def test_the_wheel_holds_the_generated_stubs_and_works_installed(tmp_path: Path, address: str) -> None:
    # --no-build-isolation: no registry here; the build needs only setuptools and protoc.
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps", "-q", "-w", str(tmp_path), str(PYTHON_DIR)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert build.returncode == 0, build.stderr
    (wheel,) = tmp_path.glob("reach_env-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "reach_env/_proto/reach_pb2.py" in names and "reach_env/_proto/reach_pb2_grpc.py" in names
    site = tmp_path / "site"
    install = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "-q", "--target", str(site), str(wheel)],
        capture_output=True,
        text=True,
    )
    assert install.returncode == 0, install.stderr
    # Only the installed copy on the path (gymnasium from wherever the tests found it).
    path = [Path(p).resolve() for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    others = [str(p) for p in path if p != PYTHON_DIR]
    code = (
        "import reach_env, sys; assert reach_env.__file__.startswith(sys.argv[1]), reach_env.__file__; "
        "env = reach_env.ReachEnv(sys.argv[2]); env.reset(seed=0); env.close(); print('ok')"
    )
    run = subprocess.run(
        [sys.executable, "-c", code, str(site), address],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join([str(site), *others])},
    )
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr
