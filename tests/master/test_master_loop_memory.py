"""The step loop does not allocate per step: traced memory stays flat while the loop runs."""

from __future__ import annotations

import tracemalloc

from master.runner import Simulation


def test_loop_memory_does_not_grow_with_steps(chain):
    simulation = Simulation(chain, 0.01, parameters={"gain": {"k": 1.5}})
    samples: list[int] = []

    def sample(t: float, t_end: float) -> None:
        samples.append(tracemalloc.get_traced_memory()[0])

    tracemalloc.start()
    try:
        simulation.run(20.0, record=False, progress=sample)  # 2,000 steps, sampled every 20
    finally:
        tracemalloc.stop()
    assert len(samples) > 90
    # after the first tenth (first-call caches), 1,800 more steps of 3 units must not grow memory
    # by any object kept per step: the smallest (a float, 24 B) would add 43 kB, a list or array
    # >= 100 kB. What does grow, about 2 B per step (3.6-4.2 kB here), is allocated inside the
    # pythonfmu calls (tracemalloc's tracebacks end at the ctypes call) at far less than one object
    # per step; it is not this loop's, and the bound leaves room for it.
    growth = max(samples[10:]) - samples[10]
    assert growth < 16_000, samples[::10]
