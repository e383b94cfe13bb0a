"""Every function numba compiles in clmfit/run is in the one list that
:func:`clmfit.run.kernels.jit` compiles (``kernels._KERNELS``), which the cache check of the
compile notice reads: found by reading the source (ast), not by running it."""

import ast
from pathlib import Path

from clmfit.run import kernels

RUN = Path(kernels.__file__).parent
NUMBA_NAMES = {"jit", "njit", "generated_jit", "vectorize", "guvectorize", "cfunc", "stencil"}


def _numba_call(node) -> bool:
    """Whether ``node`` is numba.njit(...), njit, numba.jit … (a decorator or a call)."""
    target = node.func if isinstance(node, ast.Call) else node
    if isinstance(target, ast.Attribute):
        return target.attr in NUMBA_NAMES and isinstance(target.value, ast.Name) \
            and target.value.id == "numba"
    return isinstance(target, ast.Name) and target.id in NUMBA_NAMES - {"jit"}


def test_no_function_in_clmfit_run_is_compiled_outside_the_list():
    for path in sorted(RUN.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                decorated = [d for d in node.decorator_list if _numba_call(d)]
                assert not decorated, f"{path.name}: {node.name} decorated by numba"
            if isinstance(node, ast.Call) and _numba_call(node):
                # the one place: kernels.jit, over _KERNELS
                assert path.name == "kernels.py", f"{path.name}:{node.lineno} calls numba"


def _module_functions():
    tree = ast.parse(Path(kernels.__file__).read_text(encoding="utf-8"))
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    # names bound to a function of another module (``_hermite = hermite``)
    aliases = {t.id for n in tree.body if isinstance(n, ast.Assign)
               and isinstance(n.value, ast.Name) for t in n.targets if isinstance(t, ast.Name)}
    return funcs, aliases


def test_every_function_a_kernel_calls_is_compiled_too():
    funcs, aliases = _module_functions()
    listed = set(kernels._KERNELS)
    assert listed <= set(funcs) | aliases, listed - set(funcs) - aliases
    assert set(kernels._INLINE) <= listed
    for name in listed & set(funcs):
        called = {c.func.id for c in ast.walk(funcs[name])
                  if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)}
        missing = (called & (set(funcs) | aliases)) - listed
        assert not missing, f"{name} calls {sorted(missing)}, not in kernels._KERNELS"


def test_the_list_holds_what_the_stepping_starts_from():
    # the entry points march and the tests call, and the reference loop's contact solve
    assert {"_steps", "_block_solve", "_unit_column", "_apply", "_contacts"} <= set(
        kernels._KERNELS)
