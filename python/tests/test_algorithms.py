"""affordflow.algorithms against references: the C++ CLI on the same inputs (bit for bit where
the CLI prints exact numbers), formulas computed here with NumPy, and the simulator's ground
truth. Run from the project root with PYTHONPATH=build/python; AFFORDFLOW_CLI names the CLI."""

import csv
import json
import math
import os
import subprocess

import numpy as np
import pytest

import affordflow as af

from conftest import ROOT

DATA = ROOT / "tests" / "data"
FEATURES = DATA / "features"
CLI = os.environ.get("AFFORDFLOW_CLI", str(ROOT / "build" / "bin" / "affordflow"))
A = af.algorithms

pytestmark = pytest.mark.skipif(A is None, reason="this build has no affordflow.algorithms")


def run_af(*args):
    """The CLI's standard output (a non-zero exit fails the test with its stderr)."""
    args = [str(a) for a in args]
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert r.returncode == 0, f"affordflow {' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    return r.stdout


def cli_json(*args):
    return json.loads(run_af(*args))


def cli_csv_vector(*args):
    """`affordflow features ... --format csv`: a names row and a values row (shortest float32
    text), as names and float32 values."""
    names, values = run_af(*args).strip().splitlines()
    return names.split(","), np.array([float(v) for v in values.split(",")], dtype=np.float32)


def rotation(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    r = np.eye(3)
    r[i, i] = r[j, j] = c
    r[i, j], r[j, i] = -s, s
    return r


def angle_deg(r):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))


@pytest.fixture(scope="module")
def l_tool():
    """The L-shaped test tool (480 points, no normals) as held: frame 'hand'."""
    return A.read_cloud(str(FEATURES / "l_tool.ply"), frame="hand")


