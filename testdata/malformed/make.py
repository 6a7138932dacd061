#!/usr/bin/env python3
"""Writes the malformed-input corpus beside this script: small files, one per case, and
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

# Mesh formats that are not read (refused by their signature before assimp), nesting past the
# limit (128), counts and lengths that lie, indices out of range, OBJ statements not read.
def ref_glb(total_extra=0, json_len=None):
    import json as _json
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    idx = struct.pack("<3I", 0, 1, 2)
    j = _json.dumps({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
                     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                                   {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}],
                     "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
                     "buffers": [{"byteLength": 48}]}).encode()
    j += b" " * (-len(j) % 4)
    total = 12 + 8 + len(j) + 8 + 48
    return (b"glTF" + struct.pack("<II", 2, total + total_extra) + struct.pack("<I", json_len or len(j)) + b"JSON" + j +
            struct.pack("<I", 48) + b"BIN\0" + pos + idx)
NOT_READ = "not a mesh format this tool reads"
case("mesh", "motion.bvh", "HIERARCHY\nROOT hip\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n End Site\n {\n"
     "  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n", NOT_READ + " (BVH)")
case("mesh", "scene.ogex", 'Metric {key {"distance"} {float {1}}}\n', NOT_READ + " (OpenGEX)")
case("mesh", "scene.fbx", "; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n}\n", NOT_READ + " (FBX)")
case("mesh", "binary.fbx", b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400) + b"\0" * 32, NOT_READ + " (FBX)")
case("mesh", "model.ac", "AC3Db\nOBJECT world\nkids 0\n", NOT_READ + " (AC3D)")
case("mesh", "frames.x", "xof 0303txt 0032\n" + "Frame f {\n" * 20 + "}\n" * 20, NOT_READ + " (DirectX .x)")
case("mesh", "model.3ds", b"MM" + struct.pack("<I", 16) + b"\0" * 10, NOT_READ + " (3DS)")
case("mesh", "deep.dae", '<?xml version="1.0"?>\n<COLLADA version="1.4.1">' + "<node>" * 1000 + "</node>" * 1000 + "</COLLADA>\n",
     "XML nested deeper than 128 levels")
case("mesh", "count.dae", '<?xml version="1.0"?>\n<COLLADA><float_array count="99999999999">0</float_array></COLLADA>\n',
     'COLLADA count="99999999999" is more than the file')
case("mesh", "deep.gltf", '{"asset":{"version":"2.0"},"extras":' + "[" * 1000 + "]" * 1000 + "}", "JSON nested deeper than 128 levels")
case("mesh", "gltf1.gltf", '{"asset":{"version":"1.0"}}', "glTF version '1.0' is not read")
case("mesh", "lying.glb", ref_glb(total_extra=400), "GLB header says")
case("mesh", "json_len.glb", ref_glb(json_len=0xF0000000), "GLB chunk 0: length 4026531840 runs past the end of the file")
case("mesh", "accessor.glb", ref_glb().replace(b'"count": 3, "type": "VEC3"', b'"count": 9, "type": "VEC3"'),
     "accessors[0]: 9 elements of 12 bytes run past bufferView 0 (36 bytes)")
case("mesh", "huge.off", "OFF\n4000000000 4000000000 0\n0 0 0\n", "4000000000 vertices and 4000000000 faces need at least")
case("mesh", "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "face 0: vertex index 3 out of range (3 vertices)")
case("mesh", "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: vertex index 4 out of range (3 vertices so far)")
case("mesh", "negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "vertex index -4 out of range")
case("mesh", "surface.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ncstype bspline\n", "free-form geometry ('cstype')")
case("mesh", "far.obj", "v 0 0 0\nv 1 0 0\nv 0 1e155 0\nf 1 2 3\n", "vertex 2: coordinate 1e+155 m is outside the range")
case("mesh", "off_named.obj", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "named .obj but its content is OFF")
# Deep or cyclic node graphs in shallow files (assimp expanded them recursively: SIGSEGV), index
# values beyond the vertices in the binary buffer and float index accessors (read as another mesh).
def gltf_doc(nodes=None, idx=(0, 1, 2), comp=5125):
    import base64, json as _json
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    ib = struct.pack("<3I", *idx) if comp == 5125 else struct.pack("<3f", *idx)
    return _json.dumps({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                        "nodes": nodes or [{"mesh": 0}],
                        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
                        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                                      {"bufferView": 1, "componentType": comp, "count": 3, "type": "SCALAR"}],
                        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
                        "buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64," +
                                     base64.b64encode(pos + ib).decode()}]})
case("mesh", "node_cycle.gltf", gltf_doc([{"mesh": 0, "children": [1]}, {"children": [0]}]), "more than 128 levels of parents")
case("mesh", "node_chain.gltf", gltf_doc([{"children": [i + 1]} for i in range(3000)] + [{"mesh": 0}]),
     "more than 128 levels of parents")
case("mesh", "index_value.gltf", gltf_doc(idx=(0, 1, 3)), "index 3 (element 2) out of range (3 vertices)")
case("mesh", "float_index.gltf", gltf_doc(comp=5126), "indices are not an unsigned byte, short or int SCALAR accessor")
DAE_GEOMETRY = ('<library_geometries><geometry id="g"><mesh><source id="p"><float_array id="a" count="9">0 0 0 1 0 0 0 1 0'
                '</float_array><technique_common><accessor source="#a" count="3" stride="3"><param name="X" type="float"/>'
                '<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>'
                '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices><triangles count="1">'
                '<input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles></mesh></geometry>'
                '</library_geometries>')
case("mesh", "instance_cycle.dae", '<?xml version="1.0"?>\n<COLLADA version="1.4.1">' + DAE_GEOMETRY +
     '<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/><instance_node url="#n"/></node></visual_scene>'
     '</library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>\n', "COLLADA node instances itself")
case("mesh", "instance_chain.dae", '<?xml version="1.0"?>\n<COLLADA version="1.4.1">' + DAE_GEOMETRY + "<library_nodes>" +
     "".join(f'<node id="c{i}"><instance_node url="#c{i + 1}"/></node>' for i in range(3000)) + '<node id="c3000"><instance_geometry url="#g"/></node>' +
     '</library_nodes><library_visual_scenes><visual_scene id="s"><node id="r"><instance_node url="#c0"/></node>'
     '</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>\n',
     "deeper than 128 levels")
case("ply", "far.ply", cloud(body="0 0 0 0 0 1 0\n1e155 0 0 0 0 1 0\n1 1 1 0 0 1 0\n").replace(b"float", b"double"),
     "vertex 1: x = 1e+155 m is outside the range |c| <= 1e+06 m")
# Clouds whose comments the fitting tools read (fg-cluster, fg-fit: "meta").
case("meta", "cover_radius.ply", cloud(extra="").replace(b"element vertex", b"comment fghocbf cover_radius 1e308\nelement vertex"),
     "cover_radius must be a number in [0, 1000] m")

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
case("csv", "negative_overflow.csv", "t,x,y,z\n0,0.5,0,0.5\n1,-1e400,0,0.5\n", "not finite '-1e400' (outside the range of a double)")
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
