"""The designs' per-test callback (certificate::DesignSettings::callback): it sees increasing counts,
returning False stops a design or a frontier with Status.Interrupted, an exception it raises
(KeyboardInterrupt included) is raised, and a real SIGINT (Ctrl-C) stops a design of a market."""
import os
import signal
import threading
import time

import pytest

import coevo


@pytest.fixture(scope="module")
def inst():
    return coevo.dynamics.default_instance()


def no_sr(**kw):  # from rho = 0.01, not from the spectral radius: ~70 uncertified tests first
    return dict(start_at_spectral_radius=False, **kw)


def test_callback_sees_increasing_counts_and_changes_nothing(inst):
    seen = []
    d = coevo.designs.design(inst, "exact", callback=seen.append)
    ref = coevo.designs.design(inst, "exact")
    assert (d.omega, d.rho, d.verified, d.status) == (ref.omega, ref.rho, ref.verified, ref.status)
    assert [i.tests for i in seen] == list(range(1, d.evaluations + 1))
    assert all(i.method == "exact" for i in seen)
    assert all(a.elapsed_s <= b.elapsed_s for a, b in zip(seen, seen[1:]))
    assert seen[-1].rho == d.rho and seen[-1].omega == d.omega and seen[-1].verified


@pytest.mark.parametrize("method", ["exact", "reduced"])
def test_returning_false_stops_the_design_after_k_tests(inst, method):
    seen = []
    d = coevo.designs.design(inst, method, callback=lambda i: seen.append(i) or len(seen) < 3, **no_sr())
    assert d.status == coevo.Status.Interrupted
    assert len(seen) == 3 and d.evaluations == 3
    assert [round(i.rho, 12) for i in seen] == [0.01, 0.02, 0.03]
    assert not d.found and not d.verified and d.omega == 0.0  # nothing certified below rho(A_F)
    assert "after 3 tests" in d.message


def test_returning_false_stops_the_frontier(inst):
    rhos = [0.74, 0.8, 0.9, 0.95]
    full = coevo.designs.frontier(inst, "exact", rhos)
    seen = []
    f = coevo.designs.frontier(inst, "exact", rhos, callback=lambda i: seen.append(i.tests) or len(seen) < 2)
    assert seen == [1, 2] and len(f) == len(rhos)
    assert [(g.rho, g.omega, g.verified) for g in f[:2]] == [(g.rho, g.omega, g.verified) for g in full[:2]]
    assert all(g.status == coevo.Status.Interrupted and not g.verified and g.omega == 0.0 for g in f[2:])
    p = coevo.designs.prepare(inst, "exact")
    f2 = p.frontier(rhos, callback=lambda i: i.tests < 2)
    assert [g.omega for g in f2] == [g.omega for g in f]


def test_keyboard_interrupt_from_the_callback_is_raised(inst):
    seen = []

    def cb(info):
        seen.append(info.tests)
        if info.tests == 4:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        coevo.designs.design(inst, "exact", callback=cb, **no_sr())
    assert seen == [1, 2, 3, 4]  # no test after the one that raised
    p = coevo.designs.prepare(inst, "reduced")
    with pytest.raises(ZeroDivisionError):
        p.design(callback=lambda i: 1 / 0, **no_sr())


def test_sigint_stops_a_design_of_the_market(inst):
    # a real Ctrl-C, without a Python callback: a thread sends SIGINT once the design has begun;
    # the design checks for it after every test (PyErr_CheckSignals) and raises KeyboardInterrupt
    started = threading.Event()
    seen = []

    def cb(info):  # to know the design is running and how far it got; the sleep (with the GIL
        seen.append(info.tests)  # released) makes the 9900-test scan last > 10 s whatever the machine
        started.set()
        time.sleep(0.001)

    def interrupt():
        started.wait(60)
        os.kill(os.getpid(), signal.SIGINT)
    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # 0.0001 steps from 0.01: 9900 tests, > 10 s: the signal comes first
            coevo.designs.design(inst, "reduced", rho_step=0.0001, callback=cb, **no_sr())
    finally:
        t.join()
    assert seen and seen[-1] < 9900  # stopped long before the scan's end
