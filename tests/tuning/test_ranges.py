import pytest
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.tuning.ranges import PAPER_RANGES, parse_range


def test_paper_ranges_include_borders():
    kd = parse_range(PAPER_RANGES["kd"]).values()
    assert kd.size == 10 and kd[0] == 0.0 and kd[-1] == 0.2
    assert_allclose(parse_range("1:91:10").values(), [1, 11, 21, 31, 41, 51, 61, 71, 81, 91])
    assert list(parse_range("5:5:1").values()) == [5.0]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("91:1:10", "inverted range"),
        ("1:91:0", "count must be at least 1"),
        ("1:91:-3", "count must be at least 1"),
        ("1:91", "expected low:high:count"),
        ("", "expected low:high:count"),
        ("a:91:10", "bounds must be numbers"),
        ("1:91:2.5", "count must be a whole number"),
        ("1:2:1", "a count of 1 needs low == high"),
        ("1:inf:3", "bounds must be finite"),
    ],
)
def test_bad_ranges(text, message):
    with pytest.raises(InputError, match=message) as info:
        parse_range(text, "--kp-range")
    assert "--kp-range" in str(info.value)
