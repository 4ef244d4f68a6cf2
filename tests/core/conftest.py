"""Fixtures of the core tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from flint import ctx

#: Bits of arb's reference values: exact to far below a double's ulp.
ARB_PRECISION = 200


@pytest.fixture
def arb_precision() -> Iterator[None]:
    """python-flint's working precision at ``ARB_PRECISION`` bits for one test."""
    previous = ctx.prec
    ctx.prec = ARB_PRECISION
    yield
    ctx.prec = previous
