"""Checks the Shapely 2 layer (shapely2_compat) against brute force on
random boxes and points: STRtree.query with "intersects" / "within" for one
geometry and for an array, None / empty tree entries, an empty tree, and the
vectorised LineString.project. Needs no NAVSIM.

    /usr/bin/python3 -m navsim_oracle.selfcheck   (from tools/)
"""
import random
import sys

import numpy as np

from . import shapely2_compat


def main():
    shapely2_compat.install()
    import shapely
    from shapely.geometry import Point, Polygon
    from shapely.strtree import STRtree

    rng = random.Random(1)

    def box_coords():
        cx, cy, w, h, a = rng.uniform(0, 50), rng.uniform(0, 50), rng.uniform(0.1, 8), rng.uniform(0.1, 8), rng.uniform(0, 3.2)
        c = np.array([[w, h], [-w, h], [-w, -h], [w, -h], [w, h]]) / 2
        r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        return c @ r.T + [cx, cy]

    geoms = list(shapely.creation.polygons(np.array([box_coords() for _ in range(300)]))) + [None, Polygon()]
    tree = STRtree(geoms, 10)
    valid = [i for i, g in enumerate(geoms) if g is not None and not g.is_empty]
    bad = 0
    for k in range(400):
        q = shapely.creation.polygons(box_coords()) if k % 2 else Point(rng.uniform(0, 50), rng.uniform(0, 50))
        for pred in ("intersects", "within"):
            got = tree.query(q, predicate=pred).tolist()
            bad += got != [i for i in valid if getattr(q, pred)(geoms[i])]
    qs = shapely.creation.polygons(np.array([box_coords() for _ in range(50)]))
    got = tree.query(qs, predicate="intersects")
    want = np.array([(i, j) for i, q in enumerate(qs) for j in valid if q.intersects(geoms[j])]).T
    bad += not (got.shape == want.shape and (got == want).all())
    bad += STRtree([], 10).query(qs, predicate="intersects").shape != (2, 0)
    line = shapely.creation.linestrings(np.array([[0, 0], [10, 0], [10, 10]], float))
    bad += line.project([Point(5, 1), Point(11, 5)]).tolist() != [5.0, 15.0] or line.project(Point(5, 1)) != 5.0
    print("shapely2_compat selfcheck:", "ok" if not bad else f"{bad} mismatches")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
