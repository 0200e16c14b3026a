#!/usr/bin/env python3
"""Writes the fuzz harnesses' seed corpora, fuzz/corpus/<harness>/, from data/meshes and
data/scenes (small, valid files of each format; a few hundred bytes to 80 kB each).

    tools/fuzz_seeds.py [--sdfbake build-res/tools/sdfbake/sdfbake]

The .vdb seeds need sdfbake (a tiny bake of data/meshes/box.obj); without it they are left as
they are.
"""
import argparse
import os
import shutil
import struct
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def read_obj(path):
    v, f = [], []
    for line in open(path):
        p = line.split()
        if not p:
            continue
        if p[0] == "v":
            v.append(tuple(float(x) for x in p[1:4]))
        elif p[0] == "f":
            f.append(tuple(int(x.split("/")[0]) - 1 for x in p[1:]))
    return v, f


TET = ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])
QUAD = ([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)])  # a polygon to triangulate


def obj(m):
    v, f = m
    return "".join("v %r %r %r\n" % p for p in v) + "".join("f " + " ".join(str(i + 1) for i in t) + "\n" for t in f)


def ply_ascii(m):
    v, f = m
    h = "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" \
        "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(v), len(f))
    return h + "".join("%r %r %r\n" % p for p in v) + "".join("%d %s\n" % (len(t), " ".join(map(str, t))) for t in f)


def ply_binary(m):
    v, f = m
    h = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
         "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
         % (len(v), len(f))).encode()
    b = b"".join(struct.pack("<3f", *p) for p in v)
    b += b"".join(struct.pack("<B%di" % len(t), len(t), *t) for t in f)
    return h + b


def tris(m):
    v, f = m
    for t in f:
        for k in range(1, len(t) - 1):
            yield v[t[0]], v[t[k]], v[t[k + 1]]


def stl_ascii(m):
    s = "solid seed\n"
    for a, b, c in tris(m):
        s += " facet normal 0 0 0\n  outer loop\n" + "".join("   vertex %r %r %r\n" % p for p in (a, b, c))
        s += "  endloop\n endfacet\n"
    return s + "endsolid seed\n"


def stl_binary(m):
    t = list(tris(m))
    b = b"seed".ljust(80, b" ") + struct.pack("<I", len(t))
    for a, bb, c in t:
        b += struct.pack("<12fH", 0, 0, 0, *a, *bb, *c, 0)
    return b


def off(m):
    v, f = m
    return "OFF\n%d %d 0\n" % (len(v), len(f)) + "".join("%r %r %r\n" % p for p in v) + \
        "".join("%d %s\n" % (len(t), " ".join(map(str, t))) for t in f)


def put(harness, name, data):
    d = os.path.join(CORPUS, harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as out:
        out.write(data.encode() if isinstance(data, str) else data)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sdfbake")
    a = ap.parse_args()
    box = read_obj(os.path.join(ROOT, "data", "meshes", "box.obj"))
    for name, m in (("tet", TET), ("quad", QUAD), ("box", box)):
        put("fuzz_mesh_obj", name + ".obj", obj(m))
        put("fuzz_mesh_ply", name + "-ascii.ply", ply_ascii(m))
        put("fuzz_mesh_ply", name + "-binary.ply", ply_binary(m))
        put("fuzz_mesh_stl", name + "-ascii.stl", stl_ascii(m))
        put("fuzz_mesh_stl", name + "-binary.stl", stl_binary(m))
        put("fuzz_mesh_off", name + ".off", off(m))
    scenes = os.path.join(ROOT, "data", "scenes")
    os.makedirs(os.path.join(CORPUS, "fuzz_scene_json"), exist_ok=True)
    for f in sorted(os.listdir(scenes)):
        if f.endswith(".json"):
            shutil.copy(os.path.join(scenes, f), os.path.join(CORPUS, "fuzz_scene_json", f))
    put("fuzz_scene_json", "minimal.json", '{ "cloth": { "rectangle": { "columns": 3, "rows": 3 } } }\n')
    if a.sdfbake:
        with tempfile.TemporaryDirectory() as tmp:
            os.makedirs(os.path.join(CORPUS, "fuzz_vdb"), exist_ok=True)
            for name, args in (("box-r12.vdb", ["--resolution", "12"]),
                               ("box-r10-winding.vdb", ["--resolution", "10", "--band", "1", "--sign", "winding"])):
                out = os.path.join(tmp, name)
                subprocess.run([a.sdfbake, os.path.join(ROOT, "data", "meshes", "box.obj"), "-o", out, "--quiet",
                                "--no-accuracy"] + args, check=True)
                shutil.copy(out, os.path.join(CORPUS, "fuzz_vdb", name))


if __name__ == "__main__":
    main()
