"""Independent exact reference used by the Python test suite.

Nothing here is shared with the engine: wrenches are rebuilt from the vertex list with
``fractions.Fraction`` (``wrenches``), positive spanning is decided by an exact simplex
plus exact rank (``exact_lp``), and test parts and finger sets come from seeded
generators (``polygons``). The engine decides positive spanning by determinant signs of
wrench pairs and triples; this package never forms a determinant of a wrench triple, so
the two cannot share a mistake.
"""
