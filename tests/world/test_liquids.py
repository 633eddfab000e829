import pytest

from delta_bt.world.liquids import Liquid, load_color_table


@pytest.fixture(scope="module")
def table():
    return load_color_table()


@pytest.mark.parametrize(("parts", "color"), [
    ({"blue": 50, "yellow": 50}, "green"),
    ({"red": 40, "blue": 60}, "purple"),
    ({"red": 30, "yellow": 30}, "orange"),
    ({"red": 10, "yellow": 10, "blue": 10}, "brown"),
    ({"blue": 80}, "blue"),
    ({}, ""),
])
def test_mixing_table(table, parts, color):
    assert Liquid(dict(parts)).color(table) == color


def test_minor_components_below_the_fraction_do_not_change_the_colour(table):
    # min_fraction is 0.15: 14 % yellow leaves it blue, 16 % makes it green.
    assert Liquid({"blue": 86, "yellow": 14}).color(table) == "blue"
    assert Liquid({"blue": 84, "yellow": 16}).color(table) == "green"


def test_take_is_proportional_and_add_accumulates():
    liquid = Liquid({"blue": 30.0, "yellow": 10.0})
    taken = liquid.take(20.0)
    assert taken == pytest.approx({"blue": 15.0, "yellow": 5.0})
    assert liquid.volume_ml == pytest.approx(20.0)
    liquid.add({"blue": 5.0})
    assert liquid.volumes["blue"] == pytest.approx(20.0)
    assert sum(liquid.take(100.0).values()) == pytest.approx(25.0) and liquid.volume_ml == 0.0


def test_unlisted_mix_uses_the_default(table):
    assert table.mix(frozenset({"green", "purple"})) == table.unlisted_mix
