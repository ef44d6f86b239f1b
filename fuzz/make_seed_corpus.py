#!/usr/bin/env python3
"""Regenerates tests/fuzz/corpus/ (the fuzz targets' seeds) from the repository's scenes
and OBJs. Run from the repository root: python3 fuzz/make_seed_corpus.py

Inputs follow fuzz/fuzz_common.h's layout (files separated by NULs). Scenes name their
OBJ "in.obj" and carry it (and its MTL, "in.mtl") after the JSON; OBJs for fuzz_obj that
name an MTL get it in front, renamed "in.mtl". Files over 100 KB are skipped.
"""
import glob
import os
import re

MAX_BYTES = 100 * 1024
ROOT = "tests/fuzz/corpus"
# The OBJ (and MTL) the scene seeds carry: a cube with per-face materials.
MESH = (open("tests/data/obj-edge-cases/cube.obj", "rb").read().replace(b"mtllib cube.mtl", b"mtllib in.mtl")
        + b"\0" + open("tests/data/obj-edge-cases/cube.mtl", "rb").read())


def put(target, name, data):
    if len(data) > MAX_BYTES:
        return
    os.makedirs(os.path.join(ROOT, target), exist_ok=True)
    with open(os.path.join(ROOT, target, name), "wb") as f:
        f.write(data)


def doc_example():
    text = open("docs/scene-format.md").read()
    return re.search(r"```json\n(.*?)```", text, re.S).group(1)


scenes = sorted(glob.glob("scenes/*.json") + glob.glob("scenes/stability/*.json"))
sources = [(os.path.relpath(p, "scenes").replace("/", "-"), open(p).read()) for p in scenes]
sources.append(("scene-format-example.json", doc_example()))
# The OBJ's own MTL materials (no "material" override), as a mesh and as instances.
sources.append(("mesh-mtl-materials.json", '{"objects": [{"type": "mesh", "file": "in.obj", "rotate": [0, 1, 0, 30]},\n'
                '  {"type": "instances", "file": "in.obj", "transforms": [{"translate": [2, 0, 0]}, {"scale": -1}]}]}\n'))
for name, text in sources:
    names_file = '"file"' in text
    text = re.sub(r'"file"\s*:\s*"[^"]*"', '"file": "in.obj"', text)
    data = text.encode() + (b"\0" + MESH if names_file else b"")
    put("fuzz_scene_json", name, data)
    # Render seeds: tiny images, one sample, a few instances at most (fuzz_render clamps
    # anyway; small seeds keep every execution fast).
    small = re.sub(r'"width"\s*:\s*\d+', '"width": 8', text)
    small = re.sub(r'"height"\s*:\s*\d+', '"height": 6', small)
    small = re.sub(r'"spp"\s*:\s*\d+', '"spp": 1', small)
    small = re.sub(r'"count"\s*:\s*\[[^\]]*\]', '"count": [2, 2, 2]', small)
    put("fuzz_render", name, small.encode() + (b"\0" + MESH if names_file else b""))

objs = sorted(glob.glob("tests/data/obj-edge-cases/*.obj") + glob.glob("tests/data/obj/*.obj"))
for path in objs:
    data = open(path, "rb").read()
    m = re.search(rb"^[ \t]*mtllib[ \t]+(\S+)", data, re.M)
    if m:
        mtl = os.path.join(os.path.dirname(path), m.group(1).decode())
        data = data[: m.start(1)] + b"in.mtl" + data[m.end(1):]
        if os.path.exists(mtl):
            data = open(mtl, "rb").read() + b"\0" + data
    put("fuzz_obj", os.path.basename(os.path.dirname(path)) + "-" + os.path.basename(path), data)
