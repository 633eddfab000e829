import json

from helpers import SCENES

from delta_bt.cli import main

LAB = str(SCENES / "chemical_lab.yaml")


def test_plan_json_and_pddl_out_validate_independently(tmp_path, capsys, domain):
    out = tmp_path / "pddl"
    assert main(["plan", "Can you make green liquid in the cylinder?", "--scene", LAB, "--json",
                 "--pddl-out", str(out)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["success"] and report["plan"][0] == "(face lab_area home)"
    assert report["skeleton"][:2] == ["Pick(blue_beaker)", "Pour(blue_beaker, cylinder)"]
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "plan.pddl", "problem.pddl"]
    plan_lines = (out / "plan.pddl").read_text().splitlines()
    assert plan_lines == report["plan"]
    # The written files are complete PDDL: parse them back and validate with unified-planning.
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import PlanValidator

    reader = PDDLReader()
    problem = reader.parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    plan = reader.parse_plan(problem, str(out / "plan.pddl"))
    with PlanValidator(problem_kind=problem.kind) as validator:
        assert validator.validate(problem, plan).status.name == "VALID"


def test_plan_text_marks_inserted_actions(capsys):
    assert main(["plan", "Place the beaker from the shelf onto the coaster.", "--scene",
                 str(SCENES / "tight_shelf.yaml")]) == 0
    out = capsys.readouterr().out
    assert "Face(shelf)" in out and "(inserted by the search)" in out and "(pick beaker shelf)" in out


def test_plan_bad_instruction_exits_2(capsys):
    assert main(["plan", "Sing a song", "--scene", LAB]) == 2
    assert "'sing' is not a verb it knows" in capsys.readouterr().err


def test_failing_plan_exits_1_and_explains(tmp_path, capsys):
    replies = tmp_path / "r.jsonl"
    replies.write_text(json.dumps({"reply": "1. Place(cylinder, lab_area)"}) + "\n")
    assert main(["plan", "x", "--scene", LAB, "--planner", "replay", "--replay", str(replies), "--explain",
                 "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert not report["success"] and report["explanation"]["failure"]["action"] == "Place(cylinder, lab_area)"
    index = report["explanation"]["failure"]["index"]
    assert report["explanation"]["searched"][index - 1].endswith("Place(cylinder, lab_area)")
    assert "holding cylinder" in report["explanation"]["failure"]["unmet"]
    assert "handempty" in report["explanation"]["failure"]["state"]


def test_explain_shows_index_unmet_precondition_and_state(tmp_path, capsys):
    plan = tmp_path / "plan.txt"
    plan.write_text("1. Face(lab_area)\n2. Pick(mug)\n")
    assert main(["explain", str(plan), "--scene", LAB]) == 1
    out = capsys.readouterr().out
    assert "  1. (face lab_area home)" in out
    assert "action 2 fails: Pick(mug): unmet precondition (saved mug), (mapped lab_area)" in out
    assert "state before it: " in out and "(facing lab_area)" in out
    plan.write_text("1. Face(lab_area)\n2. LookFor(mug)\n3. Pick(mug)\n")
    assert main(["explain", str(plan), "--scene", LAB, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["executable"]


def test_bench_planning_json(capsys):
    assert main(["bench", "planning", "--max-objects", "2", "--repeats", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result["paper_tasks_ms"]) == {"tight_shelf", "chemical_lab", "grocery_stocking"}
    assert [row["objects"] for row in result["sizes"]] == [1, 2]
    for row in result["sizes"]:
        assert row["grounded_ms"] > 0 and row["fast_downward_ms"] > 0 and row["grounded_len"] > 0
        assert row["fast_downward_len"] and row["pyperplan_len"]
    assert result["parse_instructions"] >= 200 and 0 < result["parse_ms_median"] <= result["parse_ms_max"]


def test_bench_planning_names_a_missing_or_bad_corpus(tmp_path, capsys):
    assert main(["bench", "planning", "--max-objects", "1", "--repeats", "1", "--corpus",
                 str(tmp_path / "none.yaml")]) == 2
    assert "none.yaml: instruction corpus not found; pass --corpus FILE" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("tight_shelf:\n  - {goal: []}\n")
    assert main(["bench", "planning", "--max-objects", "1", "--repeats", "1", "--corpus", str(bad)]) == 2
    assert "bad.yaml:2: key 'tight_shelf[0]': an entry needs say: <instruction>" in capsys.readouterr().err
