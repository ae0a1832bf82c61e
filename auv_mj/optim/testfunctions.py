"""Benchmark functions for the optimiser tests and the quality table.

All live on the box ``BOX = (-5, 10)`` per dimension, which is deliberately asymmetric: its centre
is 2.5, not 0. The *shifted* variants have their optimum (f = 0) at ``default_shift(dim)``, a fixed
vector away from both the origin and the centre:
``o_i = -4.2 + 13.4 * frac(0.37 + 0.618034 i)`` (dim 5: 0.76, 9.04, 3.92, -1.20, 7.08). The
*unshifted* sphere and Rastrigin have their optimum at the origin, the unshifted Rosenbrock at
(1, ..., 1). The objects are picklable (for process pools) and callable as ``f(x) -> float``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

BOX: tuple[float, float] = (-5.0, 10.0)


def default_shift(dim: int) -> np.ndarray:
    """Fixed optimum location of the shifted functions (inside BOX, away from 0 and 2.5)."""
    i = np.arange(dim)
    return -4.2 + 13.4 * np.mod(0.37 + 0.618034 * i, 1.0)


def _sphere(z: np.ndarray) -> float:
    return float(np.sum(z * z))


def _rastrigin(z: np.ndarray) -> float:
    return float(10.0 * z.size + np.sum(z * z - 10.0 * np.cos(2.0 * np.pi * z)))


def _rosenbrock(z: np.ndarray) -> float:
    return float(np.sum(100.0 * (z[1:] - z[:-1] ** 2) ** 2 + (1.0 - z[:-1]) ** 2))


_KERNELS: dict[str, Callable[[np.ndarray], float]] = {
    "sphere": _sphere,
    "rastrigin": _rastrigin,
    "rosenbrock": _rosenbrock,
}
# the kernel's own optimum: z* = 0 for sphere/rastrigin, 1 for rosenbrock
_KERNEL_OPT: dict[str, float] = {"sphere": 0.0, "rastrigin": 0.0, "rosenbrock": 1.0}


@dataclass(frozen=True)
class TestFunction:
    """``f(x) = kernel(x - x_opt + z*)``; minimum 0 at ``x_opt``, searched on ``bounds``."""

    __test__ = False  # not a pytest test class

    name: str
    kind: str
    x_opt: tuple[float, ...]

    @property
    def dim(self) -> int:
        """Number of dimensions."""
        return len(self.x_opt)

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """BOX in every dimension."""
        return [BOX] * self.dim

    def __call__(self, x: np.ndarray) -> float:
        z = np.asarray(x, dtype=float) - np.asarray(self.x_opt) + _KERNEL_OPT[self.kind]
        return _KERNELS[self.kind](z)


def _make(kind: str, dim: int, shifted: bool) -> TestFunction:
    if dim < 2:
        raise ValueError("test functions need dim >= 2")
    x_opt = default_shift(dim) if shifted else np.full(dim, _KERNEL_OPT[kind])
    name = ("shifted_" if shifted else "") + kind
    return TestFunction(name, kind, tuple(float(v) for v in x_opt))


def shifted_sphere(dim: int) -> TestFunction:
    """Sphere with its optimum at default_shift(dim)."""
    return _make("sphere", dim, True)


def shifted_rastrigin(dim: int) -> TestFunction:
    """Rastrigin with its optimum at default_shift(dim)."""
    return _make("rastrigin", dim, True)


def shifted_rosenbrock(dim: int) -> TestFunction:
    """Rosenbrock with its optimum at default_shift(dim)."""
    return _make("rosenbrock", dim, True)


def sphere(dim: int) -> TestFunction:
    """Sphere, optimum at the origin."""
    return _make("sphere", dim, False)


def rastrigin(dim: int) -> TestFunction:
    """Rastrigin, optimum at the origin."""
    return _make("rastrigin", dim, False)


def rosenbrock(dim: int) -> TestFunction:
    """Rosenbrock, optimum at (1, ..., 1)."""
    return _make("rosenbrock", dim, False)


SHIFTED: tuple[Callable[[int], TestFunction], ...] = (
    shifted_sphere,
    shifted_rastrigin,
    shifted_rosenbrock,
)
UNSHIFTED: tuple[Callable[[int], TestFunction], ...] = (sphere, rastrigin, rosenbrock)
