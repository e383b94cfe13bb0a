"""``python -m clmfit`` and the ``clmfit`` script run the command line (:func:`run`)."""

import sys


def run() -> int:
    """The program: :func:`clmfit.cli.main` on ``sys.argv``; a Ctrl-C before its handlers are
    in place (while :mod:`clmfit.cli` itself is imported) is one line and exit 130 too.
    """
    try:
        from clmfit.cli import main

        return main()
    except KeyboardInterrupt:
        print("clmfit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(run())
