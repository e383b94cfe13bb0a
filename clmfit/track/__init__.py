"""The track in the frequency domain: parameters, foundations per Floquet mode and receptances."""

from clmfit.track.parameters import TrackParameters, load_track

__all__ = ["TrackParameters", "load_track"]
