"""Names that moved between modules stay importable from their old place for a while, with a
:class:`DeprecationWarning` naming the new place (a module ``__getattr__``, PEP 562)."""

from __future__ import annotations

import importlib
import warnings


def moved(old_module: str, names: dict):
    """A module ``__getattr__`` for ``old_module`` serving ``names`` (old name -> "new.module")
    from their new module, with a DeprecationWarning naming it; other names raise AttributeError."""

    def __getattr__(name):
        if name in names:
            new = names[name]
            warnings.warn(f"{old_module}.{name} moved to {new}.{name}", DeprecationWarning, stacklevel=2)
            return getattr(importlib.import_module(new), name)
        raise AttributeError(f"module {old_module!r} has no attribute {name!r}")

    return __getattr__


def warn_deprecated(old: str, new: str, *, stacklevel: int = 3) -> None:
    """A DeprecationWarning for an attribute or keyword renamed to ``new`` (kept one release)."""
    warnings.warn(f"{old} is deprecated: use {new}", DeprecationWarning, stacklevel=stacklevel)
