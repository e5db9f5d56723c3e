#!/usr/bin/env python3
"""Reuse benchmark: a 12-size sweep on one subject from Python against 12 command-line runs.

Three ways to get deposition at 12 MMADs (0.5 to 10 um, log-spaced) on the default case with
particles.count = N:
  cli:      12 x `lungdose run --quiet --set aerosol.mmad_um=D --set particles.count=N` (each run builds
            subject, tree and flow again and writes every output file);
  py-run:   12 x lungdose.run(case) (every stage again, no files);
  py-reuse: subject, tree and flow once, then 12 x lungdose.track + lungdose.analyse.
Each way runs `--repeats` times; the medians are printed. Checks that every Python result has the
command line's outcome_hash for the same case. Compare numbers from one machine only.

    PYTHONPATH=build/python python3 bench/python_sweep.py --particles 20000 --threads 2
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "build", "python"))
import lungdose  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--particles", type=int, default=20000)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--binary", default=os.path.join(ROOT, "build", "lungdose"))
    args = p.parse_args()
    sizes = [float(f"{d:.6g}") for d in np.geomspace(0.5, 10.0, 12)]

    def case_for(d):
        c = lungdose.Case()
        c.update({"particles.count": args.particles, "aerosol.mmad_um": d})
        return c

    def cli():
        hashes = []
        with tempfile.TemporaryDirectory() as tmp:
            for i, d in enumerate(sizes):
                out = os.path.join(tmp, str(i))
                cmd = [args.binary, "run", "--quiet", "--threads", str(args.threads), "--out", out]
                for o in case_for(d).overrides:
                    cmd += ["--set", o]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                with open(os.path.join(out, "summary.json")) as f:
                    hashes.append(json.load(f)["outcome_hash"])
        return hashes

    def py_run():
        return [lungdose.run(case_for(d), threads=args.threads).outcome_hash for d in sizes]

    def py_reuse():
        case = case_for(sizes[0])
        subject = lungdose.build_subject(case, threads=args.threads)
        tree = lungdose.grow_tree(case, subject, threads=args.threads)
        flow = lungdose.solve_flow(case, tree, threads=args.threads)
        hashes = []
        for d in sizes:
            case["aerosol.mmad_um"] = d
            particles = lungdose.track(case, tree, flow, threads=args.threads)
            hashes.append(lungdose.analyse(case, subject, tree, particles).summary["outcome_hash"])
        return hashes

    times = {"cli": [], "py-run": [], "py-reuse": []}
    results = {}
    for r in range(args.repeats):
        for name, fn in (("cli", cli), ("py-run", py_run), ("py-reuse", py_reuse)):
            t0 = time.perf_counter()
            results[name] = fn()
            times[name].append(time.perf_counter() - t0)
            print(f"repeat {r + 1}: {name:8s} {times[name][-1]:6.2f} s", file=sys.stderr)
    same = results["cli"] == results["py-run"] == results["py-reuse"]
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"12-size sweep, particles.count = {args.particles}, threads = {args.threads}, "
          f"median of {args.repeats}:")
    for k in times:
        print(f"  {k:8s} {med[k]:7.2f} s  (runs: {', '.join(f'{t:.2f}' for t in times[k])})")
    print(f"  ratio cli / py-reuse = {med['cli'] / med['py-reuse']:.2f}, "
          f"py-run / py-reuse = {med['py-run'] / med['py-reuse']:.2f}")
    print(f"  outcome hashes equal across the three ways for all 12 sizes: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
