"""File formats: readers and writers behind one validated, atomic interface."""
