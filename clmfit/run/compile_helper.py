"""A first run's compilation on two cores: a helper process compiles some of the kernels
:func:`clmfit.run.kernels._steps` calls into numba's cache while this process compiles the
others, then ``_steps``, which loads the helper's from the cache
(:func:`compile_parallel`; the split is :func:`clmfit.run.kernel_plan.split`'s).

Either process, when it reaches a kernel the other compiles, waits until that kernel's cache
entry (its exact signature) is written, then loads it. A wait ends, and the waiting process
compiles the kernel itself, when the other process has ended, after :data:`WAIT_S`, or when
the cache cannot be read: the result is the same kernel, only the time differs. The helper
ends with this process's compilation (it is stopped and reaped, also on Ctrl-C), and does not
run on one core, for a variant of ``_steps`` not recorded (:mod:`clmfit.run.kernel_signatures`)
or already cached, or with ``CLMFIT_COMPILE_HELPER=0``. :func:`prestart` starts it with a
run's setup (``clmfit.simulate``), when no variant of ``_steps`` is cached yet: its imports
then overlap the setup, and it waits for its share on its standard input.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from clmfit.run import kernel_plan, kernels

#: Environment variable: ``0`` compiles the kernels in one process.
ENV = kernels.HELPER_ENV
#: CPU time from the helper's start to its first compilation (Python, numpy, numba and the
#: kernels' modules imported) on the two-core reference machine [s].
HELPER_START_S = 0.6
#: Longest wait for the other process's kernels in one compilation [s] (then compiled here).
WAIT_S = 3 * kernels.COMPILE_S
#: Interval of looking for the other process's cache entries [s].
POLL_S = 0.02
#: Exit status of a helper that compiled a signature not in the plan (the recorded
#: signatures are stale: ``python -m clmfit.run.kernel_plan`` records them again).
STALE = 3
#: Name of the note :func:`compile_parallel` leaves in ``_steps``'s cache folder.
REPORT = "compile-plan.json"

_pending = None  # the helper prestart() started, until compile_parallel takes it


def _wanted() -> bool:
    """Whether a helper may pay: two cores, not switched off, the kernels not cached."""
    if os.environ.get(ENV) == "0" or kernels.cores() < 2:
        return False
    kernels.jit()
    return not kernels.cached(kernels._steps)


def prestart() -> None:
    """Start the helper ahead of :func:`compile_parallel` (its imports then overlap this
    process's setup of the run), if a first run's compilation is to come; it waits for its
    share on its standard input, and ends if none comes (at the latest with this process).
    """
    global _pending
    if _pending is not None and _pending.poll() is None:
        return
    _pending = _start() if _wanted() else None


def compile_parallel(args) -> bool:
    """Compile :func:`clmfit.run.kernels._steps` for ``args`` (or load it from numba's cache),
    with a helper process compiling part of its kernels where that pays.

    Parameters
    ----------
    args : tuple
        The arguments the run calls ``_steps`` with.

    Returns
    -------
    bool
        Whether a helper took part (False: nothing is compiled here; the first call of
        ``_steps`` compiles, or loads, it in this process alone).
    """
    global _pending
    proc, _pending = _pending, None
    try:
        plan = _plan(args) if os.environ.get(ENV) != "0" and kernels.cores() >= 2 else None
        if plan is not None and _has_entry(kernels._steps, plan["sig"]):
            plan = None  # compiled before (another variant may be new: the cache is per kernel)
        started = proc is not None and proc.poll() is None
        if proc is not None and not started:
            stop(proc)  # (reaped)
            proc = None
        helper = (frozenset() if plan is None
                  else kernel_plan.split(plan, 0.0 if started else HELPER_START_S))
        if helper and not started:
            proc = _start()
        if not helper or proc is None or not _send(proc, plan, helper):
            return False
        sig = plan["sig"]
        before = misses()
        with waiting(plan, helper, lambda: proc.poll() is None):
            _compile_share(plan, helper, mine=False)
            kernels._steps.compile(sig)
        rc = stop(proc)
        _report(kernels._steps, plan, helper, rc, before)
        return True
    finally:
        if proc is not None:
            stop(proc)


def _has_entry(dispatcher, sig) -> bool:
    """Whether this process or numba's cache holds ``dispatcher`` for ``sig``."""
    if sig in dispatcher.overloads:
        return True
    return wait_for_entry(dispatcher, sig, lambda: False, 0.0)


def _plan(args):
    """The recorded variant ``_steps`` takes with ``args`` and its signature (None: none)."""
    kernels.jit()
    try:
        sig = tuple(kernels._steps.typeof_pyval(a) for a in args)
        plan = kernel_plan.variant(kernel_plan.spell(sig))
    except (TypeError, ValueError, ImportError):
        return None
    return None if plan is None else {**plan, "sig": sig}


def _compile_share(plan, helper, mine, alive=None):
    """Compile the kernels of ``plan`` that are the helper's (``mine``) or not, in order
    (while ``alive()``, if given: the process they are for still runs).
    """
    for name, _, sigs, _ in plan["kernels"]:
        if (name in helper) == mine:
            if alive is not None and not alive():
                return
            for text in sigs:
                try:
                    getattr(kernels, name).compile(kernel_plan.parse(text))
                except Exception:  # stale: the signature the run needs compiles where needed
                    continue


def _planned(plan):
    """{kernel: its planned signatures}."""
    return {name: {kernel_plan.parse(s) for s in sigs} for name, _, sigs, _ in plan["kernels"]}


@contextlib.contextmanager
def waiting(plan, others, alive):
    """While inside: a compilation here of a signature ``plan`` gives to one of ``others``
    first waits for that signature's cache entry (see the module docstring).

    Parameters
    ----------
    plan : dict
        A :func:`clmfit.run.kernel_plan.variant`.
    others : collection of str
        The kernels the other process compiles.
    alive : callable
        Whether the other process still runs (no argument).

    Yields
    ------
    None
    """
    deadline = time.monotonic() + WAIT_S
    planned = _planned(plan)
    hooked = []
    for name in others:
        d = getattr(kernels, name)
        original = d.compile

        def compile_waiting(sig, d=d, original=original, sigs=planned[name]):
            if tuple(sig) in sigs and tuple(sig) not in d.overloads:
                wait_for_entry(d, tuple(sig), alive, deadline)
            return original(sig)

        d.compile = compile_waiting
        hooked.append(d)
    try:
        yield
    finally:
        for d in hooked:
            vars(d).pop("compile", None)


def wait_for_entry(dispatcher, sig, alive, deadline) -> bool:
    """Wait until numba's cache holds ``dispatcher`` compiled for ``sig``.

    Parameters
    ----------
    dispatcher : numba.core.registry.CPUDispatcher
        A kernel compiled with ``cache=True``.
    sig : tuple
        The signature (numba types).
    alive : callable
        Whether the process that writes it still runs (no argument).
    deadline : float
        ``time.monotonic()`` after which not to wait [s].

    Returns
    -------
    bool
        Whether the entry is there (False: compile it here).
    """
    try:
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        index = cache._cache_file._load_index
    except Exception:  # numba's internals changed, or no cache: compile it here
        return False
    while True:
        running = alive()
        try:
            if key in index():
                return True
        except Exception:
            return False
        if not running or time.monotonic() > deadline:
            return False
        time.sleep(POLL_S)


def _start():
    """A helper process, waiting for its share on its standard input (None: cannot start)."""
    root = str(Path(kernels.__file__).resolve().parents[2])  # this process's clmfit
    code = (f"import sys; sys.path.insert(0, {root!r}); "
            "from clmfit.run.compile_helper import main; sys.exit(main())")
    if not sys.executable:
        return None
    try:
        return subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                text=True)
    except OSError:
        return None


def _send(proc, plan, helper) -> bool:
    """Give the helper its share: the variant's index and the kernels' names, one line."""
    from clmfit.run.kernel_signatures import VARIANTS

    index = next(i for i, v in enumerate(VARIANTS) if v["steps"] == plan["steps"])
    try:
        proc.stdin.write(" ".join([str(index), *sorted(helper)]) + "\n")
        proc.stdin.close()
    except OSError:  # it ended
        return False
    return True


def stop(proc) -> int:
    """End the helper (if it still runs) and reap it.

    Parameters
    ----------
    proc : subprocess.Popen
        The helper.

    Returns
    -------
    int
        Its exit status (negative: ended by a signal).
    """
    if proc.stdin is not None and not proc.stdin.closed:
        with contextlib.suppress(OSError):
            proc.stdin.close()  # a helper still waiting for its share ends
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=0.5 if proc.poll() is None else None)
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
    return proc.wait()


