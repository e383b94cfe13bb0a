"""The track options of the commands that build a track (``receptance``, ``simulate``,
``report``): ``--track`` (a JSON of track parameters) and ``--rail`` (the rail model).
"""

from __future__ import annotations

from clmfit.track.parameters import RAIL_MODELS, load_track


def add_track_args(parser) -> None:
    """Add ``--track`` and ``--rail``."""
    parser.add_argument("--track", metavar="JSON",
                        help="track parameters overriding the defaults (SI; docs/receptance.md)")
    parser.add_argument("--rail", choices=RAIL_MODELS, default=None,
                        help="rail model (default: the track file's, else euler-bernoulli, the "
                             "paper's; timoshenko puts the pinned-pinned frequency near 1070 Hz)")


def track_from_args(args):
    """The :class:`~clmfit.track.parameters.TrackParameters` of ``--track`` and ``--rail``."""
    return load_track(args.track, overrides={"rail_model": args.rail} if args.rail else None)
