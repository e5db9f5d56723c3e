"""Stage results as numpy arrays: documented shapes, dtypes and units; read-only views of the C++
arrays (no copies: the base of every view is the object that owns the data)."""
import numpy as np
import pytest

import lungdose


def _is_view_of(array, owner):
    return array.base is owner and not array.flags.writeable and not array.flags.owndata


def test_tree_arrays_have_documented_dtypes_shapes_and_units(stages):
    t = stages.tree
    n = t.airway_count
    assert n == len(t) > 1000
    expect = {"parent": np.int32, "first_child": np.int32, "child_count": np.int8, "radius_m": np.float64,
              "length_m": np.float64, "generation": np.int16, "horsfield_order": np.int16, "lobe": np.uint8,
              "cluster_of": np.int32, "proximal_node": np.int32, "distal_node": np.int32}
    for name, dtype in expect.items():
        a = getattr(t, name)
        assert a.dtype == dtype and a.shape == (n,), name
        assert _is_view_of(a, t), name
    assert t.proximal_m.shape == t.distal_m.shape == (n, 3)
    assert _is_view_of(t.distal_m, t)  # grown trees are canonical: node a + 1 ends airway a
    # Units: the trachea is tree.trachea_diameter_mm = 18 mm wide and 120 mm long (template).
    case = stages.case
    assert t.radius_m[0] == pytest.approx(case["tree.trachea_diameter_mm"] / 2 * 1e-3, rel=1e-12)
    assert t.length_m[0] == pytest.approx(case["tree.trachea_length_mm"] * 1e-3, rel=1e-12)
    assert np.allclose(np.linalg.norm(t.distal_m - t.proximal_m, axis=1), t.length_m, rtol=1e-12, atol=1e-15)
    assert t.parent[0] == -1 and np.all(t.parent[1:] < np.arange(1, n))
    assert np.all(t.generation[1:] == t.generation[t.parent[1:]] + 1)


def test_clusters_are_views_and_hold_the_lung_gas_volume(stages):
    t, s = stages.tree, stages.subject
    c = t.clusters
    assert len(c) == c.count == int(np.sum(t.child_count == 0))
    assert c.volume_m3.dtype == np.float64 and c.volume_m3.shape == (c.count,)
    assert c.centroid_m.shape == (c.count, 3) and c.lobe.dtype == np.uint8
    assert _is_view_of(c.volume_m3, c)
    # Cluster gas volumes sum to the lung gas volume [m^3] (tree/airway_tree.hpp), 3.5 L by default.
    assert c.volume_m3.sum() == pytest.approx(s.total_gas_volume_m3, rel=1e-9)
    assert s.total_gas_volume_m3 == pytest.approx(stages.case["subject.synthetic.gas_volume_mL"] * 1e-6, rel=0.01)
    assert np.all(t.child_count[c.airway] == 0) and np.all(t.cluster_of[c.airway] == np.arange(c.count))


def test_subject_arrays(stages):
    s = stages.subject
    nz, ny, nx = s.labels.shape
    assert s.labels.dtype == np.uint8 and s.shells.shape == s.labels.shape
    assert _is_view_of(s.labels, s)
    assert np.allclose(s.spacing_m, 3e-3)
    assert set(np.unique(s.labels)) == {0, 1, 2, 3, 4, 5}
    # Lobe volume = voxel count x voxel volume [m^3].
    counts = np.bincount(s.labels.ravel(), minlength=6)[1:]
    assert np.allclose(s.lobe_volume_m3, counts * s.voxel_volume_m3, rtol=1e-12)
    assert s.gravity_m_per_s2[2] == pytest.approx(-9.80665)
    assert s.region is None and s.gas_fraction is None


