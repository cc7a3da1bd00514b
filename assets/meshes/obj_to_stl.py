#!/usr/bin/env python3
"""Converts a Wavefront OBJ of a real object into the STL armtwin keeps in
assets/meshes: turned from y-up (as these models are drawn) to z-up, its
bounding box centred on the origin in x and y and its lowest point at z = 0,
so that a scene's `center` with z = 0 stands it on the table. Faces of more
than three corners are split into fans; nothing else about the surface is
changed (holes and open seams stay, which is why these models are kept).

    python3 assets/meshes/obj_to_stl.py IN.obj OUT.stl [--ascii]

See assets/meshes/README.md for where each model comes from and its licence.
"""
import struct
import sys


def read_obj(path):
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                x, y, z = map(float, parts[1:4])
                vertices.append((x, -z, y))
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    lo = [min(v[k] for v in vertices) for k in range(3)]
    hi = [max(v[k] for v in vertices) for k in range(3)]
    shift = (-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2])
    vertices = [tuple(v[k] + shift[k] for k in range(3)) for v in vertices]
    return [tuple(vertices[i] for i in face) for face in faces]


def normal(a, b, c):
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    length = sum(x * x for x in n) ** 0.5 or 1.0
    return [x / length for x in n]


def write_binary(triangles, out, header=b"converted by assets/meshes/obj_to_stl.py"):
    with open(out, "wb") as f:
        f.write(header.ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for t in triangles:
            f.write(struct.pack("<3f", *normal(*t)))
            for v in t:
                f.write(struct.pack("<3f", *v))
            f.write(struct.pack("<H", 0))


def write_ascii(triangles, out, name):
    with open(out, "w") as f:
        f.write(f"solid {name}\n")
        for t in triangles:
            f.write("  facet normal {:.6e} {:.6e} {:.6e}\n    outer loop\n".format(*normal(*t)))
            for v in t:
                f.write("      vertex {:.6e} {:.6e} {:.6e}\n".format(*v))
            f.write("    endloop\n  endfacet\n")
        f.write(f"endsolid {name}\n")


def main():
    args = [a for a in sys.argv[1:] if a != "--ascii"]
    if len(args) != 2:
        sys.exit(__doc__)
    triangles = read_obj(args[0])
    if "--ascii" in sys.argv:
        write_ascii(triangles, args[1], args[1].rsplit("/", 1)[-1].split(".")[0])
    else:
        write_binary(triangles, args[1])


if __name__ == "__main__":
    main()
