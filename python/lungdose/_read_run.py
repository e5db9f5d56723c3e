"""lungdose.read_run: a command-line run's output folder as the objects lungdose.run returns.

The files hold less than the computed objects, so the objects read back have complete = False and
the stage functions refuse them:
  - summary.json -> Run.summary (everything summary.json holds);
  - subject.vti, subject.json -> Subject (labels, shells, grid, lobe volumes; no gas fraction, no
    region mask unless subject.vti has one);
  - tree.vtp, clusters.vtp, deposition_clusters.csv -> Tree and Tree.clusters (airways, nodes,
    radii, lobes; cluster centroids, volumes, lobes, feeding airways; no voxel lists);
  - flow.csv, tree.vtp -> Flow (trachea flow and pressure, pleural pressure, lung and lobe volumes
    per step, as written: 6 significant digits; per-airway flow at peak inspiration only);
  - deposits.vtp -> Particles (the lung deposits only: fate, diameter, mass, airway, cluster,
    position);
  - tree.vtp, clusters.vtp -> Deposition (mass and count per airway and per cluster; every other
    tally is in Deposition.summary).
An object whose files are missing (a `lungdose tree` run has no flow) is None.
"""

import base64
import csv
import json
import os
import zlib
import xml.etree.ElementTree as ET

import numpy as np

from . import _lungdose

_VTK_TYPES = {
    "Float32": np.float32, "Float64": np.float64, "Int8": np.int8, "UInt8": np.uint8, "Int16": np.int16,
    "UInt16": np.uint16, "Int32": np.int32, "UInt32": np.uint32, "Int64": np.int64, "UInt64": np.uint64,
}


