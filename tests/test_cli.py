import json
import subprocess
import sys

import pytest
from helpers import SCENES

from delta_bt.cli import main


def test_scene_show_json(capsys):
    assert main(["scene", "show", str(SCENES / "chemical_lab.yaml"), "--json", "--seed", "2"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["seed"] == 2 and "lab_area" in data["locations"]
    names = {o["name"] for o in data["objects"]}
    assert {"cylinder", "blue_beaker", "yellow_flask"} <= names
    for obj in data["objects"]:
        assert {"name", "category", "material", "location", "pose", "liquid"} <= set(obj)
        assert len(obj["pose"]["position"]) == 3


def test_scene_show_text(capsys):
    assert main(["scene", "show", str(SCENES / "tight_shelf.yaml")]) == 0
    out = capsys.readouterr().out
    assert "Place the beaker from the shelf onto the coaster." in out and "transparent" in out
    assert "shelf, coaster" in out


def test_bad_scene_exits_2_with_a_message_and_no_traceback(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text((SCENES / "tight_shelf.yaml").read_text().replace("type: beaker", "type: teapot"))
    assert main(["scene", "show", str(path)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "teapot" in err and "Traceback" not in err


def test_console_script_help_and_bad_scene():
    help_text = subprocess.run([sys.executable, "-m", "delta_bt.cli", "--help"], capture_output=True, text=True)
    assert help_text.returncode == 0 and "scene" in help_text.stdout and "bench" in help_text.stdout
    missing = subprocess.run([sys.executable, "-m", "delta_bt.cli", "scene", "show", "nope.yaml"],
                             capture_output=True, text=True)
    assert missing.returncode == 2 and "nope.yaml: file not found" in missing.stderr


@pytest.mark.parametrize("flag", [[], ["--json"]])
def test_bench_sim_prints_measured_figures(capsys, flag):
    assert main(["bench", "sim", "--checks", "50", "--executions", "2", *flag]) == 0
    out = capsys.readouterr().out
    if flag:
        data = json.loads(out)
        assert data["collision_check_us_median"] > 0 and data["execute_2s_ms_median"] > 0
    else:
        assert "median" in out and " us " in out and " ms " in out



