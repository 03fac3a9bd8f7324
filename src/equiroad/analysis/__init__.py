"""Spectra, metrics and signal checks: pure numerics over float64 arrays."""
