import itertools
import json
import os

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.errors import ConfigError
from delta_bt.eval.bench_demo import errors
from delta_bt.perception.depth import PerceptionError
from delta_bt.sim.demo_recorder import record
from delta_bt.skills.demo_parse import ParseConfig, parse_demonstration
from delta_bt.skills.demo_track import steady_spin
from delta_bt.skills.smoothing import smooth, smooth_series, subsample, whittaker_series
from delta_bt.skills.trajectory_db import DEFAULT_DB, TrajectoryDB, build
from delta_bt.world.demonstration import Demonstration
from delta_bt.world.hand import INDEX_TIP, THUMB_TIP, WRIST, skeleton, wrist_frame


def test_wrist_frame_on_hand_made_keypoints():
    k = np.zeros((21, 3))
    k[WRIST] = (0.0, 0.0, 0.0)
    k[THUMB_TIP] = (0.03, 0.09, 0.01)
    k[INDEX_TIP] = (-0.03, 0.09, 0.01)
    T = wrist_frame(k)
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    d_t, d_i = k[THUMB_TIP] / np.linalg.norm(k[THUMB_TIP]), k[INDEX_TIP] / np.linalg.norm(k[INDEX_TIP])
    z = np.cross(d_t, d_i)
    np.testing.assert_allclose(R[:, 2], z / np.linalg.norm(z), atol=1e-12)  # z = thumb x index
    np.testing.assert_allclose(R[:, 1], (d_t + d_i) / np.linalg.norm(d_t + d_i), atol=1e-12)  # y = their mean
    np.testing.assert_allclose(R[:, 0], np.cross(R[:, 1], R[:, 2]), atol=1e-12)  # x = y x z
    np.testing.assert_allclose(T[:3, 3], (k[THUMB_TIP] + k[INDEX_TIP]) / 2, atol=1e-12)
    # The scripted skeleton has exactly the wrist frame it was built from.
    pose = geo.transform(geo.rotvec_to_matrix([0.4, -1.1, 0.3]), [0.2, -0.1, 0.6])
    np.testing.assert_allclose(wrist_frame(skeleton(pose, 0.07)), pose, atol=1e-12)


def test_subsampling_spacing():
    s = np.linspace(0.0, 1.0, 200)
    T = np.array([geo.transform(geo.rot_z(0.6 * si), (0.3 * si, 0.05 * np.sin(6 * si), 0.0)) for si in s])
    kept = subsample(T)
    assert kept[0] == 0 and kept[-1] == len(T) - 1
    for a, b in itertools.pairwise(kept[:-1]):
        d, angle = geo.pose_distance(T[a], T[b])
        assert d >= 0.02 or angle >= np.radians(5.0)
        d_before, a_before = geo.pose_distance(T[a], T[b - 1])
        assert d_before < 0.02 and a_before < np.radians(5.0)  # kept as soon as the threshold is passed


def test_smoothing_stays_within_its_bounds_and_reduces_acceleration():
    rng = np.random.default_rng(0)
    x = np.linspace(0.0, 0.2, 30) + rng.normal(0.0, 0.002, 30)
    y = smooth_series(x, 0.003)
    assert np.all(np.abs(y - x) <= 0.003 + 1e-7) and y[0] == x[0] and y[-1] == x[-1]
    assert np.abs(np.diff(y, 2)).sum() < 0.5 * np.abs(np.diff(x, 2)).sum()
    T = np.array([geo.transform(geo.rot_x(0.02 * i + rng.normal(0, 0.005)), (0.01 * i, 0.0, rng.normal(0, 0.002)))
                  for i in range(20)])
    S = smooth(T, 0.003, np.radians(1.0))
    assert np.abs(S[:, :3, 3] - T[:, :3, 3]).max() <= 0.003 + 1e-7
    assert max(geo.rotation_angle(a[:3, :3], b[:3, :3]) for a, b in zip(S, T)) <= np.radians(1.0) + 1e-6


def test_whittaker_denoising_keeps_a_line_and_removes_noise():
    rng = np.random.default_rng(1)
    line = np.linspace(0.0, 0.3, 40)
    np.testing.assert_allclose(whittaker_series(line, 5.0), line, atol=1e-12)  # unbiased where linear
    noisy = line + rng.normal(0.0, 0.003, 40)
    assert np.abs(whittaker_series(noisy, 5.0) - line).std() < 0.6 * np.abs(noisy - line).std()