def test_flow_arrays_and_units(stages):
    f, case = stages.flow, stages.case
    n = f.steps
    assert f.time_s.shape == (n,) and f.time_s[0] == 0.0
    assert f.airway_flow_m3_per_s.shape == (n, stages.tree.airway_count)
    assert f.airway_flow_m3_per_s.dtype == np.float32
    assert f.cluster_volume_m3.shape == (n, stages.tree.clusters.count)
    assert f.lobe_volume_m3.shape == (n, 5)
    assert _is_view_of(f.airway_flow_m3_per_s, f) and _is_view_of(f.time_s, f)
    # Constant inspiratory flow of breathing.inhalation_flow_L_per_min [m^3/s] at the trachea ...
    q = case["breathing.inhalation_flow_L_per_min"] * 1e-3 / 60
    assert np.max(f.trachea_flow_m3_per_s) == pytest.approx(q, rel=1e-6)
    assert f.airway_flow_m3_per_s[:, 0] == pytest.approx(f.trachea_flow_m3_per_s, rel=1e-6, abs=1e-12)
    # ... which inhales breathing.tidal_volume_mL [m^3] (flows are step means: a sum over steps).
    dt = np.diff(f.time_s)
    inhaled = np.sum(np.clip(f.trachea_flow_m3_per_s[1:], 0, None) * dt)
    assert inhaled == pytest.approx(case["breathing.tidal_volume_mL"] * 1e-6, rel=1e-6)
    # Per-airway flow at a time: linear between stored steps; at a stored time, the stored row.
    k = f.peak_inspiration_step
    assert np.array_equal(f.airway_flow_at(f.time_s[k]), f.airway_flow_at_step(k).astype(np.float64))
    mid = 0.5 * (f.time_s[k] + f.time_s[k + 1])
    assert f.airway_flow_at(mid) == pytest.approx(0.5 * (f.airway_flow_at_step(k).astype(float) +
                                                         f.airway_flow_at_step(k + 1).astype(float)))
    assert np.shares_memory(f.peak_inspiration_airway_flow_m3_per_s, f.airway_flow_m3_per_s)
    with pytest.raises(ValueError, match="outside the solution"):
        f.airway_flow_at(-1.0)


def test_particle_arrays_and_units(stages):
    p, case = stages.particles, stages.case
    n = case["particles.count"]
    assert len(p) == p.count == n
    expect = {"fate": np.uint8, "diameter_m": np.float64, "mass_kg": np.float64, "seed_time_s": np.float64,
              "end_time_s": np.float64, "airway": np.int32, "generation": np.int16, "cluster": np.int32,
              "voxel": np.int32}
    for name, dtype in expect.items():
        a = getattr(p, name)
        assert a.dtype == dtype and a.shape == (n,), name
        assert _is_view_of(a, p), name
    assert p.position_m.shape == (n, 3)
    assert set(p.fate_counts) == set(lungdose.FATES) and sum(p.fate_counts.values()) == n
    assert np.array_equal(np.bincount(p.fate, minlength=6), [p.fate_counts[f] for f in lungdose.FATES])
    # Mass-weighted lognormal sampling: the median aerodynamic diameter is the MMAD [m].
    assert np.median(p.diameter_m) == pytest.approx(case["aerosol.mmad_um"] * 1e-6, rel=0.05)
    alveolar = p.fate == lungdose.Fate.ALVEOLAR
    assert np.all(p.cluster[alveolar] >= 0) and np.all(p.airway[p.fate == lungdose.Fate.MOUTH_THROAT] == -1)
    assert np.all(p.end_time_s >= p.seed_time_s)


def test_deposition_arrays_agree_with_the_summary(stages):
    d, p = stages.deposition, stages.particles
    mb = d.summary["mass_balance"]
    assert d.airway_mass_kg.shape == (stages.tree.airway_count,)
    assert d.cluster_mass_kg.shape == (stages.tree.clusters.count,)
    assert _is_view_of(d.airway_mass_kg, d) and _is_view_of(d.cluster_mass_kg, d)
    assert d.airway_mass_kg.sum() == pytest.approx(mb["mass_kg"]["airways"], rel=1e-12)
    assert d.cluster_mass_kg.sum() == pytest.approx(mb["mass_kg"]["alveolar"], rel=1e-12)
    assert d.airway_count.sum() == mb["counts"]["airways"] and d.cluster_count.sum() == mb["counts"]["alveolar"]
    # Tally views (strided over mass/count pairs) match the particles.
    for code, name in enumerate(lungdose.FATES):
        assert d.fate_count[code] == p.fate_counts[name]
        assert d.fate_mass_kg[code] == pytest.approx(p.mass_kg[p.fate == code].sum(), rel=1e-12)
    assert d.fate_mass_kg.base is d
    assert d.generation_mass_kg.sum() == pytest.approx(d.conducting_mass_kg, rel=1e-12)
    assert d.inhaled_mass_kg == pytest.approx(p.mass_kg.sum(), rel=1e-12)
    assert d.lobe_mass_kg.shape == (5,) and d.shell_mass_kg.shape == (2, 10)
    assert d.summary["outcome_hash"] == p.outcome_hash


def test_views_are_read_only(stages):
    with pytest.raises(ValueError, match="read-only"):
        stages.tree.radius_m[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        stages.particles.fate[:] = 0
