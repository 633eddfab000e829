"""``bench instructions``: the corpus's run sample, each instruction a trial of its own scene."""

import pytest
from eval_fakes import echo_instruction_trial

from delta_bt.errors import ConfigError
from delta_bt.eval import bench_instructions
from delta_bt.eval.methods import TASKS


def test_the_sample_is_the_corpus_entries_marked_run_each_in_a_task_scene():
    pairs = bench_instructions.sample()
    assert len(pairs) >= 20 and {scene for scene, _ in pairs} == set(TASKS)
    assert ("tight_shelf", "Place the beaker from the shelf onto the coaster.") in pairs


def test_each_instruction_runs_as_asked_and_is_reported(tmp_path):
    corpus = tmp_path / "corpus.yaml"
    corpus.write_text('chemical_lab:\n  - {say: "Pour the red cup into the mug.", run: true}\n'
                      '  - {say: "Pick up the mug.", run: true}\n  - {say: "Pick up the beaker."}\n')
    result = bench_instructions.run(str(corpus), seed=4, workers=2, trial_fn=echo_instruction_trial)
    assert [r["instruction"] for r in result["runs"]] == ["Pour the red cup into the mug.", "Pick up the mug."]
    assert [r["success"] for r in result["runs"]] == [True, False] and result["succeeded"] == 1
    text = bench_instructions.report(result)
    assert "scene variation 4" in text and "FAILED (motion)" in text and "succeeded: 1 of 2" in text


def test_a_run_entry_outside_a_task_scene_is_refused(tmp_path):
    corpus = tmp_path / "corpus.yaml"
    corpus.write_text('demo_table:\n  - {say: "Pick up the mug.", run: true}\n')
    with pytest.raises(ConfigError, match=r"'Pick up the mug\.' is marked run: true in scene 'demo_table'"):
        bench_instructions.sample(str(corpus))
