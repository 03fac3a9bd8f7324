"""Write tests/slow_tests.txt, the tests that the quick subset (``pytest -m "not slow"``)
leaves out: every test that took ``--over`` seconds or more (setup included) in a full
run's JUnit report.

    python -m pytest -p no:randomly --junitxml=/tmp/junit.xml
    python tests/slow_tests.py /tmp/junit.xml [--over 0.5]

or, from a run of the quick subset, the new slow tests added to the list (``--add``)::

    python -m pytest -m "not slow" -p no:randomly --junitxml=/tmp/junit.xml
    python tests/slow_tests.py /tmp/junit.xml --add

tests/conftest.py marks the listed tests ``slow``; a test marked in its own module stays
so. Regenerate the list when the suite changes much: a new slow test not listed runs in
the quick subset until then (it is not lost, only slower).
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ElementTree
from pathlib import Path

LIST = Path(__file__).with_name("slow_tests.txt")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("junit", type=Path, help="a full run's --junitxml report")
    parser.add_argument("--over", type=float, default=0.5, help="seconds (default 0.5)")
    parser.add_argument(
        "--add",
        action="store_true",
        help="keep the listed tests and add these (a quick subset's run)",
    )
    args = parser.parse_args()
    root = ElementTree.parse(args.junit).getroot()
    slow = []
    for case in root.iter("testcase"):
        if float(case.get("time", 0.0)) >= args.over:
            module = case.get("classname", "").replace(".", "/") + ".py"
            slow.append(f"{module}::{case.get('name')}")
    if args.add and LIST.exists():
        slow += [line for line in LIST.read_text().splitlines() if line and line[0] != "#"]
        slow = list(dict.fromkeys(slow))
    header = (f"# tests of {args.over:g} s or more in a full run on this project's machine "
              f"(tests/slow_tests.py regenerates it)\n")  # fmt: skip
    LIST.write_text(header + "".join(f"{node}\n" for node in sorted(slow)))
    print(f"{LIST}: {len(slow)} tests")


if __name__ == "__main__":
    main()
