"""Old option spellings kept for one release, each use answered by a one-line warning.

``deprecated_alias(parser, "--fmin", "--fit-fmin", type=float)`` makes ``--fmin X`` set what
``--fit-fmin X`` sets and print ``warning: --fmin is deprecated, use --fit-fmin``. The old name
is hidden from ``--help``; the README's options table lists it until it goes.
"""

from __future__ import annotations

import argparse
import sys


class _Deprecated(argparse.Action):
    def __init__(self, option_strings, dest, new=None, **kwargs):
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: warning: {option_string} is deprecated, use {self.new} "
              "(the old name goes in the next release)", file=sys.stderr)
        if self.nargs == 0:
            values = self.const
        setattr(namespace, self.dest, values)


def deprecated_alias(parser, old: str, new: str, dest: str | None = None, flag: bool = False,
                     **kwargs) -> None:
    """Add ``old`` as a hidden, warning alias of the option ``new``.

    Parameters
    ----------
    parser : argparse.ArgumentParser or argument group
    old, new : str
        The old and the current spelling (``"--fmin"``, ``"--fit-fmin"``).
    dest : str, optional
        The destination of ``new`` (default: derived from ``new`` as argparse does).
    flag : bool
        ``new`` is a store-true flag.
    **kwargs
        ``type``, ``nargs``, ``metavar`` … as given to ``new``.
    """
    dest = dest or new.lstrip("-").replace("-", "_")
    if flag:
        kwargs.update(nargs=0, const=True)
    parser.add_argument(old, dest=dest, action=_Deprecated, new=new, help=argparse.SUPPRESS,
                        default=argparse.SUPPRESS, **kwargs)