def test_a_held_symmetric_objects_spin_follows_the_object_not_the_tracker():
    # A bottle tilting about x; tracking gives its axis but a random spin about it, and the hand's
    # approach axis (+x of the object at the start) is known to a few degrees.
    rng = np.random.default_rng(2)
    true = [geo.transform(geo.rot_x(a), (0.5, 0.0, 0.1)) for a in np.linspace(0.0, 1.8, 25)]
    tracked = np.array([T @ geo.transform(geo.rot_z(rng.uniform(-np.pi, np.pi))) for T in true])
    tools = np.array([T @ geo.transform(geo.rot_y(np.pi / 2) @ geo.rot_x(rng.normal(0.0, 0.05))) for T in true])
    out = steady_spin(tracked, tools, 20.0)
    errors = [np.degrees(geo.rotation_angle(a[:3, :3], b[:3, :3])) for a, b in zip(out, true)]
    assert np.median(errors) < 2.0
    np.testing.assert_allclose(out[:, :3, 2], tracked[:, :3, 2], atol=1e-9)  # the axes are the tracker's


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos")
    return {skill: record(skill, "cola_bottle", out / skill, seed=3) for skill in ("pick", "place", "pour")}


@pytest.fixture(scope="module")
def recorded_glass(tmp_path_factory):
    out = tmp_path_factory.mktemp("glass_demos")
    return {skill: record(skill, "beaker", out / skill, seed=3) for skill in ("pick", "place", "pour")}


@pytest.mark.parametrize("skill", ["pick", "place", "pour"])
def test_recorded_then_parsed_reproduces_the_script(recorded, skill):
    parsed = parse_demonstration(recorded[skill], ParseConfig(depth="auto"))  # the camera's own depth
    truth = json.loads((recorded[skill] / "truth.json").read_text())
    true_obj = np.array(truth["object_poses"])
    pos = [np.linalg.norm(a[:3, 3] - b[:3, 3]) for a, b in zip(parsed.object_poses, true_obj)]
    axis = [np.arccos(np.clip(a[:3, 2] @ b[:3, 2], -1.0, 1.0)) for a, b in zip(parsed.object_poses, true_obj)]
    # Object trajectory: median within 4 mm and 1.5 deg (measured here: 0.5 to 3.5 mm, 0.1 to 1.2 deg).
    assert np.median(pos) <= 0.004 and np.degrees(np.median(axis)) <= 1.5
    # The end-effector trajectory, from noisy keypoints (1.5 px, 3 mm): median within 5 mm and 3 deg
    # (measured with seed 3: pick 1.4 mm 2.5 deg, place 1.4 mm 1.4 deg, pour 2.1 mm 1.4 deg).
    ee_pos, ee_rot, _ = errors(recorded[skill], parsed)
    assert np.median(ee_pos) <= 5.0 and np.median(ee_rot) <= 3.0
    assert parsed.reference == {"pick": "initial object pose", "place": "final object pose",
                                "pour": "target container pose"}[skill]
    assert len(parsed.times) >= 5 and np.all(np.diff(parsed.times) > 0)


@pytest.mark.parametrize("object_type", ["cola_bottle", "beaker"])
@pytest.mark.parametrize("skill", ["pick", "place", "pour"])
def test_opaque_and_glass_demonstrations_parse_with_the_default_learned_stereo(recorded, recorded_glass,
                                                                             object_type, skill):
    folder = (recorded if object_type == "cola_bottle" else recorded_glass)[skill]
    parsed = parse_demonstration(folder)
    assert parsed.parameters["depth"] == "sim_learned_stereo" and parsed.parameters["lost_frames"] == []
    ee_pos, ee_rot, obj = errors(folder, parsed)
    # Measured with seed 3 (mm, deg; end effector, then object): cola bottle pick 2.0 2.2 4.6, place
    # 1.7 1.1 4.3, pour 3.9 1.8 7.8; beaker pick 1.6 1.3 3.0, place 1.5 1.7 5.2, pour 3.5 1.4 11.
    # The end effector's target is 5 mm and 3 degrees, for opaque and transparent objects alike.
    assert np.median(ee_pos) <= 5.0 and np.median(ee_rot) <= 3.0
    assert np.median(obj) <= (20.0 if object_type == "beaker" else 10.0)
    assert len(parsed.times) >= 5 and np.all(np.diff(parsed.times) > 0)


