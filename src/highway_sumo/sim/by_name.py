"""Classes found by a name they carry: how a traffic source (``traffic.source``) and a road kind
(``road.network``) are picked, so that adding one is adding one module, with no list to extend."""

from __future__ import annotations

import importlib
from pathlib import Path


def classes_by_name(package: str, folder: Path, pattern: str, attribute: str) -> dict[str, type]:
    """``name -> class`` for every class defined in a module of ``package`` (in ``folder``) matching the glob
    ``pattern`` whose ``attribute`` is a str (the name it is found by)."""
    found: dict[str, type] = {}
    for path in sorted(folder.glob(pattern)):
        if path.stem == "__init__":
            continue
        module = importlib.import_module(f"{package}.{path.stem}")
        for cls in vars(module).values():
            if not isinstance(cls, type) or cls.__module__ != module.__name__:
                continue  # not a class, or one the module imported
            name = vars(cls).get(attribute)  # its own, not a base class's
            if isinstance(name, str):
                if name in found and found[name] is not cls:
                    raise RuntimeError(f"{attribute} {name!r} is claimed by both {found[name].__qualname__} and "
                                       f"{cls.__qualname__}")
                found[name] = cls
    return found
