"""Gains files: what ``tune -o`` writes, read back with its step; bad values named."""

import json

import pytest

from equiroad.errors import ConfigError
from equiroad.io.gains_file import load_gains, resolve_gains, write_gains


def test_the_tuned_step_comes_back_and_a_given_one_wins(tmp_path):
    path = write_gains(tmp_path / "g.json", {"kp": 30.0, "ki": 1.0, "kd": 0.2, "loop": "implicit",
                                             "dt": 2e-5, "error_pct": 1.5})  # fmt: skip
    assert load_gains(path) == {"kp": 30.0, "ki": 1.0, "kd": 0.2, "loop": "implicit", "dt": 2e-5}
    chosen = resolve_gains(path, kp=10.0, dt=1e-5)
    assert chosen == {"kp": 10.0, "ki": 1.0, "kd": 0.2, "loop": "implicit", "dt": 1e-5}
    assert "dt" not in resolve_gains(None)  # the estimator's default step


@pytest.mark.parametrize(
    ("dt", "says"), [(-1e-5, "above 0"), (0, "above 0"), (5.0, "at most 1"), ("x", "a step in s")]
)
def test_a_bad_step_names_the_file_and_key(tmp_path, dt, says):
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"kp": 25.0, "ki": 0.0, "kd": 0.194, "dt": dt}))
    with pytest.raises(ConfigError, match=f"g.json: key 'dt' must be .*{says}"):
        load_gains(path)


def test_a_whole_cars_gains_file_gives_a_set_per_wheel(tmp_path):
    import json

    from equiroad.errors import ConfigError
    from equiroad.io.gains_file import load_corner_gains

    path = tmp_path / "car.json"
    rows = {"F": {"kp": 91.0, "ki": 0.0, "kd": 0.197}, "R": {"kp": 91.0, "ki": 0.0, "kd": 0.2}}
    path.write_text(json.dumps({"per_wheel": rows, "loop": "explicit", "dt": 1e-5}))
    assert load_corner_gains(path, ("F", "R")) == {"kp": [91.0, 91.0], "ki": [0.0, 0.0],
                                                   "kd": [0.197, 0.2], "loop": "explicit",
                                                   "dt": 1e-5}  # fmt: skip
    path.write_text(json.dumps({"per_wheel": {"F": rows["F"]}}))
    with pytest.raises(ConfigError, match=r"car.json: key 'per_wheel' must give every corner"):
        load_corner_gains(path, ("F", "R"))
    path.write_text(json.dumps({"per_wheel": rows | {"R": {"kp": "fast", "ki": 0, "kd": 0}}}))
    with pytest.raises(ConfigError, match=r"per_wheel R: key 'kp' must be a number"):
        load_corner_gains(path, ("F", "R"))
    path.write_text(json.dumps({"kp": 10.0, "ki": 1.0, "kd": 0.1}))  # one set for all
    assert load_corner_gains(path, ("F", "R"))["kp"] == 10.0
