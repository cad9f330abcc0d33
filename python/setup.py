"""Generates the gRPC stubs from ../proto before the package is built (see generate_stubs.py)."""
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

sys.path.insert(0, str(Path(__file__).resolve().parent))
import generate_stubs  # noqa: E402


class BuildWithStubs(build_py):
    def run(self) -> None:
        generate_stubs.generate(Path(__file__).resolve().parent)
        super().run()


setup(cmdclass={"build_py": BuildWithStubs})
