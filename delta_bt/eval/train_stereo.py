"""``delta-bt train-stereo``: train the stereo refinement network of the ``sim_learned_stereo``
stand-in (:mod:`delta_bt.perception.stereo_net`) on the simulator's renders.

The renderer's truth is the training label here (SIMULATION ONLY, as a synthetic training set is
made; the robot side only ever loads the trained weights). Views: the robot's camera in seeded
variations of the three task scenes (seeds from :data:`TRAIN_SEEDS`, never used by the tests,
benchmarks or the committed evaluation), looking at their locations as LookFor does and at their
objects from random sides, heights and distances; and the demonstration camera of ``delta-bt demo
record`` with every catalogue object and the hand (a fifth of the views). Each example is the
network's input (the left image and the dense matcher's disparity), the true disparity of the
first surface and the true transparency mask, at the network's resolution.

Training: Adam, L1 on the disparity (glass pixels weighted 4 times, where the network must correct
the matcher) plus binary cross-entropy on transparency (glass pixels weighted 4 times: they are a
small share), random crops, seeded.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.arguments import natural, positive

#: Scene variations used for training only.
TRAIN_SEEDS = (20000, 30000)
SCENES = ("tight_shelf", "chemical_lab", "grocery_stocking")
VIEWS_PER_SCENE = 4
DEMO_SHARE = 0.2
CROP = (144, 192)
GLASS_WEIGHT = 4.0
#: Glass is a small share of the pixels: its transparency errors weigh this much more.
POSITIVE_WEIGHT = 4.0


def _look(point: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A camera pose looking at ``point`` from the robot's side: back, up and sideways at random."""
    from delta_bt.eval.bench_motion import look_at

    toward = point[:2] / max(np.linalg.norm(point[:2]), 1e-9)
    side = np.array([-toward[1], toward[0]])
    eye = point + np.array([*(-toward * rng.uniform(0.18, 0.45) + side * rng.uniform(-0.15, 0.15)),
                            rng.uniform(0.1, 0.35)])
    return look_at(eye, point)


def robot_views(rng: np.random.Generator, count: int):
    """``count`` robot-camera views: (left, right, K, baseline, true depth, transparent mask)."""
    from delta_bt.bt.views import view_pose
    from delta_bt.eval.session import OpenedWorld
    from delta_bt.motion.ik import IKError, ToolIK
    from delta_bt.world.scene import load_scene

    made = 0
    while made < count:
        name = SCENES[int(rng.integers(len(SCENES)))]
        seed = int(rng.integers(*TRAIN_SEEDS))
        scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{name}.yaml", seed)
        opened = OpenedWorld()
        world = opened(scene, seed)
        sim = opened.truth.sim
        ik = ToolIK(sim.robot)
        for _ in range(VIEWS_PER_SCENE):
            if rng.random() < 0.4:
                loc = list(scene.locations.values())[int(rng.integers(len(scene.locations)))]
                T = view_pose(sim.robot, loc) @ geo.transform(geo.rotvec_to_matrix(rng.normal(0, np.radians(4), 3)),
                                                              rng.normal(0.0, 0.03, 3))
            else:
                obj = list(scene.objects.values())[int(rng.integers(len(scene.objects)))]
                point = obj.T_world_object[:3, 3] + [0.0, 0.0, rng.uniform(0.2, 0.8) * obj.model.height]
                T = _look(point, rng)
            try:
                sim.state.q = ik.solve(T, sim.robot.named("home"))
            except IKError:
                continue
            frame = world.camera.capture()
            render = opened.truth.camera.last_left
            yield frame.left, frame.right, frame.K, frame.baseline, render.true_depth, render.transparent
            made += 1
            if made >= count:
                return


def demo_views(rng: np.random.Generator, count: int):
    """``count`` views of the demonstration camera, each a random frame of a random recording."""
    from delta_bt.sim.demo_recorder import prepare
    from delta_bt.world.objects import load_catalogue

    objects = list(load_catalogue())
    for _ in range(count):
        skill = ("pick", "place", "pour")[int(rng.integers(3))]
        rec = prepare(skill, objects[int(rng.integers(len(objects)))], int(rng.integers(1 << 30)))
        drawn, _, _ = rec.frame(int(rng.integers(len(rec.tools))))
        left = rec.renderer.render(rec.T_left, drawn, rec.objects)
        right = rec.renderer.render(rec.T_right, drawn, rec.objects)
        cam = rec.renderer.camera
        yield left.rgb, right.rgb, cam.K, cam.baseline, left.true_depth, left.transparent