@pytest.fixture(scope="module")
def sphere():
    """3000 points on a 10 cm sphere centred 30 cm along x (the viewpoint, the origin, is
    outside), and their outward unit directions."""
    rng = np.random.default_rng(3)
    v = rng.normal(size=(3000, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return np.array([0.3, 0.0, 0.0]) + 0.1 * v, v


# ---- files --------------------------------------------------------------------------------------


def test_cloud_files_round_trip(tmp_path):
    c = A.read_cloud(str(FEATURES / "l_tool_normals.pcd"), frame="hand")
    assert isinstance(c, af.PointCloud) and len(c) == 480 and c.frame == "hand"
    assert c.normals.shape == (480, 3)
    A.write_cloud(c, str(tmp_path / "c.pcd"))
    d = A.read_cloud(str(tmp_path / "c.pcd"), frame="tool")
    assert d.frame == "tool"
    np.testing.assert_array_equal(d.points, c.points)
    np.testing.assert_array_equal(d.normals, c.normals)
    pts = np.array([[0.0, 0.1, 0.2], [1.5, -2.0, 0.25]])
    A.write_cloud(pts, str(tmp_path / "p.ply"), binary=False)
    back = A.read_cloud(str(tmp_path / "p.ply")).points
    np.testing.assert_array_equal(back, pts.astype(np.float32))
    with pytest.raises(FileNotFoundError, match="nothing.pcd"):
        A.read_cloud(str(tmp_path / "nothing.pcd"))
    with pytest.raises(ValueError, match=r"\.pcd or \.ply"):
        A.write_cloud(c, str(tmp_path / "c.xyz"))
    with pytest.raises(ValueError, match="empty.pcd"):
        A.read_cloud(str(FEATURES / "empty.pcd"))


# ---- normals ------------------------------------------------------------------------------------


@pytest.mark.parametrize("options,kwargs", [([], {}), (["--radius", "0.03"], {"radius": 0.03}),
                                            (["--k", "8", "--viewpoint", "0", "1", "0"],
                                             {"k": 8, "viewpoint": (0, 1, 0)})])
def test_normals_equal_the_cli(tmp_path, l_tool, options, kwargs):
    out = tmp_path / "n.pcd"
    run_af("features", "normals", FEATURES / "l_tool.ply", "--out", out, *options)
    ref = A.read_cloud(str(out))
    got = A.normals(l_tool, **kwargs)
    assert got.frame == "hand"
    np.testing.assert_array_equal(got.points, ref.points)
    np.testing.assert_array_equal(got.normals, ref.normals)


def test_normals_are_unit_and_face_the_viewpoint(sphere):
    pts, v = sphere
    for kwargs in ({}, {"radius": 0.03}):
        n = A.normals(pts, **kwargs).normals.astype(np.float64)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-5)
        # flipped towards the viewpoint (the origin): n . (0 - p) >= 0
        assert ((n * -pts).sum(axis=1) >= -1e-6).all()
        # and along the sphere's radius (the smallest-eigenvalue direction of a small cap)
        assert np.abs((n * v).sum(axis=1)).min() > 0.98
    centre = np.array([0.3, 0.0, 0.0])
    n = A.normals(pts, viewpoint=centre).normals.astype(np.float64)
    assert ((n * v).sum(axis=1) < -0.98).all()  # every normal points in, at the centre
    # a plane 20 cm in front: the normal towards the origin is -z
    g = np.stack(np.meshgrid(np.linspace(-0.05, 0.05, 21), np.linspace(-0.05, 0.05, 21)), -1)
    plane = np.c_[g.reshape(-1, 2), np.full(21 * 21, 0.2)]
    np.testing.assert_allclose(A.normals(plane).normals, np.tile([0, 0, -1], (441, 1)), atol=1e-5)


def test_normals_drop_non_finite_points(sphere):
    pts = sphere[0].copy()
    pts[5, 1] = np.nan
    cloud, stats = A.normals(af.PointCloud(pts, frame="camera"), stats=True)
    assert cloud.frame == "camera" and len(cloud) == len(pts) - 1
    assert A.normals(pts, frame="camera").frame == "camera"
    assert A.normals(pts).frame == ""
    assert stats["dropped_non_finite"] == 1 and stats["points"] == len(pts) - 1
    np.testing.assert_array_equal(cloud.points, np.delete(pts, 5, axis=0).astype(np.float32))


def test_normals_bad_arguments(sphere):
    pts = sphere[0]
    with pytest.raises(ValueError, match=r"shape \(N, 3\), not \(4, 2\)"):
        A.normals(np.zeros((4, 2)))
    with pytest.raises(TypeError, match="array of numbers, not str"):
        A.normals("points")
    with pytest.raises(ValueError, match="not both"):
        A.normals(pts, k=10, radius=0.02)
    with pytest.raises(ValueError, match="'grid' or 'kdtree'"):
        A.normals(pts, search="octree")
    with pytest.raises(ValueError, match="viewpoint must be 3 numbers"):
        A.normals(pts, viewpoint=(0, 0))
    with pytest.raises(ValueError, match="k must be in"):
        A.normals(pts, k=0)
    with pytest.raises(ValueError, match="non-finite"):
        A.normals(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="no points"):
        A.normals(np.zeros((0, 3)))


# ---- OMS-EGI ------------------------------------------------------------------------------------


@pytest.mark.parametrize("preset,length", [("BALAN", 296), ("OCCUP", 293), ("EGI", 216)])
def test_omsegi_presets_equal_the_cli(l_tool, preset, length):
    names, ref = cli_csv_vector("features", "omsegi", FEATURES / "l_tool.ply", "--preset", preset)
    fv = A.omsegi(l_tool, preset)
    assert isinstance(fv, af.FeatureVector)
    assert len(fv) == length == len(ref) == A.omsegi_length(preset)
    assert fv.descriptor == "omsegi:" + preset
    assert fv.names == names == A.omsegi_names(preset)
    assert fv.values.dtype == np.float32
    np.testing.assert_array_equal(fv.values, ref)
    # an array is taken to be in the oriented variant's frame, 'hand', or in the one it names
    np.testing.assert_array_equal(A.omsegi(np.asarray(l_tool.points), preset).values, ref)
    np.testing.assert_array_equal(
        A.omsegi(np.asarray(l_tool.points), preset, frame="hand").values, ref)


def test_omsegi_variants_and_options_equal_the_cli(l_tool):
    l_tool_canonical = A.read_cloud(str(FEATURES / "l_tool.ply"), frame="tool")
    _, ref = cli_csv_vector("features", "omsegi", FEATURES / "l_tool.ply", "--preset", "EGI",
                            "--canonical")
    fv = A.omsegi(l_tool_canonical, "EGI", variant="canonical")
    assert fv.descriptor == "omsegi:EGI:canonical"
    np.testing.assert_array_equal(fv.values, ref)

    names, ref = cli_csv_vector("features", "omsegi", FEATURES / "l_tool.ply", "--depth", 1,
                                "--bins", 3)
    fv = A.omsegi(l_tool, depth=1, bins=3)
    assert fv.descriptor == "omsegi:D1N3" and len(fv) == 135 == A.omsegi_length(1, 3)
    assert fv.names == names
    np.testing.assert_array_equal(fv.values, ref)

    _, ref = cli_csv_vector("features", "omsegi", FEATURES / "l_tool.ply", "--preset", "BALAN",
                            "--radius", "0.02")
    np.testing.assert_array_equal(A.omsegi(l_tool, radius=0.02).values, ref)

    # normals the cloud carries are used as given
    given = A.read_cloud(str(FEATURES / "l_tool_normals.pcd"), frame="hand")
    _, ref = cli_csv_vector("features", "omsegi", FEATURES / "l_tool_normals.pcd", "--preset",
                            "BALAN")
    fv, stats = A.omsegi(given, stats=True)
    np.testing.assert_array_equal(fv.values, ref)
    assert stats == {"points": 480, "dropped_non_finite": 0, "normals_estimated": False,
                     "degenerate_normals": 0}
    assert A.omsegi(l_tool, stats=True)[1]["normals_estimated"] is True


def test_omsegi_structure(l_tool):
    # BALAN: 37 voxels (1 + 4 + 32) of 2^3 bins; each histogram sums to 1, or 0 when empty
    sums = A.omsegi(l_tool, "BALAN").values.reshape(37, 8).sum(axis=1)
    assert sums[0] == pytest.approx(1.0, abs=1e-6)
    assert np.all(np.isclose(sums, 1.0, atol=1e-6) | (sums == 0))
    # A diagonal line through the box: of the half with lower y (levels >= 1 keep it) it crosses
    # one voxel of level 1 and two of level 2; the other histograms are empty (zeros).
    t = np.linspace(0.0, 1.0, 400, dtype=np.float32)[:, None]
    line = af.PointCloud(np.hstack([t, -t, t]) * 0.1, frame="hand")
    line_sums = A.omsegi(line, "BALAN").values.reshape(37, 8).sum(axis=1)
    assert np.all(np.isclose(line_sums, 1.0, atol=1e-6) | (line_sums == 0))
    assert (line_sums > 0).sum() == 1 + 1 + 2
    occup = A.omsegi(l_tool, "OCCUP").values  # N = 1: an occupancy grid
    assert set(np.unique(occup)) <= {0.0, 1.0}
    for depth in range(5):
        for bins in range(1, 5):
            expected = (1 + sum(8 ** level // 2 for level in range(1, depth + 1))) * bins ** 3
            assert A.omsegi_length(depth, bins) == expected


def test_omsegi_bad_arguments(l_tool):
    pts = np.asarray(l_tool.points)
    with pytest.raises(ValueError, match="unknown preset 'BALANCE'"):
        A.omsegi(l_tool, "BALANCE")
    with pytest.raises(ValueError, match="set by preset EGI"):
        A.omsegi(l_tool, "EGI", depth=1, bins=2)
    with pytest.raises(ValueError, match="both depth"):
        A.omsegi(l_tool, depth=2)
    with pytest.raises(ValueError, match=r"depth must be in \[0, 7\]"):
        A.omsegi(l_tool, depth=9, bins=2)
    with pytest.raises(ValueError, match="variant must be 'oriented'"):
        A.omsegi(l_tool, variant="sideways")
    with pytest.raises(ValueError, match="expected a cloud in frame 'hand', got frame 'camera'"):
        A.omsegi(af.PointCloud(pts, frame="camera"))
    with pytest.raises(ValueError, match="expected a cloud in frame 'tool', got frame 'hand'"):
        A.omsegi(l_tool, variant="canonical")
    with pytest.raises(ValueError, match="without a frame"):
        A.omsegi(af.PointCloud(pts))
    with pytest.raises(ValueError, match="expected a cloud in frame 'hand', got frame 'camera'"):
        A.omsegi(pts, frame="camera")
    with pytest.raises(ValueError, match="names the frame of an"):
        A.omsegi(l_tool, frame="tool")
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        A.omsegi(pts[:, :2])
    with pytest.raises(TypeError, match="not dict"):
        A.omsegi({"points": pts})
    with pytest.raises(ValueError, match="no points"):
        A.omsegi(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="unknown preset"):
        A.omsegi_length("nope")
    with pytest.raises(ValueError, match="depth must be"):
        A.omsegi_length(8, 2)


# ---- 2D shape features --------------------------------------------------------------------------


@pytest.mark.parametrize("mask,anchors", [("bar.png", None), ("rectangle.png", None),
                                          ("bar.png", ((100, 40), (100, 170))),
                                          ("rectangle.png", ((20, 50), (180, 50)))])
def test_shape2d_equals_the_cli(mask, anchors):
    path = FEATURES / mask
    extra = [] if anchors is None else ["--tip", *anchors[0], "--hand", *anchors[1]]
    ref = cli_json("features", "shape2d", path, "--format", "json", *extra)
    kwargs = {} if anchors is None else {"tip": anchors[0], "hand": anchors[1]}
    image = A.read_mask(str(path))
    assert image.encoding == "mono8"
    fv = A.shape2d(image, **kwargs)
    assert fv.descriptor == "shape2d" and len(fv) == 75
    assert fv.names == ref["names"] == A.shape2d_names()
    np.testing.assert_array_equal(fv.values, np.array(ref["values"], dtype=np.float32))
    # the same mask as a uint8 array and as a bool array
    np.testing.assert_array_equal(A.shape2d(image.array, **kwargs).values, fv.values)
    np.testing.assert_array_equal(A.shape2d(image.array >= 128, **kwargs).values, fv.values)


def test_shape2d_of_a_rectangle():
    w, h = 60, 20  # a W x H pixel rectangle has the (W-1) x (H-1) contour polygon
    mask = np.zeros((50, 100), np.uint8)
    mask[10:10 + h, 20:20 + w] = 255
    fv = A.shape2d(mask)
    v = dict(zip(fv.names, fv.values.astype(np.float64)))
    assert v["area"] == pytest.approx((w - 1) * (h - 1))
    assert v["hull_area"] == pytest.approx((w - 1) * (h - 1))
    assert v["solidity"] == pytest.approx(1.0)
    assert v["aspect_ratio"] == pytest.approx((w - 1) / (h - 1), rel=1e-5)
    assert v["length"] == pytest.approx(w - 1, rel=1e-4)
    assert v["width"] == pytest.approx(h - 1, rel=1e-4)
    assert v["defect_depth_1"] == 0


def test_normalise_mask():
    image = A.read_mask(str(FEATURES / "rectangle.png"))
    mask, tip, hand = A.normalise_mask(image, (20, 50), (180, 50))
    assert isinstance(mask, af.Image) and mask.encoding == "mono8"
    assert abs(tip[0] - hand[0]) < 1.0 and tip[1] < hand[1]  # the tooltip straight above the hand
    assert mask.height < hand[1]  # cropped above the hand
    np.testing.assert_array_equal(
        A.shape2d(mask).values, A.shape2d(image, tip=(20, 50), hand=(180, 50)).values)


def test_shape2d_bad_arguments():
    with pytest.raises(TypeError, match="uint8 .* or bool, not float64"):
        A.shape2d(np.ones((10, 10)))
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        A.shape2d(np.zeros((10, 10, 3), np.uint8))
    with pytest.raises(ValueError, match="mono8"):
        A.shape2d(af.Image(np.zeros((4, 4, 3), np.uint8)))
    with pytest.raises(TypeError, match="not list"):
        A.shape2d([[0, 255], [255, 0]])
    with pytest.raises(ValueError, match="no foreground"):
        A.shape2d(A.read_mask(str(FEATURES / "black.png")))
    with pytest.raises(ValueError, match="both tip and hand"):
        A.shape2d(np.zeros((4, 4), np.uint8), tip=(1, 1))
    with pytest.raises(ValueError, match="signature"):
        A.shape2d(np.zeros((4, 4), np.uint8), signature_samples=100)


# ---- tool incorporation -------------------------------------------------------------------------


def test_tool_frame_equals_the_cli(l_tool):
    ref = cli_json("incorporate", "frame", FEATURES / "l_tool.ply", "--json")
    f = A.tool_frame(l_tool)
    exact = dict(rtol=0, atol=1e-12)
    np.testing.assert_allclose(f["tooltip"], ref["tooltip"], **exact)
    np.testing.assert_allclose(f["centroid"], ref["origin"], **exact)
    np.testing.assert_allclose(f["base"][:3, 3], ref["base_origin"], **exact)
    for k, axis in enumerate(("eff", "han", "sym")):
        np.testing.assert_allclose(f["axes"][:, k], ref["axes"][axis], **exact)
    for key in ("phi_deg", "delta_cm", "tilt_deg"):
        assert f[key] == pytest.approx(ref[key], abs=1e-9)
    assert f["stick"] == ref["stick"] and f["points"] == ref["points"] == 480
    np.testing.assert_allclose(f["base"][:3, :3], f["axes"], atol=1e-9)

    canonical = A.canonize(l_tool)
    assert canonical.frame == "tool" and len(canonical) == 480
    base_inv = np.linalg.inv(f["base"])
    expected = np.asarray(l_tool.points, np.float64) @ base_inv[:3, :3].T + base_inv[:3, 3]
    np.testing.assert_allclose(canonical.points, expected, atol=1e-6)


@pytest.mark.parametrize("phi", [0.0, 45.0, -90.0])
def test_tool_frame_finds_a_simulated_tooltip(phi):
    tool = A.tool("rake0")
    f = A.tool_frame(tool.oriented_cloud(phi=phi))
    assert not f["stick"]
    assert np.linalg.norm(f["tooltip"] - tool.tooltip_in_hand(phi=phi)) < 0.01  # metres
    assert abs(f["phi_deg"] - phi) < 10


def test_tool_frame_bad_arguments(l_tool):
    with pytest.raises(ValueError, match="frame 'hand', got frame 'tool'"):
        A.tool_frame(af.PointCloud(l_tool.points, frame="tool"))
    with pytest.raises(ValueError, match="algorithms.tool_frame"):
        A.tool_frame(np.random.default_rng(0).normal(size=(10, 3)))  # fewer than 50 points
    with pytest.raises(ValueError, match="frame 'hand'"):
        A.canonize(af.PointCloud(l_tool.points))


def test_canonize_model_equals_the_cli_and_undoes_a_move(tmp_path):
    tool = A.tool("hook3")
    R = rotation("y", 35) @ rotation("x", 28)
    t = np.array([0.1, -0.2, 0.3])
    c = tool.cloud
    moved = af.PointCloud(np.asarray(c.points, np.float64) @ R.T + t,
                          normals=np.asarray(c.normals, np.float64) @ R.T, frame="scan")
    path = tmp_path / "moved.pcd"
    A.write_cloud(moved, str(path))
    ref = cli_json("incorporate", "canonize", path, "--out", tmp_path / "c.pcd", "--json")
    k = A.canonize_model(A.load_tool(str(path)).cloud)
    np.testing.assert_allclose(k["to_canonical"][:3], ref["to_canonical"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(k["tooltip"], ref["tooltip"], rtol=0, atol=1e-12)
    assert k["handle_side"] == ref["handle_side"] == "shape"
    assert k["end_spread_ratio"] == pytest.approx(ref["end_spread_ratio"], rel=1e-12)
    assert k["canonical"].frame == "tool" and len(k["canonical"]) == len(c)
    # the canonical frame found from the shape is the tool's own: to_canonical undoes the move
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    undo = k["to_canonical"] @ T
    assert angle_deg(undo[:3, :3]) < 3.0
    assert np.linalg.norm(undo[:3, 3]) < 0.005
    assert np.linalg.norm(k["tooltip"] - tool.tooltip) < 0.01


def test_grasp_angles_invert_grasp_transform():
    g = A.grasp_angles(A.grasp_transform(phi=30.0, delta=2.0))
    assert g["phi_deg"] == pytest.approx(30.0, abs=1e-9)
    assert g["delta_cm"] == pytest.approx(2.0, abs=1e-9)
    assert g["tilt_deg"] == pytest.approx(0.0, abs=1e-9)
    assert g["roll_deg"] == pytest.approx(0.0, abs=1e-9)
    P = A.grasp_transform(phi=30.0, delta=2.0, tilt=10.0)
    assert P.shape == (4, 4)
    np.testing.assert_allclose(P[:3, :3] @ P[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(P[:3, :3], rotation("z", 10) @ rotation("y", -30), atol=1e-12)
    g = A.grasp_angles(P)  # the tilt and delta come back; phi is the effector's azimuth then
    assert g["tilt_deg"] == pytest.approx(10.0, abs=1e-9)
    assert g["delta_cm"] == pytest.approx(2.0, abs=1e-9)
    x = P[:3, 0]
    assert g["phi_deg"] == pytest.approx(math.degrees(math.atan2(x[2], x[0])), abs=1e-9)
    plain = A.grasp_transform(phi=0.0, delta=3.0)
    np.testing.assert_allclose(plain[:3, 3], [0, -0.03, 0], atol=1e-12)  # out of the hand: -Y
    tool = A.tool("hoe2")
    held = tool.oriented_cloud(phi=30.0, delta=2.0, tilt=10.0)
    assert held.frame == "hand"
    expected = np.asarray(tool.cloud.points, np.float64) @ P[:3, :3].T + P[:3, 3]
    np.testing.assert_allclose(held.points, expected, atol=1e-5)
    np.testing.assert_allclose(tool.tooltip_in_hand(phi=30.0, delta=2.0, tilt=10.0),
                               P[:3, :3] @ tool.tooltip + P[:3, 3], atol=1e-9)
    with pytest.raises(ValueError, match="4 x 4"):
        A.grasp_angles(np.eye(3))


def test_estimate_pose_equals_the_cli_and_the_truth(tmp_path):
    tool = A.tool("hook3")
    view = A.render_view(tool, 0, phi=45.0, delta=2.0, seed=3)
    cloud = A.view_to_cloud(view)
    assert cloud.frame == "hand" and len(cloud) > 300
    e = A.estimate_pose(cloud, tool)
    assert e["ok"], e["error"]
    assert abs(e["phi_deg"] - 45.0) < 5 and abs(e["delta_cm"] - 2.0) < 1.0
    assert np.linalg.norm(e["tooltip"] - tool.tooltip_in_hand(phi=45.0, delta=2.0)) < 0.02
    assert e["oriented"].frame == "hand" and len(e["oriented"]) > 0
    np.testing.assert_array_equal(e["P"][3], [0, 0, 0, 1])
    # the CLI on the same clouds (binary files read back bit for bit)
    A.write_cloud(tool.cloud, str(tmp_path / "model.pcd"))
    A.write_cloud(cloud, str(tmp_path / "view.pcd"))
    ref = cli_json("incorporate", "pose", "--model", tmp_path / "model.pcd", "--view",
                   tmp_path / "view.pcd", "--json")
    np.testing.assert_allclose(e["P"], ref["P"], rtol=0, atol=1e-9)
    assert e["phi_deg"] == pytest.approx(ref["phi_deg"], abs=1e-7)
    assert e["rmse_m"] * 1000 == pytest.approx(ref["fitness_rmse_mm"], rel=1e-9)
    # from the camera view itself (with the free-space check), and from a model cloud
    e2 = A.estimate_pose([view], A.read_cloud(str(tmp_path / "model.pcd"), frame="tool"))
    assert e2["ok"], e2["error"]
    assert abs(e2["phi_deg"] - 45.0) < 5


def test_reconstruct_merges_the_views():
    tool = A.tool("rake0")
    views = A.render_views(tool)
    assert [v.view for v in views] == [0, 1, 2, 3, 4]
    r = A.reconstruct(views)
    assert r["accepted"] + r["rejected"] == 5 and r["accepted"] >= 3
    model = r["model"]
    assert model.frame == "hand" and model.normals is not None and len(model) > 1000
    f = A.tool_frame(model)
    assert np.linalg.norm(f["tooltip"] - tool.tooltip_in_hand()) < 0.02


def test_incorporation_bad_arguments(l_tool):
    tool = A.tool("rake0")
    with pytest.raises(TypeError, match="CameraView"):
        A.view_to_cloud(l_tool)
    with pytest.raises(ValueError, match="crop_min must be below crop_max"):
        A.view_to_cloud(A.render_view(tool, noise=False, color=False), crop_min=(0, 0, 0),
                        crop_max=(0.1, -0.1, 0.1))
    with pytest.raises(ValueError, match="frame 'tool'"):
        A.estimate_pose(l_tool, l_tool)  # the model must be canonical
    with pytest.raises(TypeError, match="CameraView"):
        A.reconstruct([l_tool])


# ---- simulator ----------------------------------------------------------------------------------

ACTION_KEYS = ["effect_m", "dx_m", "dy_m", "direction_deg", "rotation_deg", "sim_time_s"]


def test_drag_equals_the_cli():
    ref = cli_json("sim", "drag", "--tool", "rake0", "--phi", 0, "--theta", 270, "--json")
    r = A.drag("rake0", 270.0)
    assert r["feasible"] == ref["feasible"] is True and r["touched"] == ref["touched"]
    for key in ACTION_KEYS:
        assert r[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key
    np.testing.assert_allclose(r["object_start_m"], ref["object_start_m"], rtol=1e-12)
    np.testing.assert_allclose(r["object_end_m"], ref["object_end_m"], rtol=1e-12)
    assert r["steps"] == ref["steps"]
    # towards the robot (+X of R), by about the drag's 15 cm
    assert 0.05 < r["dx_m"] < 0.2
    assert r["effect_m"] == pytest.approx(math.hypot(r["dx_m"], r["dy_m"]), rel=1e-9)
    np.testing.assert_allclose(r["object_end_m"][:2] - r["object_start_m"][:2],
                               [r["dx_m"], r["dy_m"]], atol=1e-12)
    # a Tool object and its name are the same tool; the same seed gives the same numbers
    again = A.drag(A.tool("rake0"), 270.0, seed=1)
    assert again["effect_m"] == r["effect_m"]


def test_pull_equals_the_cli():
    ref = cli_json("sim", "pull", "--tool", "hook3", "--phi", 90, "--alpha", 2, "--seed", 5,
                   "--json")
    r = A.pull("hook3", 2.0, phi=90.0, seed=5)
    for key in ACTION_KEYS:
        assert r[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-15), key
    np.testing.assert_allclose(r["object_end_m"], ref["object_end_m"], rtol=1e-12)


def test_simulator_bad_arguments():
    with pytest.raises(ValueError, match="spoon0"):
        A.drag("spoon0", 0.0)
    with pytest.raises(TypeError, match="algorithms.Tool"):
        A.drag(3, 0.0)
    with pytest.raises(ValueError, match="no field 'gravity'"):
        A.drag("rake0", 0.0, world={"gravity": 9.8})
    with pytest.raises(ValueError, match="aim_tooltip must be 3 numbers"):
        A.drag("rake0", 0.0, aim_tooltip=(0.0, -0.2))
    with pytest.raises(ValueError, match="length"):
        A.drag("rake0", 0.0, length=0.0)
    with pytest.raises(ValueError, match="exploration view 0 .. 4"):
        A.render_view("rake0", 7)
    with pytest.raises(FileNotFoundError):
        A.load_tool("/nonexistent/tool.obj")


def test_tools():
    names = A.tool_names()
    assert len(names) == 50 and names[0] == "rake0" and "stick9" in names
    assert {"rake", "hoe", "hook", "shovel", "stick"} <= set(A.families())
    t = A.tool("hook3")
    assert t.name == "hook3" and t.family == "hook" and t.source == "procedural"
    assert t.cloud.frame == "tool" and t.cloud.normals is not None and t.tooltip.shape == (3,)
    assert len(t.fingerprint) == 16
    assert t.fingerprint == A.tool("hook3").fingerprint != A.tool("hook4").fingerprint


def test_render_view_equals_the_cli(tmp_path):
    run_af("sim", "render", "--tool", "rake0", "--phi", 30, "--view", 2, "--seed", 4,
           "--out", tmp_path)
    meta = json.loads((tmp_path / "rake0_view2.json").read_text())
    v = A.render_view("rake0", 2, phi=30.0, seed=4)
    assert isinstance(v, af.CameraView) and v.view == 2
    assert v.depth.encoding == "32FC1" and v.depth.array.shape == (480, 640)
    assert v.intrinsics == meta["intrinsics"]
    np.testing.assert_allclose(v.T_robot_camera, meta["T_robot_camera"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(v.T_robot_hand, meta["T_robot_hand"], rtol=0, atol=1e-15)
    label = A.read_image(str(tmp_path / "rake0_view2_label.png")).array
    np.testing.assert_array_equal(v.label.array, label)
    assert (label == 1).sum() > 500  # the tool is in view
    color = A.read_image(str(tmp_path / "rake0_view2_color.png"))
    assert color.encoding == "rgb8"
    np.testing.assert_array_equal(v.color.array, color.array)
    # depth_to_mm16: round(m * 1000) in float32 (halves away from zero), 0 = no measurement
    d = v.depth.array
    mm = np.where(np.isfinite(d) & (d > 0),
                  np.minimum(65535, np.floor(d * np.float32(1000) + np.float32(0.5))), 0)
    depth_mm = A.read_image(str(tmp_path / "rake0_view2_depth_mm.png"))
    assert depth_mm.encoding == "16UC1"
    np.testing.assert_array_equal(depth_mm.array, mm)
    # render_views: view k with seed + k
    views = A.render_views("rake0", [0, 2], phi=30.0, seed=2)
    np.testing.assert_array_equal(views[1].depth.array, d)
    assert views[0].view == 0
    quiet = A.render_view("rake0", 2, phi=30.0, seed=4, noise=False, color=False)
    assert quiet.color is None and not np.array_equal(quiet.depth.array, d)


# ---- learning -----------------------------------------------------------------------------------


def hex_positions(rows, cols):
    return np.array([(c + 0.5 * (r % 2), r * math.sqrt(3) / 2)
                     for r in range(rows) for c in range(cols)])


def sq_dists(a, b):
    return ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)


def grnn_reference(inputs, targets, sigma, queries):
    """Nadaraya-Watson with the exponents shifted by the smallest distance, by brute force."""
    d2 = sq_dists(queries, inputs)
    w = np.exp(-(d2 - d2.min(axis=1, keepdims=True)) / (2 * sigma * sigma))
    return (w @ targets) / w.sum(axis=1, keepdims=True)


def test_som_bmu_is_the_nearest_prototype():
    rng = np.random.default_rng(5)
    weights = rng.normal(size=(12, 5))
    samples = rng.normal(size=(200, 5))
    som = A.Som(weights, 3, 4)
    assert (som.rows, som.cols, som.units, som.dim, som.lattice) == (3, 4, 12, 5, "hexagonal")
    np.testing.assert_array_equal(som.weights, weights)
    nearest = np.argmin(sq_dists(samples, weights), axis=1)
    bmu = som.bmu(samples)
    assert bmu.dtype == np.int64 and bmu.shape == (200,)
    np.testing.assert_array_equal(bmu, nearest)
    assert som.bmu(samples[7]) == nearest[7]
    np.testing.assert_allclose(som.positions, hex_positions(3, 4), atol=1e-12)
    np.testing.assert_allclose(som.map(samples), som.positions[nearest], atol=1e-12)
    np.testing.assert_allclose(som.map(samples[3]), som.positions[nearest[3]], atol=1e-12)
    qe = np.linalg.norm(samples - weights[nearest], axis=1).mean()
    assert som.quantization_error(samples) == pytest.approx(qe, rel=1e-5)
    rect = A.Som(weights, 3, 4, lattice="rectangular")
    np.testing.assert_allclose(rect.positions, [(c, r) for r in range(3) for c in range(4)])
    assert sorted(rect.neighbours(5)) == [1, 4, 6, 9]
    u = som.u_matrix()
    assert u.shape == (3, 4)
    for unit in range(12):
        near = som.neighbours(unit)
        expected = np.mean([np.linalg.norm(weights[unit] - weights[n]) for n in near])
        assert u[unit // 4, unit % 4] == pytest.approx(expected, rel=1e-9)


def test_train_som():
    rng = np.random.default_rng(6)
    samples = np.r_[rng.normal(0, 0.1, size=(60, 4)), rng.normal(1, 0.1, size=(60, 4))]
    som = A.train_som(samples, rows=4, cols=5, epochs=20, seed=3)
    assert som.weights.shape == (20, 4) and len(som.quantization_errors) == 21
    # far better than one prototype at the mean, and the two clusters map to different units
    qe_mean = np.linalg.norm(samples - samples.mean(axis=0), axis=1).mean()
    assert som.quantization_errors[-1] < 0.5 * qe_mean
    assert not set(som.bmu(samples[:60]).tolist()) & set(som.bmu(samples[60:]).tolist())
    nearest = np.argmin(sq_dists(samples, som.weights), axis=1)
    qe = np.linalg.norm(samples - som.weights[nearest], axis=1).mean()
    assert som.quantization_errors[-1] == pytest.approx(qe, rel=1e-4)
    assert som.quantization_error(samples) == pytest.approx(qe, rel=1e-4)
    again = A.train_som(samples, rows=4, cols=5, epochs=20, seed=3, threads=2)
    np.testing.assert_array_equal(again.weights, som.weights)  # independent of the threads
    seq = A.train_som(samples, rows=4, cols=5, epochs=5, algorithm="sequential", init="random")
    assert seq.quantization_error(samples) < 0.5 * qe_mean
    assert 0.0 <= som.topographic_error(samples) <= 1.0


def test_som_bad_arguments():
    rng = np.random.default_rng(7)
    with pytest.raises(ValueError, match=r"2-D \(rows, columns\)"):
        A.train_som(rng.normal(size=10))
    with pytest.raises(ValueError, match="NaN"):
        A.train_som(np.full((5, 2), np.nan))
    with pytest.raises(TypeError, match="array of numbers"):
        A.train_som("samples")
    with pytest.raises(ValueError, match="lattice must be 'hexagonal' or 'rectangular'"):
        A.train_som(rng.normal(size=(10, 2)), lattice="triangular")
    with pytest.raises(ValueError, match="radius_decay"):
        A.train_som(rng.normal(size=(10, 2)), radius_decay="fast")
    with pytest.raises(ValueError, match="12 weight rows for a lattice of 2 x 2"):
        A.Som(rng.normal(size=(12, 3)), 2, 2)
    som = A.Som(rng.normal(size=(4, 3)), 2, 2)
    with pytest.raises(ValueError, match="samples have 2 values, the map's prototypes 3"):
        som.bmu(np.zeros((5, 2)))


def test_grnn_equals_the_formula():
    rng = np.random.default_rng(8)
    x = rng.normal(size=(40, 3))
    y = np.c_[np.sin(x[:, 0]), x[:, 1] * x[:, 2]]
    q = rng.normal(size=(7, 3))
    g = A.Grnn(x, y, 0.5)
    assert g.sigma == 0.5 and g.cv_error is None
    np.testing.assert_allclose(g.predict(q), grnn_reference(x, y, 0.5, q), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(g.predict(q[2]), grnn_reference(x, y, 0.5, q[2:3])[0], rtol=1e-10)
    far = np.array([[50.0, 50.0, 50.0]])  # the nearest input's target, not 0 / 0
    nearest = np.argmin(sq_dists(far, x)[0])
    np.testing.assert_allclose(g.predict(far)[0], y[nearest], rtol=1e-9)
    one = A.Grnn(x, y[:, 0], 0.3)  # 1-D targets: one number per query
    p = one.predict(q)
    assert p.shape == (7,)
    np.testing.assert_allclose(p, grnn_reference(x, y[:, :1], 0.3, q)[:, 0], rtol=1e-10)
    assert isinstance(one.predict(q[0]), float)


def test_grnn_fit_chooses_sigma_by_cross_validation():
    rng = np.random.default_rng(9)
    x = rng.uniform(-1, 1, size=(60, 2))
    y = np.sin(3 * x[:, :1]) + 0.05 * rng.normal(size=(60, 1))
    g = A.Grnn.fit(x, y, folds=5, seed=2)
    s = math.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean())
    assert s / 100 <= g.sigma <= 3 * s  # the search range [s / 50, 2 s], give or take a step
    assert g.cv_error is not None and g.cv_error > 0
    np.testing.assert_allclose(g.predict(x[:5]), grnn_reference(x, y, g.sigma, x[:5]), rtol=1e-10)
    # the chosen sigma fits better than a much wider one (which smooths the sine away)
    assert np.abs(g.predict(x) - y).mean() < np.abs(A.Grnn(x, y, 2 * s).predict(x) - y).mean()


def test_grnn_bad_arguments():
    x = np.zeros((4, 2))
    with pytest.raises(ValueError, match="sigma must be a positive number"):
        A.Grnn(x, np.zeros(4), 0.0)
    with pytest.raises(ValueError, match="4 inputs, 3 targets"):
        A.Grnn(x, np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="queries have 3 values, the inputs 2"):
        A.Grnn(x, np.zeros(4), 1.0).predict(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="folds"):
        A.Grnn.fit(x, np.zeros(4), folds=0)


SMALL = DATA / "learning" / "small"


def read_trials(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_load_dataset():
    d = A.load_dataset(str(SMALL))
    assert isinstance(d, af.Dataset)
    rows = read_trials(SMALL / "trials.csv")
    assert len(d) == len(rows) == 12 and d.action == "drag"
    assert list(d.action_values) == [0, 90, 180, 270]
    np.testing.assert_array_equal(
        d.effects, [[float(r[f"eff_{k}"]) for k in range(4)] for r in rows])
    np.testing.assert_array_equal(
        d.features["F"], [[float(r[f"F_{k}"]) for k in range(3)] for r in rows])
    with pytest.raises(FileNotFoundError):
        A.load_dataset(str(SMALL / "missing"))
    with pytest.raises(ValueError, match="bad_number.csv"):
        A.load_dataset(str(DATA / "learning" / "bad_number.csv"))


def test_make_splits():
    """make_splits and percentage_improvement (python/src/learning_api.cpp) on a dataset that
    load_dataset read."""
    d = A.load_dataset(str(SMALL))  # 3 tools x 2 grasps x 2 trials
    poses = list(zip(d.columns()["tool"], d.columns()["phi"].tolist()))
    splits = A.make_splits(d, "RAND", runs=4, folds=2, seed=3)
    assert len(splits) == 4
    for s in splits:
        train, test = s["train"], s["test"]
        assert train.dtype == np.int64 and len(test) == 6
        assert sorted(np.r_[train, test].tolist()) == list(range(12))  # a partition
        # each tool-pose's two trials are dealt into different folds
        assert sorted(poses[i] for i in test) == sorted(set(poses))
    # split s tests fold s % 2 of partition s // 2: the two folds of a partition are complements
    assert sorted(np.r_[splits[0]["test"], splits[1]["test"]].tolist()) == list(range(12))
    again = A.make_splits(d, "RAND", runs=4, folds=2, seed=3)
    assert all(np.array_equal(a["test"], b["test"]) for a, b in zip(splits, again))
    tools = d.tools
    one_out = A.make_splits(d, "1OUT")
    assert [s["label"] for s in one_out] == sorted(set(tools))
    for s in one_out:
        assert {tools[i] for i in s["test"]} == {s["label"]}
        assert s["label"] not in {tools[i] for i in s["train"]}
    with pytest.raises(ValueError, match="LEAVE_ONE"):
        A.make_splits(d, "LEAVE_ONE")
    with pytest.raises(ValueError, match="1OUT needs at least 2 tools"):
        A.make_splits(A.load_dataset(str(DATA / "learning" / "one_tool.csv")), "1OUT")
    assert A.percentage_improvement(1.0, 4.0) == pytest.approx(75.0)
    assert A.percentage_improvement(1.0, 0.0) == 0.0


@pytest.fixture(scope="module")
def small_model(tmp_path_factory):
    out = tmp_path_factory.mktemp("models")
    run_af("learn", "--dataset", SMALL, "--features", "F", "--som", "3x3", "--epochs", 10,
        "--splits", "RAND", "--runs", 1, "--no-action-selection", "--threads", 1,
        "--save-model", out)
    return out / "F"


def test_model_predicts_as_the_cli_and_as_numpy(small_model):
    m = A.load_model(str(small_model))
    assert (m.architecture, m.preset, m.descriptor, m.feature_dim) == ("som-grnn", "F",
                                                                      "omsegi:F", 3)
    assert list(m.action_values) == [0, 90, 180, 270] and m.effect_unit == "m"
    assert m.action == "drag" and not m.needs_grasp and m.trials == 12
    assert {p["tool"] for p in m.tool_poses} == {"rake0", "hook0", "stick0"}
    x = A.load_dataset(str(SMALL)).features["F"]
    y = m.predict(x)
    assert y.shape == (12, 4)
    ref = cli_json("predict", "--model", small_model, "--features", SMALL / "trials.csv", "--json")
    np.testing.assert_allclose(y, [p["effects"] for p in ref["predictions"]], rtol=1e-12)
    np.testing.assert_allclose(m.predict(x[4]), y[4], rtol=1e-12)
    fv = af.FeatureVector(x[4], descriptor="omsegi:F")
    np.testing.assert_allclose(m.predict(fv), y[4], rtol=1e-6)  # float32 values
    # the model's arrays, read with NumPy: tool-pose BMU -> GRNN -> nearest affordance unit
    info = json.loads((small_model / "model.json").read_text())
    s = info["som_grnn"]
    arrays = {k: np.load(small_model / v["file"]) for k, v in info["arrays"].items()}
    tp, ap = s["tool_pose_som"], s["affordance_som"]
    assert tp["lattice"] == ap["lattice"] == "hexagonal"
    bmu = np.argmin(sq_dists(x, arrays["tool_pose_som"]), axis=1)
    coords = hex_positions(tp["rows"], tp["cols"])[bmu]
    lattice = grnn_reference(arrays["grnn_inputs"], arrays["grnn_targets"], s["sigma"], coords)
    units = np.argmin(sq_dists(lattice, hex_positions(ap["rows"], ap["cols"])), axis=1)
    np.testing.assert_allclose(y, arrays["affordance_som"][units], rtol=1e-12)


def test_model_bad_arguments(small_model):
    m = A.load_model(str(small_model))
    with pytest.raises(ValueError, match="reads omsegi:F vectors of 3 values, the features have 2"):
        m.predict(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="got omsegi:BALAN with 3 values"):
        m.predict(af.FeatureVector(np.zeros(3), descriptor="omsegi:BALAN"))
    with pytest.raises(ValueError, match="takes no grasp"):
        m.predict(np.zeros(3), phi=0.0, delta=0.0)
    with pytest.raises(ValueError, match="not OMS-EGI"):
        m.predict(af.PointCloud(np.zeros((3, 3)), frame="hand"))
    with pytest.raises(ValueError, match="NaN"):
        m.predict(np.array([0.0, np.nan, 1.0]))
    with pytest.raises(FileNotFoundError):
        A.load_model(str(small_model / "missing"))
    with pytest.raises(ValueError, match="algorithms.load_model"):
        A.load_model(str(DATA / "hostile" / "model" / "crc_mismatch"))


def test_model_predicts_from_a_cloud_as_the_cli(tmp_path):
    """A BALAN model of simulator tools: predictions from a cloud (OMS-EGI computed inside) equal
    `affordflow predict --cloud` and predictions from the cloud's feature vector."""
    tools = [A.tool(n) for n in ("rake0", "hook3", "stick0")]
    rows = []
    for t in tools:
        for phi in (-90.0, 0.0, 90.0):
            fv = A.omsegi(t.oriented_cloud(phi=phi), "BALAN")
            for trial in range(2):
                effects = [0.01 * (k + 1) + 0.02 * math.cos(math.radians(phi + 90 * k))
                           + 0.001 * trial + 0.01 * len(t.name) for k in range(4)]
                rows.append([t.name, t.family, phi, 0.0, trial, *effects, *fv.values.tolist()])
    data = tmp_path / "data"
    data.mkdir()
    with open(data / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["tool", "family", "phi", "delta", "trial", *[f"eff_{k}" for k in range(4)],
                    *[f"BALAN_{i}" for i in range(296)]])
        w.writerows(rows)
    (data / "dataset.json").write_text(json.dumps(
        {"action": "drag", "action_values": [0, 90, 180, 270], "effect_unit": "m"}))
    run_af("learn", "--dataset", data, "--features", "BALAN", "--som", "3x3", "--epochs", 10,
        "--splits", "RAND", "--runs", 1, "--no-action-selection", "--threads", 1,
        "--save-model", tmp_path / "models")
    m = A.load_model(str(tmp_path / "models" / "BALAN"))
    assert m.descriptor == "omsegi:BALAN" and m.feature_dim == 296
    cloud_file = tmp_path / "hook.pcd"
    A.write_cloud(A.tool("hook3").oriented_cloud(phi=45.0), str(cloud_file))
    cloud = A.read_cloud(str(cloud_file), frame="hand")
    ref = cli_json("predict", "--model", tmp_path / "models" / "BALAN", "--cloud", cloud_file,
                   "--json")
    y = m.predict(cloud)
    assert y.shape == (4,)
    np.testing.assert_allclose(y, ref["predictions"][0]["effects"], rtol=1e-12)
    np.testing.assert_array_equal(m.predict(A.omsegi(cloud)), y)
    np.testing.assert_array_equal(m.predict(A.omsegi(cloud).values), y)
    with pytest.raises(ValueError, match="frame 'hand'"):
        m.predict(A.read_cloud(str(cloud_file)))
    with pytest.raises(ValueError, match="omsegi:EGI"):
        m.predict(A.omsegi(cloud, "EGI"))


def test_sizes_that_would_only_allocate_are_value_errors():
    with pytest.raises(ValueError, match="more than 10\\^7"):
        A.Som(np.zeros((65536, 1)), 65536, 65537, "rectangular")  # the product wraps an int
    with pytest.raises(ValueError, match="more than 10\\^7"):
        A.train_som(np.zeros((10, 2)), rows=100000, cols=1000)
    ds = A.load_dataset(str(ROOT / "tests/data/learning/small"))
    with pytest.raises(ValueError, match="runs 0 to 100000"):
        A.make_splits(ds, "RAND", runs=2**31 - 1)  # every split holds every trial's index
