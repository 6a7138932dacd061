#!/usr/bin/env python3
"""The audit's second set of cases (scripts/audit.py --set new; docs/robustness.md "Audit, second
set"): the same classes and verdicts as audit.py's own cases, none of them in audit.py, in
testdata/malformed or in a fuzz corpus, generated from --seed:

- bad input: every mesh format's odd corners (OFF, OBJ, PLY, STL; glTF/GLB and COLLADA with deep
  JSON/XML and deep or cyclic node graphs, lying lengths, counts and offsets, indices out of range
  in the binary buffer; assimp's other formats by signature, also under another format's
  extension), valid variants that must read as the same mesh as their plain form (tabs, form
  feeds, CRLF, comments, colours, quads, big-endian PLY, a binary STL whose header says "solid"),
  non-UTF-8 comments and strings in PLY, OBJ, envelope JSON and CSV headers;
- bad usage: every numeric option of every tool (their --help-all) with nan, inf, -inf, 1e400,
  -1e400, 2^64 (exit 2 and one line that names the option) and 1e-400, -1 (any exit, never
  "inf" in the message for an underflow);
- resource bounds: every numeric option at 1e9 and the integer ones at 2^63-1 (within the time
  limit and 1 GiB, whatever the exit);
- environment: signals during writes of fg-scene, fg-verify, fg-sample, fg-cluster; ulimit -f for
  every tool that writes; a read-only output folder (the tool run as nobody); missing folders,
  output names of NAME_MAX and NAME_MAX + 1 characters, names and comments that are not UTF-8,
  /dev/full on stdout, a folder as input;
- reproducibility: fg-scene, fg-filter, fg-verify, fg-plot, fg-cluster, fg-fit, fg-sample twice
  (and fg-fit with 1 and 2 threads), byte for byte.
"""
import json, os, re, resource, shutil, signal, struct, subprocess, time

from audit import box, case, cloud, envelope, glb, gltf_doc, grid_box, obj, reference, stl, write

NOBODY = 65534


def off(v, t, sep=" ", nl="\n", head="OFF", quads=False, colours=False, comments=False):
    faces = []
    if quads:
        faces = [(t[i][0], t[i][1], t[i][2], t[i + 1][2]) for i in range(0, len(t), 2)]
    else:
        faces = list(t)
    lines = [head, sep.join(str(x) for x in (len(v), len(faces), 0))]
    if comments:
        lines.insert(1, "# a comment \xff" if False else "# a comment")
    for p in v:
        lines.append(sep.join(repr(c) for c in p) + (sep + sep.join(["0.5", "0.5", "0.5", "1"]) if colours else ""))
        if comments:
            lines.append("   # between vertices")
    for f in faces:
        lines.append(sep.join(str(x) for x in (len(f),) + tuple(f)) + (sep + "1 0 0" if colours else ""))
    return nl.join(lines) + nl


def ply_mesh(v, t, fmt="ascii", comment=b"", count_type="uchar", index_type="int"):
    head = (b"ply\nformat " + fmt.encode() + b" 1.0\n" + comment + b"element vertex %d\nproperty float x\n"
            b"property float y\nproperty float z\nelement face %d\nproperty list " % (len(v), len(t)) +
            count_type.encode() + b" " + index_type.encode() + b" vertex_indices\nend_header\n")
    if fmt == "ascii":
        body = "".join("%r %r %r\n" % tuple(struct.unpack("<3f", struct.pack("<3f", *p))) for p in v) + \
            "".join("3 %d %d %d\n" % f for f in t)
        return head + body.encode()
    e = "<" if fmt == "binary_little_endian" else ">"
    ct = {"uchar": "B", "uint8": "B", "int": "i", "ushort": "H"}[count_type]
    it = {"int": "i", "uint": "I", "int32": "i", "uint32": "I", "ushort": "H"}[index_type]
    body = b"".join(struct.pack(e + "3f", *p) for p in v) + b"".join(struct.pack(e + ct + "3" + it, 3, *f) for f in t)
    return head + body


def gltf_json(v, t, mutate=None, uri=None):
    """A glTF with the binary as a data URI (or `uri`); `mutate(j)` edits the JSON first."""
    import base64
    j, binc = gltf_doc(v, t)
    j["buffers"][0]["uri"] = uri or "data:application/octet-stream;base64," + base64.b64encode(binc).decode()
    if mutate:
        mutate(j)
    return json.dumps(j)


def glb_raw(json_bytes, binc, version=2, total_delta=0, json_type=b"JSON", bin_len_delta=0):
    js = json_bytes + b" " * (-len(json_bytes) % 4)
    total = 12 + 8 + len(js) + 8 + len(binc)
    return (b"glTF" + struct.pack("<II", version, total + total_delta) + struct.pack("<I", len(js)) + json_type + js +
            struct.pack("<I", len(binc) + bin_len_delta) + b"BIN\0" + binc)


def glb_json(v, t, mutate=None, binc=None, **kw):
    pos = b"".join(struct.pack("<3f", *p) for p in v)
    idx = b"".join(struct.pack("<3I", *tri) for tri in t)
    b = binc if binc is not None else pos + idx
    j = json.loads(gltf_json(v, t))
    del j["buffers"][0]["uri"]
    j["buffers"][0]["byteLength"] = len(b)
    if mutate:
        mutate(j)
    return glb_raw(json.dumps(j).encode(), b, **kw)


