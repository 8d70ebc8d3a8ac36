"""The GIL is released while C++ runs (sweep, case, step_many): another Python thread runs
meanwhile. With a long switch interval the thread that calls fsmh is not preempted (for 10 s),
so the main thread gets the interpreter during the C++ part only if that part releases it. Held,
the main thread gets a few iterations at most, at the hand-overs before and after the call
(measured: 2 with the release removed from sweep); released, one every half millisecond of
the call's C++ work (measured: about 3,300 for this sweep, 320 for one case, on an idle machine;
a busy one stretches the sleeps). The threshold of 50 is between the two, independent of how
fast the machine is within a factor of ten."""

import sys
import threading
import time

import numpy as np

import fsmh


def iterations_while_running(call):
    entering = threading.Event()
    state = {"done": False, "result": None}

    def worker():
        entering.set()
        state["result"] = call()  # small inputs: no numpy operation here releases the GIL itself
        state["done"] = True

    old = sys.getswitchinterval()
    sys.setswitchinterval(10.0)
    try:
        t = threading.Thread(target=worker)
        t.start()
        entering.wait()
        n = 0
        while not state["done"]:
            n += 1
            time.sleep(0.0005)  # lets the worker take the GIL back when its C++ part returns
        t.join()
    finally:
        sys.setswitchinterval(old)
    assert state["result"] is not None
    return n


def test_sweep_releases_the_gil():
    # 40 cases at 1 kHz, every tick simulated: long in C++, tiny arrays in Python
    cases = fsmh.paper_grid()[::1890].copy()
    assert len(cases) == 40
    n = iterations_while_running(lambda: fsmh.sweep(cases, dt=0.001, exhaustive=True, threads=1))
    assert n > 50, n


def test_case_releases_the_gil():
    # Six cases in a row: one alone gave 320 iterations idle but 48 in a float32 ctest on two busy
    # cores (17 Dec 2026: the main thread's 0.5 ms sleeps overshoot under load). Held, the GIL still
    # gives a few iterations per call at most (the hand-overs), about 12-18 for the six.
    n = iterations_while_running(lambda: [fsmh.case(ego_kmh=60, cutin_kmh=10, long_dist=100, lat_vel=0.3,
                                                    model="fsm-h", dt=0.001) for _ in range(6)])
    assert n > 50, n


def test_step_many_releases_the_gil():
    bank = fsmh.ControllerArray("fsm-h", 300000)
    p = fsmh.perception_array(300000)
    p["ego_speed_mps"] = 30.0
    p["objects"]["valid"][:, 0] = 1
    p["objects"]["rel_x_m"][:, 0] = np.linspace(6.0, 120.0, 300000)
    p["objects"]["speed_mps"][:, 0] = 20.0
    p["objects"]["length_m"][:, 0] = 4.3
    p["objects"]["width_m"][:, 0] = 1.9
    out = np.empty(300000, dtype=fsmh.command_dtype)
    n = iterations_while_running(lambda: [bank.step_many(p, out=out) for _ in range(5)])
    assert n > 50, n
