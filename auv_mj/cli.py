"""The ``auv-mj`` command line.

Each subcommand is a pair (add its arguments, run it) in :data:`COMMANDS`. Bad input raises
:class:`~auv_mj.errors.InputError`, which becomes one line on stderr and exit code 2 (argparse's own
usage errors also exit with 2). Heavy modules are imported inside the handlers so ``--help`` is fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from auv_mj.errors import InputError

EXIT_INPUT = 2
EXIT_DIVERGED = 3


def _floats(text: str, n: int, what: str) -> list[float]:
    parts = [p for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{what}: {text!r} is not {n} comma-separated numbers") from None
    if len(values) != n:
        raise InputError(f"{what}: expected {n} comma-separated numbers, got {len(values)}")
    return values


# ---- simulate --------------------------------------------------------------------------------------
def _add_simulate(p: argparse.ArgumentParser) -> None:
    p.add_argument("--inputs", required=True, help="CSV with t,delta_r,delta_s,delta_bp,delta_bs,n_rpm")
    p.add_argument("--out", required=True, help="output CSV (one row per input row time)")
    p.add_argument("--u0", type=float, default=1.8288, help="initial surge speed, m/s (1.8288)")
    p.add_argument("--z0", type=float, default=20.0, help="initial depth, m (20)")
    p.add_argument("--dt", type=float, default=None, help="largest physics step, s (0.05)")
    p.add_argument("--current", default="0,0,0", help="ocean current VN,VE,VD in m/s (0,0,0)")
    p.add_argument("--rpm-limit", type=float, default=None, help="propeller limit, rpm (1500)")


def _run_simulate(args: argparse.Namespace) -> int:
    from auv_mj.openloop import read_inputs, simulate_open_loop, with_rpm_limit, write_states
    from auv_mj.plant.mujoco_plant import DEFAULT_TIMESTEP
    from auv_mj.vehicle.constants import NPS_AUV_II

    current = _floats(args.current, 3, "--current")
    params = with_rpm_limit(NPS_AUV_II, args.rpm_limit)
    t, commands = read_inputs(args.inputs)
    states, warnings = simulate_open_loop(
        t, commands, u0=args.u0, z0=args.z0, current_ned=current, params=params,
        max_step=DEFAULT_TIMESTEP if args.dt is None else args.dt)
    write_states(args.out, t, states)
    if warnings:
        print(f"auv-mj: warning: the simulation diverged (MuJoCo warnings {warnings}); "
              f"{args.out} holds what was computed", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


# ---- linearize -------------------------------------------------------------------------------------
def _add_linearize(p: argparse.ArgumentParser) -> None:
    p.add_argument("--plane", required=True, choices=["steering", "diving"])
    p.add_argument("--u0", type=float, required=True, help="surge speed, m/s")
    p.add_argument("--ts", type=float, default=None, help="sample time for the ZOH Ad, Bd, s")
    p.add_argument("--method", choices=["analytic", "numeric"], default="analytic")
    p.add_argument("--json", action="store_true", help="print JSON (the only output format)")


def _run_linearize(args: argparse.Namespace) -> int:
    from auv_mj.linear import linear_model

    if not args.u0 > 0.0:
        raise InputError(f"--u0 must be positive, got {args.u0}")
    if args.ts is not None and not args.ts > 0.0:
        raise InputError(f"--ts must be positive, got {args.ts}")
    model = linear_model(args.plane, args.u0, method=args.method, ts=args.ts)
    print(json.dumps(model.to_dict(), indent=None if args.json else 2))
    return 0


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]
COMMANDS: list[Command] = [
    ("simulate: open-loop simulation of the nonlinear vehicle from a CSV of commands",
     _add_simulate, _run_simulate),
    ("linearize: linear steering or diving model at a surge speed", _add_linearize, _run_linearize),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="auv-mj", description="MuJoCo testbed for MPC tuning of the NPS AUV II.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for summary, add, run in COMMANDS:
        name, _, text = summary.partition(": ")
        p = sub.add_parser(name, help=text, description=text)
        add(p)
        p.set_defaults(handler=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except InputError as exc:
        print(f"auv-mj: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("auv-mj: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
