"""Exceptions shared by every layer."""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input (a config, a CSV, a CLI value): the message names the problem.

    The command line turns it into one line on stderr and exit code 2.
    """
