import pytest

from delta_bt.world.liquids import Liquid, liquid_mesh, load_color_table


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


def test_a_liquid_body_fills_the_cavity_to_its_level(catalogue):
    import trimesh

    beaker = catalogue["beaker"]
    vertices, faces = liquid_mesh(beaker, 60.0)
    body = trimesh.Trimesh(vertices, faces)
    assert body.is_watertight
    level = beaker.liquid_height(60.0)
    assert vertices[:, 2].min() == pytest.approx(beaker.cavity_floor) and vertices[:, 2].max() == pytest.approx(level)
    # 3 % inside the walls: 0.97^2 of the volume, up to the 12-ring, 24-side polygon's own shortfall
    assert abs(body.volume) * 1e6 == pytest.approx(60.0 * 0.97 ** 2, rel=0.04)
    assert liquid_mesh(beaker, 0.0) is None
