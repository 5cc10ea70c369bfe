"""depth_to_cloud from Python: a depth image and a CameraInfo (a dict) fed to a graph give the
pinhole closed form, in metres for 16UC1 (mm) and 32FC1 (m) alike; recorded into MCAP and
replayed, they give the same clouds at the recorded stamps."""
import subprocess

import numpy as np
import pytest

import affordflow as af

GRAPH = """
name: depth
inputs:
  depth: {type: Image, to: cloud.depth}
  info: {type: CameraInfo, to: cloud.info}
outputs:
  cloud: {type: PointCloud, frame: camera, from: cloud.cloud}
  stats: {type: Record, from: cloud.stats}
nodes:
  cloud: {type: depth_to_cloud, params: {max_range: 4.0}}
"""


def info(w, h):
    return {"frame": "camera_depth_optical_frame", "width": w, "height": h,
            "distortion_model": "plumb_bob", "D": [0.0] * 5,
            "K": [[525.0, 0, (w - 1) / 2], [0, 525.0, (h - 1) / 2], [0, 0, 1]]}


def expected(depth_m, k):
    h, w = depth_m.shape
    v, u = np.mgrid[0:h, 0:w]
    ok = (depth_m > 0) & np.isfinite(depth_m) & (depth_m <= 4.0)
    z = depth_m[ok]
    x = (u[ok] - k[0][2]) / k[0][0] * z
    y = (v[ok] - k[1][2]) / k[1][1] * z
    return np.stack([x, y, z], axis=1).astype(np.float32), int((~ok).sum())


def test_depth_images_and_camera_info_give_the_pinhole_cloud(tmp_path):
    rng = np.random.default_rng(2)
    metres = rng.uniform(0.3, 5.0, (48, 64)).astype(np.float32)
    metres[0, :5] = [0, np.nan, np.inf, 4.5, 0.0]
    g = af.Graph.from_text(GRAPH, file=str(tmp_path / "g.yaml"))
    assert g.ok, g.validate()
    cal = info(64, 48)
    mm = np.nan_to_num(np.round(metres * 1000), posinf=0).clip(0, 65535).astype(np.uint16)
    r = g.run(out=str(tmp_path / "run"),
              inputs={"depth": [af.Image(metres, frame="camera"), af.Image(mm, frame="camera")],
                      "info": [cal, cal]},
              outputs=["cloud", "stats"])
    ref, invalid = expected(metres, cal["K"])
    got = r.outputs["cloud"][0]
    assert got.frame == "camera" and len(got) == len(ref)
    np.testing.assert_allclose(got.points, ref, atol=1e-6)
    assert r.outputs["stats"][0] == {"points": len(ref), "invalid": invalid}
    ref_mm, invalid_mm = expected(mm.astype(np.float32) / 1000, cal["K"])
    got_mm = r.outputs["cloud"][1]
    assert len(got_mm) == len(ref_mm)
    np.testing.assert_allclose(got_mm.points, ref_mm, atol=1e-6)
    # The millimetre image's cloud is the metre image's within 1 mm wherever both are valid.
    both = np.isfinite(metres) & (metres > 0) & (metres <= 4.0) & (mm > 0) & (mm <= 4000)
    a = expected(np.where(both, metres, 0), cal["K"])[0]
    b = expected(np.where(both, mm.astype(np.float32) / 1000, 0), cal["K"])[0]
    assert np.abs(a - b).max() < 0.001


def test_a_bad_calibration_is_an_error_naming_what_is_wrong(tmp_path):
    g = af.Graph.from_text(GRAPH, file=str(tmp_path / "g.yaml"))
    bad = info(64, 48)
    bad["distortion_model"] = "kannala"
    with pytest.raises(af.RunError, match="unknown distortion model 'kannala'"):
        g.run(out=str(tmp_path / "run"),
              inputs={"depth": [af.Image(np.ones((48, 64), np.float32))], "info": [bad]})
    with pytest.raises(ValueError, match="K has 4 values, not 9"):
        g.run(out=str(tmp_path / "run"),
              inputs={"depth": [af.Image(np.ones((48, 64), np.float32))],
                      "info": [dict(info(64, 48), K=[1, 2, 3, 4])]})


RECORD = """
name: record
inputs:
  depth: {type: Image, to: bag.in0}
  info: {type: CameraInfo, to: bag.in1}
nodes:
  bag: {type: mcap_record, params: {path: camera.mcap, topics: [/camera/depth/image_raw, /camera/depth/camera_info]}}
"""

REPLAY = """
name: replay
params:
  bag: {default: camera.mcap}
nodes:
  play: {type: mcap_source, params: {path: "${bag}", images: [/camera/depth/image_raw], infos: [/camera/depth/camera_info]}}
  cloud: {type: depth_to_cloud, params: {max_range: 4.0}}
edges:
  - {from: play.image0, to: cloud.depth}
  - {from: play.info0, to: cloud.info}
"""


def test_a_recorded_depth_camera_replays_into_the_same_cloud(tmp_path, cli):
    rng = np.random.default_rng(4)
    frames = [rng.integers(300, 5000, (48, 64)).astype(np.uint16) for _ in range(3)]
    cal = info(64, 48)
    stamps = [1_700_000_000_000_000_000 + k * 33_000_000 for k in range(3)]
    rec = af.Graph.from_text(RECORD, file=str(tmp_path / "record.yaml"))
    assert rec.ok, rec.validate()
    rec.run(out=str(tmp_path / "rec"),
            inputs={"depth": [(t, af.Image(f, frame="camera_depth_optical_frame"))
                              for t, f in zip(stamps, frames)],
                    "info": [(t, cal) for t in stamps]})
    bag = tmp_path / "rec" / "camera.mcap"
    assert bag.is_file()
    info_text = subprocess.run([cli, "bag", "info", str(bag)], capture_output=True, text=True)
    assert info_text.returncode == 0, info_text.stderr
    assert "sensor_msgs/msg/CameraInfo" in info_text.stdout
    play = af.Graph.from_text(REPLAY, file=str(tmp_path / "replay.yaml"), set={"bag": str(bag)})
    assert play.ok, play.validate()
    r = play.run(out=str(tmp_path / "play"), outputs=["cloud.cloud"])
    assert r.stamps["cloud.cloud"] == stamps
    for got, depth in zip(r.outputs["cloud.cloud"], frames):
        ref, _ = expected(depth.astype(np.float32) / 1000, cal["K"])
        assert len(got) == len(ref)
        np.testing.assert_allclose(got.points, ref, atol=1e-6)
