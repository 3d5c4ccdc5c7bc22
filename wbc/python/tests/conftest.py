"""Shared paths and robots of the Python tests."""

from pathlib import Path

import pytest

import wbc

#: The repository root (wbc/python/tests/ → ../../..).
ROOT = Path(__file__).resolve().parents[3]
ROBOTS = ROOT / "robots"


@pytest.fixture(scope="session")
def biped():
    return wbc.Robot.builtin("biped")


@pytest.fixture(scope="session")
def talos():
    return wbc.Robot.builtin("talos")
