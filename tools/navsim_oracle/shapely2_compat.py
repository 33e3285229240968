"""The few Shapely 2 functions that NAVSIM's scoring path calls, on top of
Debian 12's Shapely 1.8.5 (same GEOS library, so the same predicates).

NAVSIM (commit 0a380a9) is written against the Shapely 2 API; on its scoring
path (pdm_score -> PDMSimulator, PDMScorer, PDMObservation, PDMOccupancyMap /
PDMDrivableMap, PDMPath, pdm_scorer_utils) it uses exactly:

  * ``shapely.creation.polygons(coords)``: coords (..., M, 2) -> object
    array (...) of Polygons (pdm_array_representation, pdm_observation);
  * ``shapely.creation.linestrings(coords)``: (M, 2) -> LineString (pdm_path);
    the line's ``project`` is then called with a *list of points*
    (PDMPath.project -> ``LineString.project([p0, p1])``), which Shapely 2
    vectorises (``line_locate_point``); Shapely 1.8 does not;
  * ``from shapely import Point, LineString, Polygon, creation`` (top-level
    names, pdm_scorer, pdm_scorer_utils);
  * ``shapely.strtree.STRtree(geoms, node_capacity)`` and
    ``tree.query(geom_or_array, predicate=...)`` returning *integer
    indices*: a 1-D array for one geometry, a (2, n) array [input index,
    tree index] for an array of geometries (PDMOccupancyMap.query /
    .intersects, PDMDrivableMap.is_in_layer). Shapely 1.8's STRtree takes
    ``items`` as its second positional argument and returns geometries, so
    it is replaced.
  * ``shapely.vectorized.contains`` and ``shapely.ops.substring`` exist in
    1.8 with the same meaning and are left alone.

Semantics kept from Shapely 2:
  * STRtree.query: candidates are the tree geometries whose envelope
    intersects the input's envelope (GEOS STRtree, via 1.8's
    ``query_items``); with a predicate, a candidate is kept when
    ``predicate(input, tree_geometry)`` holds (e.g. "within":
    ``input.within(tree_geom)``), evaluated by GEOS through Shapely 1.8.
    None and empty tree geometries are never returned. Results are sorted
    ascending (by input index, then tree index), as Shapely 2 returns them.
    NAVSIM's uses are order-independent anyway (NC/TTC/TLC take minima and
    each token appears once per query; is_in_layer tests membership).
  * Only the predicates NAVSIM uses ("intersects", "within") and None are
    accepted; anything else raises, so an unsupported use cannot pass
    silently.

Install with ``install()`` before importing any NAVSIM module.
"""
import sys
import types
import warnings

import numpy as np
import shapely
import shapely.geometry
import shapely.strtree
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

_Shapely18STRtree = shapely.strtree.STRtree

_PREDICATES = {
    None: None,
    "intersects": lambda a, b: a.intersects(b),
    "within": lambda a, b: a.within(b),
}


class LineString2(LineString):
    """A LineString whose ``project`` accepts an array of points (Shapely 2
    ``line_locate_point`` broadcasting) and otherwise behaves as 1.8's."""

    def project(self, other, normalized=False):
        if isinstance(other, BaseGeometry):
            return LineString.project(self, other, normalized)
        return np.array([LineString.project(self, p, normalized) for p in other], dtype=np.float64)


def _per_geometry(coords, make, name):
    """An object array of make(coords[idx]) over the leading axes of a
    (..., M, 2) coordinate array (a 0-d input gives one geometry)."""
    coords = np.asarray(coords, dtype=np.float64)
    if coords.ndim < 2 or coords.shape[-1] != 2:
        raise NotImplementedError(f"shapely2_compat.{name}: expects a (..., M, 2) coordinate array")
    lead = coords.shape[:-2]
    if not lead:
        return make(coords)
    result = np.empty(lead, dtype=object)
    for idx in np.ndindex(*lead):
        result[idx] = make(coords[idx])
    return result


def polygons(geometries, holes=None, indices=None, out=None, **kwargs):
    """shapely.creation.polygons for the form NAVSIM uses: a coordinate array
    (..., M, 2) of shells without holes -> object array (...) of Polygons."""
    if holes is not None or indices is not None or out is not None or kwargs:
        raise NotImplementedError("shapely2_compat.polygons: only polygons(coords) is provided")
    return _per_geometry(geometries, Polygon, "polygons")


def linestrings(coords, y=None, z=None, indices=None, out=None, **kwargs):
    """shapely.creation.linestrings for a coordinate array (..., M, 2)."""
    if y is not None or z is not None or indices is not None or out is not None or kwargs:
        raise NotImplementedError("shapely2_compat.linestrings: only linestrings(coords) is provided")
    return _per_geometry(coords, LineString2, "linestrings")


class STRtree:
    """Shapely 2's STRtree interface (indices, predicates) over GEOS's STRtree
    as exposed by Shapely 1.8."""

    def __init__(self, geoms, node_capacity=10):
        arr = np.empty(len(geoms), dtype=object)
        for i, g in enumerate(geoms):
            arr[i] = g
        self.geometries = arr
        self.node_capacity = node_capacity
        keep = [i for i, g in enumerate(arr) if g is not None and not g.is_empty]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # 1.8's notice that `items` goes away in 2.0
            self._tree = _Shapely18STRtree([arr[i] for i in keep], items=keep, node_capacity=node_capacity) if keep else None

    def __len__(self):
        return len(self.geometries)

    def _query_one(self, geom, predicate):
        if geom is None or self._tree is None or geom.is_empty:
            return []
        test = _PREDICATES[predicate]
        found = sorted(self._tree.query_items(geom))
        if test is None:
            return found
        return [i for i in found if test(geom, self.geometries[i])]

    def query(self, geometry, predicate=None, distance=None):
        if predicate not in _PREDICATES:
            raise NotImplementedError(f"shapely2_compat.STRtree.query: predicate {predicate!r} is not provided")
        if distance is not None:
            raise NotImplementedError("shapely2_compat.STRtree.query: distance is not provided")
        if geometry is None or isinstance(geometry, BaseGeometry):
            return np.array(self._query_one(geometry, predicate), dtype=np.intp)
        geoms = np.asarray(geometry, dtype=object)
        if geoms.ndim == 0:
            return np.array(self._query_one(geoms.item(), predicate), dtype=np.intp)
        if geoms.ndim != 1:
            raise NotImplementedError("shapely2_compat.STRtree.query: expects one geometry or a 1-D array")
        pairs = [(i, j) for i, g in enumerate(geoms) for j in self._query_one(g, predicate)]
        if not pairs:
            return np.zeros((2, 0), dtype=np.intp)
        return np.array(pairs, dtype=np.intp).T


_installed = False


def install():
    """Expose the functions above under their Shapely 2 names."""
    global _installed
    if _installed:
        return
    if not shapely.__version__.startswith("1.8"):
        raise RuntimeError(f"shapely2_compat is written for Shapely 1.8, found {shapely.__version__}")
    creation = types.ModuleType("shapely.creation")
    creation.__doc__ = "Shapely 2 creation functions used by NAVSIM (tools/navsim_oracle/shapely2_compat.py)"
    creation.polygons = polygons
    creation.linestrings = linestrings
    sys.modules["shapely.creation"] = creation
    shapely.creation = creation
    shapely.strtree.STRtree = STRtree
    shapely.STRtree = STRtree
    shapely.Point = Point
    shapely.LineString = LineString
    shapely.Polygon = Polygon
    _installed = True
