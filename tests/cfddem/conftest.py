"""Fixtures of the cfddem tests (helpers live in cfddem_helpers.py)."""
import pytest

from cfddem import build_info


@pytest.fixture
def solver_built():
    why = build_info.missing_reason()
    if why:
        pytest.skip(why)
