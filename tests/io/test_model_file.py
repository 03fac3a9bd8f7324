import pytest

from equiroad.errors import ConfigError
from equiroad.io.model_file import load_model
from equiroad.models.quarter_car import QuarterCar

GOOD = """[quarter_car]
unsprung_mass = 50
sprung_mass = 400.0
tyre_stiffness = 138200
tyre_damping = 220
suspension_stiffness = 19300
suspension_damping = 2500
"""


def test_load_paper_model(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(GOOD)
    assert load_model(path) == QuarterCar.paper()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (GOOD.replace("tyre_damping = 220\n", ""), r"\[quarter_car\]: missing key 'tyre_damping'"),
        (GOOD + "bump_stop = 1\n", "unknown key 'bump_stop'"),
        (GOOD.replace("= 400.0", '= "heavy"'), "key 'sprung_mass' must be a number"),
        (GOOD.replace("= 138200", "= 0"), "key 'tyre_stiffness' must be positive"),
        (GOOD.replace("= 2500", "= -1"), "key 'suspension_damping' must not be negative"),
        (
            GOOD.replace("[quarter_car]", "[car]"),
            r"missing \[quarter_car\] \(or \[golden_car\], \[half_car\], \[full_car\]\) table",
        ),
        ("[quarter_car\n", "invalid TOML"),
    ],
)
def test_errors_name_file_and_key(tmp_path, text, message):
    path = tmp_path / "car.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as info:
        load_model(path)
    assert "car.toml" in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such model file"):
        load_model(tmp_path / "none.toml")


def test_a_one_model_command_checks_and_names_the_channel_tables(tmp_path):
    """``load_model`` (simulate, verify, tune) checks every table, and says which channel
    tables it does not use; a bad one is an error even there."""
    import warnings

    from equiroad.errors import ConfigError, InputWarning
    from equiroad.io.model_file import load_model

    text = (
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
    )
    path = tmp_path / "car.toml"
    path.write_text(text + "[quarter_car.FL]\nsprung_mass = 450.0\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = load_model(path)
    assert model.sprung_mass == 400.0
    assert [w.category for w in caught] == [InputWarning] and "(FL)" in str(caught[0].message)
    path.write_text(text + "[quarter_car.FL]\nsprung_mass = -1.0\n")
    with pytest.raises(
        ConfigError, match=r"\[quarter_car.FL\]: key 'sprung_mass' must be positive"
    ):
        load_model(path)
