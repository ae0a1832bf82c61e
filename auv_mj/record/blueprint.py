"""The default Rerun blueprint of a recording: what the viewer opens on.

Tab **Episodes** (when there are episodes): the 3D view of the vehicle(s) in the NED world, beside
per loop a time series of reference vs output, one of the error and one of the fin (command,
applied and actual), and under the 3D view tabs with the metrics, the event log and the actuators
(shaft speed, bow planes). Tab **Convergence** (when there are tuning runs): best so far per run,
the mean per algorithm, the population, and a summary table; these are on the ``iteration`` (or
``evaluations``) timeline, which the time panel selects when there are no episodes.
"""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from auv_mj.record.convergence import ConvergenceLayout
from auv_mj.record.episode import ACTUATOR_NAMES, ROOT, EpisodeLayout
from auv_mj.scenarios import PLANES

_PLANE_TITLES = {
    "steering": ("Heading psi: reference vs output (deg)", "Heading error psi_ref - psi (deg)",
                 "Rudder delta_r: command, applied, actual (deg)"),
    "diving": ("Depth z: reference vs output (m)", "Depth error z_ref - z (m)",
               "Stern planes delta_s: command, applied, actual (deg)"),
}


#: Initial camera offset from the first vehicle (NED, m): behind, to port and above it.
EYE_OFFSET = (-14.0, -9.0, -6.0)


def _plane_views(episodes: Sequence[EpisodeLayout], plane: str) -> list[rrb.TimeSeriesView]:
    eps = [e for e in episodes if plane in e.planes]
    spec = PLANES[plane]
    titles = _PLANE_TITLES.get(plane, (f"{plane}: reference vs output", f"{plane}: error",
                                       f"{plane}: fin (deg)"))
    ref_out = [p for e in eps for p in (f"+ /{e.root}/{plane}/reference", f"+ /{e.root}/{plane}/output")]
    error = [f"+ /{e.root}/{plane}/error" for e in eps]
    fin = []
    for e in eps:
        fin += [f"+ /{e.root}/{plane}/command", f"+ /{e.root}/{plane}/applied"]
        if e.has_actuators:
            fin.append(f"+ /{e.root}/actuators/{spec.input}")
    legend = rrb.PlotLegend(rrb.Corner2D.RightBottom)
    return [rrb.TimeSeriesView(name=titles[0], origin=f"/{ROOT}", contents=ref_out,
                               plot_legend=legend),
            rrb.TimeSeriesView(name=titles[1], origin=f"/{ROOT}", contents=error,
                               plot_legend=legend),
            rrb.TimeSeriesView(name=titles[2], origin=f"/{ROOT}", contents=fin,
                               plot_legend=legend)]


def episodes_container(episodes: Sequence[EpisodeLayout]) -> rrb.Container:
    """The **Episodes** tab."""
    planes = [p for p in PLANES if any(p in e.planes for e in episodes)]
    start = episodes[0].start
    scene = rrb.Spatial3DView(
        name="Vehicle (NED world: x north, y east, z down)", origin=f"/{ROOT}",
        contents=[f"+ /{e.root}/scene/**" for e in episodes],
        eye_controls=rrb.EyeControls3D(
            kind=rrb.Eye3DKind.Orbital, position=[s + o for s, o in zip(start, EYE_OFFSET)],
            look_target=list(start), eye_up=[0.0, 0.0, -1.0],
            tracking_entity=f"/{episodes[0].vehicle}/hull"),
    )
    info: list[rrb.View] = [
        rrb.TextDocumentView(name=f"Metrics: {e.name}", origin=f"/{e.root}/metrics",
                             contents=f"+ /{e.root}/metrics")
        for e in episodes]
    info.append(rrb.TextLogView(name="Events", origin=f"/{ROOT}",
                                contents=[f"+ /{e.root}/events" for e in episodes]))
    acting = [e for e in episodes if e.has_actuators]
    if acting:
        info.append(rrb.TimeSeriesView(
            name="Shaft speed n (rpm)", origin=f"/{ROOT}",
            contents=[f"+ /{e.root}/actuators/n_rpm" for e in acting]))
        info.append(rrb.TimeSeriesView(
            name="All fins, actual (deg)", origin=f"/{ROOT}",
            contents=[f"+ /{e.root}/actuators/{a}" for e in acting for a in ACTUATOR_NAMES[:4]]))
    left = rrb.Vertical(scene, rrb.Tabs(*info, active_tab=0), row_shares=[3, 2])
    columns = [_plane_views(episodes, p) for p in planes]
    grid = rrb.Grid(*[columns[c][r] for r in range(3) for c in range(len(columns))],
                    grid_columns=len(columns))
    return rrb.Horizontal(left, grid, column_shares=[1, max(1, len(columns))], name="Episodes")


def convergence_container(conv: ConvergenceLayout) -> rrb.Container:
    """The **Convergence** tab."""
    best = [f"+ /{r.path}/best_so_far" for r in conv.runs]
    views: list[rrb.View] = [
        rrb.TimeSeriesView(name="Best so far per run (timeline: iteration or evaluations)",
                           origin=f"/{conv.root}", contents=best or f"/{conv.root}/**")]
    logs = [f"+ /{r.path}/log10_best_so_far" for r in conv.runs if r.has_log10]
    if logs:
        views.append(rrb.TimeSeriesView(name="log10 best so far per run", origin=f"/{conv.root}",
                                        contents=logs))
    if conv.means:
        views.append(rrb.TimeSeriesView(name="Mean best so far per algorithm (timeline: iteration)",
                                        origin=f"/{conv.root}",
                                        contents=[f"+ /{m}" for m in conv.means]))
    pops = [f"+ /{r.path}/population" for r in conv.runs if r.has_population]
    if pops:
        views.append(rrb.TimeSeriesView(name="Population fitness", origin=f"/{conv.root}",
                                        contents=pops + best,
                                        plot_legend=rrb.PlotLegend(visible=False)))
    views.append(rrb.TextDocumentView(name="Convergence summary", origin=f"/{conv.root}/summary",
                                      contents=f"+ /{conv.root}/summary"))
    return rrb.Grid(*views, grid_columns=2, name="Convergence")


def build_blueprint(episodes: Sequence[EpisodeLayout] = (),
                    convergence: ConvergenceLayout | None = None) -> rrb.Blueprint:
    """The blueprint of a recording holding ``episodes`` and/or ``convergence``."""
    tabs: list[rrb.Container] = []
    if episodes:
        tabs.append(episodes_container(episodes))
    if convergence is not None and convergence.runs:
        tabs.append(convergence_container(convergence))
    timeline = "t" if episodes else "iteration"
    body = tabs[0] if len(tabs) == 1 else rrb.Tabs(*tabs, active_tab=0)
    if not tabs:
        body = rrb.Vertical(rrb.TextLogView(name="Empty recording", origin="/"))
    return rrb.Blueprint(body, rrb.TimePanel(timeline=timeline, state=rrb.PanelState.Expanded),
                         rrb.SelectionPanel(state=rrb.PanelState.Collapsed), collapse_panels=False,
                         auto_views=False)
