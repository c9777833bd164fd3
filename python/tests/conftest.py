# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Shared fixtures of the Python tests (run by ctest: python/CMakeLists.txt sets the paths)."""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get(
    "TRUCKMPC_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


def source(relative):
    """A file of the source tree (scenarios/, vehicles/, tests/data/)."""
    return os.path.join(SOURCE_DIR, relative)


@pytest.fixture(scope="session")
def cli():
    """Runs the truckmpc command line; returns the CompletedProcess (text)."""
    path = os.environ.get("TRUCKMPC_CLI")
    if not path:
        pytest.fail("TRUCKMPC_CLI is not set (run the tests through ctest)")

    def run(*args):
        return subprocess.run([path, *map(str, args)], capture_output=True, text=True,
                              check=False)
    return run