def test_the_default_database_rebuilds_identically():
    assert build().to_text() == DEFAULT_DB.read_text()
    db = TrajectoryDB.load()
    assert set(db.entries) == {"pick", "place", "pour"}
    assert db.get("pick").T_ref_ee.shape[1:] == (4, 4)


def test_an_interrupted_write_leaves_the_old_database(tmp_path, monkeypatch):
    path = tmp_path / "db.json"
    db = TrajectoryDB.load()
    db.save(path)
    before = path.read_text()

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # the process dies between writing and renaming

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        TrajectoryDB({"pick": db.get("pick")}).save(path)
    monkeypatch.undo()
    assert path.read_text() == before and TrajectoryDB.load(path).entries.keys() == db.entries.keys()
    assert [p.name for p in tmp_path.iterdir()] == ["db.json"]  # no half-written file left


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d.update(format="other"), "not a trajectory database"),
    (lambda d: d.update(version=9), "version 9 is not supported"),
    (lambda d: d["skills"].update(wave=d["skills"]["pick"]), r"key 'skills.wave': unknown skill"),
    (lambda d: d["skills"]["pick"].pop("times"), r"key 'skills.pick.times': missing key"),
    (lambda d: d["skills"]["pick"]["T_ref_ee"][0].__setitem__(0, 2.0), r"skills.pick.T_ref_ee': poses must be rigid"),
    (lambda d: d["skills"]["place"]["times"].pop(), r"key 'skills.place': times, T_ref_ee and T_ref_obj"),
])
def test_bad_database_entries_are_named(tmp_path, edit, message):
    data = json.loads(DEFAULT_DB.read_text())
    edit(data)
    path = tmp_path / "db.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=message):
        TrajectoryDB.load(path)


def test_bad_demonstration_folders(recorded, tmp_path):
    import shutil

    folder = tmp_path / "pick"
    shutil.copytree(recorded["pick"], folder)
    (folder / "left" / "000003.png").unlink()
    with pytest.raises(ConfigError, match="1 of 26 left images are missing"):
        Demonstration(folder)
    shutil.copy(recorded["pick"] / "left" / "000003.png", folder / "left" / "000003.png")
    (folder / "hand_keypoints.json").write_text('{"order": "MANO", "frames": [1, 2]}')
    with pytest.raises(ConfigError, match="one entry per timestamp"):
        Demonstration(folder)


def test_a_hand_without_depth_in_the_first_frame_is_named(recorded, tmp_path):
    import shutil

    folder = tmp_path / "pick"
    shutil.copytree(recorded["pick"], folder)
    keypoints = json.loads((folder / "hand_keypoints.json").read_text())
    keypoints["frames"][0]["uv"] = [[-50.0, -50.0]] * 21  # detected, but off the depth map
    (folder / "hand_keypoints.json").write_text(json.dumps(keypoints))
    with pytest.raises(PerceptionError, match="frame 0: fewer than 6 of the hand's keypoints have depth"):
        parse_demonstration(folder)


def test_cli_records_and_parses_into_a_database(tmp_path, capsys):
    from delta_bt.cli import main

    out, db = tmp_path / "place", tmp_path / "db.json"
    assert main(["demo", "record", "--skill", "place", "--object", "juice_bottle", "--out", str(out)]) == 0
    assert main(["demo", "parse", str(out), "--skill", "place", "--db", str(db)]) == 0
    loaded = TrajectoryDB.load(db)
    assert loaded.get("place").object == "juice_bottle" and "frame 24/24" in capsys.readouterr().err
    assert main(["demo", "parse", str(out), "--skill", "place", "--db", str(tmp_path)]) == 2  # a folder
    assert "is a folder; give a database file" in capsys.readouterr().err
    assert main(["demo", "parse", str(out), "--skill", "pick", "--db", str(db)]) == 2
    assert main(["demo", "parse", str(out), "--skill", "place", "--db", str(db), "--depth", "lidar"]) == 2
    err = capsys.readouterr().err
    assert "unknown depth estimator 'lidar'" in err and "sgbm" in err and "Traceback" not in err


