"""Where the first run's compilation goes: each kernel's CPU seconds of compiling, exclusive of
the kernels it calls, for ``clmfit.simulate(speed_kmh=300)`` into an empty numba cache.

numba's compile events (``numba.core.event``) nest: a kernel's callees compile while it is
typed, so each kernel's own share is its time less its callees'. CPU time of this process
(``time.process_time``), not wall time, so the table holds on a shared machine. The second
column is the part of it spent holding numba's LLVM lock (``numba:llvm_lock``: LLVM's
optimisation and machine code, and building and parsing the IR modules); the rest is numba's
own (bytecode analysis, type inference, lowering to LLVM IR, the argument wrappers, caching).

``--stages`` breaks the step kernel's own compilation (``_steps``, the last and longest, on the
critical path of a first run) into numba's stages (bytecode to typed IR, type inference, which
includes compiling or loading every callee, lowering to LLVM IR) and LLVM's (the function passes
on ``_steps`` and on its Python wrapper, the module passes and the machine code of its final
module): numba links the callees' modules into the caller's and runs the module passes and the
code generation over all of them again, so the functions of that final module are listed too.

``--wrapper`` compiles ``_steps`` again in the same process (its callees compiled: only its own
code), with and without numba's Python wrapper (the unboxing of its ~70 arrays in nested
tuples): the difference bounds what packing its arguments into a few buffers could save.

``--opt N`` compiles everything at LLVM optimisation level N (``NUMBA_OPT``, default 3) and
then times the warm step at 100 sleepers against a banded solve of the same matrix
(``benchmarks/bench_simulate.py``): what a lower level saves in compile time against what it
costs in step speed (measured, issue 28: levels 1 and 2 save at most 0.5 s of the ~11 s and
slow the step by about 20 %, level 0 by 20-40 times; ``NUMBA_LOOP_VECTORIZE=0`` saves nothing
and halves the step speed).

Run: ``python benchmarks/compile_table.py [--extended] [--stages] [--wrapper] [--opt N]`` (one
cold compilation, 10–30 s).
"""

import argparse
import collections
import os
import re
import sys
import tempfile
import time

os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp()  # empty: everything compiles
if "--stages" in sys.argv:  # (read when numba is imported)
    os.environ["NUMBA_LLVM_PASS_TIMINGS"] = "1"
if "--opt" in sys.argv[:-1]:
    os.environ["NUMBA_OPT"] = sys.argv[sys.argv.index("--opt") + 1]

import timing  # first: puts this checkout's clmfit on the path
from numba.core import event

import clmfit


class _Nested(event.Listener):
    """Each compiled function's inclusive and exclusive CPU seconds."""

    def __init__(self):
        self.stack, self.own = [], collections.defaultdict(float)
        self.llvm = collections.defaultdict(float)

    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        self.stack.append([f"{f.__module__.rsplit('.', 1)[-1]}.{f.__name__}",
                           time.process_time(), 0.0])

    def on_end(self, ev):
        name, t0, inner = self.stack.pop()
        took = time.process_time() - t0
        self.own[name] += took - inner
        if self.stack:
            self.stack[-1][2] += took


class _LLVM(event.Listener):
    """CPU seconds holding the LLVM lock, charged to the function compiling at the time."""

    def __init__(self, nested):
        self.nested, self.depth, self.t0 = nested, 0, 0.0

    def on_start(self, ev):
        if self.depth == 0:
            self.t0 = time.process_time()
        self.depth += 1

    def on_end(self, ev):
        self.depth -= 1
        if self.depth == 0 and self.nested.stack:
            self.nested.llvm[self.nested.stack[-1][0]] += time.process_time() - self.t0


def table(extended=False):
    """(total CPU seconds of the run, {kernel: own compile CPU seconds},
    {kernel: of which holding the LLVM lock})."""
    listener = _Nested()
    t = time.process_time()
    with event.install_listener("numba:compile", listener), \
            event.install_listener("numba:llvm_lock", _LLVM(listener)):
        if extended:
            spectra = clmfit.load_spectra(timing.ROOT / "datasets" / "table1_soil.csv")
            model = clmfit.fit_clm_extended(spectra)
            clmfit.simulate(foundations="clm-extended", extended=model, speed_kmh=300)
        else:
            clmfit.simulate(speed_kmh=300)
    return time.process_time() - t, dict(listener.own), dict(listener.llvm)


