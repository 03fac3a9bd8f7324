"""Many recordings or gain sets at once, through a concurrent.futures Executor."""
