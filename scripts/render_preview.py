"""Render a shipped vehicle's ``preview.png``: its ``scene.xml`` at the first keyframe through the
vehicle's ``chase`` camera, 640 x 360, with MuJoCo's offscreen renderer.

Headless: ``MUJOCO_GL=egl`` works on the project's machine (``osmesa`` is not installed there).
Run from the repository root::

    MUJOCO_GL=egl python scripts/render_preview.py npsauv2 remus100
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402  (after MUJOCO_GL)
from PIL import Image  # noqa: E402

from auv_mj.vehicle import load  # noqa: E402

WIDTH, HEIGHT = 640, 360


def render(name: str) -> str:
    """Write ``assets/<name>/preview.png`` (PNG, optimised) and return its path."""
    vehicle = load(name)
    model = mujoco.MjModel.from_xml_path(str(vehicle.scene))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, HEIGHT, WIDTH) as renderer:
        renderer.update_scene(data, camera="chase")
        pixels = renderer.render()
    out = vehicle.folder / "preview.png"
    Image.fromarray(pixels).save(out, optimize=True)
    return str(out)


if __name__ == "__main__":
    for vehicle_name in sys.argv[1:] or ["npsauv2", "remus100"]:
        path = render(vehicle_name)
        print(f"wrote {path} ({os.path.getsize(path) / 1024:.0f} KB)")
