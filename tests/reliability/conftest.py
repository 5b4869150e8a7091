"""Fixtures of the reliability tests (helpers: reliability_helpers.py)."""

import pathlib

import pytest


@pytest.fixture
def bad_yaml(tmp_path):
    """Writes a scenario file and returns its path."""

    def write(text: str, name: str = "bad.yaml") -> pathlib.Path:
        p = tmp_path / name
        p.write_text(text)
        return p

    return write
