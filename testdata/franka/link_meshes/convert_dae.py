#!/usr/bin/env python3
"""COLLADA link meshes -> compact vertex/triangle files for scripts/check_trajectory.py.

Usage: convert_dae.py OUT_DIR LINK.dae...   (writes OUT_DIR/<stem>.fgm for each input)

Reads every <node> of the visual scene (nested nodes compose their <matrix> elements, row-major
4 x 4), instantiates the node's <instance_geometry> and writes the triangles in the link frame.
Only <triangles> primitives with a VERTEX input are read; <lines> (link 5 has some) bound no
surface and are skipped; any other primitive is an error. Vertices are merged by exact position after the node matrix.

Output .fgm, little-endian: b"FGMESH01", uint32 vertex count V, uint32 triangle count T,
V x 3 float32 (x y z, metres, link frame), T x 3 uint32 vertex indices.
"""
import struct
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.collada.org/2005/11/COLLADASchema}"


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def read_geometries(root):
    geoms = {}
    for g in root.iter(NS + "geometry"):
        mesh = g.find(NS + "mesh")
        sources = {}
        for s in mesh.findall(NS + "source"):
            fa = s.find(NS + "float_array")
            sources[s.get("id")] = [float(v) for v in fa.text.split()]
        verts = {}
        for v in mesh.findall(NS + "vertices"):
            inp = [i for i in v.findall(NS + "input") if i.get("semantic") == "POSITION"][0]
            verts[v.get("id")] = inp.get("source").lstrip("#")
        tris = []
        for child in mesh:
            tag = child.tag[len(NS):]
            if tag in ("source", "vertices", "lines", "linestrips"):  # lines bound no surface
                continue
            if tag != "triangles":
                raise SystemExit("error: geometry %s: primitive <%s> not supported" % (g.get("id"), tag))
            inputs = child.findall(NS + "input")
            stride = max(int(i.get("offset")) for i in inputs) + 1
            vin = [i for i in inputs if i.get("semantic") == "VERTEX"][0]
            pos = sources[verts[vin.get("source").lstrip("#")]]
            off = int(vin.get("offset"))
            idx = [int(v) for v in child.find(NS + "p").text.split()]
            count = int(child.get("count"))
            if len(idx) != count * 3 * stride:
                raise SystemExit("error: geometry %s: <p> has %d indices, expected %d" % (g.get("id"), len(idx), count * 3 * stride))
            for t in range(count):
                tri = []
                for c in range(3):
                    k = idx[(3 * t + c) * stride + off]
                    tri.append(tuple(pos[3 * k:3 * k + 3]))
                tris.append(tri)
        geoms[g.get("id")] = tris
    return geoms


def walk(node, parent, geoms, out):
    m = parent
    mx = node.find(NS + "matrix")
    if mx is not None:
        v = [float(x) for x in mx.text.split()]
        m = matmul(parent, [v[0:4], v[4:8], v[8:12], v[12:16]])
    for child in node:
        tag = child.tag[len(NS):]
        if tag in ("translate", "rotate", "scale", "lookat", "skew", "instance_node"):
            raise SystemExit("error: node %s: <%s> not supported" % (node.get("id"), tag))
    for ig in node.findall(NS + "instance_geometry"):
        for tri in geoms[ig.get("url").lstrip("#")]:
            out.append([tuple(sum(m[r][k] * p[k] for k in range(3)) + m[r][3] for r in range(3)) for p in tri])
    for ch in node.findall(NS + "node"):
        walk(ch, m, geoms, out)


def convert(path):
    root = ET.parse(path).getroot()
    unit = root.find(NS + "asset/" + NS + "unit")
    if unit is not None and float(unit.get("meter", "1")) != 1.0:
        raise SystemExit("error: %s: unit is not metres" % path)
    geoms = read_geometries(root)
    tris = []
    eye = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    for scene in root.iter(NS + "visual_scene"):
        for node in scene.findall(NS + "node"):
            walk(node, eye, geoms, tris)
    index, verts, faces = {}, [], []
    for tri in tris:
        f = []
        for p in tri:
            key = struct.pack("<3f", *p)  # merge at the stored precision
            if key not in index:
                index[key] = len(verts)
                verts.append(key)
            f.append(index[key])
        if len(set(f)) == 3:
            faces.append(f)
    return verts, faces


def main():
    if len(sys.argv) < 3:
        raise SystemExit("usage: convert_dae.py OUT_DIR LINK.dae...")
    out_dir = sys.argv[1]
    for path in sys.argv[2:]:
        verts, faces = convert(path)
        stem = path.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        with open("%s/%s.fgm" % (out_dir, stem), "wb") as f:
            f.write(b"FGMESH01" + struct.pack("<II", len(verts), len(faces)))
            f.write(b"".join(verts))
            f.write(b"".join(struct.pack("<3I", *t) for t in faces))
        xs = [struct.unpack("<3f", v) for v in verts]
        lo = [min(p[i] for p in xs) for i in range(3)]
        hi = [max(p[i] for p in xs) for i in range(3)]
        print("%s: %d vertices, %d triangles, bbox min %s max %s" % (stem, len(verts), len(faces),
              " ".join("%.4f" % v for v in lo), " ".join("%.4f" % v for v in hi)))


if __name__ == "__main__":
    main()
