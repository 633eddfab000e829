"""The ``delta-bt bench`` registry: each benchmark's module in :mod:`delta_bt.eval`, its help and
its options (data only: the command line is built from it and imports a module when it runs)."""

#: bench name -> (module in delta_bt.eval, help, its options: (flag, type, default, help)); each
#: option is passed to the module's ``run()`` under its own name.
BENCHES = {
    "sim": ("bench_sim", "simulator: collision check and 2 s trajectory execution",
            (("--scene", str, None, "scene YAML (default: chemical_lab)"),
             ("--checks", int, 2000, "collision checks timed"), ("--executions", int, 15, "2 s runs timed"))),
    "planning": ("bench_planning", "language front end per instruction; grounded search vs Fast Downward and pyperplan",
                 (("--max-objects", int, 10, "largest grocery problem (objects) of the planner comparison"),
                  ("--repeats", int, 5, "repeats of the grounded search per problem"),
                  ("--corpus", str, None, "instruction corpus the language front end is timed over "
                                          "(default: tests/planning/instructions.yaml)"))),
    "instructions": ("bench_instructions", "the instruction corpus's run: true sample on the simulated robot",
                     (("--corpus", str, None, "instruction corpus (default: tests/planning/instructions.yaml)"),
                      ("--seed", int, 0, "scene variation"), ("--workers", int, 2, "runs in parallel"))),
    "skills": ("bench_skills", "the skill matrix: pick, place and pour on every object and place, over seeds",
               (("--seeds", int, 10, "scene variations per cell"), ("--seed", int, 5000, "first scene variation"),
                ("--scene", str, "all", "one task scene, or all"), ("--skill", str, "all", "pick, place, pour or all"),
                ("--workers", int, 2, "trials run in parallel"), ("--plot-path", str, "skills.png", "PNG to write"))),
    "motion": ("bench_motion", "global planning, IK and last-inch tracking over seeded queries",
               (("--queries", int, 100, "seeded queries per scene"), ("--seed", int, 0, "seed of the queries"))),
    "perception": ("bench_perception", "depth, segmentation and 6D pose accuracy over seeded views",
                   (("--seeds", int, 4, "seeded variations of each scene"),)),
    "sensitivity": ("bench_sensitivity", "task success against the learned-stereo error scale (0 to 4x)",
                    (("--trials", int, 3, "trials per task and scale"), ("--seed", int, 2000, "first scene seed"),
                     ("--workers", int, 2, "trials run in parallel"),
                     ("--plot-path", str, "sensitivity.png", "PNG to write"))),
    "tick": ("bench_tick", "per-tick cost of the compiled trees against bare py_trees",
             (("--ticks", int, 2000, "ticks timed per tree"),)),
    "demo": ("bench_demo", "demonstration parsing: time per frame, trajectory errors",
             (("--seed", int, 1, "seed of the recorded demonstrations"),)),
    "halting": ("bench_halting", "halt latency: request to arm still, over runs halted at random moments",
                (("--trials", int, 20, "runs halted"), ("--seed", int, 0, "seed of the moments"),
                 ("--latest", float, 8.0, "latest moment (s after the first tick)"))),
    "viewer": ("bench_viewer", "tick-rate cost of an attached live viewer against none",
               (("--ticks", int, 200, "ticks per measured block"),)),
}
