"""Studies that combine estimators, models and analysis (the paper's verification)."""
