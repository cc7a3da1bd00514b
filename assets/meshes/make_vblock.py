#!/usr/bin/env python3
"""Writes vblock.stl: a V-block fixture (a block with a 90-degree groove
along its top, as machinists hold round stock in), in millimetres, as a
binary STL. Made for armtwin and released with it (MIT OR Apache-2.0).

    python3 assets/meshes/make_vblock.py assets/meshes/vblock.stl

The block is 100 mm long (x), 80 mm wide (y) and 60 mm tall (z), its
groove 30 mm deep; its origin is the centre of its bottom face, so that a
scene's `center` with z = 0 stands it on the table. Closed and wound
outward, and not convex (the groove).
"""
import sys

from obj_to_stl import write_binary

# The cross-section in (y, z), counter-clockwise seen from +x.
SECTION = [(-40, 0), (40, 0), (40, 60), (30, 60), (0, 30), (-30, 60), (-40, 60)]
# Its triangles (indices into SECTION), counter-clockwise seen from +x.
FAN = [(0, 1, 4), (1, 2, 3), (1, 3, 4), (0, 4, 5), (0, 5, 6)]
HALF_LENGTH = 50


def triangles():
    front = [(HALF_LENGTH, y, z) for y, z in SECTION]
    back = [(-HALF_LENGTH, y, z) for y, z in SECTION]
    for a, b, c in FAN:
        yield front[a], front[b], front[c]
        yield back[a], back[c], back[b]
    n = len(SECTION)
    for i in range(n):
        j = (i + 1) % n
        # The side between section edges i -> j, facing out of the section.
        yield back[i], back[j], front[j]
        yield back[i], front[j], front[i]


def main(out):
    write_binary(list(triangles()), out, b"armtwin V-block fixture, millimetres")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "vblock.stl")