def stages():
    """Rows (what, seconds, kind) of ``_steps``' compilation in this process, and the functions
    of its final LLVM module (name, linkage, basic blocks): numba's stages in wall seconds
    (its pass timers), LLVM's in CPU seconds (user + system, LLVM's pass timers)."""
    from clmfit.run import kernels

    rows, funcs = [], []
    for sig, res in kernels._steps.overloads.items():
        meta = kernels._steps.get_metadata(sig)
        for passes in meta.get("pipeline_times", {}).values():
            for name, t in passes.items():
                took = t.init + t.run + t.finalize
                if took >= 0.02:
                    rows.append((f"numba {name.split('_', 1)[-1]}", took, "wall"))
        for rec in meta.get("llvm_pass_timings") or ():
            what = rec.name
            if what.startswith("Function passes on"):
                what = ("LLVM function passes, the Python wrapper" if "_ZN7cpython" in what
                        else "LLVM function passes, _steps" if "_steps" in what
                        else "LLVM function passes, " + _short(what[20:].strip("'")))
            else:
                what = "LLVM " + what
            took = rec.timings.list_records()[-1].user_system_time
            if took >= 0.02:
                rows.append((what, took, "CPU"))
        for fn in res.library._final_module.functions:
            if not fn.is_declaration:
                funcs.append((fn.name, fn.linkage.name, len(list(fn.blocks))))
    return rows, funcs


def wrapper_share():
    """CPU seconds of compiling ``_steps`` alone (its callees compiled in this process) with
    and without numba's Python wrapper, for the signature the run took."""
    import numba

    from clmfit.run import kernels

    sig = kernels._steps.signatures[0]
    out = []
    for wrapper in (True, False):
        d = numba.njit(no_cpython_wrapper=not wrapper, no_cfunc_wrapper=True)(
            kernels._steps.py_func)
        t = time.process_time()
        d.compile(sig)
        out.append(time.process_time() - t)
    return tuple(out)


def step_cost():
    """The warm step at 100 sleepers over a banded solve of its matrix, and its real-time
    factor (``bench_simulate.measure``)."""
    import bench_simulate

    m = bench_simulate.measure(100, reference=False)
    return m["compiled_step_s"] / m["solve_s"], m["compiled_rtf"]


def _short(symbol):
    """clmfit.run.kernels._apply out of numba's mangled symbol (else the symbol)."""
    rest, names = symbol.removeprefix("_ZN"), []
    while m := re.match(r"\d+", rest):
        k, n = len(m.group()), int(m.group())
        names.append(rest[k:k + n])
        rest = rest[k + n:]
    return ".".join(names) or symbol[:50]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--extended", action="store_true", help="the extended CLM's run")
    p.add_argument("--stages", action="store_true", help="_steps' stages of compilation")
    p.add_argument("--wrapper", action="store_true",
                   help="_steps compiled again, with and without its Python wrapper")
    p.add_argument("--opt", type=int, choices=range(4), default=None,
                   help="LLVM optimisation level (NUMBA_OPT), and the warm step's cost")
    args = p.parse_args()
    total, own, llvm = table(args.extended)
    print(f"run with compilation: {total:.2f} s CPU, of which compiling "
          f"{sum(own.values()):.2f} s ({sum(llvm.values()):.2f} s holding the LLVM lock)")
    for name, s in sorted(own.items(), key=lambda kv: -kv[1]):
        print(f"  {name:32s} {s:6.2f} s   LLVM {llvm.get(name, 0.0):5.2f} s")
    if args.stages:
        rows, funcs = stages()
        print("_steps' compilation by stage (numba's: wall, including its callees' compilation "
              "in type inference; LLVM's: CPU):")
        for what, took, kind in rows:
            print(f"  {what:48s} {took:6.2f} s {kind}")
        print(f"its final LLVM module: {len(funcs)} functions (linkage, basic blocks after "
              "optimisation)")
        for name, linkage, blocks in funcs:
            print(f"  {_short(name):40s} {linkage:14s} {blocks:5d}")
    if args.wrapper:
        with_w, without = wrapper_share()
        print(f"_steps alone: {with_w:.2f} s CPU with its Python wrapper, {without:.2f} s "
              f"without: the wrapper {with_w - without:.2f} s")
    if args.opt is not None:
        ratio, rtf = step_cost()
        print(f"NUMBA_OPT={args.opt}: warm step at 100 sleepers {ratio:.2f} x a banded solve "
              f"of its matrix, {rtf:.1f} x real time")


if __name__ == "__main__":
    main()
