"""The foundations as built: the row's geometry plus the foundation model, receiver and rails.

:class:`FoundationRow` extends :class:`clmfit.soil.geometry.FoundationGeometry` (whose four
dimensions the surrogate's settings and the geometric tables key on) with what changes the
meaning of X_j: a flexible or rigid foundation, the mean or centre receiver, the footprint's
name and the rails it carries (:mod:`clmfit.soil.footprint`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from clmfit.errors import InputError
from clmfit.soil.geometry import FoundationGeometry

#: The foundation models and receivers (see :class:`FoundationRow`).
FOUNDATIONS = ("flexible", "rigid")
RECEIVERS = ("mean", "centre")


@dataclass(frozen=True)
class FoundationRow(FoundationGeometry):
    """The row of foundations and how each bears on the soil.

    Parameters
    ----------
    spacing_m, n, patch_x_m, patch_y_m
        As :class:`FoundationGeometry` (pitch [m], receivers each side, footprint along and
        across the track [m]).
    foundation : str
        ``"flexible"``: a uniform pressure (today's model); ``"rigid"``: each foundation moves
        as a rigid body, the contact pressure solved for (:mod:`clmfit.soil.rigid`).
    receiver : str
        ``"mean"``: X_j is the mean displacement over foundation j; ``"centre"``: at its
        centre (as an FE run reading one node). The same for a rigid foundation.
    footprint : str
        What the footprint is (:mod:`clmfit.soil.footprint`), recorded in the header.
    rails : int
        Rails a foundation carries, each with the same force: 1 (a rail seat) or 2 (a
        sleeper). X_j is per newton on one rail: ``rails`` times the displacement per newton
        on the foundation.
    welded : bool
        Rigid foundations only: every foundation rigid and all interacting
        (:mod:`clmfit.soil.welded`); by default the others are free, seeing foundation 0's
        field only.
    """

    foundation: str = "flexible"
    receiver: str = "mean"
    footprint: str = "rail-seat"
    rails: int = 1
    welded: bool = False

    def validate(self, source: str = "geometry", names: dict | None = None) -> FoundationRow:
        """Raise :class:`InputError` for impossible geometry or an unknown model; return self.

        Parameters
        ----------
        source : str
            Where the geometry comes from, put before each message (none when empty).
        names : dict, optional
            How the user wrote each field (``{"foundation": "--foundation"}``).

        Returns
        -------
        FoundationRow
            ``self``.
        """
        super().validate(source, names)
        names = names or {}
        prefix = f"{source}: " if source else ""
        for field, allowed in (("foundation", FOUNDATIONS), ("receiver", RECEIVERS)):
            if getattr(self, field) not in allowed:
                raise InputError(f"{prefix}{names.get(field, field)} {getattr(self, field)!r}: "
                                 f"expected {' or '.join(allowed)}")
        if self.rails not in (1, 2) or isinstance(self.rails, bool):
            raise InputError(f"{prefix}rails = {self.rails!r}: expected 1 (a rail seat) or 2 "
                             "(a sleeper carrying both rails)")
        if self.welded is not False and (self.welded is not True or self.foundation != "rigid"):
            raise InputError(f"{prefix}{names.get('welded', 'welded')} needs "
                             f"{names.get('foundation', 'foundation')} rigid (flexible "
                             "foundations carry a given pressure and do not interact)")
        return self

    def metadata(self) -> dict:
        """The geometry and the foundation model as header strings of the spectra CSV.

        Returns
        -------
        dict of str to str
            The header keys and values.
        """
        meta = super().metadata()
        meta.update(load=self.load_description(), foundation=self.foundation,
                    footprint=self.footprint, receiver=self.receiver, rails=str(int(self.rails)),
                    coupling="welded" if self.welded else "free")
        return meta

    def load_description(self) -> str:
        """What X_j is, in words (the header's ``load``).

        Returns
        -------
        str
            The description.
        """
        per = "" if self.rails == 1 else (f"; per newton on one of the {self.rails} rails, each "
                                          "carrying the same force")
        if self.foundation == "rigid" and self.welded:
            return ("rigid foundations, all interacting, foundation 0 under a unit force and "
                    "the others under none, X_j = settlement of foundation j" + per)
        if self.foundation == "rigid":
            return ("rigid foundation 0 under a unit force, X_j = displacement of foundation j, "
                    "a massless rigid body carrying no force in foundation 0's field" + per)
        where = ("mean displacement over" if self.receiver == "mean"
                 else "displacement at the centre of")
        return f"uniform pressure on foundation 0, X_j = {where} foundation j" + per


def model_of(geometry) -> tuple[str, str, int]:
    """(foundation, receiver, rails) of any geometry (a plain FoundationGeometry is today's:
    flexible, mean, one rail).

    Parameters
    ----------
    geometry : object
        A foundation geometry (:class:`FoundationGeometry` or a rigid/welded one).

    Returns
    -------
    foundation, receiver : str
        ``"flexible"`` or ``"rigid"``; ``"mean"`` or the receiver point.
    rails : int
        Rails loading each foundation (1 or 2).
    """
    return (getattr(geometry, "foundation", "flexible"), getattr(geometry, "receiver", "mean"),
            int(getattr(geometry, "rails", 1)))


def is_welded(geometry) -> bool:
    """Whether the row's rigid foundations all interact (:mod:`clmfit.soil.welded`).

    Parameters
    ----------
    geometry : object
        A foundation geometry; one without a ``welded`` attribute is not welded.

    Returns
    -------
    bool
        True for a welded row.
    """
    return bool(getattr(geometry, "welded", False))


#: Names that changed, old → new; the old ones stay for one release with a DeprecationWarning.
RENAMED = {"Foundations": "FoundationRow"}


def __getattr__(name):
    if name in RENAMED:
        warnings.warn(f"clmfit.soil.foundations.{name} is called {RENAMED[name]} now; the old "
                      "name goes in the next release", DeprecationWarning, stacklevel=2)
        return globals()[RENAMED[name]]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
