"""Reuse: varying the aerosol reuses tree and flow; varying the breathing reuses the tree. The reused
results equal a fresh run of each case bitwise (and the command line's)."""
import pytest

import lungdose
from conftest import small_case


def test_size_sweep_reusing_tree_and_flow_equals_fresh_runs(stages, cli, tmp_path):
    reused = {}
    for mmad in (1.0, 5.0):
        case = small_case(**{"aerosol.mmad_um": mmad})
        p = lungdose.track(case, stages.tree, stages.flow)
        reused[mmad] = lungdose.analyse(case, stages.subject, stages.tree, p).summary
    assert reused[1.0]["outcome_hash"] != reused[5.0]["outcome_hash"]
    # Fresh: every stage again, from Python for one size and on the command line for the other.
    fresh = lungdose.run(small_case(**{"aerosol.mmad_um": 1.0}))
    assert reused[1.0]["outcome_hash"] == fresh.outcome_hash
    assert reused[1.0]["deposition"] == fresh.summary["deposition"]
    rc, stderr, summary = cli(small_case(**{"aerosol.mmad_um": 5.0}), tmp_path)
    assert rc == 0, stderr
    assert reused[5.0]["outcome_hash"] == summary["outcome_hash"]
    assert reused[5.0]["mass_balance"] == summary["mass_balance"]


def test_breathing_change_reuses_the_tree(stages):
    case = small_case(**{"breathing.tidal_volume_mL": 900, "breathing.inhalation_flow_L_per_min": 30})
    flow = lungdose.solve_flow(case, stages.tree)
    assert flow.tree is stages.tree
    assert flow.summary["tidal_volume_mL"] == pytest.approx(900, rel=1e-6)
    p = lungdose.track(case, stages.tree, flow)
    assert p.outcome_hash == lungdose.run(case).outcome_hash


def test_analysis_keys_need_no_new_particles(stages):
    case = small_case(**{"analysis.size_bins": 10})
    d = lungdose.analyse(case, stages.subject, stages.tree, stages.particles)
    assert d.summary["outcome_hash"] == stages.particles.outcome_hash
    assert d.summary["mass_balance"] == stages.deposition.summary["mass_balance"]
