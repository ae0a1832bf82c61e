"""A ``--scheduler`` address checked before anything is created.

:func:`check_scheduler` refuses an address that is not one (``notanaddress``: no port), a
``--scheduler`` without ``--backend dask``, and an address where no Dask scheduler answers within
:data:`PROBE_TIMEOUT_S` (nothing listening, or another server such as HTTP that never completes
Dask's handshake, where ``distributed.Client`` would wait forever): one
:class:`~auv_mj.errors.InputError` line each.
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
from typing import Any

from auv_mj.errors import InputError

#: Seconds to wait for a Dask scheduler's identity reply.
PROBE_TIMEOUT_S = 10.0

_PROTOCOLS = ("tcp", "tls", "ucx", "ws", "wss")


async def _identity(address: str, timeout: float) -> Any:
    from distributed.comm import connect

    comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
    try:
        await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
        return await asyncio.wait_for(comm.read(), timeout)
    finally:
        comm.abort()


def _probe(address: str, timeout: float) -> Any:
    # in a thread: the caller may already run an event loop (Jupyter, tests)
    with cf.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, _identity(address, timeout)).result()


def parse_scheduler_address(address: str) -> tuple[str, str, int]:
    """``(protocol, host, port)`` of ``[PROTOCOL://]HOST:PORT``, or :class:`InputError`."""
    from distributed.comm import parse_address, parse_host_port

    text = address.strip()
    try:
        protocol, location = parse_address(text)
        host, port = parse_host_port(location)
    except (ValueError, TypeError):
        raise InputError(f"--scheduler {address!r}: not a scheduler address; expected "
                         f"[tcp://]HOST:PORT, e.g. tcp://127.0.0.1:8786") from None
    if protocol not in _PROTOCOLS:
        raise InputError(f"--scheduler {address!r}: unknown protocol {protocol!r}; expected one "
                         f"of {list(_PROTOCOLS)}")
    if not host or not 0 < int(port) < 65536:
        raise InputError(f"--scheduler {address!r}: not a scheduler address; expected "
                         f"[tcp://]HOST:PORT with a port in 1..65535")
    return protocol, host, int(port)


def check_scheduler(address: str | None, backend: str, *, timeout: float | None = None) -> None:
    """Refuse a bad ``--scheduler`` before any file is created (see the module docstring)."""
    if address is None:
        return
    if backend != "dask":
        raise InputError("--scheduler needs --backend dask")
    protocol, host, port = parse_scheduler_address(address)
    wait = PROBE_TIMEOUT_S if timeout is None else timeout
    full = f"{protocol}://{host}:{port}"
    try:
        reply = _probe(full, wait)
    except (asyncio.TimeoutError, TimeoutError):
        raise InputError(f"--scheduler {address}: no Dask scheduler answered within {wait:g} s "
                         f"(is something else listening there?)") from None
    except OSError as exc:
        raise InputError(f"--scheduler {address}: cannot reach a Dask scheduler ({exc})") from None
    except Exception as exc:  # a peer that speaks another protocol: a comm or decode error
        raise InputError(f"--scheduler {address}: not a Dask scheduler "
                         f"({type(exc).__name__})") from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise InputError(f"--scheduler {address}: the server there is not a Dask scheduler")
