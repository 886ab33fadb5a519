"""Limits: validation and TOML loading."""

from __future__ import annotations

import pytest

from mintraj import Limits, LimitsError

PAPER = dict(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16, j_t_max=12)


def test_valid_limits_are_floats():
    lim = Limits(**PAPER)
    assert lim.j_r_max == 16.0 and isinstance(lim.j_r_max, float)
    with pytest.raises(AttributeError):
        lim.v_max = 2.0  # frozen


@pytest.mark.parametrize("field", list(PAPER))
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), "fast", True])
def test_bad_values_name_the_field(field, value):
    with pytest.raises(LimitsError, match=f"limit {field} must be"):
        Limits(**{**PAPER, field: value})


def test_from_toml_top_level_and_table(tmp_path):
    f = tmp_path / "l.toml"
    f.write_text("v_max = 1.75\na_r_max = 1.6\na_t_max = 0.8\nj_r_max = 16\nj_t_max = 12\n")
    assert Limits.from_toml(f) == Limits(**PAPER)
    g = tmp_path / "m.toml"
    g.write_text("[loaded]\nv_max = 1\na_r_max = 2\na_t_max = 1\nj_r_max = 4\nj_t_max = 4\n")
    assert Limits.from_toml(g, table="loaded").v_max == 1.0


@pytest.mark.parametrize(
    "text, message",
    [
        ("v_max = 1\n", r"missing limit key\(s\) a_r_max, a_t_max, j_r_max, j_t_max"),
        ("v_max = 1\na_r_max = 2\na_t_max = 1\nj_r_max = 4\nj_t_max = 4\nvmax = 3\n", r"unknown limit key\(s\) vmax"),
        ("v_max = -1\na_r_max = 2\na_t_max = 1\nj_r_max = 4\nj_t_max = 4\n", r"limit v_max must be > 0, got -1\.0"),
        ("v_max = = 1", "is not valid TOML"),
    ],
)
def test_bad_toml(tmp_path, text, message):
    f = tmp_path / "l.toml"
    f.write_text(text)
    with pytest.raises(LimitsError, match=message):
        Limits.from_toml(f)


def test_missing_file_and_table(tmp_path):
    with pytest.raises(LimitsError, match="cannot read limits file"):
        Limits.from_toml(tmp_path / "none.toml")
    f = tmp_path / "l.toml"
    f.write_text("x = 1\n")
    with pytest.raises(LimitsError, match=r"has no table \[loaded\]"):
        Limits.from_toml(f, table="loaded")


def test_replace_validates():
    lim = Limits(**PAPER)
    assert lim.replace(v_max=2.0).v_max == 2.0
    with pytest.raises(LimitsError, match="limit v_max must be > 0, got 0.0"):
        lim.replace(v_max=0)
    with pytest.raises(LimitsError, match="unknown limit 'speed'"):
        lim.replace(speed=1)


def test_limits_are_keyword_only():
    """Five numbers in a row are easy to swap (a_r_max and a_t_max, say)."""
    with pytest.raises(TypeError):
        Limits(1.75, 1.6, 0.8, 16.0, 12.0)
    with pytest.raises(TypeError):
        Limits(1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
    assert Limits(**PAPER).as_dict() == {k: float(v) for k, v in PAPER.items()}
