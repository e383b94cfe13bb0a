"""Node tables of FE exports: which foundation each FE node belongs to, and the mean over it.

A node table is a CSV file ``node,x_m[,y_m]``::

    # nodes of the surface, x along the track, 0 at the loaded foundation
    node,x_m,y_m
    PART-1-1.101,0.0,-0.1
    PART-1-1.102,0.0,0.1
    201,0.6,-0.1

``node`` is the node label, optionally preceded by its part instance and a dot
(``PART-1-1.101``); a bare label matches that label in any instance. ``x_m`` is the position
along the track [m] of the *foundation* the node belongs to (0 at the loaded one), ``y_m`` an
optional position across the track [m], kept for the record. Nodes that share an ``x_m`` belong
to one foundation and their displacements are averaged (the mean displacement over the
foundation).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError
from clmfit.files.csvtext import data_lines, parse_number
from clmfit.files.text import read_text

#: Two node positions closer than this [m] are the same foundation.
SAME_POSITION_M = 1e-6


@dataclass(frozen=True)
class NodeTable:
    """Positions along the track of the FE nodes, read from a node table.

    Attributes
    ----------
    path : str
        The file it was read from (for messages and provenance).
    x_m : dict
        ``(instance, label) → x`` [m]; instance is ``""`` for a bare label.
    y_m : dict
        ``(instance, label) → y`` [m] where the table gives it.
    lines : dict
        ``(instance, label) → line`` number in the file.
    """

    path: str
    x_m: dict
    y_m: dict
    lines: dict

    def position(self, instance: str, label: str, where: str = "") -> float | None:
        """x [m] of a node, or None when the table does not hold it.

        ``instance.label`` matches that entry, else a bare ``label`` entry. A bare label in the
        data (no instance) matches the one entry of that label, whatever its instance.

        Parameters
        ----------
        instance : str
            The node's instance in the data (``""`` when none).
        label : str
            The node's label.
        where : str
            The file and line, for the message when a bare label is ambiguous (default none).

        Returns
        -------
        float or None
            x [m].
        """
        key = self.entry(instance, label, where)
        return None if key is None else self.x_m[key]

    def entry(self, instance: str, label: str, where: str = "") -> tuple | None:
        """The table's key ``(instance, label)`` that a node of the data matches, or None.

        Parameters
        ----------
        instance : str
            The node's instance in the data (``""`` when none).
        label : str
            The node's label.
        where : str
            The file and line, for the message when a bare label is ambiguous (default none).

        Returns
        -------
        tuple of str or None
            The key.
        """
        key = (instance.upper(), label)
        if key in self.x_m:
            return key
        if ("", label) in self.x_m:
            return ("", label)
        if instance:
            return None
        hits = sorted(k for k in self.x_m if k[1] == label)
        if len(hits) > 1:
            names = ", ".join(f"{i}.{lab}" for i, lab in hits)
            raise InputError(
                f"{where}node {label} matches several nodes of the node table {self.path} "
                f"({names}); name its part instance"
            )
        return hits[0] if hits else None

    def check_all_used(self, used, source: str) -> None:
        """Raise :class:`InputError` when a node of the table has no data in ``source``.

        A foundation's mean would otherwise be over fewer nodes than the table gives it, or a
        foundation would silently drop out (a file cut short loses its last nodes).

        Parameters
        ----------
        used : set of tuple
            The keys (:meth:`entry`) that the data matched.
        source : str
            The data file(s), for the message.
        """
        unused = [k for k in self.x_m if k not in used]
        if unused:
            k = min(unused, key=lambda key: self.lines[key])
            label = f"{k[0]}.{k[1]}" if k[0] else k[1]
            more = f" (and {len(unused) - 1} more)" if len(unused) > 1 else ""
            raise InputError(
                f"{source}: no data for node {label}{more} of the node table {self.path} "
                f"(line {self.lines[k]}, foundation x = {self.x_m[k]:g} m); expected every "
                "node of the table (is the file cut short?)"
            )

    def __len__(self) -> int:
        return len(self.x_m)


def read_node_table(path) -> NodeTable:
    """Read a node table ``node,x_m[,y_m]`` (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    NodeTable

    Raises
    ------
    InputError
        Naming the file and line for a missing column, a bad number or a node given twice.
    """
    name = str(path)
    text = read_text(path, "a node table CSV")
    header = None
    header_line = 0
    x_m, y_m, lines = {}, {}, {}
    for lineno, line in data_lines(text):
        fields = [f.strip() for f in next(csv.reader([line]))]
        if header is None:
            header, header_line = fields, lineno
            missing = [c for c in ("node", "x_m") if c not in header]
            if missing:
                raise InputError(
                    f"{name}: line {lineno}: missing column(s) {', '.join(missing)}; "
                    "expected a node table 'node,x_m[,y_m]'"
                )
            continue
        if len(fields) != len(header):
            raise InputError(
                f"{name}: line {lineno}: {len(fields)} fields, expected {len(header)} "
                f"({','.join(header)})"
            )
        row = dict(zip(header, fields, strict=True))
        key = node_key(row["node"])
        if not key[1]:
            raise InputError(f"{name}: line {lineno}: column node: empty node label")
        if key in lines:
            raise InputError(
                f"{name}: line {lineno}: node {row['node']!r} appears twice (first on line "
                f"{lines[key]})"
            )
        x_m[key] = parse_number(row["x_m"], f"{name}: line {lineno}: column x_m")
        if row.get("y_m", "") != "" and "y_m" in row:
            y_m[key] = parse_number(row["y_m"], f"{name}: line {lineno}: column y_m")
        lines[key] = lineno
    if header is None:
        raise InputError(f"{name}: empty file, expected a node table 'node,x_m[,y_m]'")
    if not x_m:
        raise InputError(f"{name}: no nodes after the header on line {header_line}")
    return NodeTable(name, x_m, y_m, lines)


def node_key(text: str) -> tuple[str, str]:
    """``"PART-1-1.123"`` → ``("PART-1-1", "123")``; ``"123"`` → ``("", "123")``.

    Parameters
    ----------
    text : str
        A node name, optionally ``INSTANCE.label``.

    Returns
    -------
    instance, label : str
        The instance upper-cased (``""`` when none) and the label.
    """
    text = text.strip()
    inst, _, label = text.rpartition(".")
    return inst.upper(), label.strip()


def foundation_means(freq_hz, x_m, node, X, lines, source: str):
    """Average the records of the nodes of one foundation at each frequency.

    Parameters
    ----------
    freq_hz, x_m : array_like, shape (m,)
        Frequency [Hz] and foundation position [m] of each node record.
    node : sequence of str, shape (m,)
        Node name of each record (for messages).
    X : array_like of complex, shape (m,)
        Displacement per unit force [m/N] of each record.
    lines : array_like, shape (m,)
        Line of each record in the source (numbers, or text such as ``"12 of a.rpt"``).
    source : str
        Name used in messages.

    Returns
    -------
    freq_hz, x_m, X, lines : numpy.ndarray
        One record per (frequency, foundation), on the line of its first node record.

    Raises
    ------
    InputError
        When a node appears twice at one frequency, or a foundation misses one of its nodes at
        some frequency (the mean would then be over different nodes).
    """
    freq = np.asarray(freq_hz, float)
    x = np.asarray(x_m, float)
    X = np.asarray(X, complex)
    lines = np.asarray(lines)
    xkey = np.rint(x / SAME_POSITION_M).astype(np.int64)
    members: dict[int, set] = {}
    seen: dict[tuple, int] = {}
    for k in range(freq.size):
        members.setdefault(int(xkey[k]), set()).add(node[k])
        key = (freq[k], node[k])
        if key in seen:
            raise InputError(
                f"{source}: line {lines[k]}: node {node[k]} at {freq[k]:g} Hz appears twice "
                f"(first on line {lines[seen[key]]})"
            )
        seen[key] = k
    groups: dict[tuple, list[int]] = {}
    for k in range(freq.size):
        groups.setdefault((freq[k], int(xkey[k])), []).append(k)
    out_f, out_x, out_X, out_l = [], [], [], []
    for (f, xk), ks in groups.items():
        have = {node[k] for k in ks}
        lack = sorted(members[xk] - have)
        if lack:
            raise InputError(
                f"{source}: node {lack[0]} (foundation x = {x[ks[0]]:g} m) has no value at "
                f"{f:g} Hz; expected every node of a foundation at every frequency"
            )
        out_f.append(f)
        out_x.append(x[ks[0]])
        out_X.append(X[ks].mean())
        out_l.append(lines[ks[0]])
    return np.array(out_f), np.array(out_x), np.array(out_X), np.array(out_l, dtype=lines.dtype)
