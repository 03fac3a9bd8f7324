"""Figures and reports (matplotlib is imported lazily, Agg backend)."""
