"""Figures of the paper and of the experiments beyond it. matplotlib (an optional dependency,
``fgrasp[plot]``) is imported only when a figure is drawn, never through pyplot."""
