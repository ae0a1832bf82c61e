"""Safe YAML loading that remembers where each key was written, for error messages with line numbers.

:func:`load_yaml` returns plain data (dicts, lists, scalars) built with ``yaml.SafeLoader``; every
mapping is a :class:`LocatedDict` that knows the line of each of its keys, so a validator can say
``quick.yaml:12: budget.iterations: must be a positive integer``. Duplicate keys are errors.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_mj.errors import InputError
from auv_mj.textio import read_text


class LocatedDict(dict):
    """A dict that also records the 1-based source line of each key (``key_lines``)."""

    key_lines: dict[Any, int]
    line: int | None

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.key_lines = {}
        self.line = None


class _KeyError(Exception):
    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line, self.message = line, message


class _Loader(yaml.SafeLoader):
    """SafeLoader whose mappings are LocatedDicts and that rejects duplicate keys."""


def _construct_mapping(loader: _Loader, node: yaml.MappingNode) -> LocatedDict:
    loader.flatten_mapping(node)
    out = LocatedDict()
    out.line = node.start_mark.line + 1
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise _KeyError(key_node.start_mark.line + 1, "unhashable mapping key") from None
        if key in out:
            raise _KeyError(key_node.start_mark.line + 1, f"duplicate key {key!r}")
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = key_node.start_mark.line + 1
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_yaml(path: str | Path) -> Any:
    """Load a YAML file safely; raise :class:`InputError` for unreadable or malformed files."""
    path = Path(path)
    text = read_text(path)  # UTF-8 with or without BOM, UTF-16 with BOM; else one line
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader derives from SafeLoader
    except _KeyError as exc:
        raise InputError(f"{path}:{exc.line}: {exc.message}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"{path}{where}: invalid YAML: {problem}") from None
    return data


def dump_yaml(data: Any) -> str:
    """Plain YAML text of plain data (for the resolved config written with the results)."""
    return yaml.safe_dump(plain_data(data), sort_keys=False, default_flow_style=None)


def plain_data(value: Any) -> Any:
    """Plain dicts (string keys), lists and Python scalars of nested mappings, sequences and
    numpy scalars (the one converter for YAML/JSON-ready config data)."""
    if isinstance(value, Mapping):
        return {str(k): plain_data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain_data(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
