"""The instruction corpus's sample (the entries marked ``run: true``) run on the simulated robot:
each is planned by the rules backend, compiled, run in its scene and judged by its own goal, and
every one must succeed. Slow (about six minutes on two cores): ``make test-slow``, which CI runs
after ``make test``."""

import pytest

from delta_bt.eval import bench_instructions


@pytest.mark.slow
def test_every_instruction_of_the_sample_succeeds_in_the_simulator():
    result = bench_instructions.run(seed=0, workers=2)
    failures = [f"{row['instruction']} ({row['scene']}): {row['category']} at {row['node']}: {row['reason'][:200]}"
                for row in result["runs"] if not row["success"]]
    assert not failures, f"{len(failures)} of {result['total']} failed:\n" + "\n".join(failures)
