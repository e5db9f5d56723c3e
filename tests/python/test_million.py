"""A 10^6-particle result hands out its outcome arrays without copying them."""
import tracemalloc

import numpy as np

import lungdose

N = 1_000_000


def test_a_million_particle_outcomes_are_not_copied():
    rng = np.random.default_rng(1)
    fate = rng.integers(0, 6, N).astype(np.uint8)
    diameter = rng.lognormal(np.log(3e-6), 0.5, N)
    mass = np.full(N, 1e-15)
    position = rng.normal(size=(N, 3))
    p = lungdose.Particles.from_arrays(fate, diameter, mass, seed_time_s=np.zeros(N), end_time_s=np.ones(N),
                                       airway=np.full(N, -1, np.int32), cluster=np.full(N, -1, np.int32),
                                       position_m=position)
    del diameter, mass, position  # the object holds its own copy; the arrays below are views of it
    assert len(p) == N
    assert p.nbytes == N * (1 + 4 * 8 + 3 * 4 + 2 + 24)  # fate, 4 float64, 3 int32, int16, 3 float64

    tracemalloc.start()  # numpy reports its data allocations to tracemalloc
    try:
        before, _ = tracemalloc.get_traced_memory()
        arrays = {name: getattr(p, name) for name in ("fate", "diameter_m", "mass_kg", "seed_time_s", "end_time_s",
                                                        "airway", "generation", "cluster", "voxel", "position_m")}
        again = {name: getattr(p, name) for name in arrays}
        after, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    viewed = sum(a.nbytes for a in arrays.values()) + sum(a.nbytes for a in again.values())
    assert viewed == 2 * p.nbytes  # 124 MB seen through views ...
    assert peak - before < 100_000  # ... for less than 100 kB of Python allocations
    for name, a in arrays.items():
        assert a.base is p and not a.flags.owndata, name
        assert np.shares_memory(a, again[name]), name
        assert a.__array_interface__["data"][0] == again[name].__array_interface__["data"][0], name
    assert np.array_equal(arrays["fate"], fate)
    assert p.outcome_hash is not None
