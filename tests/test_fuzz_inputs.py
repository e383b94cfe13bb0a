"""Mutants of every shipped example file, fed through the readers and the commands that take them.

Each mutant (empty, truncated, binary, BOM, CRLF, NaN/Inf, huge, negative, duplicated and
unsorted rows, missing and extra columns, wrong header version, one frequency, zero force, a
folder, a missing path, a very long line, unicode and markup) goes through ``clmfit.cli.main``.
The contract checked for each, whatever the mutant: exit 0 with finite output, or exit 2 with
one error line; never a traceback or an internal error (exit 1), never a hang (each case is
bounded by an alarm), never a NaN or Inf written, never an output written by a failing run,
never a numpy RuntimeWarning on stderr.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import signal
from dataclasses import asdict
from pathlib import Path

import pytest

from clmfit.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "datasets"
ABQ = DATA / "abaqus"
#: Wall-clock bound of one case [s]; a valid run of each command here takes well under 2 s.
CASE_TIMEOUT_S = 30


class _Hang(BaseException):
    """Raised by the alarm: the case ran past CASE_TIMEOUT_S."""


def _alarm(signum, frame):
    raise _Hang()


# --- mutations of text tables --------------------------------------------------------------


def _split(text: str):
    lines = text.splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#") and ln.strip()]
    return head, body


def _join(head, body, newline="\n"):
    return newline.join([*head, *body]) + newline


def _numeric_fields(row: str):
    cells = next(csv.reader([row]))
    out = []
    for k, c in enumerate(cells):
        try:
            float(c)
        except ValueError:
            continue
        out.append(k)
    return cells, out


def _set_cell(text: str, value: str, which: int = -1) -> str:
    """Replace a numeric cell of the middle data row with ``value``."""
    head, body = _split(text)
    r = len(body) // 2
    cells, nums = _numeric_fields(body[r])
    if not nums:
        return text
    cells[nums[which]] = value
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow(cells)
    body[r] = buf.getvalue()
    return _join(head, body)


def _negate(text: str) -> str:
    head, body = _split(text)
    r = len(body) // 2
    cells, nums = _numeric_fields(body[r])
    if not nums:
        return text
    v = cells[nums[-1]]
    cells[nums[-1]] = v[1:] if v.startswith("-") else "-" + v
    body[r] = ",".join(cells)
    return _join(head, body)


def _drop_last_column(text: str) -> str:
    head, body = _split(text)
    return _join(head, [",".join(next(csv.reader([b]))[:-1]) for b in body])


def _cut_in_last_number(text: str) -> str:
    t = text.rstrip("\n")
    m = re.search(r"\d+\D*$", t)
    return t[: m.start() + 1] if m and m.start() > 0 else t[:-3]


def _first_frequency_only(text: str) -> str:
    head, body = _split(text)
    first = next(csv.reader([body[1]]))[0] if len(body) > 1 else None
    return _join(head, [body[0], *[b for b in body[1:] if b.split(",")[0] == first]])


TABLE_MUTANTS = {
    "empty": lambda t: "",
    "header-only": lambda t: _join(_split(t)[0], _split(t)[1][:1]),
    "cut-in-number": _cut_in_last_number,
    "cut-in-half": lambda t: t[: len(t) // 2],
    "binary": lambda t: "\x00\x01\xff" * 50,
    "bom": lambda t: "\ufeff" + t,
    "crlf": lambda t: t.replace("\n", "\r\n"),
    "nan": lambda t: _set_cell(t, "nan"),
    "inf": lambda t: _set_cell(t, "inf"),
    "huge": lambda t: _set_cell(t, "1e300"),
    "tiny": lambda t: _set_cell(t, "1e-320"),
    "negative": _negate,
    "text-cell": lambda t: _set_cell(t, "True"),
    "duplicated-rows": lambda t: _join(_split(t)[0], _split(t)[1] + _split(t)[1][1:3]),
    "unsorted-rows": lambda t: _join(_split(t)[0], _split(t)[1][:1] + _split(t)[1][:0:-1]),
    "missing-column": _drop_last_column,
    "extra-column": lambda t: _join(_split(t)[0], [b + ",1" for b in _split(t)[1]]),
    "one-frequency": _first_frequency_only,
    "long-line": lambda t: "#" + "x" * 200_000 + "\n" + t,
    "unicode-markup": lambda t: "# note: É€ $x^2$ $\\frac{$ <b>b</b> & \\\n" + t,
}

SPECTRA_ONLY = {
    "wrong-version": lambda t: t.replace("clmfit-spectra: 1", "clmfit-spectra: 99", 1),
    "zero-force": lambda t: re.sub(r"force_N: .*", "force_N: 0", t, count=1),
    "tiny-force": lambda t: re.sub(r"force_N: .*", "force_N: 1e-320", t, count=1),
    "all-zero": lambda t: _join(_split(t)[0], _split(t)[1][:1] + [
        ",".join([*b.split(",")[:2], "0", "0"]) for b in _split(t)[1][1:]]),
    "sign-flipped": lambda t: _join(_split(t)[0], _split(t)[1][:1] + [
        ",".join(b.split(",")[:2] + [_flip(c) for c in b.split(",")[2:]])
        for b in _split(t)[1][1:]]),
    "huge-frequency": lambda t: _set_cell(t, "1e300", which=0),
    "far-receiver": lambda t: _set_cell(t, "6e9", which=1),
}


def _flip(c: str) -> str:
    return c[1:] if c.startswith("-") else "-" + c


# --- mutations of JSON files ---------------------------------------------------------------


def _leaves(doc, path=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(doc, list):
        for k, v in enumerate(doc):
            yield from _leaves(v, (*path, k))
    elif isinstance(doc, int | float) and not isinstance(doc, bool):
        yield path


def _set_leaf(doc, value, raw=False):
    doc = json.loads(json.dumps(doc))
    path = next(_leaves(doc), None)
    if path is None:
        return json.dumps(doc)
    node = doc
    for k in path[:-1]:
        node = node[k]
    marker = "__MUTANT__"
    node[path[-1]] = marker if raw else value
    text = json.dumps(doc)
    return text.replace(f'"{marker}"', value) if raw else text


def _drop_key(doc):
    doc = json.loads(json.dumps(doc))
    path = next(_leaves(doc), None)
    if path is None:
        return json.dumps(doc)
    node = doc
    for k in path[:-1]:
        node = node[k]
    del node[path[-1]]
    return json.dumps(doc)


JSON_MUTANTS = {
    "empty": lambda d: "",
    "truncated": lambda d: json.dumps(d)[: len(json.dumps(d)) // 2],
    "binary": lambda d: "\x00\x01\xff" * 50,
    "bom": lambda d: "\ufeff" + json.dumps(d),
    "nan": lambda d: _set_leaf(d, "NaN", raw=True),
    "infinity": lambda d: _set_leaf(d, "Infinity", raw=True),
    "huge": lambda d: _set_leaf(d, "1e400", raw=True),
    "big-int": lambda d: _set_leaf(d, "9" * 5000, raw=True),
    "negative": lambda d: _set_leaf(d, -1e6),
    "zero": lambda d: _set_leaf(d, 0),
    "string-number": lambda d: _set_leaf(d, "36e6"),
    "bool": lambda d: _set_leaf(d, True),
    "null": lambda d: _set_leaf(d, None),
    "missing-key": _drop_key,
    "extra-key": lambda d: json.dumps({**d, "unexpected_key": 1}),
    "array": lambda d: json.dumps([d]),
    "deep": lambda d: "[" * 100_000 + "]" * 100_000,
    "unicode-markup": lambda d: json.dumps({**d, "note": "É€ $x^2$ <b>"}) if "note" in d
    else json.dumps(d).replace("{", '{"\u00e9$x$": 1, ', 1),
}

COMMON = {
    "folder": None,  # the path is a folder
    "missing": None,  # the path does not exist
}


# --- the files, and the commands that take them --------------------------------------------


def _track_json():
    from clmfit.track.parameters import TrackParameters

    return asdict(TrackParameters())


def _vehicle_json():
    from clmfit.run.vehicle import VehicleParameters

    return VehicleParameters().as_dict()


def _commands(kind, src, out, mutant):
    """The command lines that read a file of ``kind`` at ``src``, writing into ``out``."""
    o = str(out / "out.csv")
    if kind == "spectra":
        argvs = [
            ["calibrate", src, "-q", "--json", str(out / "c.json")],
            ["convert", src, "-q", "-o", o],
        ]
        if mutant in ("unicode-markup", "cut-in-half"):  # the report echoes the file's header
            argvs.append(["report", "--soil", src, "--no-receptance", "--no-simulation",
                          "--no-networks", "-q", "-o", str(out / "r")])
        return argvs
    if kind == "dataset":
        return [["train", src, "--hidden", "2", "--max-iter", "5", "--restarts", "1", "-q",
                 "-o", str(out / "w.json")]]
    if kind == "abaqus":
        return [["convert", src, "--nodes", str(ABQ / "nodes.csv"), "-q", "-o", o]]
    if kind == "table":
        return [["convert", src, "--nodes", str(ABQ / "nodes.csv"), "--columns",
                 "freq=Freq,node=NodeID,mag=w_abs,phase=w_phase_deg", "-q", "-o", o]]
    if kind == "nodes":
        return [["convert", str(ABQ / "ssd-u3.rpt"), "--nodes", src, "-q", "-o", o]]
    if kind == "profile":
        return [["soil", "--profile", src, "--n", "2", "--fmin", "5", "--fmax", "10",
                 "--df", "5", "-q", "-o", o]]
    if kind == "soils":
        return [["predict", "--csv", src, "-q", "-o", o]]
    if kind == "calibration":
        return [["receptance", "--params", src, "--fmax", "20", "--df", "5", "-q", "-o", o],
                ["simulate", "--params", src, "--sleepers", "30", "-q", "--json",
                 str(out / "s.json")]]
    if kind == "track":
        return [["receptance", "--track", src, "--fmax", "20", "--df", "5", "-q", "-o", o]]
    if kind == "vehicle":
        return [["simulate", "--vehicle", src, "--sleepers", "30", "-q", "--json",
                 str(out / "s.json")]]
    if kind == "weights":
        return [["predict", "--weights", src, "--E", "160e6", "--rho", "1600", "--nu", "0.3",
                 "--beta", "4e-4", "-q", "--json", str(out / "p.json")]]
    raise AssertionError(kind)


def _small_dataset_csv() -> str:
    lines = (DATA / "training.csv").read_text(encoding="utf-8").splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    return "\n".join(lines[: len(head) + 81]) + "\n"


def _small_soils_csv() -> str:
    _head, body = _split((DATA / "heldout.csv").read_text(encoding="utf-8"))
    return _join([], [",".join(r.split(",")[:5]) for r in body[:6]])


def _sources():
    """(kind, name, text or JSON document, mutants)."""
    calib = {
        "format": "clmfit-calibration", "version": 1,
        "parameters": {"m_f": 146.78, "k_f": 36.24e6, "d_f": 73.56e3, "k_c": 12.43e6,
                       "d_c": -8.25e3},
        "fit": {"model": "clm"},
    }
    weights = json.loads((ROOT / "clmfit" / "data" / "weights.json").read_text())
    return [
        ("spectra", "spectra.csv", (ABQ / "spectra.csv").read_text(), {**TABLE_MUTANTS,
                                                                        **SPECTRA_ONLY}),
        ("abaqus", "ssd-u3.rpt", (ABQ / "ssd-u3.rpt").read_text(), {
            k: TABLE_MUTANTS[k] for k in ("empty", "cut-in-number", "cut-in-half", "binary",
                                          "bom", "crlf", "long-line", "unicode-markup")}),
        ("table", "table.csv", (ABQ / "table.csv").read_text(), TABLE_MUTANTS),
        ("nodes", "nodes.csv", (ABQ / "nodes.csv").read_text(), TABLE_MUTANTS),
        ("profile", "layers.csv", (DATA / "soft_over_stiff_layers.csv").read_text(),
         TABLE_MUTANTS),
        ("soils", "soils.csv", _small_soils_csv(), TABLE_MUTANTS),
        ("dataset", "training.csv", _small_dataset_csv(), {
            k: TABLE_MUTANTS[k] for k in ("empty", "header-only", "cut-in-number", "cut-in-half",
                                          "binary", "crlf", "nan", "inf", "huge", "text-cell",
                                          "duplicated-rows", "missing-column", "extra-column")}),
        ("calibration", "clm.json", calib, JSON_MUTANTS),
        ("track", "track.json", _track_json(), JSON_MUTANTS),
        ("vehicle", "vehicle.json", _vehicle_json(), JSON_MUTANTS),
        ("weights", "weights.json", weights, {
            k: JSON_MUTANTS[k] for k in ("empty", "truncated", "nan", "string-number", "null",
                                         "missing-key", "array", "deep")}),
    ]


def _cases():
    for kind, name, source, mutants in _sources():
        for mname in [*mutants, *COMMON]:
            yield pytest.param(kind, name, source, mname, mutants.get(mname),
                               id=f"{kind}-{mname}")


def _finite_csv(text: str) -> bool:
    body = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    return not any(re.search(r"(?i)(^|,)\s*[-+]?(nan|inf|infinity)\s*(,|$)", ln) for ln in body)


def _finite_json(text: str) -> bool:
    def bad(s):
        raise ValueError(s)

    try:
        json.loads(text, parse_constant=bad)
    except ValueError:
        return False
    return True


@pytest.mark.parametrize(("kind", "name", "source", "mname", "mutate"), list(_cases()))
def test_mutant_ends_in_a_result_or_one_line(kind, name, source, mname, mutate, tmp_path,
                                             capsys):
    work = tmp_path / "in"
    work.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    path = work / name
    if mname == "folder":
        path.mkdir()
    elif mname == "missing":
        pass
    else:
        text = mutate(source) if mutate else source
        data = text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
        if mname == "binary":
            data = b"\x00\x01\xff\xfe" * 50
        path.write_bytes(data)
    for argv in _commands(kind, str(path), out, mname):
        previous = signal.signal(signal.SIGALRM, _alarm)
        signal.alarm(CASE_TIMEOUT_S)
        try:
            code = main(argv)
        except _Hang:
            pytest.fail(f"{' '.join(argv)}: still running after {CASE_TIMEOUT_S} s")
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, previous)
        err = capsys.readouterr().err
        cmd = f"clmfit {' '.join(argv)}"
        assert "Traceback" not in err, f"{cmd}: traceback\n{err}"
        assert code in (0, 2), f"{cmd}: exit {code}\n{err}"
        assert "RuntimeWarning" not in err, f"{cmd}: numpy warning on stderr\n{err}"
        written = sorted(p for p in out.iterdir())
        if code == 2:
            errors = [ln for ln in err.splitlines() if ": error: " in ln]
            assert len(errors) == 1, f"{cmd}: expected one error line\n{err}"
            assert not written, f"{cmd}: exit 2 but wrote {[p.name for p in written]}"
        else:
            for p in written:
                if p.suffix not in (".csv", ".json"):
                    continue
                text = p.read_text(encoding="utf-8")
                ok = _finite_json(text) if p.suffix == ".json" else _finite_csv(text)
                assert ok, f"{cmd}: non-finite number written to {p.name}"
        for p in written:
            p.unlink()


def test_mutants_cover_every_shipped_kind():
    """The fuzz cases reach every kind of input file clmfit reads from datasets/."""
    kinds = {k for k, *_ in _sources()}
    assert {"spectra", "abaqus", "table", "nodes", "profile", "soils", "dataset",
            "calibration", "track", "vehicle", "weights"} <= kinds
    assert sum(1 for _ in _cases()) > 150
    assert math.isfinite(CASE_TIMEOUT_S)
