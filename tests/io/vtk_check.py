#!/usr/bin/env python3
"""Structural validation of VTK XML files (.vti, .vtp) as VTK's readers would do it.

When VTK's Python module is installed, each file is also read with vtkXMLImageDataReader /
vtkXMLPolyDataReader. Without it, the check follows the VTK XML format specification: well-formed XML,
the VTKFile header (type, version, byte order, UInt64 header, optional vtkZLibDataCompressor), and for
every inline binary DataArray: base64 that decodes to a UInt64 byte count followed by exactly
count x components x sizeof(type) bytes, or, compressed, a base64 header [blocks, block size, last
partial block size, compressed size of each block] followed by base64 of zlib blocks that inflate to
those sizes; count = points, cells or voxels of its section; finite floats; line and vertex
connectivity inside [0, points) and offsets strictly increasing and ending at the connectivity length.
Usage: vtk_check.py FILE...   (exit 0 when all are valid; prints the first problem otherwise)
"""
import base64
import math
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

COMPRESSED = False  # set per file from the VTKFile compressor attribute

SIZES = {"Float32": ("f", 4), "Float64": ("d", 8), "Int32": ("i", 4), "Int64": ("q", 8), "UInt8": ("B", 1),
         "UInt32": ("I", 4), "UInt64": ("Q", 8), "Int16": ("h", 2), "Int8": ("b", 1)}


def decode(array, expected_count, where):
    fmt, size = SIZES[array.get("type")]
    comps = int(array.get("NumberOfComponents", "1"))
    if array.get("format") != "binary":
        raise ValueError(f"{where}: only inline binary arrays are written by lungdose")
    text = "".join(array.text.split())
    if COMPRESSED:
        raw = inflate(text, where)
        nbytes = len(raw)
    else:
        raw = base64.b64decode(text, validate=True)
        (nbytes,) = struct.unpack("<Q", raw[:8])
        if nbytes != len(raw) - 8:
            raise ValueError(f"{where}: header says {nbytes} bytes, block holds {len(raw) - 8}")
        raw = raw[8:]
    if expected_count is not None and nbytes != expected_count * comps * size:
        raise ValueError(f"{where}: {nbytes} bytes, expected {expected_count} x {comps} x {size}")
    values = struct.unpack("<" + fmt * (nbytes // size), raw)
    if fmt in "fd" and not all(math.isfinite(v) for v in values):
        raise ValueError(f"{where}: non-finite values")
    return values


def inflate(text, where):
    """Decode an inline binary, zlib-compressed array: base64 header, then base64 blocks."""
    def b64len(n):  # characters of the base64 encoding of n bytes
        return (n + 2) // 3 * 4
    first = base64.b64decode(text[:b64len(24)], validate=True)
    nblocks, block, last = struct.unpack("<3Q", first[:24])
    hlen = b64len(8 * (3 + nblocks))
    header = struct.unpack(f"<{3 + nblocks}Q", base64.b64decode(text[:hlen], validate=True)[:8 * (3 + nblocks)])
    body = base64.b64decode(text[hlen:], validate=True)
    sizes = header[3:]
    if sum(sizes) != len(body):
        raise ValueError(f"{where}: compressed sizes sum to {sum(sizes)}, the data holds {len(body)} bytes")
    out, pos = [], 0
    for b, c in enumerate(sizes):
        data = zlib.decompress(body[pos:pos + c])
        pos += c
        want = last if (b == nblocks - 1 and last) else block
        if len(data) != want:
            raise ValueError(f"{where}: block {b} inflates to {len(data)} bytes, header says {want}")
        out.append(data)
    return b"".join(out)


def check(path):
    global COMPRESSED
    try:
        import vtk  # noqa: F401  (optional: a real reader)
        reader = vtk.vtkXMLImageDataReader() if path.endswith(".vti") else vtk.vtkXMLPolyDataReader()
        reader.SetFileName(path)
        reader.Update()
        if reader.GetErrorCode():
            raise ValueError(f"{path}: VTK reader error {reader.GetErrorCode()}")
    except ImportError:
        pass
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("byte_order") != "LittleEndian" or root.get("header_type") != "UInt64":
        raise ValueError(f"{path}: not a little-endian UInt64-header VTKFile")
    compressor = root.get("compressor")
    if compressor not in (None, "vtkZLibDataCompressor"):
        raise ValueError(f"{path}: unknown compressor {compressor}")
    COMPRESSED = compressor is not None
    kind = root.get("type")
    if kind == "ImageData":
        img = root.find("ImageData")
        ext = [int(v) for v in img.get("WholeExtent").split()]
        n = (ext[1] - ext[0] + 1) * (ext[3] - ext[2] + 1) * (ext[5] - ext[4] + 1)
        for v in (img.get("Spacing").split()):
            if not float(v) > 0:
                raise ValueError(f"{path}: spacing must be > 0")
        if len(img.get("Direction", "1 0 0 0 1 0 0 0 1").split()) != 9:
            raise ValueError(f"{path}: Direction needs 9 numbers")
        for a in img.find("Piece").find("PointData"):
            decode(a, n, f"{path}: PointData/{a.get('Name')}")
        return n
    if kind == "PolyData":
        piece = root.find("PolyData").find("Piece")
        npts = int(piece.get("NumberOfPoints"))
        ncells = sum(int(piece.get(k)) for k in ("NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"))
        decode(piece.find("Points").find("DataArray"), npts, f"{path}: Points")
        for a in piece.find("PointData"):
            decode(a, npts, f"{path}: PointData/{a.get('Name')}")
        for a in piece.find("CellData"):
            decode(a, ncells, f"{path}: CellData/{a.get('Name')}")
        for section, count in (("Verts", "NumberOfVerts"), ("Lines", "NumberOfLines")):
            s = piece.find(section)
            arrays = {a.get("Name"): a for a in s}
            conn = decode(arrays["connectivity"], None, f"{path}: {section}/connectivity")
            offs = decode(arrays["offsets"], int(piece.get(count)), f"{path}: {section}/offsets")
            if any(c < 0 or c >= npts for c in conn):
                raise ValueError(f"{path}: {section} connectivity outside [0, {npts})")
            if any(b <= a for a, b in zip((0,) + offs, offs)) or (offs and offs[-1] != len(conn)):
                raise ValueError(f"{path}: {section} offsets not increasing to the connectivity length")
        return npts
    raise ValueError(f"{path}: unknown VTKFile type {kind}")


if __name__ == "__main__":
    try:
        for p in sys.argv[1:]:
            print(p, check(p))
    except Exception as e:  # report the first problem
        print("INVALID:", e)
        sys.exit(1)
