"""Config validation helpers: values with their location (file, key path, line), checked one by one.

Every check raises :class:`~auv_mj.errors.InputError` as ``FILE:LINE: key.path: message``. Used by
every study's config (:mod:`auv_mj.experiment.config`, :mod:`auv_mj.robustness.config`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from auv_mj.errors import InputError
from auv_mj.limits import size_error
from auv_mj.study.yamlio import LocatedDict


class At:
    """Where a value sits in a config: file, dotted key path, line."""

    def __init__(self, file: str, path: str = "", line: int | None = None):
        self.file, self.path, self.line = file, path, line

    def key(self, container: Any, key: Any) -> At:
        line = container.key_lines.get(key, self.line) if isinstance(container, LocatedDict) else self.line
        path = f"{self.path}.{key}" if self.path else str(key)
        return At(self.file, path, line)

    def index(self, i: int, value: Any) -> At:
        line = value.line if isinstance(value, LocatedDict) and value.line else self.line
        return At(self.file, f"{self.path}[{i}]", line)

    def error(self, message: str) -> InputError:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return InputError(f"{where}: {self.path or 'config'}: {message}")


def mapping(value: Any, at: At, allowed: set[str], required: Sequence[str] = ()) -> Mapping:
    if not isinstance(value, Mapping):
        raise at.error(f"must be a mapping, got {type(value).__name__}")
    for k in value:
        if k not in allowed:
            raise at.key(value, k).error(f"unknown key; expected one of {sorted(allowed)}")
    for k in required:
        if k not in value:
            raise at.error(f"missing key {k!r}")
    return value


def number(value: Any, at: At, *, positive: bool = False, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise at.error(f"must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise at.error(f"must be positive, got {value!r}")
    if minimum is not None and value < minimum:
        raise at.error(f"must be >= {minimum:g}, got {value!r}")
    return float(value)


def integer(value: Any, at: At, *, minimum: int | None = None, limit: str | None = None) -> int:
    """An integer (an integer-valued float such as ``1.0e8`` counts), at least ``minimum`` and
    within the size limit named ``limit`` (:data:`auv_mj.limits.LIMITS`)."""
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if isinstance(value, str):
        num = _numeric_text(value)
        if num is not None and limit is not None and size_error(limit, num):
            raise at.error(size_error(limit, num))
        if num is not None:
            raise at.error(f"must be an integer, got the text {value!r} (YAML reads 1e8 as text: "
                           f"write {num:.0f} or 1.0e+8)")
    if isinstance(value, bool) or not isinstance(value, int):
        raise at.error(f"must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise at.error(f"must be >= {minimum}, got {value}")
    if limit is not None and size_error(limit, value):
        raise at.error(size_error(limit, value))
    return int(value)


def _numeric_text(text: str) -> float | None:
    try:
        num = float(text)
    except ValueError:
        return None
    return num if math.isfinite(num) else None


def boolean(value: Any, at: At) -> bool:
    if not isinstance(value, bool):
        raise at.error(f"must be true or false, got {value!r}")
    return value


def string(value: Any, at: At, choices: Sequence[str] | None = None) -> str:
    if not isinstance(value, str):
        raise at.error(f"must be a string, got {value!r}")
    if choices is not None and value not in choices:
        raise at.error(f"unknown value {value!r}; expected one of {sorted(choices)}")
    return value


def interval(value: Any, at: At, *, integers: bool = False) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise at.error(f"must be a [lower, upper] pair, got {value!r}")
    conv = integer if integers else number
    lo, hi = conv(value[0], at), conv(value[1], at)
    if not lo < hi:
        raise at.error(f"lower bound {lo:g} must be below the upper bound {hi:g}")
    return lo, hi



#: A name that becomes a file or folder name: one safe path component (no separators, no ``..``,
#: no leading dot or dash, no spaces or control characters).
SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")
SAFE_NAME_MAX = 100


def safe_name(value: Any, at: At, what: str = "name") -> str:
    """A string that is safe as a single path component (see :data:`SAFE_NAME`)."""
    text = string(value, at)
    if not SAFE_NAME.fullmatch(text) or len(text) > SAFE_NAME_MAX or ".." in text:
        raise at.error(f"{what} {text!r} cannot be a file name: use letters, digits and _ . + - "
                       f"(starting with a letter or digit, no '..', at most {SAFE_NAME_MAX} "
                       f"characters)")
    return text
