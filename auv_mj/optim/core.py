"""Core of :mod:`auv_mj.optim`: search space, ask/tell base class, result, ``minimize`` driver.

Layers, from the user inwards:

* :class:`SearchSpace` maps the user's (real) coordinates to the *internal* coordinates the
  algorithms search in ("raw", "unit" or "log" per dimension) and rounds integer dimensions.
* :class:`Algorithm` is the ask/tell base class. Subclasses write their algorithm as a generator
  (``_run``): ``F = yield X`` hands a batch of candidates to the caller and receives their fitness,
  ``yield ITERATION_END`` marks the end of an iteration. The base class turns that into ``ask()`` /
  ``tell()``, pads truncated tells and counts iterations.
* :func:`minimize` is a generic driver over the ask/tell loop: budgets, evaluation (serial,
  process pool or a user map), NaN handling, best-so-far tracking, history, callback.
"""

from __future__ import annotations

import math
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Generator, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import Bounds

COORDS: tuple[str, ...] = ("raw", "unit", "log")
ITERATION_END: Any = object()  # sentinel yielded by Algorithm._run at the end of each iteration
METHODS: dict[str, type[Algorithm]] = {}

Batch = Generator[Any, np.ndarray, None]


def register(name: str) -> Callable[[type[Algorithm]], type[Algorithm]]:
    """Class decorator: add an :class:`Algorithm` subclass to :data:`METHODS` under ``name``."""

    def deco(cls: type[Algorithm]) -> type[Algorithm]:
        if name in METHODS:
            raise RuntimeError(f"method {name!r} registered twice")
        cls.name = name
        METHODS[name] = cls
        return cls

    return deco


# --------------------------------------------------------------------------------------------------
# Search space
# --------------------------------------------------------------------------------------------------


def _parse_bounds(bounds: Any) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(bounds, Bounds):
        lb = np.atleast_1d(np.asarray(bounds.lb, dtype=float))
        ub = np.atleast_1d(np.asarray(bounds.ub, dtype=float))
        if lb.ndim != 1 or lb.shape != ub.shape:
            raise ValueError(
                f"bounds: lb and ub must be 1-D of equal length, got {lb.shape}, {ub.shape}"
            )
    else:
        try:
            arr = np.asarray(bounds, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                "bounds must be a sequence of (lb, ub) pairs or scipy.optimize.Bounds"
            ) from exc
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"bounds must have shape (dim, 2), got shape {arr.shape}")
        lb, ub = arr[:, 0].copy(), arr[:, 1].copy()
    if lb.size == 0:
        raise ValueError("bounds: at least one dimension is required")
    if not (np.all(np.isfinite(lb)) and np.all(np.isfinite(ub))):
        raise ValueError("bounds must be finite")
    bad = np.flatnonzero(lb >= ub)
    if bad.size:
        raise ValueError(
            f"bounds: lower bound must be < upper bound, violated in dimension(s) {bad.tolist()}"
        )
    return lb, ub


def _per_dim(value: Any, dim: int, what: str) -> list[Any]:
    if isinstance(value, str) or not isinstance(value, Iterable):
        return [value] * dim
    out = list(value)
    if len(out) != dim:
        raise ValueError(f"{what}: expected {dim} entries (one per dimension), got {len(out)}")
    return out