def example(left, right, K, baseline, true_depth, glass) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(network input, true disparity (NaN where no surface), transparency) at the network's resolution."""
    import cv2

    from delta_bt.perception.image_stereo import ImageStereo
    from delta_bt.perception.stereo_net import DISPARITY_SCALE, factor, network_input

    grey = [cv2.cvtColor(im, cv2.COLOR_RGB2GRAY) for im in (left, right)]
    x = network_input(left, ImageStereo().disparity(*grey))
    k = factor(left.shape[1])
    h, w = x.shape[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        disparity = np.where(np.isfinite(true_depth), float(K[0, 0]) * baseline / true_depth, np.nan)
    target = cv2.resize(np.nan_to_num(disparity, nan=-1.0).astype(np.float32), (w, h),
                        interpolation=cv2.INTER_NEAREST) / k / DISPARITY_SCALE
    target[target < 0] = np.nan
    mask = cv2.resize(glass.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST)
    return x.astype(np.float16), target.astype(np.float16), mask


def generate(count: int, out: str | Path, seed: int = 0, progress=None) -> Path:
    """Render ``count`` examples into ``out`` (one ``.npz`` per example)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    demos = round(count * DEMO_SHARE)
    sources = [demo_views(rng, demos), robot_views(rng, count - demos)]
    index = 0
    for source in sources:
        for view in source:
            x, target, mask = example(*view)
            np.savez_compressed(out / f"{seed:04d}_{index:05d}.npz", x=x, target=target, glass=mask)
            index += 1
            if progress is not None:
                progress(index, count)
    return out


def _crop(arrays, rng, size=CROP):
    h, w = arrays[0].shape[-2:]
    ch, cw = min(size[0], h), min(size[1], w)
    top, left = int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))
    return [a[..., top:top + ch, left:left + cw] for a in arrays]


def train(data: str | Path, out: str | Path, epochs: int = 15, batch: int = 16, seed: int = 0, base: int = 8,
          progress=None) -> dict:
    """Train on the examples in ``data``; write the weights to ``out``; returns the training figures."""
    import torch

    from delta_bt.perception.stereo_net import build_network

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    files = sorted(Path(data).glob("*.npz"))
    if not files:
        from delta_bt.errors import ConfigError

        raise ConfigError("no training examples (*.npz) there", source=str(data))
    examples = []
    for f in files:
        with np.load(f) as z:
            examples.append((z["x"].astype(np.float32), z["target"].astype(np.float32), z["glass"].astype(np.float32)))
    held = max(1, len(examples) // 20)  # a twentieth for validation
    order = rng.permutation(len(examples))
    validation, training = [examples[i] for i in order[:held]], [examples[i] for i in order[held:]]
    net = build_network(base)
    optimiser = torch.optim.Adam(net.parameters(), lr=2e-3)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs * (len(training) // batch + 1))
    positive = torch.tensor(POSITIVE_WEIGHT)
    history = []
    started = time.perf_counter()
    for epoch in range(epochs):
        net.train()
        losses = []
        for start in range(0, len(training), batch):
            chosen = training[start:start + batch]
            crops = [_crop([x, t[None], g[None]], rng) for x, t, g in chosen]
            x = torch.from_numpy(np.stack([c[0] for c in crops]))
            t = torch.from_numpy(np.stack([c[1] for c in crops]))
            g = torch.from_numpy(np.stack([c[2] for c in crops]))
            d, logit = net(x)
            known = torch.isfinite(t)
            weight = (1.0 + (GLASS_WEIGHT - 1.0) * g)[known]
            bce = torch.nn.functional.binary_cross_entropy_with_logits(logit, g, pos_weight=positive)
            loss = (weight * (d[known] - t[known]).abs()).mean() + bce
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            losses.append(loss.item())
        rng.shuffle(training)
        figures = evaluate(net, validation)
        history.append({"epoch": epoch + 1, "loss": round(float(np.mean(losses)), 5), **figures})
        if progress is not None:
            progress(history[-1])
    torch.save({"model": net.state_dict(), "base": base, "examples": len(examples), "epochs": epochs,
                "seed": seed}, str(out))
    return {"examples": len(examples), "validation": held, "history": history,
            "seconds": round(time.perf_counter() - started, 1), "weights": str(out)}


def evaluate(net, examples) -> dict:
    """Median absolute disparity error (network px) on glass and other pixels, and the glass IoU."""
    import torch

    from delta_bt.perception.stereo_net import DISPARITY_SCALE

    net.eval()
    glass_err, other_err, ious = [], [], []
    with torch.no_grad():
        for x, t, g in examples:
            d, logit = net(torch.from_numpy(x)[None])
            d, p = d[0, 0].numpy(), logit[0, 0].numpy() > 0
            err = np.abs(d - t) * DISPARITY_SCALE
            known = np.isfinite(t)
            if (known & (g > 0)).any():
                glass_err.append(float(np.median(err[known & (g > 0)])))
                ious.append(float((p & (g > 0)).sum() / max((p | (g > 0)).sum(), 1)))
            other_err.append(float(np.median(err[known & (g == 0)])))
    return {"glass_px": round(float(np.median(glass_err)), 3) if glass_err else None,
            "other_px": round(float(np.median(other_err)), 3), "glass_iou": round(float(np.median(ious)), 3)
            if ious else None}


def add_parser(commands) -> None:
    """Add the ``train-stereo`` command to ``delta-bt``'s subcommands."""
    p = commands.add_parser("train-stereo", help="render examples and train the sim_learned_stereo stand-in's "
                            "refinement network (SIMULATION: the renderer's truth as labels)")
    p.add_argument("--views", type=natural, default=2000, help="examples to render first (0: use DATA as it is)")
    p.add_argument("--data", required=True, help="folder of examples (*.npz)")
    p.add_argument("--epochs", type=positive, default=15, help="training epochs (default 15)")
    p.add_argument("--seed", type=natural, default=0, help="seed of the rendered views and the training")
    p.add_argument("--out", required=True, help="weights file to write (the shipped one: "
                   "delta_bt/perception/data/stereo_refiner.pt)")
    p.set_defaults(func=command)


def command(args) -> int:
    """``delta-bt train-stereo``."""
    import json
    import sys



    def rendered(done: int, total: int) -> None:
        print(f"\rrendering: {done}/{total}", end="" if done < total else "\n", file=sys.stderr, flush=True)

    if args.views:
        generate(args.views, args.data, seed=args.seed, progress=rendered)
    result = train(args.data, args.out, epochs=args.epochs, seed=args.seed,
                   progress=lambda row: print(json.dumps(row), file=sys.stderr, flush=True))
    last = result["history"][-1]
    print(f"trained on {result['examples']} examples in {result['seconds']} s: validation glass "
          f"{last['glass_px']} px, other {last['other_px']} px, glass IoU {last['glass_iou']}; wrote {args.out}")
    return 0
