"""Reports from results rows: Table I's layout, the failure breakdown, the chart, the README."""

import io

from delta_bt.eval.campaign import write_rows
from delta_bt.eval.methods import STUDY
from delta_bt.eval.report import chart, markdown, readme_section, update_readme
from delta_bt.eval.trial import TrialRecord


def _row(task, method, ablation, trial, category=""):
    return TrialRecord(task, method, ablation, trial, trial, not category, category, "node" if category else "",
                       "why" if category else "", "simulated_vlm", 2, 0, 6, 0.5, 0.1, 1.0, 2.0, 3.0, 3.7).row()


def _study():
    rows = []
    for method, ablation in STUDY:
        for task in ("tight_shelf", "chemical_lab", "grocery_stocking"):
            rows += [_row(task, method, ablation, 0), _row(task, method, ablation, 1, "motion" if
                                                                             task == "chemical_lab" else "")]
    rows.append(_row("grocery_stocking", "yodo", "none", 2, "spill"))
    return rows


def test_the_table_is_laid_out_like_table_one():
    lines = markdown(_study()).splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("| Method |"))
    assert lines[header] == ("| Method | Depth | 6D pose | Collision checking | Plan refinement | Plan search | "
                             "Task 1: tight shelf | Task 2: chemical lab | Task 3: grocery stocking | Paper |")
    body = lines[header + 2:header + 2 + len(STUDY)]
    assert [line.split(" | ")[0] for line in body] == [
        "| (1) raw depth", "| (2) no 6D pose (position)", "| (3) no refinement, no search",
        "| (4) refinement, no search", "| **Ours**", "| ClearGrasp", "| YODO"]
    assert body[0] == "| (1) raw depth | raw | ✓ | ✓ | ✓ | ✓ | 100 % (2/2) | 50 % (1/2) | 100 % (2/2) | 60/30/20 |"
    assert body[2].startswith("| (3) no refinement, no search | ✓ | ✓ | ✓ |  |  |")
    assert body[4].endswith("| 100/80/70 |")
    assert body[6] == "| YODO | ✓ | category |  | ✓ | ✓ | 100 % (2/2) | 50 % (1/2) | 67 % (2/3) | – |"
    breakdown = lines.index("Failures by category (trials):")
    assert "| YODO | – | motion 1 | spill 1 |" in lines[breakdown:]


def test_rows_of_another_planner_are_named_and_missing_tasks_left_out():
    rows = [_row("tight_shelf", "ours", "none", 0), {**_row("tight_shelf", "ours", "none", 0), "planner": "openai"},
            _row("tight_shelf", "ours", "none", 1)]
    text = markdown(rows)
    assert "| **Ours** | ✓ | ✓ | ✓ | ✓ | ✓ | 100 % (2/2) | 100/80/70 |" in text
    assert "| **Ours [openai]** | ✓ | ✓ | ✓ | ✓ | ✓ | 100 % (1/1) | 100/80/70 |" in text
    assert "chemical lab" not in text


def test_the_chart_is_a_png_with_a_panel_per_task():
    from matplotlib.image import imread

    one = imread(io.BytesIO(chart([_row("tight_shelf", "ours", "none", 0)])))
    three = imread(io.BytesIO(chart(_study())))
    assert one.ndim == 3 and three.shape[1] > 2 * one.shape[1]


def test_the_readme_section_is_inserted_then_replaced_in_place(tmp_path):
    write_rows(tmp_path / "results.csv", _study())
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\n## Status\n\nbuilt\n\n## Commands\n\nlist\n")
    section = readme_section(tmp_path, ["delta-bt eval --task all --method all --trials 2 --out results"], "results")
    update_readme(readme, section)
    text = readme.read_text()
    assert text.startswith("# x\n\n## Status\n\nbuilt\n\n## Results\n") and text.endswith("## Commands\n\nlist\n")
    assert "![success rates and failure breakdown](results/results.png)" in text
    assert "2 to 3 seeded trial(s) per task and row" in " ".join(text.split())
    update_readme(readme, section)
    assert readme.read_text() == text
    other = readme_section(tmp_path, ["delta-bt eval --task tight_shelf --trials 1 --out results"], "results")
    update_readme(readme, other)
    again = readme.read_text()
    assert "--task tight_shelf --trials 1" in again and "--method all --trials 2" not in again
    assert again.count("## Results") == 1 and again.startswith("# x\n\n## Status\n\nbuilt\n\n## Results\n")
    assert again.endswith("## Commands\n\nlist\n")
