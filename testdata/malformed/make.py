#!/usr/bin/env python3
"""Writes the malformed-input corpus (issue 15) beside this script: small files, one per case, and
MANIFEST (format, file, expected exit code, expected error substring), read by
tools/tests/malformed.sh, which runs every case against every tool that reads its format.
Run it again after editing a case: python3 testdata/malformed/make.py"""
import os, struct
HERE = os.path.dirname(os.path.abspath(__file__))
rows = []

def case(fmt, name, data, want, code=2):
    os.makedirs(os.path.join(HERE, fmt), exist_ok=True)
    with open(os.path.join(HERE, fmt, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    rows.append(f"{fmt}\t{fmt}/{name}\t{code}\t{want}")

# PLY clouds (fg-cluster, fg-fit, fg-plot envelope --cloud): x y z nx ny nz label.
def cloud(fmt="ascii", n=3, body=None, extra=""):
    h = (f"ply\nformat {fmt} 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\nproperty int label\n" + extra + "end_header\n")
    if body is None:
        body = "".join(f"{i} 0 0 0 0 1 0\n" for i in range(n))
    return h.encode() + (body if isinstance(body, bytes) else body.encode())
case("ply", "empty.ply", b"", "empty file")
case("ply", "no_magic.ply", b"plx\nformat ascii 1.0\n", "not a PLY file")
case("ply", "header_cut.ply", cloud()[:60], "missing end_header")
case("ply", "bad_encoding.ply", cloud().replace(b"format ascii", b"format binary_middle_endian"), "unsupported format")
case("ply", "huge_count.ply", cloud(n=99999999999, body="0 0 0 0 0 1 0\n"), "more than the limit of 5000000")
rec = struct.pack("<6fi", 0, 0, 0, 0, 0, 1, 0)
case("ply", "count_past_body.ply", cloud("binary_little_endian", 5000000, rec * 3), "truncated body")
case("ply", "trailing_bytes.ply", cloud("binary_little_endian", 2, rec * 2 + b"xyz"), "trailing bytes")
case("ply", "nan.ply", cloud(body="0 0 0 0 0 1 0\nnan 0 0 0 0 1 0\n1 1 1 0 0 1 0\n"), "x is not finite")
case("ply", "float_overflow.ply", cloud(body="0 0 0 0 0 1 0\n1e39 0 0 0 0 1 0\n1 1 1 0 0 1 0\n"), "x is not finite")
case("ply", "zero_normal.ply", cloud(body="0 0 0 0 0 1 0\n1 0 0 0 0 0 0\n1 1 1 0 0 1 0\n"), "normal has length 0")
case("ply", "not_a_number.ply", cloud(body="0 0 0 0 0 1 0\n1 zz 0 0 0 1 0\n1 1 1 0 0 1 0\n"), "not a valid float 'zz'")
face_ascii = "element face 1\nproperty list uchar int vertex_indices\n"
case("ply", "quad_face.ply", cloud(extra=face_ascii, body="0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n1 1 0 0 0 1 0\n4 0 1 2 0\n"),
     "has 4 vertices, expected 3")
case("ply", "float_indices.ply", cloud(extra="element face 1\nproperty list uchar float vertex_indices\n",
     body="0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n1 1 0 0 0 1 0\n3 0 1 2\n"), "expected an integer type")
case("ply", "index_range.ply", cloud(extra=face_ascii, body="0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n1 1 0 0 0 1 0\n3 0 1 7\n"),
     "vertex index 7 out of range")
case("ply", "too_many_faces.ply", cloud(extra="element face 3\nproperty list uchar int vertex_indices\n",
     body="0 0 0 0 0 1 0\n1 0 0 0 0 1 0\n1 1 0 0 0 1 0\n3 0 1 2\n"), "truncated body")
case("ply", "stl_bytes.ply", b"\0" * 80 + struct.pack("<I", 1) + b"\0" * 50, "not a PLY file")
case("ply", "label_float.ply", cloud().replace(b"property int label", b"property float label"),
     "property label has type float, expected an integer type")

# Meshes (fg-sample, fg-verify --mesh, fg-plot envelope --mesh): STL, PLY, OBJ.
def pmesh(fmt, body, nv=4, nf=1):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {nf}\nproperty list uchar int vertex_indices\nend_header\n").encode() + body
verts = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
face = struct.pack("<B3i", 3, 0, 1, 2)
case("mesh", "trunc_bin.ply", pmesh("binary_little_endian", verts + face)[:-20], "truncated body")
case("mesh", "count255.ply", pmesh("binary_little_endian", verts + b"\xff" + b"\0" * 12), "truncated body")
case("mesh", "trunc_ascii.ply", pmesh("ascii", b"0 0 0\n1 0 0\n"), "truncated body")
case("mesh", "more_vertices.ply", pmesh("ascii", b"0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n"), "too many values")
case("mesh", "header_cut.ply", b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n", "header")
case("mesh", "trunc.stl", b"\0" * 80 + struct.pack("<I", 1000) + b"\0" * 100, "not a valid STL file")
case("mesh", "short.stl", b"\0" * 40, "not a valid STL file")
tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 2, 0, 0, 0)  # collinear corners
case("mesh", "degenerate.stl", b"\0" * 80 + struct.pack("<I", 2) + tri * 2, "no triangles (all degenerate)")
case("mesh", "long_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf" + " 1 2 3" * 700 + "\n", "face with 2100 corners")
case("mesh", "empty.obj", b"", "empty file")

# Envelope JSON (fg-verify --envelope, fg-filter --envelope, fg-plot trajectories --envelope).
SE = '{"center": [0.5, 0, 0.3], "rotation": [[1,0,0],[0,1,0],[0,0,1]], "semi_axes": [0.04, 0.02, 0.004], "exponent": 2}'
def env(ses=SE, head='"format": "fghocbf.envelope", "version": 1'):
    return "{" + head + ', "superellipsoids": [' + ses + "]}\n"
case("envelope", "empty.json", b"", "empty")
case("envelope", "not_json.json", "format: fghocbf\n", "JSON")
case("envelope", "truncated.json", env()[:70], "JSON")
case("envelope", "wrong_format.json", env(head='"format": "other", "version": 1'), "not an fghocbf envelope")
case("envelope", "version2.json", env(head='"format": "fghocbf.envelope", "version": 2'), "version: 2 is newer than this reader")
case("envelope", "no_superellipsoids.json", env(ses=""), "must not be empty")
case("envelope", "negative_axis.json", env(SE.replace("0.02", "-0.02")), "semi_axes[1]: must be > 0")
case("envelope", "stretched_rotation.json", env(SE.replace("[[1,0,0]", "[[1.2,0,0]")), "not orthonormal")
case("envelope", "exponent_half.json", env(SE.replace('"exponent": 2', '"exponent": 0.5')), "exponent")
case("envelope", "overflow.json", env(SE.replace("0.04", "1e400")), "number overflow parsing '1e400'")
case("envelope", "too_many.json", env(",".join([SE] * 1001)), "1001 entries, more than the limit of 1000")

# Reference trajectory CSV (fg-filter, fg-plot trajectories --ref).
case("csv", "empty.csv", b"", "empty file")
case("csv", "comments_only.csv", "# nothing\n", "no header row")
case("csv", "missing_z.csv", "t,x,y\n0,0.5,0\n1,0.5,0\n", "missing column 'z'")
case("csv", "not_a_number.csv", "t,x,y,z\n0,0.5,0,0.5\n1,abc,0,0.5\n", "not a number 'abc'")
case("csv", "field_count.csv", "t,x,y,z\n0,0.5,0,0.5\n1,0.5,0\n", "expected 4 fields, got 3")
case("csv", "t_not_increasing.csv", "t,x,y,z\n0,0.5,0,0.5\n0,0.5,0,0.5\n", "t not strictly increasing")
case("csv", "one_row.csv", "t,x,y,z\n0,0.5,0,0.5\n", "need at least 2 rows")
case("csv", "vx_only.csv", "t,x,y,z,vx\n0,0.5,0,0.5,0\n1,0.5,0,0.5,0\n", "vx, vy, vz come together")
case("csv", "overflow.csv", "t,x,y,z\n0,0.5,0,0.5\n1,1e400,0,0.5\n", "not finite")
case("csv", "duplicate_column.csv", "t,x,y,z,x\n0,0.5,0,0.5,1\n1,0.5,0,0.5,1\n", "duplicate column 'x'")

# Sweep table CSV (fg-plot sweep --table).
H = "mesh,method,k,total_volume\n"
case("sweep", "empty.csv", b"", "no header row")
case("sweep", "missing_k.csv", "mesh,method,total_volume\nb,fg,1e-5\n", "missing column 'k'")
case("sweep", "no_rows.csv", H, "no rows")
case("sweep", "k_zero.csv", H + "b,fg,0,1e-5\n", "k must be an integer >= 1")
case("sweep", "k_fraction.csv", H + "b,fg,1.5,1e-5\n", "k must be an integer >= 1")
case("sweep", "volume_zero.csv", H + "b,fg,1,0\n", "total_volume must be > 0")
case("sweep", "volume_nan.csv", H + "b,fg,1,nan\n", "total_volume")
case("sweep", "field_count.csv", H + "b,fg,1\n", "expected 4 fields, got 3")
case("sweep", "many_meshes.csv", H + "".join(f"m{i},fg,1,1e-5\n" for i in range(17)), "17 meshes, more than the limit of 16")

with open(os.path.join(HERE, "MANIFEST"), "w") as f:
    f.write("# format\tfile\texpected exit\texpected stderr substring (after 'error: ')\n")
    f.write("# Written by make.py; run by tools/tests/malformed.sh against every tool reading the format.\n")
    f.write("\n".join(rows) + "\n")
