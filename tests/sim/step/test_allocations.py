"""The DEM step allocates nothing per step (numba's NRT allocation counter).

A kernel call allocates a fixed number of arrays (its outputs and scratch made once per
call); between list rebuilds a step allocates none. Counted in a subprocess with
``NUMBA_NRT_STATS=1`` (the counter must be switched on before numba starts): for the
reference case with its fixed hull, with the hull moving and turning (the prescribed
motion's quaternion update) and with a spread-moored free vessel, windows of 1 and of
41 steps without a rebuild of the neighbour or floe-hull list must allocate the same.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

SCRIPT = textwrap.dedent(
    """
    import json
    import numpy as np
    from numba.core.runtime import rtsys
    import sim
    from sim.ship.vessel import VesselParams
    from sim.step.world_step import COL_CONTACTS

    def builds(s):
        return int(s._buf.nl_info[1]), int(s._buf.hp_info[1])

    def window(s, k):
        b0 = builds(s)
        a0 = rtsys.get_allocation_stats().alloc
        rows = s.step(k)
        a1 = rtsys.get_allocation_stats().alloc
        return a1 - a0, builds(s) != b0, int(rows[:, COL_CONTACTS].min())

    base = sim.Scenario.paper_reference()
    cases = {
        "fixed hull": (base, None),
        "moving hull": (base, dict(velocity=(0.3, 0.0), yaw_rate=0.01)),
        "spread vessel": (base.replace(vessel=VesselParams()), None),
    }
    out = {}
    for name, (sc, motion) in cases.items():
        s = sim.Simulation(sc, seed=0)
        s.run(20.0)  # ice against the hull
        if motion is not None:
            s.set_hull_motion(**motion)
        s.step(2)
        found = []
        for _ in range(30):
            a_one, r_one, c_one = window(s, 1)
            a_many, r_many, c_many = window(s, 41)
            if not (r_one or r_many):
                found.append((a_one, a_many, min(c_one, c_many)))
            if len(found) == 3:
                break
        out[name] = found
    print(json.dumps(out))
    """
)


def test_no_allocation_per_step():
    env = dict(os.environ, NUMBA_NRT_STATS="1", NUMBA_NUM_THREADS="1")
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    res = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=900
    )
    assert res.returncode == 0, res.stderr[-3000:]
    import json

    out = json.loads(res.stdout.strip().splitlines()[-1])
    for name, found in out.items():
        assert len(found) == 3, f"{name}: too few windows without a list rebuild: {found}"
        for a_one, a_many, contacts in found:
            assert contacts > 0, f"{name}: no contacts in the window"
            assert a_one > 0  # the counter is on (a call boxes its outputs)
            assert a_many == a_one, f"{name}: {a_many - a_one} allocations in 40 steps"
