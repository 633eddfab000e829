"""``bench skills``: the matrix of skills × objects × locations, each cell an instruction run over seeds."""

import json

import pytest
from eval_fakes import juice_fails_trial

from delta_bt.errors import ConfigError
from delta_bt.eval import bench_skills


def test_the_cells_are_every_pick_every_place_that_fits_and_every_pour_into_a_container():
    shelf = bench_skills.cells_of("tight_shelf")
    assert [(c.skill, c.object, c.location) for c in shelf] == [
        ("pick", "beaker", "shelf"), ("place", "beaker", "coaster"), ("pick", "cola_bottle", "shelf"),
        ("place", "cola_bottle", "coaster"), ("pick", "juice_bottle", "shelf"), ("place", "juice_bottle", "coaster")]
    lab = bench_skills.cells_of("chemical_lab")
    pours = {(c.object, c.instruction) for c in lab if c.skill == "pour"}
    # the three holding liquid, each into the four other containers (the mug and the empty cylinder too)
    assert len(pours) == 12 and ("red_cup", "Pour the red cup into the cylinder.") in pours
    assert {c.location for c in lab if c.skill == "pour" and c.object == "red_cup"} == {
        "blue_beaker", "cylinder", "mug", "yellow_flask"}  # a pour's cell is named by its container
    assert not any(c.object == "mug" for c in lab if c.skill == "pour")  # empty: nothing to pour
    grocery = bench_skills.cells_of("grocery_stocking")
    colas = tuple(c.instruction for c in grocery if c.skill == "pick" and c.object.startswith("cola"))
    assert colas == ("Pick up the first cola bottle.", "Pick up the cola bottle 2.")
    for cell in shelf + lab + grocery:  # every instruction plans in its scene as written
        assert bench_skills._refusal(cell) == "", cell.instruction


def test_an_object_fits_where_its_footprint_can_stand_whole():
    assert bench_skills.fits(0.036, (0.1, 0.1, 0.005))  # the juice bottle on the 100 mm coaster
    assert not bench_skills.fits(0.07, (0.1, 0.1, 0.005))  # a mug with its handle: 140 mm
    assert bench_skills.phrase("cola_bottle", ["cola_bottle", "cola_bottle_2"]) == "first cola bottle"
    assert bench_skills.phrase("cola_bottle_2", ["cola_bottle", "cola_bottle_2"]) == "cola bottle 2"
    assert bench_skills.phrase("red_cup", ["red_cup", "red_cup_holder"]) == "red cup"


def test_each_cell_is_run_over_the_seeds_and_summarised(tmp_path):
    result = bench_skills.run(seeds=3, seed=7, scene="grocery_stocking", skill="pick", workers=2,
                              plot_path=str(tmp_path / "skills.png"), trial_fn=juice_fails_trial)
    cells = {c["object"]: c for c in result["cells"]}
    assert set(cells) == {"cola_bottle", "cola_bottle_2", "glass_bottle", "juice_bottle"}
    assert cells["cola_bottle_2"]["trials"] == 3 and cells["cola_bottle"]["trials"] == 3
    assert cells["juice_bottle"]["success_rate"] == 0.0 and cells["glass_bottle"]["success_rate"] == 1.0
    (why, count), = cells["juice_bottle"]["failures"].items()
    assert count == 3 and why.startswith("motion at plan / (pick juice_bottle l): 13 tries failed")
    assert why.endswith("…") and len(why) < 220 and "divid…" not in why  # cut at a word
    assert cells["juice_bottle"]["failed_seeds"] == [7, 8, 9] and cells["glass_bottle"]["failed_seeds"] == []
    assert result["trials"] == 12 and result["overall"] == 0.75
    assert result["lowest_cell"] == 0.0 and result["seeds"] == [7, 8, 9]
    assert (tmp_path / "skills.png").stat().st_size > 1000
    json.dumps(result)
    text = bench_skills.report(result)
    assert "pick juice_bottle at staging_area: 0 % of 3" in text and "3 x motion at" in text
    assert "failed at seeds 7, 8, 9" in text


def test_an_unknown_scene_or_skill_names_the_valid_ones():
    with pytest.raises(ConfigError, match="--scene: unknown scene 'kitchen'; valid: all, tight_shelf"):
        bench_skills.run(scene="kitchen")
    with pytest.raises(ConfigError, match="--skill: unknown skill 'wipe'; valid: all, pick, place, pour"):
        bench_skills.run(skill="wipe")
