#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Writes the rod rig's meshes (our own geometry). Run once; the outputs are committed.

mount.obj        : a pedestal, 0.12 x 0.12 x 0.30 m box with a 0.05 m bearing drum at its top, z up,
                   origin at the joint axis (top of the pedestal).
tip_weight.stl   : the tip mass, a disc of radius 0.04 m and thickness 0.06 m, axis along y,
                   centred on the origin (ASCII STL).
"""
import math

def cylinder(radius, length, n, axis):
    """Triangles of a closed cylinder centred on the origin along the given axis ('y' or 'x')."""
    def place(a, b, h):
        return (a, h, b) if axis == 'y' else (h, a, b)
    tris = []
    for i in range(n):
        t0, t1 = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
        p0 = (radius * math.cos(t0), radius * math.sin(t0))
        p1 = (radius * math.cos(t1), radius * math.sin(t1))
        lo, hi = -length / 2, length / 2
        a, b, c, d = place(*p0, lo), place(*p1, lo), place(*p1, hi), place(*p0, hi)
        tris += [(a, b, c), (a, c, d)]
        tris += [(place(0, 0, hi), d, c), (place(0, 0, lo), b, a)]
    return tris

def box(sx, sy, sz, cz):
    x, y, z = sx / 2, sy / 2, sz / 2
    v = [(-x, -y, cz - z), (x, -y, cz - z), (x, y, cz - z), (-x, y, cz - z),
         (-x, -y, cz + z), (x, -y, cz + z), (x, y, cz + z), (-x, y, cz + z)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
         (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return [(v[a], v[b], v[c]) for a, b, c in f]

def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    ux, uy, uz, vx, vy, vz = bx - ax, by - ay, bz - az, cx - ax, cy - ay, cz - az
    n = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    l = math.sqrt(sum(c * c for c in n)) or 1.0
    return tuple(c / l for c in n)

def write_stl(path, tris):
    with open(path, 'w') as f:
        f.write('solid tip_weight\n')
        for t in tris:
            f.write('  facet normal %.6f %.6f %.6f\n    outer loop\n' % normal(t))
            for p in t:
                f.write('      vertex %.6f %.6f %.6f\n' % p)
            f.write('    endloop\n  endfacet\n')
        f.write('endsolid tip_weight\n')

def write_obj(path, tris):
    with open(path, 'w') as f:
        f.write('# PHD Lab rod mount\n')
        for t in tris:
            for p in t:
                f.write('v %.6f %.6f %.6f\n' % p)
        for i in range(len(tris)):
            f.write('f %d %d %d\n' % (3 * i + 1, 3 * i + 2, 3 * i + 3))

write_stl('tip_weight.stl', cylinder(0.04, 0.06, 32, 'y'))
write_obj('mount.obj', box(0.12, 0.12, 0.30, -0.18) + [
    tuple((p[0], p[1], p[2]) for p in t) for t in cylinder(0.035, 0.10, 24, 'y')])