def test_mesh_database_add_canonicalises_and_lists(tmp_path, monkeypatch, capsys):
    import trimesh

    from delta_bt.skills import mesh_index

    # A 40 x 20 x 120 mm box in millimetres, lying along y, off-centre.
    box = trimesh.creation.box((40.0, 120.0, 20.0))
    box.apply_translation((300.0, -50.0, 70.0))
    source = tmp_path / "box.stl"
    box.export(str(source))
    out = mesh_index.add_mesh(source, "tall_box", "box", scale=0.001, up="y", directory=tmp_path / "meshes")
    mesh = trimesh.load(str(out))
    lo, hi = mesh.bounds
    np.testing.assert_allclose(lo[2], 0.0, atol=1e-9)
    np.testing.assert_allclose(hi[2], 0.12, atol=1e-6)  # the file's y (120 mm) is now up, in metres
    np.testing.assert_allclose((lo[:2] + hi[:2]) / 2, [0.0, 0.0], atol=1e-9)
    assert hi[0] - lo[0] >= hi[1] - lo[1]  # the footprint's major axis along x
    names = [e.name for e in mesh_index.list_meshes(tmp_path / "meshes")]
    assert "tall_box" in names and "beaker" in names
    with pytest.raises(ConfigError, match="already in the database"):
        mesh_index.add_mesh(source, "tall_box", "box", directory=tmp_path / "meshes")
    with pytest.raises(ConfigError, match=r"cannot read the mesh|no triangle mesh"):
        bad = tmp_path / "bad.obj"
        bad.write_text("this is not a mesh")
        mesh_index.add_mesh(bad, "bad", "box", directory=tmp_path / "meshes")


def test_hand_detector_adapter_writes_keypoints_the_parser_reads(recorded, tmp_path):
    import shutil

    from delta_bt.perception.depth import PerceptionError
    from delta_bt.skills.hand_detector import detect_hands, wilor_from_weights

    folder = tmp_path / "pick"
    shutil.copytree(recorded["pick"], folder)
    recorded_hands = Demonstration(folder).hands
    (folder / "hand_keypoints.json").unlink()
    calls = []

    def detector(rgb):  # stands in for WiLoR: replays the recorded detections
        calls.append(rgb.shape)
        h = recorded_hands[len(calls) - 1]
        return h.uv, h.xyz, h.score

    detect_hands(folder, detector)
    assert len(calls) == 26 and calls[0] == (360, 640, 3)
    again = Demonstration(folder).hands
    np.testing.assert_allclose(again[5].uv, recorded_hands[5].uv)
    with pytest.raises(PerceptionError, match="no hand detector"):
        detect_hands(folder, None)
    with pytest.raises(PerceptionError, match="WiLoR weights not found"):
        wilor_from_weights(None)


def _package_hashes() -> dict[str, str]:
    import hashlib

    from delta_bt import config

    root = config.CONFIG_ROOT.parent
    files = [p for folder in ("delta_bt", "config") for p in (root / folder).rglob("*")
             if p.is_file() and "__pycache__" not in p.parts]
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


def test_parsing_without_a_database_writes_the_users_never_the_package(recorded, tmp_path, monkeypatch, capsys):
    from delta_bt.cli import main
    from delta_bt.skills.trajectory_db import run_default
    from delta_bt.user_data import ENVIRONMENT, trajectory_db

    monkeypatch.setenv(ENVIRONMENT, str(tmp_path / "data"))
    before = _package_hashes()
    assert run_default() == DEFAULT_DB  # no user database yet: runs use the shipped one
    assert main(["demo", "parse", str(recorded["pick"]), "--skill", "pick"]) == 0
    assert _package_hashes() == before
    user = trajectory_db()
    assert user.parent == tmp_path / "data" and str(user) in capsys.readouterr().out
    db = TrajectoryDB.load(user)
    assert set(db.entries) == set(TrajectoryDB.load().entries)  # started from the shipped database
    assert db.get("pick").source == str(recorded["pick"]) and run_default() == user
