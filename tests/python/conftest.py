"""Shared fixtures of the Python tests: a small case (3 mm voxels, a few thousand particles), its
stages computed once per session, and the command-line binary for bitwise comparisons."""
import json
import os
import pathlib
import subprocess
import types

import pytest

import lungdose  # an import error fails the whole session (no silent skip)

# Small enough for a shared 2-core machine; every stage runs (subject, tree, flow, particles, analysis).
SMALL = {"particles.count": 3000, "subject.synthetic.voxel_size_mm": 3.0}


# Cheaper still, for tests of the bindings' mechanics rather than of results: 4x fewer flow steps.
FAST = {"particles.count": 500, "flow.time_step_ms": 20.0}


def small_case(**changes):
    """The default case with the SMALL keys and `changes` ({dotted key: value})."""
    case = lungdose.Case()
    case.update({**SMALL, **changes})
    return case


@pytest.fixture(scope="session")
def case():
    return small_case()


def fast_case(**changes):
    """small_case with the FAST keys and `changes`."""
    return small_case(**{**FAST, **changes})


@pytest.fixture(scope="session")
def stages(case):
    """Every stage of the small case, computed once (objects are immutable)."""
    subject = lungdose.build_subject(case)
    tree = lungdose.grow_tree(case, subject)
    flow = lungdose.solve_flow(case, tree)
    particles = lungdose.track(case, tree, flow)
    deposition = lungdose.analyse(case, subject, tree, particles)
    return types.SimpleNamespace(case=case, subject=subject, tree=tree, flow=flow, particles=particles,
                                 deposition=deposition)


def _binary():
    path = os.environ.get("LUNGDOSE_BINARY") or str(pathlib.Path(__file__).resolve().parents[2] / "build" / "lungdose")
    return path if os.path.isfile(path) else None


@pytest.fixture(scope="session")
def cli():
    """cli(case, out_dir, *args) runs `lungdose run` with the case's overrides as --set; returns
    (exit status, stderr, summary.json as a dict or None)."""
    binary = _binary()
    if binary is None:
        pytest.skip("the lungdose binary is not built (set LUNGDOSE_BINARY; ctest does)")

    def run(case, out, *args, command="run"):
        cmd = [binary, command, "--quiet", "--out", str(out)]
        for o in case.overrides:
            cmd += ["--set", o]
        p = subprocess.run(cmd + list(args), capture_output=True, text=True)
        summary = pathlib.Path(out) / "summary.json"
        return p.returncode, p.stderr, json.loads(summary.read_text()) if p.returncode == 0 and summary.exists() else None

    return run