def misses() -> dict:
    """{kernel: {signature: cache misses}} of this process so far: what it compiled itself."""
    return {name: dict(getattr(getattr(kernels, name), "_cache_misses", {}))
            for name in kernels._KERNELS}


def stale(plan, before=None) -> list:
    """Kernel signatures this process compiled that ``plan`` does not hold.

    Parameters
    ----------
    plan : dict
        A :func:`clmfit.run.kernel_plan.variant`.
    before : dict, optional
        :func:`misses` when this variant's compilation began: only what was compiled since
        counts (a process that compiled an earlier variant itself, e.g. a kernel its helper
        did not deliver in time, compiled that variant's signatures, not stale ones of this
        plan).

    Returns
    -------
    list of str
        ``name signature`` of each.
    """
    planned = _planned(plan)
    out = []
    for name in kernels._KERNELS:
        d = getattr(kernels, name)
        if name == kernel_plan.ROOT or not hasattr(d, "_cache_misses"):
            continue
        earlier = (before or {}).get(name, {})
        out += [f"{name} {kernel_plan.spell(tuple(s))}" for s, n in d._cache_misses.items()
                if n > earlier.get(s, 0) and tuple(s) not in planned.get(name, ())]
    return out


def _report(steps, plan, helper, rc, before=None):
    """Leave a note of the compilation in ``_steps``'s cache folder (tests read it)."""
    note = {"run": plan["run"], "helper": sorted(helper), "helper_status": rc,
            "stale": stale(plan, before) + (["(the helper's)"] if rc == STALE else [])}
    with contextlib.suppress(Exception):
        path = Path(steps._cache._cache_path) / REPORT
        path.write_text(json.dumps(note, indent=1), encoding="utf-8")


def main() -> int:
    """The helper: read its share (a line: the index of the variant in
    :data:`clmfit.run.kernel_signatures.VARIANTS`, the kernels' names) from the standard
    input, compile it, end (at once if the input ends first).

    Returns
    -------
    int
        Exit status: 0, :data:`STALE`, 1 (the parent ended), 130 (interrupted).
    """
    parent = os.getppid()
    try:
        from clmfit.run.kernel_signatures import VARIANTS

        kernels.jit(notice=False)
        words = sys.stdin.readline().split()
        if not words:
            return 0
        plan, helper = VARIANTS[int(words[0])], frozenset(words[1:])
        others = {row[0] for row in plan["kernels"]} - helper

        def alive():
            return os.getppid() == parent

        with waiting(plan, others, alive):
            _compile_share(plan, helper, mine=True, alive=alive)
        if not alive():
            return 1
        return STALE if stale(plan) else 0
    except KeyboardInterrupt:
        return 130