def dae(v, t, count=None, p_extra="", nodes='<node id="n0"><instance_geometry url="#g"/></node>', library_nodes=""):
    fa = " ".join(repr(c) for p in v for c in p)
    pp = " ".join(str(i) for tri in t for i in tri) + p_extra
    return ('<?xml version="1.0"?>\n<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">'
            '<asset><unit meter="1"/></asset>'
            '<library_geometries><geometry id="g"><mesh><source id="p">'
            f'<float_array id="pa" count="{count if count is not None else 3 * len(v)}">{fa}</float_array>'
            f'<technique_common><accessor source="#pa" count="{len(v)}" stride="3"><param name="X" type="float"/>'
            '<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>'
            '<vertices id="vv"><input semantic="POSITION" source="#p"/></vertices>'
            f'<triangles count="{len(t)}"><input semantic="VERTEX" source="#vv" offset="0"/><p>{pp}</p></triangles>'
            f'</mesh></geometry></library_geometries>{library_nodes}'
            f'<library_visual_scenes><visual_scene id="s">{nodes}</visual_scene></library_visual_scenes>'
            '<scene><instance_visual_scene url="#s"/></scene></COLLADA>\n')


def geometry(data):
    """A PLY's bytes without its source comment (the input's name and hash)."""
    return re.sub(rb"comment fghocbf source [^\n]*\n", b"", data)


def numeric_options(tool, sub=None):
    """(option, kind) of every numeric option in `tool [sub] --help-all` (CLI11's FLOAT / INT / UINT)."""
    argv = [tool] + ([sub] if sub else []) + ["--help-all"]
    text = subprocess.run(argv, capture_output=True, text=True, errors="replace").stdout
    found = []
    for m in re.finditer(r"^\s+((?:-\w,)?--[\w-]+(?:,--[\w-]+)*|-\w)\s+(FLOAT|INT|UINT)\b(?: x (\d+))?", text, re.M):
        names = [x for x in m.group(1).split(",") if x.startswith("--")] or [m.group(1)]
        count = int(m.group(3) or (12 if names[0] == "--transform" else 1))
        found.append((names[0], "float" if m.group(2) == "FLOAT" else "int", count))
    return found


