"""Fixtures of the Python module's tests (docs/python.md, docs/testing.md).

ctest runs them with PYTHONPATH=<build>/python, LIGHTWARP_CLI=<build>/bin/lightwarp and
LIGHTWARP_BINARY_DIR=<build>; every render runs under the validation layer, and a test fails
when the process saw any validation message during it.
"""
import os
import pathlib

import pytest

import lightwarp

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
SHARED_ASSETS = SOURCE_DIR.parent / "shared" / "assets"


@pytest.fixture
def cli():
    path = os.environ.get("LIGHTWARP_CLI")
    if not path:
        pytest.skip("LIGHTWARP_CLI is not set (ctest sets it)")
    return path


@pytest.fixture
def shared_models():
    folder = SHARED_ASSETS / "models"
    if not folder.is_dir():
        pytest.skip(f"no shared models at {folder}")
    return folder


@pytest.fixture(autouse=True)
def no_validation_messages():
    before = lightwarp._validation_messages()
    yield
    assert lightwarp._validation_messages() == before, "the validation layer reported messages (see stderr)"
