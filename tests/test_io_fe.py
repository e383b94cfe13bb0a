"""Readers of FE exports: ABAQUS XY reports, node tables, generic tables, ``clmfit convert``.

The reference spectra are the X_j of an infinite CLM chain computed by quadrature over the chain
wavenumber (conftest, independent of the readers and of the closed form used for the shipped
examples). Each foundation is seen through FE nodes whose displacements are X_j·F·(1 ± δ), so
the mean over a foundation is X_j·F exactly.

Tolerances: an ABAQUS report carries 6 significant digits, so each real or imaginary part is off
by at most 5e-6 of its own size; the complex mean of two nodes of size ≤ 1.1|X| is then off by
at most ~8e-6 |X|: we allow 2e-5 |X|. CSV files written with 12 digits are allowed 1e-10 |X|.
"""

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE1, chain_spectra_by_quadrature

from clmfit.cli import main
from clmfit.errors import ClmfitWarning, InputError
from clmfit.io import load_spectra, read_spectra, write_abaqus_report, write_spectra
from clmfit.io.abaqus import parse_heading
from clmfit.io.abaqus_writer import abaqus_number

EXAMPLES = Path(__file__).resolve().parents[1] / "datasets" / "abaqus"
FREQ = np.arange(2.0, 42.0, 2.0)
N_SIDE = 3
FORCE = 500.0
RPT_TOL = 2e-5
CSV_TOL = 1e-10


@pytest.fixture(scope="module")
def reference():
    """Exact chain spectra, j = -3..3 at 0.6 m, 20 frequencies."""
    return chain_spectra_by_quadrature(TABLE1, FREQ, n=N_SIDE)


def node_values(ref):
    """label → (x_m, complex displacement [m] under FORCE) for two nodes per foundation j >= 0."""
    out = {}
    for j in range(N_SIDE + 1):
        delta = 0.07 * np.exp(1j * (0.5 + j))
        for k, sign in ((1, 1), (2, -1)):
            out[f"{10 * (j + 1) + k}"] = (0.6 * j, ref.at(j) * FORCE * (1 + sign * delta))
    return out


