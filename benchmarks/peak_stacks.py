"""Where a command's memory peaks: run an ``equiroad`` command in this process and, every
10 ms, read its own peak resident memory (VmHWM in ``/proc/self/status``); at each new
peak keep every thread's stack. The last peaks and their stacks are printed at the end
(how the 8 h and 4 kHz peaks of docs/guide/long-records.md were found).

    python benchmarks/peak_stacks.py survey drive.rsp --all --speed-channel speed -o s.csv
    python benchmarks/peak_stacks.py reconstruct drive.rsp --all -o h.drv --report r

The sampling thread costs little, but a peak shorter than 10 ms can be missed: read
the stacks as where the memory was held, and confirm a fix by the benchmark's figure.
"""

from __future__ import annotations

import sys
import threading
import time
import traceback

#: Seconds between samples, and the peaks (with stacks) printed at the end.
_EVERY_S = 0.01
_SHOWN = 6


def _memory_mb() -> tuple[int, int]:
    """(VmRSS, VmHWM) of this process, MB."""
    fields = {}
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(("VmRSS", "VmHWM")):
                fields[line.split(":")[0]] = int(line.split()[1]) // 1024
    return fields["VmRSS"], fields["VmHWM"]


def _stacks(skip: int) -> str:
    """Every thread's innermost frames but the sampler's, one line each."""
    lines = []
    for ident, frame in sys._current_frames().items():
        if ident != skip:
            frames = traceback.extract_stack(frame)[-8:][::-1]
            lines.append(" <- ".join(f"{f.name}:{f.lineno}" for f in frames))
    return "\n   ".join(lines)


def main() -> int:
    peaks: list[tuple[int, str]] = []

    def sample() -> None:
        me = threading.get_ident()
        while True:
            time.sleep(_EVERY_S)
            _, peak = _memory_mb()
            if not peaks or peak > peaks[-1][0]:
                peaks.append((peak, _stacks(me)))

    threading.Thread(target=sample, daemon=True).start()
    sys.argv = ["equiroad", *sys.argv[1:]]
    from equiroad.cli.app import main as equiroad_main

    try:
        code = equiroad_main()
    finally:
        now, peak = _memory_mb()
        print(f"RSS at the end {now} MB, peak {peak} MB", file=sys.stderr)
        for value, where in peaks[-_SHOWN:]:
            print(f"-- {value} MB:\n   {where}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