class SearchSpace:
    """Box-bounded search space with integer dimensions and per-dimension search coordinates.

    Parameters
    ----------
    bounds : sequence of (lb, ub) pairs or scipy.optimize.Bounds, in user coordinates; lb < ub.
    integrality : bool or sequence of bool (default all False). An integer dimension [a, b] (a, b
        integers) is searched as a continuous variable on [a - 0.5, b + 0.5] and mapped to
        ``floor(v + 0.5)`` clipped to [a, b], so each integer owns a unit-width cell.
    coords : "raw" | "unit" | "log", one for all dimensions, a sequence, or a mapping name -> coord.
        raw: internal = value. unit: internal = (value - lo) / (hi - lo) in [0, 1]. log: internal =
        log10(value), needs lo > 0 (for integers lo = a - 0.5). lo, hi are the (relaxed) bounds.
    names : optional names of the dimensions (default "x0", "x1", ...).
    """

    def __init__(
        self,
        bounds: Any,
        integrality: bool | Sequence[bool] | None = None,
        coords: str | Sequence[str] | Mapping[str, str] = "raw",
        names: Sequence[str] | None = None,
    ) -> None:
        lb, ub = _parse_bounds(bounds)
        dim = lb.size
        self.names: tuple[str, ...] = (
            tuple(f"x{i}" for i in range(dim))
            if names is None
            else tuple(str(n) for n in _per_dim(names, dim, "names"))
        )
        if len(set(self.names)) != dim:
            raise ValueError("names must be unique")
        integ = np.array(
            [
                bool(v)
                for v in _per_dim(False if integrality is None else integrality, dim, "integrality")
            ]
        )
        if isinstance(coords, Mapping):
            unknown = set(coords) - set(self.names)
            if unknown:
                raise ValueError(f"coords: unknown dimension name(s) {sorted(unknown)}")
            coords = [coords.get(n, "raw") for n in self.names]
        cl = _per_dim(coords, dim, "coords")
        for c in cl:
            if c not in COORDS:
                raise ValueError(f"coords: unknown coordinate system {c!r}; choose from {COORDS}")
        if np.any(integ & ((lb != np.round(lb)) | (ub != np.round(ub)))):
            raise ValueError("bounds of integer dimensions must be integers")
        self.dim = dim
        self.user_lower, self.user_upper, self.integrality = lb, ub, integ
        self.coords: tuple[str, ...] = tuple(cl)
        self._unit = np.array([c == "unit" for c in cl])
        self._log = np.array([c == "log" for c in cl])
        self._rlo = np.where(integ, lb - 0.5, lb)  # relaxed (continuous) user bounds
        self._rhi = np.where(integ, ub + 0.5, ub)
        bad = np.flatnonzero(self._log & (self._rlo <= 0))
        if bad.size:
            raise ValueError(
                f"coords 'log' needs a positive lower bound (a - 0.5 > 0 for integers); "
                f"violated in dimension(s) {bad.tolist()}"
            )
        self.lower = self._rlo.copy()
        self.upper = self._rhi.copy()
        self.lower[self._unit], self.upper[self._unit] = 0.0, 1.0
        self.lower[self._log] = np.log10(self._rlo[self._log])
        self.upper[self._log] = np.log10(self._rhi[self._log])

    @classmethod
    def from_named(
        cls,
        params: Mapping[str, tuple[float, float]],
        integer: Iterable[str] = (),
        coords: str | Mapping[str, str] = "raw",
    ) -> SearchSpace:
        """Build from ``{name: (lb, ub)}``; ``integer`` lists the integer-valued names."""
        names = list(params)
        ints = set(integer)
        unknown = ints - set(names)
        if unknown:
            raise ValueError(f"integer: unknown dimension name(s) {sorted(unknown)}")
        return cls([params[n] for n in names], [n in ints for n in names], coords, names)

    def _check_last(self, a: np.ndarray, what: str) -> None:
        if a.ndim not in (1, 2) or a.shape[-1] != self.dim:
            raise ValueError(
                f"{what}: expected shape ({self.dim},) or (k, {self.dim}), got {a.shape}"
            )

    def to_user(self, z: Any) -> np.ndarray:
        """Internal -> user coordinates; clips into the bounds and rounds integer dimensions."""
        z = np.asarray(z, dtype=float)
        self._check_last(z, "to_user")
        v = z.copy()
        v[..., self._unit] = self._rlo[self._unit] + z[..., self._unit] * (
            self._rhi[self._unit] - self._rlo[self._unit]
        )
        v[..., self._log] = 10.0 ** z[..., self._log]
        v = np.clip(v, self._rlo, self._rhi)
        return np.where(
            self.integrality, np.clip(np.floor(v + 0.5), self.user_lower, self.user_upper), v
        )

    def to_internal(self, x: Any) -> np.ndarray:
        """User -> internal coordinates. Raises ValueError if x is outside the bounds."""
        x = np.asarray(x, dtype=float)
        self._check_last(x, "to_internal")
        if np.any(~np.isfinite(x)) or np.any(x < self.user_lower) or np.any(x > self.user_upper):
            raise ValueError("point outside the bounds")
        z = x.copy()
        z[..., self._unit] = (x[..., self._unit] - self._rlo[self._unit]) / (
            self._rhi[self._unit] - self._rlo[self._unit]
        )
        z[..., self._log] = np.log10(x[..., self._log])
        return np.clip(z, self.lower, self.upper)

    def as_dict(self, x: Any) -> dict[str, float]:
        """Name -> value for one point in user coordinates."""
        return {n: float(v) for n, v in zip(self.names, np.asarray(x, dtype=float), strict=True)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly description of the space."""
        return {
            "names": list(self.names),
            "lower": self.user_lower.tolist(),
            "upper": self.user_upper.tolist(),
            "integrality": self.integrality.tolist(),
            "coords": list(self.coords),
        }


# --------------------------------------------------------------------------------------------------
# Random numbers and options
# --------------------------------------------------------------------------------------------------


def as_generator(rng: int | np.random.Generator | None) -> tuple[np.random.Generator, int | None]:
    """Return (generator, seed record). ``None`` draws fresh OS entropy and records it."""
    if isinstance(rng, np.random.Generator):
        return rng, None
    if rng is None:
        ss = np.random.SeedSequence()
        return np.random.default_rng(ss), int(ss.entropy)
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, (bool, np.bool_)) and rng >= 0:
        return np.random.default_rng(int(rng)), int(rng)
    raise ValueError(f"rng must be a non-negative int seed, a numpy Generator or None, got {rng!r}")


@dataclass(frozen=True)
class NoOptions:
    """Options of an algorithm that has none."""


def _is_bool(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_))


# (type of the default, accepts(value), convert, description); bool first: a bool is an int
_OPTION_TYPES: tuple[tuple[type, Callable[[Any], bool], Callable[[Any], Any], str], ...] = (
    (bool, _is_bool, bool, "a bool"),
    (int, lambda v: isinstance(v, (int, np.integer)) and not _is_bool(v), int, "an int"),
    (
        float,
        lambda v: isinstance(v, (int, float, np.number)) and not _is_bool(v),
        float,
        "a number",
    ),
    (str, lambda v: isinstance(v, str), str, "a str"),
)


def _coerce(name: str, value: Any, default: Any) -> Any:
    """Coerce an option value to the type of its default; raise ValueError on a mismatch."""
    for kind, accepts, convert, what in _OPTION_TYPES:
        if isinstance(default, kind):
            if not accepts(value):
                raise ValueError(f"option {name!r} must be {what}, got {value!r}")
            return convert(value)
    return value


# --------------------------------------------------------------------------------------------------
# Ask/tell base class
# --------------------------------------------------------------------------------------------------


class Algorithm(ABC):
    """Ask/tell base class. All positions are in internal coordinates within [lower, upper].

    Loop::

        opt = IBKA(space.lower, space.upper, max_iter=30, pop_size=10, rng=1)
        while not opt.finished:
            Z = opt.ask()                                   # (k, dim), internal coordinates
            opt.tell(Z, [f(space.to_user(z)) for z in Z])
            if opt.iteration_done: ...                      # iteration opt.nit just completed

    ``tell`` may receive only the first rows of the last ``ask`` (a truncated final batch); the
    missing candidates are treated as having fitness +inf. Non-finite fitness values are treated
    as +inf.
    Iteration 0 is the initial population; ``nit`` counts completed iterations after it.
    """

    name: ClassVar[str] = ""
    Options: ClassVar[type] = NoOptions
    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = {}
    min_pop_size: ClassVar[int] = 2

    @classmethod
    def default_pop_size(cls, dim: int) -> int:
        """Population size used when none is given (the paper's 10 unless overridden)."""
        return 10

    @classmethod
    def initial_evals(cls, pop_size: int) -> int:
        """Evaluations of iteration 0."""
        return pop_size

    @classmethod
    def evals_per_iteration(cls, pop_size: int) -> int:
        """Evaluations of each later iteration."""
        return pop_size

    @classmethod
    def resolve_options(cls, options: Mapping[str, Any] | Any | None = None) -> Any:
        """Options dataclass from a mapping: preset first, then explicit entries.

        Raises ValueError on unknown names, unknown presets and wrongly typed values.
        """
        if isinstance(options, cls.Options):
            return options
        given = dict(options or {})
        defaults = {f.name: f.default for f in fields(cls.Options)}
        unknown = sorted(set(given) - set(defaults))
        if unknown:
            raise ValueError(
                f"unknown option(s) {unknown} for method {cls.name!r}; "
                f"valid options: {sorted(defaults)}"
            )
        values: dict[str, Any] = {}
        if "preset" in defaults:
            preset = given.get("preset", defaults["preset"])
            if preset not in cls.PRESETS:
                raise ValueError(
                    f"unknown preset {preset!r} for method {cls.name!r}; "
                    f"choose from {sorted(cls.PRESETS)}"
                )
            values.update(cls.PRESETS[preset])
        values.update(given)
        return cls.Options(**{k: _coerce(k, v, defaults[k]) for k, v in values.items()})

    @classmethod
    def check_pop_size(cls, pop_size: int | None, dim: int) -> int:
        """Resolve and validate the population size."""
        pop = cls.default_pop_size(dim) if pop_size is None else pop_size
        if (
            isinstance(pop, (bool, np.bool_))
            or not isinstance(pop, (int, np.integer))
            or pop < cls.min_pop_size
        ):
            raise ValueError(
                f"pop_size must be an int >= {cls.min_pop_size} for method {cls.name!r}, "
                f"got {pop!r}"
            )
        return int(pop)

    def __init__(
        self,
        lower: Any,
        upper: Any,
        *,
        max_iter: int,
        pop_size: int | None = None,
        rng: int | np.random.Generator | None = None,
        options: Mapping[str, Any] | Any | None = None,
        x0: Any = None,
    ) -> None:
        self.lower = np.array(lower, dtype=float).ravel()
        self.upper = np.array(upper, dtype=float).ravel()
        if self.lower.shape != self.upper.shape or not np.all(self.lower < self.upper):
            raise ValueError("lower and upper must have equal shapes and lower < upper")
        self.dim = self.lower.size
        if (
            isinstance(max_iter, bool)
            or not isinstance(max_iter, (int, np.integer))
            or max_iter < 0
        ):
            raise ValueError(f"max_iter must be an int >= 0, got {max_iter!r}")
        self.max_iter = int(max_iter)
        self.pop_size = self.check_pop_size(pop_size, self.dim)
        self.rng, _ = as_generator(rng)
        self.options = self.resolve_options(options)
        self.x0: np.ndarray | None = None
        if x0 is not None:
            x0 = np.array(x0, dtype=float).ravel()
            if x0.shape != (self.dim,) or np.any(x0 < self.lower) or np.any(x0 > self.upper):
                raise ValueError("x0 must have one entry per dimension and lie within the bounds")
            self.x0 = x0
        self._fitness = np.full(0, np.inf)
        self._stop_reason: str | None = None
        self._pending: np.ndarray | None = None
        self._ends = 0
        self._exhausted = False
        self.iteration_done = False
        self._gen = self._run()

    # ---- to implement -------------------------------------------------------------------------
    @abstractmethod
    def _run(self) -> Batch:
        """Generator: ``F = yield X`` per batch, ``yield ITERATION_END`` per iteration (incl. 0)."""

    # ---- helpers for subclasses ---------------------------------------------------------------
    def _uniform(self, n: int) -> np.ndarray:
        return self.lower + self.rng.random((n, self.dim)) * (self.upper - self.lower)

    def _initial_population(self) -> np.ndarray:
        X = self._uniform(self.pop_size)
        if self.x0 is not None:
            X[0] = self.x0
        return X

    def _clip(self, X: np.ndarray) -> np.ndarray:
        return np.clip(X, self.lower, self.upper)

    # ---- public state -------------------------------------------------------------------------
    @property
    def nit(self) -> int:
        """Completed iterations after the initial population (0 once iteration 0 is done)."""
        return max(self._ends - 1, 0)

    @property
    def current_iteration(self) -> int:
        """Index of the iteration in progress (0 = initial population); after the tell that
        completes an iteration it already names the next one."""
        return self._ends

    @property
    def finished(self) -> bool:
        """True once ``max_iter`` iterations are complete (or the algorithm stopped)."""
        return self._exhausted or (self._ends - 1 >= self.max_iter) or self._stop_reason is not None

    @property
    def stop_reason(self) -> str | None:
        """Why the algorithm stopped by itself (None: it did not)."""
        return self._stop_reason

    @property
    def population_fitness(self) -> np.ndarray:
        """Fitness of the current population (+inf for non-finite or unevaluated)."""
        return np.array(self._fitness, dtype=float)

    def ask(self) -> np.ndarray:
        """Next batch of candidates, shape (k, dim), internal coordinates. Repeats until told."""
        if self._pending is None:
            if self.finished:
                raise RuntimeError("ask() after the algorithm finished")
            try:
                item = next(self._gen)
            except StopIteration:
                self._exhausted = True
                raise RuntimeError("ask() after the algorithm finished") from None
            self._pending = self._check_batch(item)
        return self._pending.copy()

    def tell(self, X: Any, F: Any) -> None:
        """Report the fitness of (the first rows of) the last ``ask``."""
        if self._pending is None:
            raise RuntimeError("tell() without a pending ask()")
        X = np.asarray(X, dtype=float)
        F = np.asarray(F, dtype=float).ravel()
        k = F.size
        if X.ndim != 2 or X.shape[0] != k or k > self._pending.shape[0] or X.shape[1] != self.dim:
            raise ValueError(
                f"tell(): X {X.shape} and F ({k},) do not match the asked batch "
                f"{self._pending.shape}"
            )
        if not np.array_equal(X, self._pending[:k]):
            raise ValueError("tell() must receive the rows returned by ask(), in order")
        full = np.full(self._pending.shape[0], np.inf)
        full[:k] = np.where(np.isfinite(F), F, np.inf)
        self._pending = None
        self.iteration_done = False
        try:
            item = self._gen.send(full)
        except StopIteration:
            self._exhausted = True
            return
        if item is ITERATION_END:
            self._ends += 1
            self.iteration_done = True
        else:
            self._pending = self._check_batch(item)

    def _check_batch(self, item: Any) -> np.ndarray:
        if item is ITERATION_END or not isinstance(item, np.ndarray) or item.ndim != 2:
            raise RuntimeError(f"{type(self).__name__}._run yielded an invalid batch")
        return item


# --------------------------------------------------------------------------------------------------
# Result
# --------------------------------------------------------------------------------------------------


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


@dataclass
class OptimizeResult:
    """Result of :func:`minimize` (also passed, in progress, to the callback).

    ``x`` is in user coordinates (integer dims exact), ``fun = inf`` if no evaluation was finite.
    ``history[i]`` has ``nit``, ``nfev_so_far``, ``best_so_far``, ``population_fitness`` and
    ``complete`` (False only for a final iteration cut short by ``max_evals``).
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    history: list[dict[str, Any]]
    message: str
    success: bool
    method: str
    options: dict[str, Any]
    pop_size: int = 0
    max_iter: int = 0
    max_evals: int | None = None
    seed: int | None = None
    space: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable dict; non-finite floats (inf) become None."""
        return _jsonable(asdict(self))


# --------------------------------------------------------------------------------------------------
# Evaluation
# --------------------------------------------------------------------------------------------------


def _collect(values: Iterable[Any], k: int) -> np.ndarray:
    out = np.full(k, np.inf)
    n = 0
    for n, v in enumerate(values, start=1):
        if n > k:
            break
        out[n - 1] = float(v)
    if n != k:
        raise ValueError(f"workers map returned {n} values for {k} points")
    return np.where(np.isfinite(out), out, np.inf)


@contextmanager
def _evaluator(
    func: Callable[[np.ndarray], float], workers: Any
) -> Iterator[Callable[[list], np.ndarray]]:
    """Yield ``evaluate(list_of_x) -> fitness array`` (non-finite -> +inf), one map per batch."""
    if callable(workers):
        yield lambda xs: _collect(workers(func, xs), len(xs))
        return
    if (
        isinstance(workers, (bool, np.bool_))
        or not isinstance(workers, (int, np.integer))
        or (workers < 1 and workers != -1)
    ):
        raise ValueError(
            f"workers must be an int >= 1, -1 (all cores) or a map-like callable, got {workers!r}"
        )
    n = (os.cpu_count() or 1) if workers == -1 else int(workers)
    if n == 1:
        yield lambda xs: _collect(map(func, xs), len(xs))
        return
    with ProcessPoolExecutor(max_workers=n) as pool:
        yield lambda xs: _collect(pool.map(func, xs), len(xs))


# --------------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------------


def schedule_length(
    cls: type[Algorithm], pop_size: int, max_iter: int | None, max_evals: int | None
) -> int:
    """Iterations T the algorithm's schedules are built for: ``max_iter``, or the iterations that
    ``max_evals`` reaches (a final partial iteration counts), whichever is smaller."""
    if max_iter is None and max_evals is None:
        raise ValueError("give a budget: max_iter and/or max_evals")
    T = math.inf
    if max_iter is not None:
        if (
            isinstance(max_iter, bool)
            or not isinstance(max_iter, (int, np.integer))
            or max_iter < 0
        ):
            raise ValueError(f"max_iter must be an int >= 0, got {max_iter!r}")
        T = int(max_iter)
    if max_evals is not None:
        if (
            isinstance(max_evals, bool)
            or not isinstance(max_evals, (int, np.integer))
            or max_evals < 1
        ):
            raise ValueError(f"max_evals must be an int >= 1, got {max_evals!r}")
        rest = int(max_evals) - cls.initial_evals(pop_size)
        T = min(T, max(0, -(-rest // cls.evals_per_iteration(pop_size))))
    return int(T)


def minimize(
    func: Callable[[np.ndarray], float],
    bounds: Any,
    *,
    method: str = "ibka",
    options: Mapping[str, Any] | None = None,
    integrality: bool | Sequence[bool] | None = None,
    coords: str | Sequence[str] | Mapping[str, str] | None = None,
    pop_size: int | None = None,
    rng: int | np.random.Generator | None = None,
    workers: int | Callable[..., Iterable[float]] = 1,
    max_iter: int | None = None,
    max_evals: int | None = None,
    callback: Callable[[OptimizeResult], bool | None] | None = None,
    x0: Any = None,
) -> OptimizeResult:
    """Minimise ``func`` over a box with one of :data:`METHODS` (see docs/optim.md).

    ``bounds`` may also be a :class:`SearchSpace` (then ``integrality`` and ``coords`` must be
    None).
    ``coords`` defaults to "raw". ``rng=None`` draws OS entropy (recorded in ``result.seed``).
    ``workers``: 1 serial, n > 1 a process pool of n (-1: all cores), or ``workers(func, xs)`` map.
    """
    if not callable(func):
        raise TypeError("func must be callable")
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose from {sorted(METHODS)}")
    cls = METHODS[method]
    if isinstance(bounds, SearchSpace):
        if integrality is not None or coords is not None:
            raise ValueError("with a SearchSpace, give integrality and coords to the SearchSpace")
        space = bounds
    else:
        space = SearchSpace(bounds, integrality, "raw" if coords is None else coords)
    opts = cls.resolve_options(options)
    pop = cls.check_pop_size(pop_size, space.dim)
    T = schedule_length(cls, pop, max_iter, max_evals)
    if callback is not None and not callable(callback):
        raise TypeError("callback must be callable")
    gen, seed = as_generator(rng)
    z0 = None if x0 is None else space.to_internal(np.asarray(x0, dtype=float).ravel())
    alg = cls(space.lower, space.upper, max_iter=T, pop_size=pop, rng=gen, options=opts, x0=z0)

    best_x: np.ndarray | None = None
    best_f = math.inf
    nfev = 0
    nit_done = 0
    history: list[dict[str, Any]] = []
    reasons: list[str] = []

    def snapshot(message: str) -> OptimizeResult:
        x = np.full(space.dim, np.nan) if best_x is None else best_x.copy()
        return OptimizeResult(
            x=x,
            fun=best_f,
            nfev=nfev,
            nit=nit_done,
            history=list(history),
            message=message,
            success=math.isfinite(best_f),
            method=method,
            options=asdict(alg.options),
            pop_size=pop,
            max_iter=T,
            max_evals=max_evals,
            seed=seed,
            space=space.to_dict(),
        )

    def record(it: int, complete: bool) -> None:
        history.append(
            {
                "nit": it,
                "nfev_so_far": nfev,
                "best_so_far": best_f,
                "population_fitness": alg.population_fitness.tolist(),
                "complete": complete,
            }
        )

    with _evaluator(func, workers) as evaluate:
        while True:
            Z = alg.ask()
            it = alg.current_iteration
            k = Z.shape[0] if max_evals is None else min(Z.shape[0], max_evals - nfev)
            X = space.to_user(Z[:k])
            F = evaluate([row.copy() for row in X])
            if best_x is None:
                best_x = X[0].copy()
            if k:
                i = int(np.argmin(F))
                if F[i] < best_f:
                    best_f, best_x = float(F[i]), X[i].copy()
            nfev += k
            alg.tell(Z[:k], F)
            out_of_evals = max_evals is not None and nfev >= max_evals
            if alg.iteration_done and k == Z.shape[0]:
                nit_done = it
                record(it, True)
                if callback is not None and callback(snapshot("in progress")):
                    reasons.append("stopped by callback")
                    break
                if it >= T:
                    reasons.append("maximum number of iterations reached")
            elif out_of_evals:
                record(it, False)
            if out_of_evals:
                reasons.append("maximum number of function evaluations reached")
            if alg.stop_reason is not None:
                reasons.append(f"algorithm stopped: {alg.stop_reason}")
            if reasons:
                break
    message = " and ".join(dict.fromkeys(reasons))
    if not math.isfinite(best_f):
        message += (
            "; no finite function value was found (all evaluations NaN or inf): "
            "x is the first evaluated point"
        )
    return snapshot(message)
