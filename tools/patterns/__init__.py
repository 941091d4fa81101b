"""Grid patterns in the unfolded wall domain, as plain functions on numpy arrays.

- :mod:`.domain`: the domain polygon with its edge tags; boundary tags of points.
- :mod:`.structured`: triangular (6.2.1-6.2.4), rectangular and brick (7.7) grids.
- :mod:`.sizefield`: size fields (constant, regions, piecewise, image, results) with
  gradient limiting and the point-count estimate.
- :mod:`.unstructured`: boundary points, circle packing 2, attract-and-repel springs.
- :mod:`.voronoi`: clipped Voronoi cells and mesh, centroidal Voronoi (Lloyd).
- :mod:`.hexagons`: hexagons at the thirds of triangles (6.2.2), 2-D or 3-D.
- :mod:`.modify`: inserted triangles, doubled-up hexagons, Voronoi + Delaunay, collapse.
- :mod:`.graph`: merging points, unique edges, faces of a planar graph, Delaunay.
- :mod:`.quality`: the quality report of 7.5.
- :mod:`.model_io`: arrays <-> cellwall models, size fields from command options.

The commands ``cw-grid`` (:mod:`cellwall.tools.grid`) and ``cw-mesh``
(:mod:`cellwall.tools.mesh`) are thin fronts over these. Lengths in metres.
"""
