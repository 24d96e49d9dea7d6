"""The one place for fgrasp's tolerances (the C++ core defines them; this module re-exports).

``QUALITY_REL_TOL``: the signed quality ``Q^`` is snapped to exactly 0 when
``|Q^| <= QUALITY_REL_TOL * max(1, max_ij |w_ij|)``, and a grasp is force-closed iff ``Q^`` lies
above that band. Facets through the origin (for a contact pair whose wrenches span a hyperplane
through the origin) give ``Q^ = 0`` exactly in theory and ``+-1e-17`` in floating point; the
band makes them count as "not force-closed", deterministically.

``MAX_MAGNITUDE``: friction values, torque scales, contact coordinates and lever arms above it,
and normals or tangents whose norm lies outside ``[1 / MAX_MAGNITUDE, MAX_MAGNITUDE]``, are
rejected with ``ValueError``: beyond it squared norms and hull determinants would overflow in
doubles and the quality would be silently wrong.
"""

from fgrasp._core import MAX_MAGNITUDE, QUALITY_REL_TOL

__all__ = ["QUALITY_REL_TOL", "MAX_MAGNITUDE"]
