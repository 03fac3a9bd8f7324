"""What the commands do, as library functions: read files, run the numerics, write
results. The command line (:mod:`equiroad.cli`) only parses options, calls one of these
and renders what it returns."""

from equiroad.workflows.reconstruction import (
    ChannelResult,
    RecordingReconstruction,
    reconstruct_recording,
)

__all__ = ["ChannelResult", "RecordingReconstruction", "reconstruct_recording"]
