"""The seed paper's reported results (protocol section 10), for side-by-side comparisons.

Wang, Zhang, Ren, Wang (2025), J. Mar. Sci. Eng. 13(10):2018, Tables 3-10, on the paper's own
(unpublished) linear model at 5 m/s. ``None`` marks a value the paper does not report.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType


@dataclasses.dataclass(frozen=True)
class PaperRow:
    table: str
    weights: str
    controller: str
    q: tuple[float, ...]
    r: float
    horizon: int
    fitness: float
    ov: float | None
    iae: float
    itae: float
    iavu: float


ROWS: tuple[PaperRow, ...] = (
    PaperRow("3/5", "W1", "ibka", (0.11, 5.09, 20.0), 0.41, 5, 306.400, 1.7e-3, 14.717, 140.870, 14.497),
    PaperRow("3/5", "W1", "bka", (0.10, 2.33, 12.01), 0.32, 16, 309.649, 3.2e-3, 14.887, 153.425, 15.524),
    PaperRow("3/5", "W1", "baseline", (0.1, 0.1, 100.0), 0.5, 10, 352.699, 3.13, 15.652, 172.288, 14.761),
    PaperRow("4/6", "W2", "ibka", (0.20, 5.18, 14.66), 0.10, 10, 308.152, 6.7e-2, 14.668, 143.862, 14.704),
    PaperRow("4/6", "W2", "bka", (0.15, 1.85, 6.83), 0.10, 5, 313.993, 4.8e-2, 15.047, 164.673, 14.701),
    PaperRow("7/8", "W3", "ibka", (1.90, 0.01, 0.40, 48.35), 0.02, 2, 383.85, None, 1.098, 18.049, 25.772),
    PaperRow("7/8", "W3", "bka", (0.01, 0.01, 0.01, 3.78), 0.01, 2, 392.29, None, 1.142, 20.316, 25.774),
    PaperRow("7/8", "W3", "baseline", (1, 1, 1, 10), 0.1, 10, 1946.89, None, 13.492, 345.682, 25.907),
    PaperRow("9/10", "W3", "woa", (0.01, 0.01, 0.01, 9.512), 0.03, 2, 395.66, None, 1.166, 20.663, 25.835),
    PaperRow("9/10", "W3", "pso", (1.37, 0.10, 0.01, 200), 0.69, 27, 397.11, None, 1.179, 20.780, 25.846),
    PaperRow("9/10", "W3", "ga", (5.35, 0.10, 0.10, 190.65), 0.39, 22, 399.93, None, 1.202, 20.238, 25.882),
    PaperRow("9/10", "W3", "gwo", (2.71, 0.21, 0.10, 200.00), 0.57, 20, 397.63, None, 1.185, 20.737, 25.841),
)

#: Headline claims (protocol section 10): relative improvement of IBKA over the baseline, percent.
CLAIMS = MappingProxyType({
    "heading_W1": {"IAE": -5.97, "ITAE": -18.24},
    "heading_W2": {"IAE": -6.29, "ITAE": -16.50},
    "depth_W3": {"IAE": -91.86, "ITAE": -94.78},
})


def rows(table: str | None = None, controller: str | None = None) -> list[PaperRow]:
    """The paper's rows, optionally filtered by table and controller."""
    return [r for r in ROWS if (table is None or r.table == table)
            and (controller is None or r.controller == controller)]
