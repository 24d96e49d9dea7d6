"""The quality tolerances, by their earlier module name; `fgrasp.constants` holds them all."""

from fgrasp.constants import MAX_MAGNITUDE, QUALITY_REL_TOL

__all__ = ["QUALITY_REL_TOL", "MAX_MAGNITUDE"]
