"""Write the NPS AUV II's display hull, a torpedo, as a Wavefront OBJ: ``assets/npsauv2/hull.obj``.

A body of revolution about x (MJCF body frame FLU, origin CO), 5.3 m long and 0.53 m in diameter
(the vehicle data's length L and cross-flow section Hx = Bx), the capsule it replaces spanning the
same x = -2.65 .. +2.65 m. A Myring-type profile:

* nose (0.8 m): Myring's ``r = R (1 - ((x - x_n) / a)^2)^(1/n)`` with n = 2 (an elliptical nose);
* parallel mid-body of radius R = 0.265 m, 3.6 m;
* tapered afterbody (0.9 m): ``r = R - (R - r_end) s^4``, s = 0 at its start, 1 at the tail, to
  the propeller hub's radius r_end = 0.06 m, so the fin roots (hinges 2.25 m aft of CO, radius
  0.24 m) sit on the hull.

Display only: the MJCF keeps the hull's mass and inertia explicit (``inertiafromgeom="false"``,
``<inertial>``), so no trajectory depends on this mesh. Run from the repository root::

    python scripts/hull_mesh.py            # rewrites assets/npsauv2/hull.obj
"""

from __future__ import annotations

import math
from pathlib import Path

LENGTH = 5.3  # m
RADIUS = 0.265  # m
NOSE = 0.8  # m
TAIL = 0.9  # m
TAIL_END_RADIUS = 0.06  # m, the propeller hub's
NOSE_EXPONENT = 2.0
TAIL_EXPONENT = 4.0
STATIONS_NOSE, STATIONS_MID, STATIONS_TAIL = 16, 2, 14
SEGMENTS = 32  # around the axis
OUT = Path(__file__).resolve().parents[1] / "auv_mj" / "assets" / "npsauv2" / "hull.obj"


def profile() -> list[tuple[float, float]]:
    """(x, r) from the nose tip (x = L/2) aft to the tail (x = -L/2), m."""
    x_nose_end = LENGTH / 2.0 - NOSE
    x_tail_start = -LENGTH / 2.0 + TAIL
    out = []
    for k in range(STATIONS_NOSE + 1):  # cosine spacing: fine near the tip
        s = 1.0 - math.cos(0.5 * math.pi * k / STATIONS_NOSE)
        x = LENGTH / 2.0 - s * NOSE
        xi = (x - x_nose_end) / NOSE
        out.append((x, RADIUS * max(1.0 - xi**NOSE_EXPONENT, 0.0) ** (1.0 / NOSE_EXPONENT)))
    for k in range(1, STATIONS_MID + 1):
        out.append((x_nose_end - (x_nose_end - x_tail_start) * k / STATIONS_MID, RADIUS))
    for k in range(1, STATIONS_TAIL + 1):
        s = k / STATIONS_TAIL
        out.append((x_tail_start - s * TAIL,
                    RADIUS - (RADIUS - TAIL_END_RADIUS) * s**TAIL_EXPONENT))
    return out


def obj_text() -> str:
    """The closed triangle mesh (outward faces, counter-clockwise seen from outside)."""
    rings = profile()
    lines = [f"# NPS AUV II display hull: {LENGTH} m x {2 * RADIUS} m, written by scripts/hull_mesh.py"]
    # the tip: one vertex; every other station: a ring of SEGMENTS vertices; the tail: a centre
    lines.append(f"v {rings[0][0]:.6f} 0 0")
    for x, r in rings[1:]:
        for j in range(SEGMENTS):
            phi = 2.0 * math.pi * j / SEGMENTS
            lines.append(f"v {x:.6f} {r * math.cos(phi):.6f} {r * math.sin(phi):.6f}")
    tail_centre = 1 + SEGMENTS * (len(rings) - 1) + 1
    lines.append(f"v {rings[-1][0]:.6f} 0 0")

    def ring(i: int, j: int) -> int:  # 1-based OBJ index of ring i (1..), segment j
        return 2 + (i - 1) * SEGMENTS + j % SEGMENTS

    faces = []
    for j in range(SEGMENTS):  # nose cap: outward normal towards +x
        faces.append((1, ring(1, j), ring(1, j + 1)))
    for i in range(1, len(rings) - 1):
        for j in range(SEGMENTS):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j), ring(i + 1, j + 1)
            faces += [(a, c, d), (a, d, b)]
    last = len(rings) - 1
    for j in range(SEGMENTS):  # tail disc: outward normal towards -x
        faces.append((tail_centre, ring(last, j + 1), ring(last, j)))
    lines += [f"f {a} {b} {c}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    OUT.write_text(obj_text())
    print(f"wrote {OUT}")
