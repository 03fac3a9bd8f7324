"""The equiroad command line (typer)."""
