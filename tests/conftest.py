"""Shared fixtures and hypothesis strategies for the test suite."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, settings

from somersault import Body
from somersault.paper import EXAMPLE

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow], print_blob=True
)
settings.load_profile("default")


@pytest.fixture(scope="session")
def nam2003() -> Body:
    return Body.nam2003()


@pytest.fixture(scope="session")
def paper_plan():
    return EXAMPLE.plan()
