"""The mesh database's simulated reconstructions: scale, smoothing, decimation, sources."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest
import trimesh

from delta_bt.errors import UnknownNameError
from delta_bt.planning.mesh_select import select_mesh
from delta_bt.skills.mesh_db import (
    MESH_SOURCES,
    RECONSTRUCTION,
    ReconstructionParams,
    decimate_profile,
    describe,
    load_mesh_database,
    padded,
    reconstruct,
    reconstruction_seed,
    scale_factor,
    scale_spec,
    smooth_profile,
)
from delta_bt.world.objects import ObjectModel, ObjectSpec

EXACT = 1e-12  # m or fraction: values the model holds fixed, equal up to float rounding
MM = 1e-3  # m per mm
HAND = 1e-6 * MM  # m: hand-computed values, to the nanometre
BOX = ((0.0, 0.0), (0.03, 0.0), (0.03, 0.1), (0.028, 0.1), (0.028, 0.004), (0.0, 0.004))


@pytest.fixture(scope="module")
def database() -> dict[str, ObjectModel]:
    return load_mesh_database()


def box_spec() -> ObjectSpec:
    return ObjectSpec("box", "transparent", (1.0, 1.0, 1.0, 0.2), BOX, (0.02, 0.08), description="test box")


def is_simple(profile) -> bool:
    """No two non-adjacent segments of the (r, z) polyline cross (strict orientation test)."""
    pts = np.asarray(profile, dtype=float)
    p, q = pts[:-1], pts[1:]

    def side(a, b, c):  # sign of the turn a -> b -> c, for every pair of segments
        return np.sign((b[:, None, 0] - a[:, None, 0]) * (c[None, :, 1] - a[:, None, 1])
                       - (b[:, None, 1] - a[:, None, 1]) * (c[None, :, 0] - a[:, None, 0]))
    cross = (side(p, q, p) * side(p, q, q) < 0) & (side(p, q, p) * side(p, q, q) < 0).T
    n = len(p)
    apart = np.abs(np.arange(n)[:, None] - np.arange(n)[None]) >= 2
    return not np.any(cross & apart)


def test_seed_depends_only_on_the_name(catalogue):
    assert reconstruction_seed("beaker") == 3300248730  # CRC-32 of b"beaker", on every machine
    again = load_mesh_database()
    for name, model in load_mesh_database().items():
        assert model.spec == again[name].spec
    scales = {name: scale_factor(reconstruction_seed(name)) for name in catalogue}
    assert len(set(scales.values())) == len(scales)
    spec = catalogue["beaker"].spec
    assert reconstruct(spec, 1) == reconstruct(spec, 1)
    assert reconstruct(spec, 1) != reconstruct(spec, 2)


def test_scale_error_lies_within_the_bound(catalogue, database):
    smoothing = RECONSTRUCTION.smoothing_length_m
    for name, exact in catalogue.items():
        model = database[name]
        s = scale_factor(reconstruction_seed(name))
        assert abs(s - 1.0) <= RECONSTRUCTION.max_scale_error
        assert model.height / exact.height == pytest.approx(s, abs=EXACT)
        # Smoothing never pushes a point outwards (a convex combination of its neighbours) and
        # moves it by about the smoothing length at most.
        assert s * (exact.footprint_radius - smoothing) <= model.footprint_radius <= s * exact.footprint_radius + EXACT
        assert abs(model.footprint_radius / exact.footprint_radius - 1.0) <= (
            RECONSTRUCTION.max_scale_error + smoothing / exact.footprint_radius)


def test_smoothing_keeps_height_base_and_axis(catalogue):
    for exact in catalogue.values():
        pts = np.array(exact.spec.profile)
        smoothed = smooth_profile(pts)
        assert smoothed[:, 1].max() == exact.height
        assert tuple(smoothed[0]) == (0.0, 0.0) and smoothed[-1, 0] == 0.0
        assert smoothed[:, 1].min() == 0.0 and smoothed[:, 0].min() >= 0.0
        base = smoothed[smoothed[:, 1] == 0.0]
        assert base[:, 0].max() > 0.9 * pts[pts[:, 1] == 0.0, 0].max()  # a base to stand on
        assert is_simple(smoothed)


def test_reconstructions_are_valid_models(catalogue, database):
    for name, exact in catalogue.items():
        model = database[name]
        s = scale_factor(reconstruction_seed(name))
        assert isinstance(model, ObjectModel) and is_simple(model.spec.profile)
        assert model.has_opening == exact.has_opening
        if exact.has_opening:
            assert model.capacity_ml > 0.0
        lo, hi = model.spec.grasp_band
        assert (lo, hi) == pytest.approx((s * exact.spec.grasp_band[0], s * exact.spec.grasp_band[1]), abs=EXACT)
        assert 0.0 <= lo < hi <= model.height
        assert model.transparent == exact.transparent
        assert model.rotationally_symmetric == exact.rotationally_symmetric
        assert model.mesh.is_watertight and model.mesh.volume > 0.0
        if model.rotationally_symmetric:  # facets around the axis: one angle per section
            xy = model.mesh.vertices[np.linalg.norm(model.mesh.vertices[:, :2], axis=1) > EXACT, :2]
            angles = np.unique(np.round(np.arctan2(xy[:, 1], xy[:, 0]), 9) % np.round(2 * np.pi, 9))
            assert len(angles) == RECONSTRUCTION.revolve_sections
    handle, exact_handle = database["mug"].spec.handle, catalogue["mug"].spec.handle
    s = scale_factor(reconstruction_seed("mug"))
    assert (handle.radius, handle.tube_radius, handle.height) == pytest.approx(
        (s * exact_handle.radius, s * exact_handle.tube_radius, s * exact_handle.height), abs=EXACT)


def test_decimation_drops_points_within_the_tolerance(catalogue):
    tolerance = RECONSTRUCTION.decimation_tolerance_m
    smoothed = smooth_profile(np.array(catalogue["wine_glass"].spec.profile))
    kept = decimate_profile(smoothed, tolerance)
    assert len(kept) < len(smoothed) / 10
    # Every resampled point lies within the tolerance of the decimated polyline.
    a, b = kept[:-1][None], kept[1:][None]
    t = np.clip(np.sum((smoothed[:, None] - a) * (b - a), axis=2) / np.sum((b - a) ** 2, axis=2), 0.0, 1.0)
    distance = np.linalg.norm(smoothed[:, None] - (a + t[..., None] * (b - a)), axis=2).min(axis=1)
    assert distance.max() <= tolerance + EXACT


def test_exact_source_is_the_catalogue(catalogue):
    exact = load_mesh_database("exact")
    assert list(exact) == list(catalogue)
    for name, model in exact.items():
        assert type(model) is ObjectModel and model.spec == catalogue[name].spec


def test_unknown_source_lists_the_choices():
    assert set(MESH_SOURCES) == {"exact", "reconstructed"}
    with pytest.raises(UnknownNameError, match="unknown mesh source 'scanned'; known: exact, reconstructed"):
        load_mesh_database("scanned")


def test_box_profile_by_hand():
    model = ObjectModel("box", scale_spec(box_spec(), 1.02))
    assert model.height == pytest.approx(102.0 * MM, abs=HAND)
    assert model.footprint_radius == pytest.approx(30.6 * MM, abs=HAND)
    assert model.rim_inner_radius == pytest.approx(28.56 * MM, abs=HAND)
    assert model.cavity_floor == pytest.approx(4.08 * MM, abs=HAND)
    assert model.spec.grasp_band == pytest.approx((20.4 * MM, 81.6 * MM), abs=HAND)
    assert model.capacity_ml == pytest.approx(np.pi * 28.56 ** 2 * 97.92 / 1000, abs=1e-9)  # 250.921 mL

    # 1 mm samples, 32 steps of weight 1/2 (sigma^2 = 32 * 0.5 * 1 mm^2 = (4 mm)^2): n steps of the
    # kernel [1/4, 1/2, 1/4] are a Binomial(2n, 1/2) kernel, so a free right-angled corner moves
    # along each of its legs by half the kernel's mean |offset|, n C(2n, n) / 4^n / 2 = 1.5895 mm.
    params = ReconstructionParams(smoothing_length_m=0.004, resample_step_m=0.001)
    assert params.smoothing_iterations == 32
    shift = 32 * comb(64, 32) / 4 ** 32 / 2
    assert shift == pytest.approx(1.5895, abs=1e-4)
    smoothed = smooth_profile(np.array(BOX), params)
    assert len(smoothed) == 1 + 30 + 100 + 2 + 96 + 28
    corner = smoothed[1 + 30 + 100 + 2 + 96 - 1]  # the cavity floor's outer corner (28, 4) mm
    assert corner / MM == pytest.approx((28.0 - shift, 4.0 + shift), abs=1e-6)

    seed = 7
    s = scale_factor(seed)
    recon = ObjectModel("box", reconstruct(box_spec(), seed))
    assert recon.height == pytest.approx(s * 100.0 * MM, abs=EXACT)
    # The straight wall stays put; decimation may replace it by a chord within its tolerance.
    assert s * (30.0 * MM - RECONSTRUCTION.decimation_tolerance_m) <= recon.footprint_radius <= s * 30.0 * MM + EXACT
    assert recon.cavity_floor == pytest.approx(s * 4.0 * MM, abs=EXACT)  # so does the floor's centre
    assert s * 28.0 * MM < recon.rim_inner_radius < s * 29.0 * MM  # the rim's inner corner rounds outwards
    assert recon.capacity_ml == pytest.approx(s ** 3 * np.pi * 28.0 ** 2 * 96.0 / 1000, rel=0.01)


def test_padding_grows_the_box_outwards_and_upwards_from_its_base():
    grown = padded(ObjectModel("box", box_spec()), 5.0 * MM)
    assert grown.height == pytest.approx(105.0 * MM, abs=EXACT)  # the base stays at z = 0
    assert grown.footprint_radius == pytest.approx(35.0 * MM, abs=HAND)  # the 30 mm wall, 5 mm out
    assert grown.mesh.bounds[0][2] == pytest.approx(0.0, abs=EXACT)
    assert grown.name == "box" and grown.spec.grasp_band == box_spec().grasp_band


def test_no_smoothing_no_decimation_is_a_pure_rescale(catalogue):
    params = ReconstructionParams(smoothing_length_m=0.0, decimation_tolerance_m=0.0)
    spec = catalogue["erlenmeyer_flask"].spec
    recon = reconstruct(spec, 3, params)
    s = scale_factor(3, params)
    assert np.array(recon.profile) == pytest.approx(s * np.array(spec.profile), abs=EXACT)


def test_describe_feeds_mesh_selection(database):
    words = describe(database)
    assert words["beaker"][:2] == ["beaker", "transparent"] and "low-form" in words["beaker"]
    for parameter, mesh in [("cola_on_the_shelf", "cola_bottle"), ("the wine glass", "wine_glass"),
                            ("ErlenmeyerFlask", "erlenmeyer_flask"), ("mug_with_handle", "mug"),
                            ("transparent bottle", "glass_bottle")]:
        assert select_mesh(parameter, words, ignore=["shelf"]) == mesh
    for name in database:  # a scene's object type selects its own reconstruction
        assert select_mesh(name, words) == name


def test_surface_distance_to_the_exact_meshes(catalogue, database):
    """Symmetric surface distance (mm) of each reconstruction to its exact mesh, printed (-s).

    The looser bound: the scale error over the object's height plus a millimetre of rounding."""
    for name, exact in catalogue.items():
        recon = database[name].mesh
        a = trimesh.sample.sample_surface(exact.mesh, 2000, seed=0)[0]
        b = trimesh.sample.sample_surface(recon, 2000, seed=0)[0]
        d = np.concatenate([trimesh.proximity.closest_point(recon, a)[1],
                            trimesh.proximity.closest_point(exact.mesh, b)[1]]) / MM
        s = scale_factor(reconstruction_seed(name))
        print(f"{name}: scale {100 * (s - 1):+.2f} %, surface distance mean {d.mean():.2f} mm, max {d.max():.2f} mm")
        assert d.mean() < RECONSTRUCTION.max_scale_error * exact.height / MM + 1.0

