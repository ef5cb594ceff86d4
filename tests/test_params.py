"""Parameter defaults, TOML round trip and one clear error per bad value."""

from __future__ import annotations

import math

import pytest

from slung import Params, ParamsError


def test_defaults_are_thesis_tables_and_physics_md():
    p = Params()
    assert (p.m, p.l, p.Ixx, p.Iyy, p.Izz, p.I_r) == (2.0, 0.205, 1.25, 1.25, 2.5, 3.36e-3)
    assert (p.k_t, p.k_r, p.g, p.m_L, p.L, p.rho, p.S_L) == (0.95, 0.105, 9.81, 1.0, 2.0, 1.2, 0.8)
    assert (p.b, p.d, p.thrust_max, p.hook_offset) == (3.0e-5, 0.011, 15.0, (0.0, 0.0, -0.1))
    for name, field in Params.model_fields.items():
        is_flag = field.annotation is bool or "bool" in str(field.annotation)
        assert "[" in field.description or is_flag, name
    assert "thesis Table 3.1" in Params.model_fields["Ixx"].description
    assert "assumed" in Params.model_fields["b"].description
    assert p.T_L == pytest.approx(2 * math.pi * math.sqrt(2.0 / 9.81))


def test_toml_round_trip(tmp_path):
    p = Params(m=2.5, hook_offset=(0.01, 0.0, -0.2), load_drag=False)
    path = tmp_path / "p.toml"
    p.save(path)
    assert Params.from_toml(path) == p


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("m", 0.0, "> 0"),
        ("m_L", -1.0, "> 0"),
        ("L", 0.0, "> 0"),
        ("Ixx", -0.1, "> 0"),
        ("Izz", 0.0, "> 0"),
        ("k_t", -0.1, ">= 0"),
        ("k_r", -1.0, ">= 0"),
        ("S_L", -0.5, ">= 0"),
        ("m", math.nan, "finite"),
        ("L", math.inf, "finite"),
        ("thrust_max", 5.0, "cannot hover"),
        ("frobnicate", 1.0, "unknown key"),
    ],
)
def test_bad_values_raise_one_clear_error(field, value, rule):
    with pytest.raises(ParamsError) as info:
        Params(**{field: value})
    msg = str(info.value)
    assert field in msg and rule in msg
    assert "\n" not in msg and "pydantic" not in msg


def test_bad_toml_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("m = -2.0\n")
    with pytest.raises(ParamsError, match="m: must be > 0"):
        Params.from_toml(path)
    path.write_text("m = [oops\n")
    with pytest.raises(ParamsError, match="cannot read"):
        Params.from_toml(path)
