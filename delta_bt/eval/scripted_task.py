"""``delta-bt scripted-task`` / ``make demo``: a whole chemical-lab task in the simulator, hand-scripted.

Pours the blue and the yellow container into the target cylinder, puts each back, and checks
that the cylinder holds green liquid with little spilled. Motions are scripted
(:mod:`delta_bt.eval.scripted`) on the simulator's ground-truth poses: SIMULATION ONLY, with no
planner or perception in the loop.
"""

from __future__ import annotations

import time

from delta_bt import config
from delta_bt.eval.scripted import ScriptedRobot
from delta_bt.motion.ik import ToolIK
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.world.scene import load_scene

SCENE = config.CONFIG_ROOT / "scenes" / "chemical_lab.yaml"
#: Most liquid (mL) the demo may spill and still count as a success.
MAX_SPILL_ML = 10.0


def main(seed: int | None = None) -> int:
    """Run the demo; prints each step. Returns 0 on success, 1 when the task failed."""
    scene = load_scene(SCENE, seed)
    sim = KinematicSimulator(scene)
    robot = ScriptedRobot(sim, ToolIK(sim.robot))
    target = "cylinder"
    wanted = scene.spec.task.parameters.get("color", "green")
    print(f"delta-bt scripted-task (scripted simulation): '{scene.instruction(color=wanted)}'")
    started = time.perf_counter()
    for source, side in (("blue_beaker", 1.0), ("yellow_flask", -1.0)):
        obj = sim.object(source)
        home = obj.T_world_object.copy()
        print(f"  pick {source} ({obj.type}, {obj.liquid.volume_ml:.0f} mL {obj.liquid.color(scene.colors)})")
        robot.pick(source)
        print(f"  pour {source} into {target}")
        robot.pour_into(target, side=side)
        print(f"  place {source} back")
        robot.place(home)
        cylinder = sim.object(target)
        print(f"    {target}: {cylinder.liquid.volume_ml:.1f} mL {sim.liquid_color(target) or 'empty'}")
    color, spilled = sim.liquid_color(target), sim.state.spilled_ml
    success = color == wanted and spilled <= MAX_SPILL_ML
    print(f"result: {target} holds {sim.object(target).liquid.volume_ml:.1f} mL of {color or 'nothing'}, "
          f"{spilled:.1f} mL spilled; {sim.state.time:.1f} s simulated in {time.perf_counter() - started:.1f} s wall")
    print("SUCCESS" if success else f"FAILED (wanted {wanted}, at most {MAX_SPILL_ML:g} mL spilled)")
    return 0 if success else 1