def _decode(array, path, header, compressed):
    """One inline binary DataArray: base64 of a byte-count header and the raw little-endian bytes, or,
    with vtkZLibDataCompressor, base64 of the block header [blocks, block size, last block size,
    compressed sizes...] followed by base64 of the zlib blocks (src/io/vtk.cpp)."""
    if array.get("format") != "binary":
        raise ValueError(f"{path}: DataArray {array.get('Name')!r}: format {array.get('format')!r} "
                         f"is not supported (lungdose writes inline binary)")
    text = "".join((array.text or "").split())
    hdr = np.dtype(header)
    if compressed:
        def b64_len(nbytes):
            return 4 * ((nbytes + 2) // 3)
        first = base64.b64decode(text[:b64_len(3 * hdr.itemsize)])
        blocks = int(np.frombuffer(first[:hdr.itemsize], dtype=hdr)[0])
        head_chars = b64_len((3 + blocks) * hdr.itemsize)
        head = np.frombuffer(base64.b64decode(text[:head_chars]), dtype=hdr)
        body = base64.b64decode(text[head_chars:])
        parts, offset = [], 0
        for size in head[3:3 + blocks]:
            parts.append(zlib.decompress(body[offset:offset + int(size)]))
            offset += int(size)
        raw = b"".join(parts)
    else:
        buf = base64.b64decode(text)
        nbytes = int(np.frombuffer(buf[:hdr.itemsize], dtype=hdr)[0])
        raw = buf[hdr.itemsize:hdr.itemsize + nbytes]
    dtype = np.dtype(_VTK_TYPES[array.get("type")])
    values = np.frombuffer(raw, dtype=dtype.newbyteorder("<")).astype(dtype)
    comps = int(array.get("NumberOfComponents", "1"))
    return values.reshape(-1, comps) if comps > 1 else values


def _read_vtk(path):
    """Arrays of a VTK XML file written by lungdose (src/io/vtk.cpp): {section: {name: array}}, with the
    ImageData attributes under "image"."""
    root = ET.parse(path).getroot()
    compressor = root.get("compressor")
    if compressor not in (None, "vtkZLibDataCompressor"):
        raise ValueError(f"{path}: VTK compressor {compressor!r} is not supported (lungdose writes vtkZLibDataCompressor)")
    header = {"UInt64": "<u8", "UInt32": "<u4"}[root.get("header_type", "UInt32")]
    out = {}
    piece = root.find("./*/Piece")
    for section in piece:
        out[section.tag] = {a.get("Name"): _decode(a, path, header, compressor is not None) for a in section.findall("DataArray")}
    image = root.find("ImageData")
    if image is not None:
        ext = [int(v) for v in image.get("WholeExtent").split()]
        out["image"] = {
            "size": (ext[1] - ext[0] + 1, ext[3] - ext[2] + 1, ext[5] - ext[4] + 1),
            "origin": np.array([float(v) for v in image.get("Origin").split()]),
            "spacing": np.array([float(v) for v in image.get("Spacing").split()]),
            "direction": np.array([float(v) for v in image.get("Direction", "1 0 0 0 1 0 0 0 1").split()]).reshape(3, 3),
        }
    return out


def _columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def _case_of(summary):
    """The run's case, rebuilt from summary.json (case file, if still there, plus every key as written);
    None when it no longer validates (e.g. a file it names is gone)."""
    info = summary.get("case", {})
    written = info.get("as_written")
    if not written:
        return None
    flat = {}

    def walk(node, prefix):
        for k, v in node.items():
            key = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                walk(v, key)
            else:
                flat[key] = v

    walk(written, "")
    try:
        path = info.get("file") or ""
        case = _lungdose.Case.from_toml(path) if path and os.path.isfile(path) else _lungdose.Case()
        case.update({k: v for k, v in flat.items() if k not in case or case[k] != v})
        return case
    except ValueError:
        return None


def read_run(directory):
    """Load the outputs of `lungdose run --out DIR` (or subject / tree / flow) into a lungdose.Run.

    Args:
        directory: the run's output folder (str or path-like); must hold summary.json.

    Returns:
        lungdose.Run with summary (dict of summary.json), case (rebuilt from summary.json, or None),
        and subject, tree, flow, particles, deposition rebuilt from the files (None where the files
        are missing). These objects have complete = False (see the module docstring of what each
        holds); Particles are the lung deposits of deposits.vtp only.

    Raises:
        ValueError: the folder has no summary.json, or a file is not one lungdose writes.
    """
    from . import Run  # the package's Run class

    d = os.fspath(directory)
    src = os.path.abspath(d)
    path = lambda name: os.path.join(d, name)  # noqa: E731
    if not os.path.isfile(path("summary.json")):
        raise ValueError(f"read_run: {path('summary.json')}: not found (is {d!r} a lungdose output folder?)")
    with open(path("summary.json")) as f:
        summary = json.load(f)

    subject = None
    if os.path.isfile(path("subject.vti")):
        vti = _read_vtk(path("subject.vti"))
        nx, ny, nz = vti["image"]["size"]
        grid = lambda a: None if a is None else a.reshape(nz, ny, nx)  # noqa: E731
        s = summary.get("subject", {})
        lobes = s.get("lobes", {})
        mL = _lungdose.units.mL
        subject = _lungdose.Subject.from_arrays(
            labels=grid(vti["PointData"]["lobe"]), spacing_m=vti["image"]["spacing"], origin_m=vti["image"]["origin"],
            direction=vti["image"]["direction"],
            lobe_volume_m3=[lobes.get(n, {}).get("volume_mL", float("nan")) * mL for n in _lungdose.LOBES],
            lobe_gas_volume_m3=[lobes.get(n, {}).get("gas_volume_mL", float("nan")) * mL for n in _lungdose.LOBES],
            shells=grid(vti["PointData"].get("shell")), region=grid(vti["PointData"].get("region")),
            summary=s, name=s.get("name", ""), source=src)

    tree = flow = particles = deposition = None
    if os.path.isfile(path("tree.vtp")):
        vtp = _read_vtk(path("tree.vtp"))
        cells = vtp["CellData"]
        lines = vtp["Lines"]["connectivity"].reshape(-1, 2)
        clusters = {}
        if os.path.isfile(path("clusters.vtp")) and os.path.isfile(path("deposition_clusters.csv")):
            cvtp = _read_vtk(path("clusters.vtp"))
            ccsv = _columns(path("deposition_clusters.csv"))
            clusters = dict(cluster_airway=ccsv["airway"].astype(np.int32), cluster_centroid_m=cvtp["Points"]["Points"],
                            cluster_volume_m3=cvtp["PointData"]["gas_volume_m3"], cluster_lobe=cvtp["PointData"]["lobe"],
                            cluster_region=cvtp["PointData"].get("region"))
        elif os.path.isfile(path("clusters.vtp")):
            cvtp = _read_vtk(path("clusters.vtp"))
        tree = _lungdose.Tree.from_arrays(
            node_position_m=vtp["Points"]["Points"], proximal_node=lines[:, 0].astype(np.int32),
            distal_node=lines[:, 1].astype(np.int32), radius_m=cells["radius_m"], lobe=cells["lobe"],
            is_central=cells.get("is_central"), summary=summary.get("tree"), source=src, **clusters)
        if "deposited_mass_kg" in cells and os.path.isfile(path("clusters.vtp")):
            cp = cvtp["PointData"]
            deposition = _lungdose.Deposition.from_arrays(
                airway_mass_kg=cells["deposited_mass_kg"], airway_count=cells["deposited_count"].astype(np.int64),
                cluster_mass_kg=cp["deposited_mass_kg"], cluster_count=cp["deposited_count"].astype(np.int64),
                summary={k: summary[k] for k in ("deposition", "mass_balance", "regions", "outcome_hash") if k in summary},
                source=src)
        if os.path.isfile(path("flow.csv")):
            u = _lungdose.units
            c = _columns(path("flow.csv"))
            lobes = [c[f"{n}_volume_mL"] * u.mL for n in _lungdose.LOBES]
            fs = summary.get("flow", {})
            flow = _lungdose.Flow.from_arrays(
                time_s=c["time_s"], trachea_flow_m3_per_s=c["trachea_flow_mL_per_s"] * u.mL_per_s,
                trachea_pressure_Pa=c["trachea_pressure_cmH2O"] * u.cmH2O,
                pleural_pressure_Pa=c["pleural_pressure_cmH2O"] * u.cmH2O, lung_volume_m3=c["lung_volume_mL"] * u.mL,
                lobe_volume_m3=np.stack(lobes, axis=1), peak_inspiration_airway_flow_m3_per_s=cells.get("flow_m3_per_s"),
                peak_inspiration_step=int(np.argmax(c["trachea_flow_mL_per_s"])), summary=fs, source=src)

    if os.path.isfile(path("deposits.vtp")):
        dv = _read_vtk(path("deposits.vtp"))
        p = dv["PointData"]
        particles = _lungdose.Particles.from_arrays(
            p["fate"], p["diameter_m"], p["mass_kg"], airway=p["airway"], cluster=p["cluster"],
            position_m=dv["Points"]["Points"], source=src)

    return Run(_case_of(summary), subject, tree, flow, particles, deposition, summary, d)
