"""Optional dependencies (the ``io`` and ``dask`` extras), imported when first needed."""

from __future__ import annotations

import importlib
from typing import Any

from .errors import SlungError


class MissingDependency(SlungError, ImportError):
    """A feature needs a package that is not installed (the message says which extra)."""


def need(module: str, extra: str) -> Any:
    """The module ``module``, or :class:`MissingDependency` naming the extra that brings it
    (``pip install "slung[io]"``)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingDependency(
            f'this needs the Python package {module.split(".")[0]!r}: pip install "slung[{extra}]"'
        ) from None


def have(module: str) -> bool:
    """Whether ``module`` can be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True
