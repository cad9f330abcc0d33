#!/usr/bin/env python3
"""Generates reach_env/_proto (messages and gRPC stubs) from proto/reach/v1/reach.proto.

The .proto is compiled as reach_env/_proto/reach.proto so that the generated modules import
each other inside the package (``from reach_env._proto import reach_pb2``); the message names
stay those of the proto package ``reach.v1``. Uses protoc with grpc_python_plugin when both
are on PATH (Debian: protobuf-compiler, protobuf-compiler-grpc), else grpcio-tools.

Usage: generate_stubs.py [OUT_DIR]   (default: the folder of this script)
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PROTO = HERE.parent / "proto" / "reach" / "v1" / "reach.proto"
PACKAGE_PROTO = Path("reach_env") / "_proto" / "reach.proto"


def _compile(include: Path, out: Path) -> None:
    args = [f"-I{include}", f"--python_out={out}", f"--pyi_out={out}", f"--grpc_out={out}"]
    protoc, plugin = shutil.which("protoc"), shutil.which("grpc_python_plugin")
    if protoc and plugin:
        cmd = [protoc, *args, f"--plugin=protoc-gen-grpc={plugin}", str(PACKAGE_PROTO)]
        subprocess.run(cmd, cwd=include, check=True)
        return
    try:
        from grpc_tools import protoc as grpc_protoc  # type: ignore[import-not-found]
    except ImportError as e:
        raise SystemExit(
            "generate_stubs: need protoc and grpc_python_plugin on PATH "
            "(apt install protobuf-compiler protobuf-compiler-grpc) or grpcio-tools "
            "(pip install grpcio-tools)"
        ) from e
    args[-1] = f"--grpc_python_out={out}"
    if grpc_protoc.main(["protoc", *args, str(include / PACKAGE_PROTO)]) != 0:
        raise SystemExit("generate_stubs: grpcio-tools' protoc failed")


def generate(out_root: Path) -> Path:
    if not PROTO.is_file():
        raise SystemExit(f"generate_stubs: {PROTO} not found (run from a Reach source tree)")
    out = out_root / "reach_env" / "_proto"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        include = Path(tmp)
        (include / PACKAGE_PROTO).parent.mkdir(parents=True)
        shutil.copyfile(PROTO, include / PACKAGE_PROTO)
        staged = include / "out"
        staged.mkdir()
        _compile(include, staged)
        for name in ("reach_pb2.py", "reach_pb2.pyi", "reach_pb2_grpc.py"):
            generated = staged / "reach_env" / "_proto" / name
            if generated.exists():
                # Replace atomically: a test importing the package meanwhile sees old or new.
                tmp_path = out / f".{name}.tmp.{os.getpid()}"
                shutil.copyfile(generated, tmp_path)
                os.replace(tmp_path, out / name)
    init = out / "__init__.py"
    if not init.exists():
        init.write_text('"""Generated from proto/reach/v1/reach.proto by generate_stubs.py."""\n')
    return out


if __name__ == "__main__":
    root = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else HERE
    print(f"generate_stubs: wrote {generate(root)}")