def write_nodes(path, values, instance="PART-1-1"):
    lines = ["node,x_m,y_m"] + [f"{instance}.{lab},{x:g},0" for lab, (x, _) in values.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def heading(label, part, style="paren"):
    if style == "history":
        word = {"re": "Real", "im": "Imaginary"}[part]
        return f"Spatial displacement: U3 {word} PI: PART-1-1 Node {label} in NSET SURFACE"
    word = {"re": "(Real)", "im": "(Imaginary)", "mag": "(Magnitude)", "phase": "(Phase)"}[part]
    return f"U:U3 {word} PI: PART-1-1 N: {label}"


def report_tables(values, layout):
    """The tables of an XY report of ``values`` in one of ABAQUS's layouts."""
    cols = []
    for label, (_, z) in values.items():
        if layout == "magphase":
            cols += [(heading(label, "mag"), np.abs(z)),
                     (heading(label, "phase"), np.degrees(np.angle(z)))]
        else:
            style = "history" if layout == "history" else "paren"
            cols += [(heading(label, "re", style), z.real), (heading(label, "im", style), z.imag)]
    if layout == "separate":  # one table per curve, as with 'separate tables'
        return [(FREQ, [c]) for c in cols]
    if layout == "per-foundation":
        return [(FREQ, cols[i:i + 4]) for i in range(0, len(cols), 4)]
    return [(FREQ, cols)]


def assert_matches(spectra, ref, tol):
    assert np.array_equal(spectra.freq_hz, ref.freq_hz)
    assert np.array_equal(spectra.j, ref.j)
    assert spectra.spacing_m == pytest.approx(0.6)
    assert np.all(np.abs(spectra.X - ref.X) <= tol * np.abs(ref.X))


# --- the format, from a report written by hand ---------------------------------------------

HANDWRITTEN = """\
********************************************************************************
XY Data Report
   force_N: 2

                  X          U:U3 PI: PART-1-1 N: 1   _U:U3 (Imag) PI: PART-1-1 N: 1

                 1.                2.E-09                   -1.E-09
                 2.                4.E-09                   -2.E-09
                 3.                6.E-09                   -3.E-09


                  X          U:U3 PI: PART-1-1 N: 2   U:U3 (Imaginary) PI: PART-1-1 N: 2

                 1.                4.E-09                   -3.E-09
                 2.                8.E-09                   -6.E-09
                 3.               12.E-09                   -9.E-09


         X      U:U3 Real PI: PART-1-1 N: 3  U:U3 Imaginary PI: PART-1-1 N: 3

        1.            1.E-09                 0.
        2.            2.E-09                 0.
        3.            3.E-09                 0.
"""


def test_handwritten_report_gives_the_hand_computed_receptances(tmp_path):
    # nodes 1 and 2 form the loaded foundation, node 3 the next one at 0.5 m; force 2 N.
    rpt = tmp_path / "hand.rpt"
    rpt.write_text(HANDWRITTEN)
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\nPART-1-1.2,0\n3,0.5\n")
    s = load_spectra(rpt, nodes=nodes)
    f = np.array([1.0, 2.0, 3.0])
    x0 = ((2 - 1j) + (4 - 3j)) / 2 * 1e-9 * f / 2  # mean of nodes 1, 2, per newton
    x1 = 1e-9 * f / 2
    assert np.array_equal(s.freq_hz, f) and s.mirrored
    np.testing.assert_allclose(s.X, np.column_stack([x1, x0, x1]), rtol=1e-14)
    assert s.metadata["source_force_N"] == "2 (header)"
    assert s.metadata["nodes_per_foundation"] == "x=0: 2; x=0.5: 1"


def test_summary_rows_and_header_blocks_between_tables_are_skipped(tmp_path):
    # The same numbers with ABAQUS's min/max/total rows after a table and a second banner.
    summary = ("\n MINIMUM            1.         2.E-09        -3.E-09\n"
               "           AT X              1.              3.\n"
               " TOTAL                          12.E-09        -6.E-09\n\n"
               "*" * 80 + "\nXY Data Report, part 2\n\n")
    rpt_a, rpt_b = tmp_path / "a.rpt", tmp_path / "b.rpt"
    rpt_a.write_text(HANDWRITTEN)
    cut = HANDWRITTEN.index("\n\n                  X          U:U3 PI: PART-1-1 N: 2")
    rpt_b.write_text(HANDWRITTEN[:cut] + "\n" + summary + HANDWRITTEN[cut:])
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\n2,0\n3,0.5\n")
    a, b = (load_spectra(p, nodes=nodes) for p in (rpt_a, rpt_b))
    assert np.array_equal(a.X, b.X)


@pytest.mark.parametrize(("text", "part", "label"), [
    ("U:U3 PI: PART-1-1 N: 123", "re", "123"),
    ("_U:U3 (Real) PI: PART-1-1 N: 7", "re", "7"),
    ("U:U3 (Imaginary) PI: SOIL-1 N: 7", "im", "7"),
    ("U:U3 PI: PART-1-1 N: 9 (Imag)", "im", "9"),
    ("U:U3 NODAL PI: PART-1-1 N: 9 Phase", "phase", "9"),
    ("U:U3 (Magnitude) PI: PART-1-1 N: 9", "mag", "9"),
    ("Spatial displacement: U3 Imaginary PI: PART-1-1 Node 44 in NSET TOP", "im", "44"),
])
def test_heading_variants(text, part, label):
    h = parse_heading(text)
    assert (h.component, h.part, h.label) == ("U3", part, label)


@pytest.mark.parametrize("text", ["S:S11 PI: PART-1-1 N: 1", "U:U3 PI: PART-1-1 N: 1 Velocity",
                                  "U:U3 PI: PART-1-1", "XYData-1"])
def test_headings_that_are_not_nodal_u3(text):
    assert parse_heading(text) is None


def test_abaqus_number_format_keeps_six_digits():
    # ABAQUS's own print form (e.g. 47.5732E-06, 1.00994, 0.): 6 significant digits.
    for v in (0.0, 1.00994, -47.5732e-6, 1.04621e-3, 12345.6, -9.87654e-12):
        s = abaqus_number(v)
        assert float(s) == pytest.approx(v, rel=5e-6, abs=0)
    assert abaqus_number(0.0) == "0." and abaqus_number(47.5732e-6) == "47.5732E-06"


# --- round trips: each layout written and read back gives the same numbers ------------------

@pytest.mark.parametrize("layout", ["single", "per-foundation", "separate", "magphase",
                                    "history"])
def test_abaqus_layouts_round_trip(tmp_path, reference, layout):
    values = node_values(reference)
    rpt = tmp_path / "u3.rpt"
    write_abaqus_report(rpt, report_tables(values, layout), header={"force_N": FORCE})
    s = load_spectra(rpt, nodes=write_nodes(tmp_path / "nodes.csv", values), spacing_m=0.6)
    assert_matches(s, reference, RPT_TOL)


def test_one_report_per_part(tmp_path, reference):
    values = node_values(reference)
    labels = list(values)
    files = []
    for i, part in enumerate((labels[:3], labels[3:])):
        path = tmp_path / f"part{i}.rpt"
        write_abaqus_report(path, report_tables({k: values[k] for k in part}, "single"))
        files.append(path)
    s = load_spectra(files, nodes=write_nodes(tmp_path / "n.csv", values), force_n=FORCE)
    assert_matches(s, reference, RPT_TOL)
    assert s.metadata["source_force_N"] == f"{FORCE:g} (option)"


def test_generic_tables_round_trip(tmp_path, reference):
    values = node_values(reference)
    nodes = write_nodes(tmp_path / "n.csv", values)
    csv_rows = ["# force_N: 500", "Freq;NodeID;w_re;w_im"]
    ws_rows = ["% exported by hand, rad/s, magnitude and phase"]
    for label, (_, z) in values.items():
        for f, v in zip(FREQ, z, strict=True):
            csv_rows.append(f"{f:g};PART-1-1.{label};{v.real:.15e};{v.imag:.15e}")
            ws_rows.append(f"  {2 * math.pi * f:.15e}   {label}   {abs(v) / FORCE:.15e}   "
                           f"{math.degrees(np.angle(v)):.15f}")
    (tmp_path / "t.csv").write_text("\n".join(csv_rows) + "\n")
    (tmp_path / "t.txt").write_text("\n".join(ws_rows) + "\n")
    a = load_spectra(tmp_path / "t.csv", nodes=nodes,
                     columns="freq=Freq,node=NodeID,re=w_re,im=w_im")
    b = load_spectra(tmp_path / "t.txt", nodes=nodes, freq_unit="rad/s",
                     columns={"freq": "1", "node": "2", "mag": "3", "phase": "4"})
    x_rows = [f"{f:.15e} {x:g} {z.real / FORCE:.15e} {z.imag / FORCE:.15e}"
              for f, row in zip(FREQ, reference.X, strict=True)
              for x, z in zip(reference.x_m, row * FORCE, strict=True)]
    (tmp_path / "x.txt").write_text("\n".join(x_rows) + "\n")
    c = load_spectra(tmp_path / "x.txt", columns="freq=1,x=2,re=3,im=4")
    for s in (a, b, c):
        assert np.allclose(s.freq_hz, reference.freq_hz, rtol=1e-14)
        assert np.all(np.abs(s.X - reference.X) <= CSV_TOL * np.abs(reference.X))
    assert a.metadata["columns"] == "freq=Freq,node=NodeID,re=w_re,im=w_im"
    assert b.metadata["freq_unit"] == "rad/s"


def test_spectra_csv_layouts_round_trip(tmp_path, reference):
    long = tmp_path / "long.csv"
    write_spectra(long, reference)
    wide = tmp_path / "wide.csv"
    head = ["freq_hz"] + [f"uz_{p}@{x:g}" for x in reference.x_m for p in ("re", "im")]
    rows = [",".join(head)]
    for f, row in zip(reference.freq_hz, reference.X, strict=True):
        rows.append(",".join([f"{f:g}"] + [f"{v:.15e}" for z in row for v in (z.real, z.imag)]))
    wide.write_text("# clmfit-spectra: 1\n" + "\n".join(rows) + "\n")
    for path in (long, wide):
        assert_matches(load_spectra(path), reference, CSV_TOL)


def test_convert_writes_provenance_and_reads_back_the_same(tmp_path, reference, capsys):
    values = node_values(reference)
    rpt = tmp_path / "u3.rpt"
    write_abaqus_report(rpt, report_tables(values, "single"), header={"force_N": FORCE})
    nodes = write_nodes(tmp_path / "nodes.csv", values)
    out = tmp_path / "spectra.csv"
    code = main(["convert", str(rpt), "--nodes", str(nodes), "--spacing", "0.6", "-o", str(out)])
    assert code == 0
    assert "7 foundations" in capsys.readouterr().out
    text = out.read_text()
    for line in (f"# source_file: {rpt}", f"# node_map: {nodes}", "# freq_unit: hz",
                 "# source_force_N: 500 (header)", "# source_format: abaqus-xy-report"):
        assert line in text
    direct = load_spectra(rpt, nodes=nodes)
    back = read_spectra(out)
    assert np.all(np.abs(back.X - direct.X) <= CSV_TOL * np.abs(direct.X))


def test_force_option_wins_over_header(tmp_path, reference):
    # X = uz / F is linear in 1/F: doubling F halves X exactly.
    values = node_values(reference)
    rpt = tmp_path / "u3.rpt"
    write_abaqus_report(rpt, report_tables(values, "single"), header={"force_N": FORCE})
    nodes = write_nodes(tmp_path / "n.csv", values)
    a = load_spectra(rpt, nodes=nodes)
    b = load_spectra(rpt, nodes=nodes, force_n=2 * FORCE)
    np.testing.assert_allclose(b.X, a.X / 2, rtol=1e-15)


def test_rad_per_s_read_as_hz_warns(tmp_path, reference, capsys):
    values = node_values(reference)
    rpt = tmp_path / "u3.rpt"
    tables = [(2 * math.pi * f, cols) for f, cols in report_tables(values, "single")]
    write_abaqus_report(rpt, tables)
    nodes = write_nodes(tmp_path / "n.csv", values)
    with pytest.warns(ClmfitWarning, match="rad/s"):
        load_spectra(rpt, nodes=nodes)
    s = load_spectra(rpt, nodes=nodes, freq_unit="rad/s", force_n=FORCE)
    np.testing.assert_allclose(s.freq_hz, FREQ, rtol=1e-5)  # 6 printed digits
    code = main(["convert", str(rpt), "--nodes", str(nodes), "-o", str(tmp_path / "o.csv"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 0 and err.count("\n") == 1 and "warning" in err and "rad/s" in err
    # a round grid in Hz is never suspected
    write_abaqus_report(rpt, report_tables(values, "single"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ClmfitWarning)
        load_spectra(rpt, nodes=nodes)


# --- the shipped example: ABAQUS report and CSV give the same calibration -------------------

def test_example_report_calibrates_like_the_equivalent_csv(tmp_path):
    rpt, nodes, csv = (EXAMPLES / n for n in ("ssd-u3.rpt", "nodes.csv", "spectra.csv"))
    a = load_spectra(rpt, nodes=nodes, spacing_m=0.6)
    b = load_spectra(csv)
    assert np.all(np.abs(a.X - b.X) <= RPT_TOL * np.abs(b.X))
    ja, jb = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["calibrate", str(rpt), "--nodes", str(nodes), "--json", str(ja)]) == 0
    assert main(["calibrate", str(csv), "--json", str(jb)]) == 0
    pa = json.loads(ja.read_text())["parameters"]
    pb = json.loads(jb.read_text())["parameters"]
    # The data agree to ~1e-5 relative and the fit is linear in them, so each parameter moves
    # by about as much; measured against the size of its group (masses, stiffnesses, dampings).
    scale = {"m_f": pb["m_f"], "k_f": pb["k_f"], "k_c": pb["k_f"], "d_f": pb["d_f"],
             "d_c": pb["d_f"]}
    for k, v in pb.items():
        assert abs(pa[k] - v) <= 1e-4 * abs(scale[k]), k


def test_example_table_matches_the_report():
    nodes = EXAMPLES / "nodes.csv"
    a = load_spectra(EXAMPLES / "table.csv", nodes=nodes,
                     columns="freq=Freq,node=NodeID,mag=w_abs,phase=w_phase_deg")
    b = load_spectra(EXAMPLES / "spectra.csv")
    assert np.all(np.abs(a.X - b.X) <= 1e-8 * np.abs(b.X))  # 10 printed digits


# --- bad input: one clear line naming file and line, exit code 2 ----------------------------

def _bad_report(tmp_path, replace_from, replace_to):
    rpt = tmp_path / "bad.rpt"
    rpt.write_text(HANDWRITTEN.replace(replace_from, replace_to, 1))
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\n2,0\n3,0.5\n")
    return rpt, nodes


@pytest.mark.parametrize(("old", "new", "line", "words"), [
    ("U:U3 PI: PART-1-1 N: 1 ", "S:S11 PI: PART-1-1 N: 1", 5, "not understood"),
    ("U:U3 PI: PART-1-1 N: 1 ", "U:U1 PI: PART-1-1 N: 1 ", 5, "holds U1; expected"),
    ("N: 2   U:U3 (Imaginary) PI: PART-1-1 N: 2", "N: 8   U:U3 (Imaginary) PI: PART-1-1 N: 8",
     12, "node PART-1-1.8 is not in the node table"),
    ("U:U3 Imaginary PI: PART-1-1 N: 3", "U:U3 Velocity PI: PART-1-1 N: 3", 19,
     "not understood"),
    ("   2.                4.E-09", "   0.5               4.E-09", 8, "must increase"),
])
def test_bad_reports_fail_with_one_line(tmp_path, capsys, old, new, line, words):
    rpt, nodes = _bad_report(tmp_path, old, new)
    assert old in HANDWRITTEN
    code = main(["convert", str(rpt), "--nodes", str(nodes), "-o", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"{rpt}: line {line}:" in err and words in err
    assert not (tmp_path / "o.csv").exists()


def test_real_parts_without_imaginary_parts(tmp_path, capsys):
    rpt = tmp_path / "re.rpt"
    write_abaqus_report(rpt, [(FREQ[:4], [("U:U3 (Real) PI: P-1 N: 1", np.ones(4)),
                                          ("U:U3 (Real) PI: P-1 N: 2", np.ones(4))])])
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\n2,0.6\n")
    code = main(["calibrate", str(rpt), "--nodes", str(nodes)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"{rpt}: line 3:" in err and "real part of node P-1.1 without its imaginary" in err


@pytest.mark.parametrize(("columns", "row", "words"), [
    ("freq=Freq,node=Node,re=re,im=Im", None, "no column 'Im'"),
    ("freq=Freq,node=Node,re=re,im=im", "4,99,1e-9,0", "line 6: node '99' is not in the node"),
    ("freq=Freq,node=Node,re=re,im=im", "1,1,1e-9,0", "line 6: frequency 1 after 3"),
])
def test_bad_tables_fail_with_one_line(tmp_path, capsys, columns, row, words):
    rows = ["Freq,Node,re,im", "1,1,1e-9,0", "2,1,1e-9,0", "3,1,1e-9,0", "1,2,1e-9,0"]
    path = tmp_path / "t.csv"
    path.write_text("\n".join(rows + ([row] if row else [])) + "\n")
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\n2,0.6\n")
    code = main(["convert", str(path), "--nodes", str(nodes), "--columns", columns,
                 "-o", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and str(path) in err and words in err


def test_input_options_are_checked(tmp_path, reference):
    csv = tmp_path / "s.csv"
    write_spectra(csv, reference)
    with pytest.raises(InputError, match="FE exports only"):
        load_spectra(csv, freq_unit="rad/s")
    other = tmp_path / "other.txt"
    other.write_text("f w\n1 2\n")
    with pytest.raises(InputError, match="give columns="):
        load_spectra(other)
    with pytest.raises(InputError, match="needs|give nodes="):
        load_spectra(EXAMPLES / "ssd-u3.rpt")
    with pytest.raises(InputError, match="re and im, or mag and phase"):
        load_spectra(other, columns="freq=f,x=w,re=w")
    nodes = tmp_path / "n.csv"
    nodes.write_text("node,x_m\n1,0\n1,0.6\n")
    with pytest.raises(InputError, match=r"n.csv: line 3: node '1' appears twice"):
        load_spectra(EXAMPLES / "ssd-u3.rpt", nodes=nodes)
