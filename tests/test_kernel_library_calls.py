"""The compiled kernels call none of the numba library functions that a first run would compile
for them alone (``np.zeros``, integer ``min``/``max``, ``int()``, … each compile a numba
function of their own, 0.02–0.14 s CPU a type: 15 of the 24 a first run compiled, about 0.5 s,
``benchmarks/compile_table.py``). Found by reading the source (ast), not by compiling it.

The float ``max`` of a few kernels stays (numba's own NaN handling, which a comparison would
change): :data:`FLOAT_MAX` lists where.
"""

import ast
from pathlib import Path

from clmfit.run import kernels

#: numpy constructors the kernels do not call (np.empty of one shape a kind is the one).
CONSTRUCTORS = {"zeros", "ones", "full", "array", "zeros_like", "empty_like", "arange"}
#: The kernels that take a float ``max`` (of peaks and changes), and how many.
FLOAT_MAX = {"_unit_column": 2, "_block_peak": 1, "_contacts": 2}


def _kernel_functions():
    tree = ast.parse(Path(kernels.__file__).read_text(encoding="utf-8"))
    return {n.name: n for n in tree.body
            if isinstance(n, ast.FunctionDef) and n.name in kernels._KERNELS}


def _calls(node):
    return [c for c in ast.walk(node) if isinstance(c, ast.Call)]


def test_the_kernels_read_here_are_the_listed_ones_of_this_module():
    # (the aliases _hermite, _contact are other modules' functions)
    assert set(_kernel_functions()) == set(kernels._KERNELS) - {"_hermite", "_contact"}


def test_no_kernel_calls_a_numpy_constructor_but_empty_nor_int():
    for name, fn in _kernel_functions().items():
        for c in _calls(fn):
            f = c.func
            if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
                assert not (f.value.id == "np" and f.attr in CONSTRUCTORS), \
                    f"{name}:{c.lineno} calls np.{f.attr}"
            assert not (isinstance(f, ast.Name) and f.id == "int"), f"{name}:{c.lineno} int()"


def test_min_and_max_only_where_listed():
    found = {}
    for name, fn in _kernel_functions().items():
        for c in _calls(fn):
            if isinstance(c.func, ast.Name) and c.func.id in ("min", "max"):
                assert c.func.id == "max", f"{name}:{c.lineno} calls min"
                found[name] = found.get(name, 0) + 1
    assert found == FLOAT_MAX
