#!/usr/bin/env python3
"""Writes the small STL files used by tests/geometry (run from this folder; output is checked in).

Base shape: a closed 10 x 20 x 40 mm box (12 triangles, float-exact coordinates, outward normals as
most CAD exporters write them). Each bad file breaks one thing; test_stl.cpp asserts on the
message (file name plus line number or triangle index)."""
import struct

P = [(0, 0, 0), (10, 0, 0), (10, 20, 0), (0, 20, 0), (0, 0, 40), (10, 0, 40), (10, 20, 40), (0, 20, 40)]
# Outward winding.
T = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
     (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def tris(idx):
    return [tuple(P[i] for i in t) for t in idx]


def ascii(name, triangles, vertex_word=None, bad_value=None):
    lines = [f"solid {name}"]
    for k, t in enumerate(triangles):
        lines += ["  facet normal 0 0 0", "    outer loop"]
        for j, v in enumerate(t):
            word = "vertex"
            if vertex_word and vertex_word[0] == k and vertex_word[1] == j:
                word = vertex_word[2]
            c = [repr(float(x)) for x in v]
            if bad_value and bad_value[0] == k and bad_value[1] == j:
                c[0] = bad_value[2]
            lines.append(f"      {word} {c[0]} {c[1]} {c[2]}")
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def binary(triangles, header=b"pellet test binary STL", nan_at=None):
    out = header.ljust(80, b"\0")[:80] + struct.pack("<I", len(triangles))
    for k, t in enumerate(triangles):
        vals = [0.0, 0.0, 0.0] + [float(x) for v in t for x in v]
        if nan_at == k:
            vals[4] = float("nan")
        out += struct.pack("<12fH", *vals, 0)
    return out


def write(name, data):
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(name, mode) as f:
        f.write(data)


box = tris(T)
write("box_mm_ascii.stl", ascii("box_mm", box))
write("box_mm_binary.stl", binary(box))
write("binary_solid_header.stl", binary(box, header=b"solid box_mm written by a CAD tool"))
write("ascii_named.bin", ascii("box_mm", box))
write("truncated.stl", binary(box)[:-30])
# 'vertx' in triangle 3, vertex 1: line 1 + 3 * 7 + 1 + 2 + 1 = 26.
write("syntax_error.stl", ascii("bad", box, vertex_word=(3, 1, "vertx")))
write("nan_ascii.stl", ascii("nan", box, bad_value=(4, 2, "nan")))
write("nan_binary.stl", binary(box, nan_at=5))
write("zero_area.stl", ascii("zero", box[:2] + [((0, 0, 0), (5, 0, 0), (10, 0, 0))] + box[2:]))
write("duplicate.stl", ascii("dup", box + [tuple(reversed(box[5]))]))
flipped = list(box)
for k in (0, 7):
    flipped[k] = (flipped[k][0], flipped[k][2], flipped[k][1])
write("flipped.stl", ascii("flipped", flipped))
write("open_box.stl", ascii("open", box[:2] + box[4:]))
fin = [((0, 0, 0), (10, 0, 0), (5, 10, 0)), ((0, 0, 0), (10, 0, 0), (5, -10, 0)),
       ((0, 0, 0), (10, 0, 0), (5, 0, 10))]
write("nonmanifold.stl", ascii("fin", fin))
write("empty.stl", "solid empty\nendsolid empty\n")
write("not_stl.stl", "hello, this is not a mesh\n")
