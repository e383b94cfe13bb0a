"""Train files of version 2: whole vehicles (car bodies, bogie frames, wheelsets, pitch).

Version 1 (:mod:`clmfit.run.train`, no ``version`` key) gives axle positions and loads, each
axle an independent half-bogie; it still loads as it did. Version 2 gives the vehicles
themselves (``clmfit-train`` of :mod:`clmfit.files.formats`)::

    {"format": "clmfit-train", "version": 2,
     "name": "...", "source": "where the numbers come from", "notes": ["...", ...],
     "wheel_radius": 0.46, "rail_radius": 0.30,                              (optional)
     "bogies": {"motor": {"m_b": 2200, "j_b": 1900, "axles_m": [-1.5, 1.5], "m_w": 1700,
                          "k_1": 2.6e6, "d_1": 12e3, "k_2": 3.26e6, "d_2": 90e3}, ...},
     "bodies": {"power car": {"m_c": 51500, "j_c": 1.05e6}, ...},
     "vehicles": [
        {"name": "power car", "body": "power car", "length_m": 22.15,
         "bogies_m": [4.075, 18.075], "bogie": "motor", "cg_m": 11.075},        (cg optional)
        ...]}

All values are those of the whole vehicle on both rails, SI: masses [kg], pitch inertias
[kg m^2], stiffnesses [N/m] and dampings [N s/m]; ``k_1``, ``d_1`` per wheelset, ``k_2``,
``d_2`` per bogie. ``bogies_m`` are the two bogie centres from the vehicle's front [m];
``bogie`` one type for both or a list of two; ``cg_m`` the body's centre of mass from the
front (default midway between the bogies). A bogie at a vehicle's end (0 or ``length_m``) on
which the neighbouring vehicle also rests (its bogie at its own front, 0) is one Jacobs bogie
of an articulated train, carrying both bodies.

Shipped trains (:data:`SHIPPED`, ``clmfit simulate --train thalys``): clmfit/data/trains/.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from clmfit.errors import InputError
from clmfit.files.json_params import check_keys, json_number, json_numbers
from clmfit.run.plausibility import warn_light_damping
from clmfit.run.vehicle import GRAVITY, RAIL_SHARE, VehicleParameters

#: The shipped trains: name → file in clmfit/data/trains/.
SHIPPED = {"thalys": "thalys.json", "ice": "ice.json", "freight": "freight.json",
           "metro": "metro.json"}
#: The version this module reads.
VERSION = 2
KEYS = ("format", "version", "name", "source", "notes", "wheel_radius", "rail_radius",
        "bogies", "bodies", "vehicles")
BOGIE_KEYS = ("m_b", "j_b", "axles_m", "m_w", "k_1", "d_1", "k_2", "d_2")
BODY_KEYS = ("m_c", "j_c")
VEHICLE_KEYS = ("name", "body", "length_m", "bogies_m", "bogie", "cg_m")
#: Two bogie centres closer than this are one (a Jacobs bogie) [m].
SAME_BOGIE_M = 0.05
#: The fields that may be 0 (the dampings).
MAY_BE_ZERO = ("d_1", "d_2")


def shipped_path(name: str) -> Path:
    """The file of a shipped train.

    Parameters
    ----------
    name : str
        A key of :data:`SHIPPED`.

    Returns
    -------
    pathlib.Path
        The file.
    """
    return Path(__file__).resolve().parents[1] / "data" / "trains" / SHIPPED[name]


def resolve(path):
    """A shipped train's file for its name, else ``path`` itself.

    Parameters
    ----------
    path : str or os.PathLike
        A name of :data:`SHIPPED` or a file.

    Returns
    -------
    str or os.PathLike
        The file to read.

    Raises
    ------
    InputError
        A bare name (no folder, no suffix) that is neither a file nor a shipped train.
    """
    if isinstance(path, str) and not Path(path).exists():
        if path in SHIPPED:
            return shipped_path(path)
        if not Path(path).suffix and "/" not in path:
            raise InputError(f"train {path!r}: no such file and no shipped train; expected "
                             f"one of {', '.join(SHIPPED)} or a train JSON", field="train")
    return path


def _numbers(doc, keys, where: str) -> dict:
    if not isinstance(doc, dict):
        raise InputError(f"{where}: expected an object of {', '.join(keys)}")
    check_keys(doc, keys, where)
    out = {}
    for key in keys:
        if key not in doc:
            raise InputError(f"{where}: missing key {key}")
        if key == "axles_m":
            out[key] = tuple(json_numbers(doc[key], f"{where}.{key}", "positions [m]"))
            continue
        v = json_number(doc[key], f"{where}.{key}", "a number in SI units")
        if not (v > 0 or (key in MAY_BE_ZERO and v == 0)):
            raise InputError(f"{where}.{key}: {v:g}, expected a value > 0"
                             + (" (or 0)" if key in MAY_BE_ZERO else ""))
        out[key] = v
    return out


def _types(doc, key: str, keys, name: str) -> dict:
    types = doc.get(key)
    if not isinstance(types, dict) or not types:
        raise InputError(f"{name}: key {key}: expected an object of named {key}")
    return {t: _numbers(v, keys, f"{name}: {key}.{t}") for t, v in types.items()}


def _vehicle_row(doc, k: int, name: str, bogies: dict, bodies: dict) -> dict:
    where = f"{name}: vehicles[{k}]"
    if not isinstance(doc, dict):
        raise InputError(f"{where}: expected an object with {', '.join(VEHICLE_KEYS[1:5])}")
    check_keys(doc, VEHICLE_KEYS, where)
    for key in ("body", "length_m", "bogies_m", "bogie"):
        if key not in doc:
            raise InputError(f"{where}: missing key {key}")
    if doc["body"] not in bodies:
        raise InputError(f"{where}.body: {doc['body']!r}, expected one of {', '.join(bodies)}")
    kinds = doc["bogie"] if isinstance(doc["bogie"], list) else [doc["bogie"]] * 2
    if len(kinds) != 2 or any(t not in bogies for t in kinds):
        raise InputError(f"{where}.bogie: {doc['bogie']!r}, expected one of "
                         f"{', '.join(bogies)} or a list of two")
    length = json_number(doc["length_m"], f"{where}.length_m", "a length > 0 [m]")
    xs = json_numbers(doc["bogies_m"], f"{where}.bogies_m", "two bogie centres [m]")
    if not (length > 0 and len(xs) == 2 and 0 <= xs[0] < xs[1] <= length):
        raise InputError(f"{where}: bogies_m {xs} on a vehicle of length_m {length:g}: "
                         "expected two bogie centres from its front, 0 <= first < second <= "
                         "length_m")
    cg = json_number(doc.get("cg_m", 0.5 * (xs[0] + xs[1])), f"{where}.cg_m",
                     "the body's centre of mass from the front [m]")
    if not xs[0] <= cg <= xs[1]:
        raise InputError(f"{where}.cg_m: {cg:g} m, expected between the bogies "
                         f"({xs[0]:g} to {xs[1]:g} m)")
    return {"name": str(doc.get("name", f"vehicle {k + 1}")), "body": bodies[doc["body"]],
            "length": length, "xs": xs, "kinds": kinds, "cg": cg, "where": where}


def _model(rows, bogie_types: dict):
    from clmfit.run.whole_vehicle import Bogie, CarBody, VehicleModel

    front, bogies, kinds, bodies = 0.0, [], [], []
    for row in rows:
        idx = []
        for x, kind in zip(row["xs"], row["kinds"], strict=True):
            at = front + x
            if bogies and abs(bogies[-1].x_m - at) <= SAME_BOGIE_M:
                if kinds[-1] != kind:
                    raise InputError(f"{row['where']}.bogie: {kind!r} at the joint, where the "
                                     f"vehicle ahead rests on a {kinds[-1]!r}: expected one "
                                     "bogie type for a shared (Jacobs) bogie")
                idx.append(len(bogies) - 1)
                continue
            if bogies and at < bogies[-1].x_m:
                raise InputError(f"{row['where']}: bogie at {at:g} m from the train's front, "
                                 "ahead of the last bogie of the vehicle before it")
            t = bogie_types[kind]
            bogies.append(Bogie(at, t["m_b"], t["j_b"], tuple(sorted(t["axles_m"])), t["m_w"],
                                t["k_1"], t["d_1"], t["k_2"], t["d_2"]))
            kinds.append(kind)
            idx.append(len(bogies) - 1)
        b = row["body"]
        bodies.append(CarBody(row["name"], b["m_c"], b["j_c"], front + row["cg"], tuple(idx)))
        front += row["length"]
    return VehicleModel(tuple(bodies), tuple(bogies)), front


def read_document(doc: dict, name: str) -> dict:
    """The parts of the :class:`~clmfit.run.train.Train` of a version-2 train document
    (:func:`clmfit.run.train.load_train` builds it).

    Parameters
    ----------
    doc : dict
        The JSON object (the module docstring gives its keys).
    name : str
        The file, for messages.

    Returns
    -------
    dict
        ``name``, ``source``, ``model`` (the whole vehicles), ``length_m``, ``axle_x_m``
        (every wheelset from the train's front [m]), ``loads_n`` (static axle loads, both
        rails [N]), ``bases`` (each axle's half-bogie but for m_c) and ``cars``.

    Raises
    ------
    InputError
        One line naming the file and the key: an unknown version or key, a missing key,
        non-numbers, bogies out of place.

    Warns
    -----
    ClmfitWarning
        A body or bogie mode damped less than
        :data:`~clmfit.run.plausibility.LIGHT_DAMPING`
        (:func:`~clmfit.run.plausibility.warn_light_damping`).
    """
    check_keys(doc, KEYS, name)
    if doc.get("format", "clmfit-train") != "clmfit-train" or doc.get("version") != VERSION:
        raise InputError(f"{name}: format {doc.get('format')!r} version "
                         f"{doc.get('version')!r}; expected clmfit-train version {VERSION} "
                         "(or a version-1 train file, without these keys)")
    bogie_types = _types(doc, "bogies", BOGIE_KEYS, name)
    body_types = _types(doc, "bodies", BODY_KEYS, name)
    cars = doc.get("vehicles")
    if not isinstance(cars, list) or not cars:
        raise InputError(f"{name}: key vehicles: expected a non-empty list of vehicles")
    rows = [_vehicle_row(c, k, name, bogie_types, body_types) for k, c in enumerate(cars)]
    model, length = _model(rows, bogie_types)
    x = model.axle_x_m
    if x.min() < 0 or x.max() > length or (len(x) > 1 and (x[1:] - x[:-1]).min() <= 1e-6):
        raise InputError(f"{name}: wheelsets at {x.round(3).tolist()} m from the front: "
                         f"expected them inside the train (0 to {length:g} m), in order, apart")
    radii = {k: json_number(doc[k], f"{name}: {k}", "a radius [m]")
             for k in ("wheel_radius", "rail_radius") if k in doc}
    warn_light_damping(model, name)
    return model_parts(model, str(doc.get("name", name)), str(doc.get("source", "")),
                       length, **radii)


def model_parts(model, name: str, source: str, length_m: float, **radii) -> dict:
    """The parts of the :class:`~clmfit.run.train.Train` of whole vehicles (as
    :func:`read_document` returns them).

    Parameters
    ----------
    model : clmfit.run.whole_vehicle.VehicleModel
        The whole vehicles.
    name, source : str
        The train's name and where its numbers come from.
    length_m : float
        The train's length over its vehicles [m].
    **radii : float
        ``wheel_radius`` and ``rail_radius`` [m] (default the paper's).

    Returns
    -------
    dict
        As :func:`read_document`.
    """
    owner = _owners(model)
    bases = []
    for g, _ in owner:
        bogie = model.bogies[g]
        n = len(bogie.axles_m)
        bases.append(replace(VehicleParameters(), m_b=bogie.m_b / n, m_w=bogie.m_w,
                             k_1=bogie.k_1, d_1=bogie.d_1, k_2=bogie.k_2 / n,
                             d_2=bogie.d_2 / n, **radii))
    return {"name": name, "source": source, "model": model, "length_m": float(length_m),
            "axle_x_m": model.axle_x_m, "loads_n": model.static_wheel_loads() / RAIL_SHARE,
            "bases": bases, "cars": tuple(car for _, car in owner)}


def _owners(model) -> list[tuple[int, str]]:
    """Each wheelset's bogie and the name of the (first) body on it."""
    names = {}
    for b in model.bodies:
        for i in b.bogies:
            names.setdefault(i, b.name)
    return [(i, names[i]) for i, g in enumerate(model.bogies) for _ in g.axles_m]


def total_mass_t(model) -> float:
    """The train's mass, every body, frame and wheelset [t].

    Parameters
    ----------
    model : clmfit.run.whole_vehicle.VehicleModel
        The whole vehicles.

    Returns
    -------
    float
        The mass [t].
    """
    return model.weight_n / GRAVITY / 1e3