def cases_more(B, W, rng):
    os.chmod(W, 0o755)  # the read-only folder cases run the tools as nobody
    v, t, lo, hi = box(rng)
    mesh = write(f"{W}/box.stl", stl(v, t))
    env = write(f"{W}/env.json", envelope(lo, hi))
    lab = write(f"{W}/lab.ply", cloud(rng, lo, hi, n=rng.randrange(200, 400)))
    ref = write(f"{W}/ref.csv", reference(n=rng.randrange(200, 400)))
    O = f"{W}/out"
    S, V, F, C, T, P, N = (f"{B}/fg-{x}" for x in ("sample", "verify", "fit", "cluster", "filter", "plot", "scene"))
    safe = f"{W}/safe.csv"
    subprocess.run([T, "--robot", "point", "--envelope", env, ref, "-o", safe], stderr=subprocess.DEVNULL)
    L = []
    refs = {}

    def vertices_of(path):
        """fg-sample --mesh-vertices bytes of a reference file (cached)."""
        if path not in refs:
            out = f"{W}/ref-{len(refs)}.ply"
            subprocess.run([S, path, "--mesh-vertices", "-o", out], stderr=subprocess.DEVNULL)
            refs[path] = open(out, "rb").read() if os.path.exists(out) else b"(reference failed)"
        return refs[path]

    def same_as(path):
        def check(code, text):
            if code != 0:
                return None
            got = open(f"{O}/s.ply", "rb").read() if os.path.exists(f"{O}/s.ply") else b""
            return None if geometry(got) == geometry(vertices_of(path)) else f"read as a different mesh than {os.path.basename(path)}"
        return check

    def mesh_case(name, data, want=(2,), like=None, stdin_want=None):
        """fg-sample by path (--mesh-vertices: compared with `like` on exit 0), fg-verify, fg-sample on stdin."""
        path = write(f"{W}/{name}", data)
        check = same_as(like) if like else None
        L.append(case("bad input", f"fg-sample {name}", [S, path, "--mesh-vertices", "-o", f"{O}/s.ply"], want, outdir=O,
                      check=check))
        L.append(case("bad input", f"fg-verify --mesh {name}", [V, "--mesh", path, "--envelope", env, "--volume-resolution",
                                                               16, "-r", f"{O}/r.json"],
                      tuple(set(want) | {1}) if 0 in want else want, outdir=O))
        sw = stdin_want or (tuple(set(want) | {2}) if 0 in want else want)  # no name: formats told by content only
        L.append(case("bad input", f"fg-sample - < {name}", [S, "-", "--mesh-vertices", "-o", f"{O}/s.ply"], sw, stdin=path,
                      outdir=O, check=check))

    n = len(v)
    # ---- OFF ----
    plain_off = write(f"{W}/plain.off", off(v, t))
    for name, text in (("tabs.off", off(v, t, sep="\t")), ("crlf.off", off(v, t, nl="\r\n")),
                       ("comments.off", off(v, t, comments=True)), ("quads.off", off(v, t, quads=True)),
                       ("coff.off", off(v, t, head="COFF", colours=True)), ("spaces.off", off(v, t, sep="  \t ")),
                       ("formfeed.off", off(v, t, sep=" \f\v "))):
        mesh_case(name, text, (0,), like=plain_off)
    body = off(v, t).split("\n")
    for name, text in (("header_counts.off", "OFF %d %d 0\n" % (n, len(t)) + "\n".join(body[2:])),):
        mesh_case(name, text, (0, 2), like=plain_off)

    def off_face(face):
        return "OFF\n%d 1 0\n" % n + "".join("%r %r %r\n" % tuple(p) for p in v) + face + "\n"
    for name, face in (("index_eq_v.off", "3 0 1 %d" % n), ("index_neg.off", "3 0 1 -1"), ("index_2p32.off", "3 0 1 4294967296"),
                       ("index_2p64.off", "3 0 1 18446744073709551616"), ("index_float.off", "3 0 1 1.5"),
                       ("corners0.off", "0"), ("corners_neg.off", "-3 0 1 2"), ("corners2.off", "2 0 1"),
                       ("corners_huge.off", "1000000000000 0 1 2"), ("corners1025.off", "1025 " + " ".join(["0"] * 1025)),
                       ("short_face.off", "3 0 1"), ("index_hex.off", "3 0 1 0x2")):
        mesh_case(name, off_face(face))
    for name, text in (("counts_neg.off", "OFF\n-8 12 0\n"), ("counts_float.off", "OFF\n8.0 12.0 0\n" + "\n".join(body[2:])),
                       ("counts_2p64.off", "OFF\n18446744073709551616 1 0\n0 0 0\n"),
                       ("faces_missing.off", "OFF\n%d %d 0\n" % (n, len(t) + rng.randrange(1, 9)) + "\n".join(body[2:])),
                       ("faces_extra.off", off(v, t) + "3 0 1 2\n"), ("coord_nan.off", off([[float("nan")] * 3] + v[1:], t)),
                       ("coord_1e400.off", off(v, t).replace(repr(v[3][1]), "1e400", 1)),
                       ("coord_1e7.off", off([[1e7, 0, 0]] + v[1:], t)),
                       ("two_coords.off", "OFF\n3 1 0\n0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), ("nul.off", off(v, t)[:20] + "\0" + off(v, t)[20:]),
                       ("header_only.off", "OFF\n"), ("empty.off", ""), ("binary.off", "OFF BINARY\n" + "\0" * 40),
                       ("4off.off", "4OFF\n3 1 0\n0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
                       ("noff.off", "nOFF\n4\n3 1 0\n0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
                       ("bom.off", "\ufeff" + off(v, t))):
        mesh_case(name, text, (0, 2) if name in ("bom.off", "counts_float.off") else (2,),
                  like=plain_off if name in ("bom.off", "counts_float.off") else None)

    # ---- OBJ ----
    plain_obj = write(f"{W}/plain.obj", obj(v, t))
    o = obj(v, t)
    vt = "".join("vt 0.5 0.5\n" for _ in v)
    vn = "vn 0 0 1\n"
    faces_vt = "".join("f %d/%d/1 %d/%d/1 %d/%d/1\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1) for a, b, c in t)
    faces_neg = "".join("f %d %d %d\n" % (a - n, b - n, c - n) for a, b, c in t)
    verts = "".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in v)
    for name, text in (("tabs_all.obj", o.replace(" ", "\t")), ("crlf.obj", o.replace("\n", "\r\n")),
                       ("formfeed.obj", o.replace(" ", " \f\v")), ("comment8.obj", "# caf\xe9 \udcff\n" + o),
                       ("vt_vn.obj", verts + vt + vn + faces_vt), ("negative_rel.obj", verts + faces_neg),
                       ("groups.obj", "o part\ng side\ns off\n" + o), ("trailing_space.obj", o.replace("\n", "  \n"))):
        mesh_case(name, text.encode("utf-8", "surrogateescape"), (0,), like=plain_obj)
    for name, text in (("usemtl.obj", "mtllib missing.mtl\nusemtl steel\n" + o), ("vw.obj", o.replace("\nf", " 1.0\nf", 1)),
                       ("vcolour.obj", "".join(f"v {a!r} {b!r} {c!r} 0.5 0.5 0.5\n" for a, b, c in v) +
                        "".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in t)),
                       ("continuation.obj", o.replace("f 1 ", "f 1 \\\n", 1))):
        mesh_case(name, text, (0, 2), like=plain_obj)
    for name, extra in (("index0.obj", "f 0 1 2"), ("index_n1.obj", "f 1 2 %d" % (n + 1)), ("index_2p63.obj", "f 1 2 9223372036854775808"),
                        ("index_2p64.obj", "f 1 2 18446744073709551617"), ("index_negn1.obj", "f 1 2 -%d" % (n + 1)),
                        ("vt_range.obj", "f 1/99 2/99 3/99"), ("vn_range.obj", "f 1//99 2//99 3//99"),
                        ("two_corners.obj", "f 1 2"), ("corners1025.obj", "f " + " ".join(str(1 + i % n) for i in range(1025))),
                        ("index_float.obj", "f 1 2 3.5"), ("v_nan.obj", "v nan nan nan\nf 1 2 %d" % (n + 1)),
                        ("v_inf.obj", "v inf 0 0\nf 1 2 %d" % (n + 1)), ("v_1e7.obj", "v 1e7 0 0\nf 1 2 %d" % (n + 1)),
                        ("v_two.obj", "v 1 2\nf 1 2 %d" % (n + 1)), ("curv.obj", "curv 0 1 1 2"), ("nul.obj", "f 1 2\0 3"),
                        ("long_line.obj", "f 1 2 3" + " " * (1 << 20) + "4")):
        mesh_case(name, o + extra + "\n")
    mesh_case("face_first.obj", "f 1 2 3\n" + o)
    mesh_case("slash_empty.obj", o + "f 1/ 2/ 3/\n", (0, 2))  # "1/": vertex 1, no texture (lenient, same indices)
    mesh_case("long_comment.obj", "#" + "x" * ((1 << 20) + 10) + "\n" + o, (0, 2), like=plain_obj)

    # ---- PLY meshes ----
    plain_ply = write(f"{W}/plain_mesh.ply", ply_mesh(v, t))
    for name, data in (("big_endian.ply", ply_mesh(v, t, "binary_big_endian")), ("little.ply", ply_mesh(v, t, "binary_little_endian")),
                       ("comment8.ply", ply_mesh(v, t, comment=b"comment \xff\xfe not UTF-8\n")),
                       ("uint_index.ply", ply_mesh(v, t, "binary_little_endian", index_type="uint")),
                       ("obj_info.ply", ply_mesh(v, t, comment=b"obj_info made by the audit\n"))):
        mesh_case(name, data, (0,), like=plain_ply)
    pm = ply_mesh(v, t)
    head, body = pm.split(b"end_header\n")
    for name, data in (("face_range.ply", pm.replace(b"\n3 0 ", b"\n3 %d " % (n + 5), 1)),
                       ("face_neg.ply", pm.replace(b"\n3 0 ", b"\n3 -1 ", 1)),
                       ("count_2p63.ply", pm.replace(b"vertex %d" % n, b"vertex 9223372036854775807")),
                       ("count_2p64.ply", pm.replace(b"vertex %d" % n, b"vertex 18446744073709551616")),
                       ("count_neg.ply", pm.replace(b"face %d" % len(t), b"face -1")),
                       ("format2.ply", pm.replace(b"ascii 1.0", b"ascii 2.0")),
                       ("no_end.ply", head), ("list_float.ply", ply_mesh(v, t).replace(b"list uchar", b"list float")),
                       ("trunc1.ply", ply_mesh(v, t, "binary_little_endian")[:-1]),
                       ("nan_bin.ply", ply_mesh([[float("nan"), 0, 0]] + v[1:], t, "binary_little_endian")),
                       ("corners0.ply", pm.replace(b"\n3 0 ", b"\n0 0 ", 1)),
                       ("bin_range.ply", ply_mesh(v, t[:-1] + [(0, 1, 2 ** 31 - 1)], "binary_little_endian")),
                       ("extra_tokens.ply", pm.replace(b"\n3 0 ", b"\n3 0 0 ", 1))):
        mesh_case(name, data)
    mesh_case("crlf_header.ply", pm.replace(b"\n", b"\r\n"), (0, 2), like=plain_ply)
    # ---- STL ----
    plain_stl = mesh
    bs = stl(v, t)
    ascii_stl = "solid x\n" + "".join(
        "facet normal 0 0 0\nouter loop\n" + "".join("vertex %r %r %r\n" % tuple(struct.unpack("<3f", struct.pack("<3f", *v[k])))
                                                    for k in tri) + "endloop\nendfacet\n" for tri in t) + "endsolid x\n"
    for name, data, want in (("solid_header.stl", b"solid binary with a misleading header".ljust(80, b" ") + bs[80:], (0,)),
                             ("ascii_tabs.stl", ascii_stl.replace(" ", "\t"), (0,)),
                             ("count_more.stl", bs[:80] + struct.pack("<I", len(t) + 1) + bs[84:], (2,)),
                             ("count_less.stl", bs[:80] + struct.pack("<I", len(t) - 1) + bs[84:], (2,)),
                             ("count_2p32.stl", bs[:80] + b"\xff\xff\xff\xff" + bs[84:], (2,)),
                             ("ascii_nan.stl", ascii_stl.replace("vertex ", "vertex nan ", 1), (2,)),
                             ("ascii_noloop.stl", ascii_stl.replace("endloop\n", "", 1), (2,)),
                             ("ascii_empty.stl", "solid x\nendsolid x\n", (2,))):
        mesh_case(name, data, want, like=plain_stl if want == (0,) else None)

    # ---- glTF / GLB ----
    good_glb = write(f"{W}/good.glb", glb(v, t))
    pos = b"".join(struct.pack("<3f", *p) for p in v)
    mesh_case("datauri.gltf", gltf_json(v, t), (0,), like=good_glb)

    def set_(path, value):
        def m(j):
            d = j
            for k in path[:-1]:
                d = d[k]
            d[path[-1]] = value
        return m
    d = rng.randrange(200000, 320000)
    for name, text in (("deep_object.gltf", '{"asset":{"version":"2.0"},"extras":' + '{"a":' * d + "1" + "}" * d + "}"),
                       ("deep129.gltf", '{"asset":{"version":"2.0"},"extras":' + "[" * 129 + "]" * 129 + "}"),
                       ("unclosed.gltf", '{"asset":{"version":"2.0"},"extras":' + "[" * d),
                       ("version1.gltf", gltf_json(v, t, set_(["asset", "version"], "1.0"))),
                       ("no_asset.gltf", gltf_json(v, t, lambda j: j.pop("asset"))),
                       ("count_1e400.gltf", gltf_json(v, t).replace('"count": %d' % n, '"count": 1e400', 1)),
                       ("count_neg.gltf", gltf_json(v, t, set_(["accessors", 0, "count"], -1))),
                       ("count_frac.gltf", gltf_json(v, t, set_(["accessors", 0, "count"], 1.5))),
                       ("count_over.gltf", gltf_json(v, t, set_(["accessors", 0, "count"], n * 50))),
                       ("view_2p64.gltf", gltf_json(v, t, set_(["bufferViews", 1, "byteOffset"], 2 ** 64))),
                       ("view_neg.gltf", gltf_json(v, t, set_(["bufferViews", 1, "byteLength"], -12))),
                       ("view_over.gltf", gltf_json(v, t, set_(["bufferViews", 1, "byteLength"], 10 ** 6))),
                       ("acc_offset.gltf", gltf_json(v, t, set_(["accessors", 1, "byteOffset"], 2 ** 40))),
                       ("stride_small.gltf", gltf_json(v, t, set_(["bufferViews", 0, "byteStride"], 4))),
                       ("float_indices.gltf", gltf_json(v, t, set_(["accessors", 1, "componentType"], 5126))),
                       ("external.gltf", gltf_json(v, t, uri="missing-%d.bin" % rng.randrange(99))),
                       ("passwd.gltf", gltf_json(v, t, uri="../../../../../../etc/passwd")),
                       ("bad_base64.gltf", gltf_json(v, t, uri="data:application/octet-stream;base64,@@@@####")),
                       ("short_base64.gltf", gltf_json(v, t, uri="data:application/octet-stream;base64,AAAA")),
                       ("no_primitives.gltf", gltf_json(v, t, set_(["meshes", 0, "primitives"], []))),
                       ("mesh_range.gltf", gltf_json(v, t, set_(["nodes", 0, "mesh"], 7))),
                       ("node_cycle.gltf", gltf_json(v, t, set_(["nodes", 0, "children"], [0]))),
                       ("node_chain.gltf", gltf_json(v, t, lambda j: j.update(
                           nodes=[{"children": [i + 1]} for i in range(d // 4)] + [{"mesh": 0}]))),
                       ("scene_range.gltf", gltf_json(v, t, set_(["scenes", 0, "nodes"], [99]))),
                       ("bad_utf8.gltf", gltf_json(v, t, set_(["asset", "generator"], "X")).encode().replace(b'"X"', b'"\xff\xfe"')),
                       ("trailing.gltf", gltf_json(v, t) + "}}]"),
                       ("brackets_in_string.gltf", gltf_json(v, t, set_(["asset", "extras"], "[" * d)))):
        want = (0,) if name == "brackets_in_string.gltf" else (0, 2) if name in ("trailing.gltf", "bad_utf8.gltf", "stride_small.gltf") else (2,)
        mesh_case(name, text, want, like=good_glb if want != (2,) else None)
    bad_idx = pos + b"".join(struct.pack("<3I", a, b, c if i else n + rng.randrange(1, 100)) for i, (a, b, c) in enumerate(t))
    for name, data in (("version1.glb", glb_json(v, t, version=1)), ("total_short.glb", glb_json(v, t, total_delta=-8)),
                       ("bin_over.glb", glb_json(v, t, bin_len_delta=64)), ("json_type.glb", glb_json(v, t, json_type=b"JSOX")),
                       ("header11.glb", glb(v, t)[:11]), ("magic_only.glb", b"glTF"), ("trunc.glb", glb(v, t)[:-5]),
                       ("index_out.glb", glb_json(v, t, binc=bad_idx)),
                       ("two_json.glb", glb(v, t) + struct.pack("<I", 4) + b"JSON" + b"{}  "),
                       ("node_cycle.glb", glb_json(v, t, set_(["nodes", 0, "children"], [0]))),
                       ("deep.glb", glb_raw(b'{"asset":{"version":"2.0"},"x":' + b"[" * d + b"]" * d + b"}", b""))):
        mesh_case(name, data, (0, 2) if name == "two_json.glb" else (2,), like=good_glb if name == "two_json.glb" else None)
    # ---- COLLADA ----
    plain_dae = write(f"{W}/plain.dae", dae(v, t))
    mesh_case("plain2.dae", dae(v, t), (0,), like=plain_dae)
    dn = rng.randrange(129, 400)
    deep_nodes = "<node>" * dn + '<instance_geometry url="#g"/>' + "</node>" * dn
    chain = "".join(f'<node id="c{i}"><instance_node url="#c{i + 1}"/></node>' for i in range(d // 10)) + \
        f'<node id="c{d // 10}"><instance_geometry url="#g"/></node>'
    for name, text in (("deep_nodes.dae", dae(v, t, nodes=deep_nodes)),
                       ("count_huge.dae", dae(v, t, count=10 ** 12)), ("count_neg.dae", dae(v, t, count=-1)),
                       ("count_short.dae", dae(v, t, count=3)), ("p_range.dae", dae(v, t, p_extra=" 0 1 %d" % (n + 7))),
                       ("instance_cycle.dae", dae(v, t, nodes='<node id="n0"><instance_node url="#n0"/></node>')),
                       ("instance_chain.dae", dae(v, t, nodes='<node id="r"><instance_node url="#c0"/></node>',
                                                 library_nodes="<library_nodes>" + chain + "</library_nodes>")),
                       ("comment_deep.dae", dae(v, t).replace("<asset>", "<!--" + "<a>" * d + "--><asset>")),
                       ("cdata.dae", dae(v, t).replace("<asset>", "<extra><![CDATA[" + "<" * 1000 + "]]></extra><asset>")),
                       ("entities.dae", '<?xml version="1.0"?>\n<!DOCTYPE COLLADA [<!ENTITY a "' + "x" * 1000 + '">' +
                        "".join(f'<!ENTITY a{i} "&a{i - 1 if i else ""};&a{i - 1 if i else ""};">' for i in range(30)) + ']>' +
                        dae(v, t).split("\n", 1)[1].replace("<asset>", "<asset><contributor><author>&a29;</author></contributor>")),
                       ("bad_utf8.dae", dae(v, t).encode().replace(b'id="g"', b'id="\xff\xfe"'))):
        want = (0, 2) if name in ("comment_deep.dae", "cdata.dae", "entities.dae", "bad_utf8.dae") else (2,)
        mesh_case(name, text, want, like=plain_dae if want != (2,) else None)
    # ---- assimp's other formats by signature, under their own and other extensions ----
    others = {"bvh": "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 0\n" + " JOINT b\n {\n OFFSET 0 1 0\n CHANNELS 0\n" * 2000 +
                     " }\n" * 2000 + "}\nMOTION\nFrames: 0\nFrame Time: 1\n",
              "ogex": "Metric {key {\"distance\"} {float {1}}}\n" + "Node {" * d + "}" * d,
              "fbx": "; FBX 7.3.0 project file\n" + "Objects: {\n" * (d // 10) + "}\n" * (d // 10),
              "fbxbin": b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7300) + struct.pack("<III", 0xFFFFFFF0, 10 ** 9, 10 ** 9) + b"\x05Objec",
              "ac": "AC3Db\nOBJECT world\nkids 1000000000\nOBJECT poly\nnumvert 1000000000\n0 0 0\n",
              "xbin": b"xof 0303bin 0032" + os.urandom(200), "xzip": b"xof 0303tzip0032" + os.urandom(200),
              "xtxt": "xof 0303txt 0032\nMesh m {\n 1000000000;\n 0;0;0;,\n}\n",
              "blend": b"BLENDER-v279" + os.urandom(100), "md2": b"IDP2" + os.urandom(100), "md3": b"IDP3" + os.urandom(100),
              "lwo": b"FORM\x00\x00\x10\x00LWO2" + os.urandom(64), "bsp": b"IBSP" + os.urandom(100),
              "zip": b"PK\x03\x04" + os.urandom(100), "amf": "<?xml version=\"1.0\"?><amf>" + "<object>" * 1000 + "</amf>",
              "x3d": "<?xml version=\"1.0\"?><X3D><Scene>" + "<Transform>" * d + "</Scene></X3D>",
              "vrml": "#VRML V2.0 utf8\n" + "Transform { children [" * 1000,
              "ms3d": b"MS3D000000" + struct.pack("<i", 4) + b"\xff" * 100, "irr": "<?xml version=\"1.0\"?><irr_scene>" + "<node>" * 1000,
              "ifc": "ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('IFC2X3'));\nENDSEC;\n", "mesh.xml": "<mesh><submeshes>" + "<submesh>" * 1000,
              "smd": "version 1\nnodes\n" + "0 \"a\" -1\n" * 1000, "q3o": b"quick3Do" + os.urandom(64)}
    ext_of = {"fbxbin": "fbx", "xbin": "x", "xzip": "x", "xtxt": "x", "zip": "3mf", "bsp": "bsp", "mesh.xml": "mesh.xml"}
    for key, data in others.items():
        mesh_case(f"other.{ext_of.get(key, key)}", data)
    for key in ("bvh", "xtxt", "fbx", "ac", "ogex"):
        for ext in ("dae", "gltf", "obj", "off", "stl", "ply"):
            mesh_case(f"{key}_as.{ext}", others[key])
        mesh_case(f"{key}_noext", others[key])

    # ---- Other readers: clouds, envelopes, CSVs with bytes that are not UTF-8 ----
    bad8 = write(f"{W}/name8.ply", cloud(rng, lo, hi, comment="comment \udcff\udcfe free\ncomment fghocbf cluster k 2 \udcc3\n"))
    L.append(case("bad input", "fg-cluster PLY comments not UTF-8", [C, "-k", 2, bad8, "-o", f"{O}/c.ply"], (0, 2), outdir=O))
    L.append(case("bad input", "fg-fit PLY comments not UTF-8", [F, bad8, "-o", f"{O}/e.json"], (0, 2), outdir=O))
    e8 = write(f"{W}/env8.json", envelope(lo, hi).encode().replace(b'"audit"', b'"\xff\xfeaudit"'))
    for name, argv, want in (("fg-verify", [V, "--mesh", mesh, "--envelope", e8, "--volume-resolution", 16, "-r", f"{O}/r.json"], (0, 1, 2)),
                             ("fg-filter", [T, "--robot", "point", "--envelope", e8, ref, "-o", f"{O}/s.csv", "--report", f"{O}/r.json"], (0, 1, 2)),
                             ("fg-plot envelope", [P, "envelope", "--envelope", e8, "--cloud", lab, "-o", f"{O}/e.png"], (0, 2))):
        L.append(case("bad input", f"{name} envelope JSON method not UTF-8", argv, want, outdir=O))
    for name, data in (("env_nan.json", envelope(lo, hi).replace('"exponent": 2', '"exponent": NaN')),
                       ("env_1e400.json", envelope(lo, hi).replace('"exponent": 2', '"exponent": 1e400')),
                       ("env_deep.json", '{"format":"fghocbf.envelope","x":' + "[" * d + "]" * d + "}"),
                       ("env_dupkey.json", envelope(lo, hi)[:-1] + ', "superellipsoids": []}'),
                       ("env_rot.json", envelope(lo, hi).replace("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[2, 0, 0], [0, 1, 0], [0, 0, 1]]"))):
        path = write(f"{W}/{name}", data)
        L.append(case("bad input", f"fg-verify {name}", [V, "--mesh", mesh, "--envelope", path, "--volume-resolution", 16,
                                                        "-r", f"{O}/r.json"], (2,) if name != "env_dupkey.json" else (0, 1, 2), outdir=O))
        L.append(case("bad input", f"fg-filter {name}", [T, "--robot", "point", "--envelope", path, ref, "-o", f"{O}/s.csv"],
                      (2,) if name != "env_dupkey.json" else (0, 1, 2), outdir=O))
    r = reference(n=500)
    for name, data, want in (("csv_head8.csv", r.replace("t,x,y,z", "t,x,y,z,\udcff").replace("\n0", ",1\n0").encode("utf-8", "surrogateescape"), (0, 1, 2)),
                             ("csv_nan.csv", r.replace(",0.05,", ",nan,", 1), (2,)), ("csv_tabs.csv", r.replace(",", "\t"), (2,)),
                             ("csv_back.csv", r + "0.0001,0.3,0.05,0.6\n", (2,)), ("csv_dup.csv", r + r.split("\n")[-2] + "\n", (2,)),
                             ("csv_1e400.csv", r.replace(",0.05,", ",1e400,", 1), (2,)), ("csv_bom.csv", "\ufeff" + r, (0, 1, 2)),
                             ("csv_crlf.csv", r.replace("\n", "\r\n"), (0, 1)), ("csv_nul.csv", r[:30] + "\0" + r[30:], (2,))):
        path = write(f"{W}/{name}", data)
        L.append(case("bad input", f"fg-filter {name}", [T, "--robot", "point", "--envelope", env, path, "-o", f"{O}/s.csv"], want,
                      outdir=O))

    # ---- Bad usage and resource bounds: every numeric option of every tool ----
    base = {S: [mesh, "-o", f"{O}/s.ply"], C: ["-k", 2, lab, "-o", f"{O}/c.ply"], F: [lab, "-o", f"{O}/e.json"],
            V: ["--mesh", mesh, "--envelope", env, "--volume-resolution", 16, "-r", f"{O}/r.json"], N: ["-o", f"{O}/s.stl"],
            T: ["--robot", "point", "--envelope", env, ref, "-o", f"{O}/s.csv"]}
    plot_base = {"envelope": ["--envelope", env, "--cloud", lab, "-o", f"{O}/p.png"],
                 "trajectories": ["--envelope", env, "--ref", ref, "--safe", f"safe={safe}", "-o", f"{O}/p.png"],
                 "section": ["--mesh", mesh, "--envelope", env, "--safe", safe, "--t", "0.1", "-o", f"{O}/p.png"],
                 "endoscope": ["--mesh", mesh, "--safe", safe, "--frames", 2, "--frame-width", 32, "--frame-height", 32, "-o", f"{O}/e.png"]}
    plans = [(tool, None, args) for tool, args in base.items()] + [(P, sub, args) for sub, args in plot_base.items()]
    for tool, sub, args in plans:
        for opt, kind, count in numeric_options(tool, sub):
            if opt in ("--help", "--version"):
                continue
            label = os.path.basename(tool) + (f" {sub}" if sub else "")
            pre_args = [tool] + ([sub] if sub else [])
            value = lambda x, count=count: ",".join([x] * count)
            # the option as the last one, so it overrides the base's own value of it
            names_opt = lambda code, text, o=opt: None if code != 2 or o.lstrip("-") in text else f"the error does not name {o}"
            for val in ("nan", "inf", "-inf", "1e400", "-1e400", str(2 ** 64)):
                L.append(case("bad usage", f"{label} {opt} {val}", pre_args + args + [opt, value(val)], (2,), outdir=O, check=names_opt))

            def no_inf(code, text, named=names_opt):
                return "an underflow reported as inf" if code == 2 and re.search(r"\binf\b", text) else named(code, text)
            L.append(case("bad usage", f"{label} {opt} 1e-400", pre_args + args + [opt, value("1e-400")], (0, 1, 2), outdir=O, check=no_inf))
            L.append(case("bad usage", f"{label} {opt} -1", pre_args + args + [opt, value("-1")], (0, 1, 2), outdir=O))  # may be valid
            for val in ("1e9",) + ((str(2 ** 63 - 1),) if kind == "int" else ()):
                L.append(case("resource bounds", f"{label} {opt} {val}", pre_args + args + [opt, value(val)], (0, 1, 2), outdir=O,
                              check=names_opt))

    # Within the earlier 4,000,000-triangle limit of a written mesh, over 1 GB through assimp's exporter.
    L.append(case("resource bounds", "fg-scene --chord-points 1000 --span-stations 999 (4e6 triangles)",
                  [N, "--chord-points", 1000, "--span-stations", 999, "-o", f"{O}/s.stl"], (0, 2), outdir=O, timeout=60))
    L.append(case("resource bounds", "fg-verify --export-level 7 of 12 super-ellipsoids (3.9e6 triangles)",
                  [V, "--mesh", mesh, "--envelope", write(f"{W}/env12.json", envelope(lo, hi, 12)), "--volume-resolution", 16,
                   "--export-level", 7, "--export-envelope", f"{O}/x.stl", "-r", f"{O}/r.json"], (0, 1, 2), outdir=O, timeout=60))

    # ---- Environment faults ----
    writers = [("fg-scene -o .obj", [N, "--span-stations", 1200, "--chord-points", 600, "-o", f"{O}/s.obj"]),
               ("fg-sample --points 2e6 binary", [S, mesh, "--points", 2000000, "-o", f"{O}/s.ply"]),
               ("fg-verify --export-envelope .obj", [V, "--mesh", mesh, "--envelope", write(f"{W}/env30.json", envelope(lo, hi, 30)),
                                                     "--volume-resolution", 16, "--export-level", 6, "--export-envelope", f"{O}/x.obj",
                                                     "-r", f"{O}/r.json"])]
    for label, argv in writers:
        # delays within the run: 30-95 % of one undisturbed run's time (later delays found it done)
        os.makedirs(O, exist_ok=True)
        t0 = time.monotonic()
        subprocess.run([str(x) for x in argv], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        took = time.monotonic() - t0
        for sig in (signal.SIGTERM, signal.SIGQUIT, signal.SIGALRM, signal.SIGUSR1, signal.SIGUSR2, signal.SIGXFSZ, signal.SIGKILL,
                    signal.SIGHUP, signal.SIGINT):
            delay = took * rng.uniform(0.3, 0.95)
            L.append(case("environment", f"{label}: {sig.name} after {delay:.2f} s", argv, (0, 1), outdir=O, send=(sig, delay),
                          timeout=60))
    fsz_runs = [("fg-scene", [N, "-o", f"{O}/s.stl"]), ("fg-cluster", [C, "-k", 2, lab, "-o", f"{O}/c.ply", "--ascii"]),
                ("fg-fit", [F, lab, "-o", f"{O}/e.json"]), ("fg-verify -r", base[V][:-2] + ["-r", f"{O}/r.json"]),
                ("fg-filter", [T] + base[T]), ("fg-plot envelope", [P] + ["envelope"] + plot_base["envelope"]),
                ("fg-sample --mesh-vertices", [S, mesh, "--mesh-vertices", "--ascii", "-o", f"{O}/s.ply"])]
    fsz_runs[3] = ("fg-verify -r", [V] + base[V])
    for label, argv in fsz_runs:
        argv = [str(a) for a in argv]
        limit = rng.choice((600, 1024, 1500))

        def lim(limit=limit):
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        L.append(case("environment", f"{label} under ulimit -f ({limit} bytes)", argv, (2,), outdir=O, pre=lim))

        def as_nobody():
            os.setgid(NOBODY)
            os.setuid(NOBODY)
        ro = f"{W}/ro"

        def ro_dir(argv=argv):
            return [a.replace(O, ro) if isinstance(a, str) else a for a in argv]
        os.makedirs(ro, exist_ok=True)
        os.chmod(ro, 0o755)
        L.append(case("environment", f"{label} into a read-only folder", ro_dir(), (2,), outdir=ro, pre=as_nobody))
        L.append(case("environment", f"{label} into a missing folder", [a.replace(O, f"{O}/no/such") for a in argv], (2,), outdir=O))
        for k, want in ((255, (0, 1)), (256, (2,))):
            def longer(a, k=k):
                if not a.startswith(O + "/"):
                    return a
                base_name = os.path.basename(a)
                stem, ext = os.path.splitext(base_name)
                return f"{O}/" + (stem + "x" * k)[:k - len(ext)] + ext
            L.append(case("environment", f"{label} -o a {k}-character name", [longer(a) for a in argv], want, outdir=O))
        odd = os.fsdecode(b"\xff\xfe-%d" % rng.randrange(100))
        L.append(case("environment", f"{label} -o a name not UTF-8",
                      [a.replace(O + "/", f"{O}/{odd}") if a.startswith(O + "/") else a for a in argv], (0, 1), outdir=O))
    odd_in = os.path.join(W, os.fsdecode(b"in\xff%d" % rng.randrange(100)))
    shutil.copy(lab, odd_in + ".ply")
    shutil.copy(env, odd_in + ".json")
    shutil.copy(ref, odd_in + ".csv")
    for label, argv, want in (("fg-cluster", [C, "-k", 2, odd_in + ".ply", "-o", f"{O}/c.ply"], (0,)),
                              ("fg-fit", [F, odd_in + ".ply", "-o", f"{O}/e.json"], (0,)),
                              ("fg-filter --report", [T, "--robot", "point", "--envelope", odd_in + ".json", odd_in + ".csv", "-o",
                                                      f"{O}/s.csv", "--report", f"{O}/r.json"], (0, 1)),
                              ("fg-plot envelope", [P, "envelope", "--envelope", odd_in + ".json", "--cloud", odd_in + ".ply", "-o", f"{O}/p.png"], (0,))):
        L.append(case("environment", f"{label} input names not UTF-8", argv, want, outdir=O))
    for label, argv in (("fg-fit -o -", [F, lab, "-o", "-"]), ("fg-cluster -o -", [C, "-k", 2, lab, "-o", "-"]),
                        ("fg-filter -o -", [T] + base[T][:-1] + ["-"])):
        L.append(case("environment", f"{label} > /dev/full", ["/bin/sh", "-c", 'exec "$@" > /dev/full', "sh"] + argv, (2,)))
    for label, argv in (("fg-cluster", [C, "-k", 2, W, "-o", f"{O}/c.ply"]), ("fg-sample", [S, W, "-o", f"{O}/s.ply"]),
                        ("fg-filter", [T, "--robot", "point", "--envelope", W, ref, "-o", f"{O}/s.csv"])):
        L.append(case("environment", f"{label} a folder as input", argv, (2,), outdir=O))
    same = write(f"{W}/same.ply", open(lab, "rb").read())
    L.append(case("environment", "fg-cluster -o its own input", [C, "-k", 2, same, "-o", same], (2,),
                  check=lambda code, text: None if open(same, "rb").read() == open(lab, "rb").read() else "the input was changed"))

    # ---- Reproducibility ----
    seed = rng.randrange(1, 10 ** 9)
    runs = [("fg-scene", [N, "--cascade", 3, "--pitch", 0.2], "-o", ".stl"), ("fg-filter", [T] + base[T][:-2], "-o", ".csv"),
            ("fg-filter --report", [T] + base[T], "--report", ".json"), ("fg-verify -r", [V] + base[V][:-2], "-r", ".json"),
            ("fg-plot envelope", [P, "envelope", "--envelope", env, "--cloud", lab], "-o", ".png"),
            ("fg-plot trajectories", [P, "trajectories", "--envelope", env, "--ref", ref, "--safe", f"safe={safe}"], "-o", ".png"),
            ("fg-cluster", [C, "-k", 3, lab, "--seed", seed], "-o", ".ply"), ("fg-fit", [F, lab], "-o", ".json"),
            ("fg-sample --cover-spacing", [S, mesh, "--seed", seed, "--cover-spacing", 0.004], "-o", ".ply"),
            ("fg-sample --mesh-vertices", [S, mesh, "--mesh-vertices"], "-o", ".ply")]
    for label, argv, flag, ext in runs:
        argv = [str(a) for a in argv]
        i = len(argv) - 1
        while i > 0:  # drop the base's own outputs (flag and path)
            if argv[i].startswith(O):
                del argv[i - 1:i + 1]
                i -= 1
            i -= 1

        def twice(code, text, argv=argv, flag=flag, ext=ext, label=label):
            outs = []
            for k in range(2):
                path = f"{W}/rep{k}{ext}"
                if os.path.exists(path):
                    os.unlink(path)
                subprocess.run(argv + [flag, path], capture_output=True, cwd=W if k else "/")
                outs.append(open(path, "rb").read() if os.path.exists(path) else b"")
            outs = [re.sub(rb'"seconds": [0-9.e+-]+', b"", x) for x in outs]  # fg-verify's run time (documented)
            return None if outs[0] == outs[1] and outs[0] else "two runs differ"
        L.append(case("reproducibility", f"{label} twice", argv + [flag, f"{O}/r{ext}"], (0, 1), outdir=O, check=twice))

    def threads(code, text):
        outs = []
        for n_threads in ("1", "2"):
            path = f"{W}/thr{n_threads}.json"
            subprocess.run([F, lab, "-o", path], capture_output=True,
                           env=dict(os.environ, OMP_NUM_THREADS=n_threads, FG_THREADS=n_threads))
            outs.append(open(path, "rb").read() if os.path.exists(path) else b"")
        return None if outs[0] == outs[1] and outs[0] else "1 and 2 threads differ"
    L.append(case("reproducibility", "fg-fit with 1 and 2 threads", [F, lab, "-o", f"{O}/e.json"], (0,), outdir=O, check=threads))
    return L
