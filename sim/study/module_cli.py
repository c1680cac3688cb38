"""``python -m sim.study.<module>``: a study module's own command line.

The module gives its flags (``add_arguments``) and its ``main(args) -> exit status``; a
``ValueError`` (a bad flag value) is printed as ``<name>: error: ...`` with exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import NoReturn


def run_module(
    prog: str,
    doc: str | None,
    add_arguments: Callable[[argparse.ArgumentParser], None],
    main: Callable[[argparse.Namespace], int],
    name: str,
) -> NoReturn:
    """Parse the command line, run ``main`` and exit with its status.

    Args:
        prog: the program's name in the usage (``"python -m sim.study.resistance"``).
        doc: the module's docstring; its first line is the description.
        add_arguments: adds the module's flags to the parser.
        main: runs the command, returns the exit status.
        name: the command's name in error messages.
    """
    ap = argparse.ArgumentParser(prog=prog, description=(doc or "").splitlines()[0])
    add_arguments(ap)
    try:
        sys.exit(main(ap.parse_args()))
    except ValueError as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        sys.exit(2)
