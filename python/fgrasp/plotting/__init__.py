"""Figures of the paper. Each module imports matplotlib lazily, inside its functions."""
