"""Objects survive the stage that made them, and arrays survive their objects (no dangling views)."""
import gc
import sys

import numpy as np

import lungdose
from conftest import fast_case


def _churn():
    # Allocate and free a lot, so freed memory would be reused (and a dangling view would change).
    junk = [np.full(1 << 16, 7.0) for _ in range(200)]
    del junk
    gc.collect()


def test_arrays_outlive_their_objects(case):
    def grow():
        return lungdose.grow_tree(case, lungdose.build_subject(case))

    radius = grow().radius_m  # the Tree itself is dropped at once
    copy = radius.copy()
    assert type(radius.base).__name__ == "Tree"
    _churn()
    assert np.array_equal(radius, copy)


def test_stage_results_keep_their_inputs_alive():
    case = fast_case()
    subject = lungdose.build_subject(case)
    tree = lungdose.grow_tree(case, subject)
    flow = lungdose.solve_flow(case, tree)
    particles = lungdose.track(case, tree, flow)
    labels = subject.labels.copy()
    radius = tree.radius_m.copy()
    clusters = tree.clusters
    volume = clusters.volume_m3
    fate = particles.fate
    fate_copy = fate.copy()
    del subject, tree, flow, clusters
    _churn()
    # particles -> flow -> tree -> subject are still reachable and intact.
    assert np.array_equal(particles.flow.tree.subject.labels, labels)
    assert np.array_equal(particles.flow.tree.radius_m, radius)
    assert volume.sum() > 0 and np.array_equal(fate, fate_copy)
    del particles
    _churn()
    assert np.array_equal(fate, fate_copy)
    assert volume.base.tree.clusters.count == volume.shape[0]


def test_a_view_holds_one_reference_to_its_owner(stages):
    p = stages.particles
    before = sys.getrefcount(p)
    views = [p.fate for _ in range(10)]
    assert sys.getrefcount(p) == before + 10
    del views
    assert sys.getrefcount(p) == before
