"""A first run's compilation on two cores (:mod:`clmfit.run.compile_helper`): the recorded
signatures (:mod:`clmfit.run.kernel_signatures`) read back exactly and are the ones a run
takes, the split between the processes is the best schedule, and every wait ends."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest
from numba.core import types

from clmfit.run import compile_helper, kernel_plan, kernels, stepping
from clmfit.run.kernel_data import Condensed
from clmfit.run.kernel_signatures import NUMBA, VARIANTS


def _signatures():
    for v in VARIANTS:
        yield v["steps"]
        for _, _, sigs, _ in v["kernels"]:
            yield from sigs


def test_every_recorded_signature_reads_back_as_written():
    texts = list(_signatures())
    assert len(texts) > 20
    for text in texts:
        assert kernel_plan.spell(kernel_plan.parse(text)) == text


def test_the_spelling_is_numbas_types():
    # the types written out by hand (the reference), then spelled and read back
    array = types.Array(types.float64, 2, "C")
    sig = (array, types.Array(types.int64, 1, "A", readonly=True), types.int64,
           types.IntegerLiteral(-1), types.Omitted(1e-12), types.none,
           types.NamedTuple((array, types.UniTuple(types.int64, 2), types.float64),
                            Condensed))
    text = kernel_plan.spell(sig)
    assert text.startswith("(Array(float64, 2, 'C'), Array(int64, 1, 'A', readonly=True), ")
    assert kernel_plan.parse(text) == sig
    with pytest.raises(TypeError, match="no spelling"):
        kernel_plan.spell(types.complex128)


def _toy(*rows, head=0.0):
    return {"run": "toy", "steps": "()", "head_s": head, "kernels": tuple(rows)}


def test_the_split_gives_the_helper_what_it_finishes_first():
    # two independent kernels of 1 s: one each, both done after 1 s (2 s in one process)
    two = _toy(("a", 1.0, (), ()), ("b", 1.0, (), ()))
    assert len(kernel_plan.split(two, 0.0)) == 1
    # b calls a, and this process types _steps for 1 s as well: the chain a, b takes 2 s
    # wherever it runs, the least possible; the helper taking a alone is no better than one
    # process (a, b wait for each other, then the typing: 3 s)
    chain = _toy(("a", 1.0, (), ()), ("b", 1.0, (), ("a",)), head=1.0)
    best = kernel_plan.split(chain, 0.0)
    assert kernel_plan._finish(chain["kernels"], best, 1.0, 0.0) == 2.0
    assert kernel_plan._finish(chain["kernels"], frozenset({"a"}), 1.0, 0.0) == 3.0
    assert kernel_plan._finish(chain["kernels"], frozenset(), 1.0, 0.0) == 3.0
    # a helper slower to start than everything takes nothing
    assert kernel_plan.split(chain, 10.0) == frozenset()


def test_the_split_is_the_best_of_every_schedule_tried_one_by_one():
    # reference: _finish of each of the 2^8 splits in turn, on random plans (a random call
    # graph, callees before callers as recorded); the split must finish as early as the best
    rng = np.random.default_rng(28)
    for _ in range(20):
        names = [f"k{j}" for j in range(8)]
        rows = tuple((names[j], float(rng.uniform(0.05, 1.5)), (),
                      tuple(names[c] for c in range(j) if rng.random() < 0.3))
                     for j in range(8))
        head, start = float(rng.uniform(0.0, 1.5)), float(rng.uniform(0.0, 1.0))
        splits = [frozenset(n for n, b in zip(names, bits, strict=True) if b)
                  for bits in np.ndindex(*(2,) * 8)]  # (the first: nothing for the helper)
        times = [kernel_plan._finish(rows, h, head, start) for h in splits]
        best = kernel_plan.split(_toy(*rows, head=head), start)
        got = kernel_plan._finish(rows, best, head, start)
        assert got <= min(times) + 1e-12
        assert best or min(times) >= times[0] - 1e-9  # nothing for the helper: nothing gained


@pytest.mark.skipif(numba.__version__ != NUMBA, reason="signatures recorded with another numba "
                    "(a run then compiles in one process: python -m clmfit.run.kernel_plan)")
def test_a_clm_run_takes_a_recorded_variant(monkeypatch):
    from clmfit.run.fe import assemble_track
    from clmfit.run.integrate import integrate
    from clmfit.run.vehicle import VehicleParameters
    from clmfit.track.parameters import TrackParameters
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    seen, helped = [], []
    parallel = compile_helper.compile_parallel

    def plan_of(args):  # what compile_parallel looks up, from the arguments of the run
        sig = tuple(kernels._steps.typeof_pyval(a) for a in args)
        seen.append(kernel_plan.variant(kernel_plan.spell(sig)))
        helped.append(parallel(args))
        return helped[-1]

    monkeypatch.setattr(stepping, "compile_parallel", plan_of)
    monkeypatch.setattr(kernels, "cores", lambda: 2)
    monkeypatch.setattr(compile_helper, "_start", lambda *a: pytest.fail("a helper started"))
    fe = assemble_track(TrackParameters(), "clm", TABLE1_MANUAL, 10, 1)
    integrate(fe, VehicleParameters(), 20.0, 1e-4, 1.0, 1.1)
    assert [v["run"] for v in seen] == ["clm"]
    assert helped == [False]  # the suite's first run compiled this variant: no helper


def test_a_first_run_with_the_helper_compiled_no_signature_not_recorded():
    # the note the last compilation with the helper left for these sources (the suite's own
    # first run, tests/conftest.py, on a cold cache): a kernel signature not recorded means
    # kernels.py changed its calls; record them again (python -m clmfit.run.kernel_plan)
    kernels.jit()
    path = Path(kernels._steps._cache._cache_path) / compile_helper.REPORT
    if not path.is_file():
        pytest.skip("these kernels were compiled without the helper (one core, or cached)")
    note = json.loads(path.read_text(encoding="utf-8"))
    assert note["stale"] == []
    assert note["helper_status"] == 0


def test_stale_counts_only_what_this_variant_compiled(monkeypatch):
    # a process that compiled the CLM variant's _unit_column itself (its helper was late)
    # and then a variant whose plan lacks that signature: not stale for the later plan
    clm, other = VARIANTS[0], next(v for v in VARIANTS[1:] if all(
        name != "_unit_column" or set(sigs).isdisjoint(_unit_sigs(VARIANTS[0]))
        for name, _, sigs, _ in v["kernels"]))
    sig = kernel_plan.parse(_unit_sigs(clm)[0])
    kernels.jit()
    d = kernels._unit_column
    misses = type(d._cache_misses)(d._cache_misses)
    misses[sig] += 1
    monkeypatch.setattr(d, "_cache_misses", misses)
    line = f"_unit_column {kernel_plan.spell(tuple(sig))}"
    assert line not in compile_helper.stale(clm)  # in the CLM's plan
    assert line in compile_helper.stale(other)  # counted against a plan without it
    before = compile_helper.misses()
    assert line not in compile_helper.stale(other, before)  # compiled before it began
    misses[sig] += 1  # compiled again during it: counts
    assert line in compile_helper.stale(other, before)


def _unit_sigs(variant):
    return [s for name, _, sigs, _ in variant["kernels"] if name == "_unit_column" for s in sigs]


def _toy_dispatcher(tmp_path):
    import numba

    (tmp_path / "toy_helper.py").write_text("def twice(x):\n    return 2 * x\n")
    sys.path.insert(0, str(tmp_path))
    try:
        import toy_helper
    finally:
        sys.path.remove(str(tmp_path))
    return numba.njit(cache=True)(toy_helper.twice)


def test_a_wait_ends_when_the_writer_ends_or_time_is_up_and_finds_a_written_entry(tmp_path):
    d = _toy_dispatcher(tmp_path)
    sig = (types.int64,)
    later = time.monotonic() + 60
    assert not compile_helper.wait_for_entry(d, sig, lambda: False, later)  # writer gone
    assert not compile_helper.wait_for_entry(d, sig, lambda: True, time.monotonic() - 1)
    d.compile(sig)  # writes the entry
    assert compile_helper.wait_for_entry(d, sig, lambda: True, later)
    assert not compile_helper.wait_for_entry(d, (types.float64,), lambda: False, later)


def test_a_helper_still_running_is_stopped_and_reaped():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    status = compile_helper.stop(proc)
    assert status != 0
    assert proc.returncode == status  # reaped: no zombie left
    done = subprocess.Popen([sys.executable, "-c", "pass"])
    done.wait()
    assert compile_helper.stop(done) == 0


def test_no_helper_on_one_core_when_switched_off_or_for_a_variant_not_recorded(monkeypatch):
    args = (np.int64(1),)
    kernels.jit()
    monkeypatch.setattr(kernels, "cached", lambda d: False)
    monkeypatch.setattr(compile_helper, "_start", lambda *a: pytest.fail("a helper started"))
    monkeypatch.setattr(kernels, "cores", lambda: 1)
    assert not compile_helper._wanted()
    assert not compile_helper.compile_parallel(args)
    monkeypatch.setattr(kernels, "cores", lambda: 2)
    monkeypatch.setenv(compile_helper.ENV, "0")
    assert not compile_helper._wanted()
    assert not compile_helper.compile_parallel(args)
    monkeypatch.delenv(compile_helper.ENV)
    assert compile_helper._wanted()
    assert not compile_helper.compile_parallel(args)  # a variant not recorded
    monkeypatch.setattr(kernels, "cached", lambda d: True)
    assert not compile_helper._wanted()


def test_cores_counts_this_process_s():
    assert 1 <= kernels.cores() <= (os.cpu_count() or 1)


def test_a_helper_given_no_share_ends_and_is_reaped(monkeypatch):
    # started ahead (simulate's setup), then the run's variant is not recorded: it is told so
    # (its input closed), ends, and is waited for
    monkeypatch.setattr(compile_helper, "_wanted", lambda: True)
    compile_helper.prestart()
    proc = compile_helper._pending
    assert proc is not None and proc.poll() is None
    assert not compile_helper.compile_parallel((np.int64(1),))
    assert compile_helper._pending is None
    assert proc.returncode is not None  # reaped

