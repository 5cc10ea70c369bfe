"""Graphs from Python: load, validate (the CLI's diagnostics), run (the CLI's bytes), feed and
collect ports."""
import glob
import os
import pathlib
import threading
import time

import numpy as np
import pytest

import affordflow as af
from conftest import run_cli, tree_bytes


@pytest.mark.parametrize("graph,sets", [
    ("graphs/examples/omsegi_features.yaml", {}),
    ("graphs/examples/omsegi_features.yaml", {"preset": "EGI", "seed": 7}),
    ("graphs/examples/crop_clouds.yaml", {}),
    ("graphs/examples/table_to_json.yaml", {}),
])
def test_a_run_from_python_writes_the_bytes_the_cli_writes(cli, tmp_path, graph, sets):
    args = [x for k, v in sets.items() for x in ("--set", f"{k}={v}")]
    run_cli(cli, "run", graph, "--out", str(tmp_path / "cli"), "--threads", "2", "--quiet", *args)
    r = af.Graph.load(graph, set=sets).run(threads=2, out=str(tmp_path / "py"))
    assert r.ok and not r.interrupted and r.threads == 2
    cli_files, py_files = tree_bytes(tmp_path / "cli"), tree_bytes(tmp_path / "py")
    assert sorted(py_files) == sorted(cli_files)
    assert len(py_files) >= 2  # graph.resolved.yaml and what the nodes wrote
    for name in cli_files:
        assert py_files[name] == cli_files[name], name
    # The summary is the CLI's, but for the timings.
    assert {n["name"] for n in r.summary["nodes"]} == {n["name"] for n in af.Graph.load(graph).nodes}
    assert (tmp_path / "py" / "summary.json").is_file()


def invalid_graphs():
    return sorted(glob.glob("tests/data/graphs/invalid-*.yaml", root_dir=pathlib.Path(__file__).parents[2]))


@pytest.mark.parametrize("graph", invalid_graphs())
def test_validate_gives_the_diagnostics_of_affordflow_validate(cli, graph):
    p = run_cli(cli, "validate", graph, check=False)
    assert p.returncode == 1
    expected = p.stdout.splitlines(keepends=True)
    assert expected[-1].startswith(f"{graph}: ")  # "FILE: N error(s)"
    ds = af.Graph.load(graph).validate()
    assert ds, graph
    assert "".join(f"{d}\n" for d in ds) == "".join(expected[:-1])
    for d in ds:
        assert isinstance(d, af.Diagnostic)
        assert d.file.startswith("tests/data/graphs/") and d.line > 0 and d.column > 0 and d.code


def test_an_invalid_graph_raises_graph_error_with_its_diagnostics():
    g = af.Graph.load("tests/data/graphs/invalid-type-mismatch.yaml")
    assert not g.ok
    with pytest.raises(af.GraphError) as e:
        g.run(out="unused")
    assert [d.code for d in e.value.diagnostics] == ["type-mismatch"]
    assert "invalid-type-mismatch.yaml:5:5" in str(e.value)


def test_a_missing_file_is_a_diagnostic_not_an_exception():
    ds = af.Graph.load("no/such/graph.yaml").validate()
    assert len(ds) == 1 and "no/such/graph.yaml" in str(ds[0])


def test_overrides_take_python_values():
    g = af.Graph.load("graphs/examples/crop_clouds.yaml", set={"box_min": [0.0, -0.2, -0.1]})
    assert g.ok, g.validate()
    crop = next(n for n in g.nodes if n["name"] == "crop")
    assert crop["params"]["min"] == "[0.0, -0.2, -0.1]"
    bad = af.Graph.load("graphs/examples/crop_clouds.yaml", set={"box_min": "oops"})
    assert not bad.ok and bad.validate()[0].code == "param-type"
    with pytest.raises(TypeError, match="set="):
        af.Graph.load("graphs/examples/crop_clouds.yaml", set=["box_min=1"])


def test_a_fed_input_replaces_the_files_source_and_outputs_are_collected(tmp_path):
    rng = np.random.default_rng(3)
    clouds = [af.PointCloud(rng.uniform(-0.1, 0.1, (500, 3)), frame="hand") for _ in range(3)]
    g = af.Graph.load("graphs/examples/omsegi_features.yaml")
    r = g.run(threads=2, out=str(tmp_path), inputs={"normals.in": clouds},
              outputs=["omsegi.features", "normals.out"])
    # The file reader fed normals.in in the file: it is gone, the tables have our three rows.
    assert "load" not in {n["name"] for n in r.summary["nodes"]}
    features = r.outputs["omsegi.features"]
    assert len(features) == 3 and r.stamps["omsegi.features"] == [0, 1, 2]
    assert all(isinstance(f, af.FeatureVector) and len(f) == 296 for f in features)
    assert features[0].descriptor == "omsegi:BALAN" and features[0].names[0].startswith("l0_")
    assert all(abs(float(np.sum(f.values[:8])) - 1.0) < 1e-5 for f in features)  # level 0 sums to 1
    normals = r.outputs["normals.out"]
    assert [len(c) for c in normals] == [500, 500, 500] and normals[0].normals.shape == (500, 3)
    rows = (tmp_path / "omsegi.csv").read_text().splitlines()
    assert len(rows) == 4  # header + 3


ROUND_TRIP = """
name: round_trip
inputs:
  value: {{type: {type}, to: pass.in}}
outputs:
  value: {{type: {type}, from: pass.out}}
nodes:
  pass: {{type: pass_through}}
"""


def test_values_round_trip_through_a_graph_without_changing_a_bit(tmp_path):
    rng = np.random.default_rng(5)
    pts = rng.standard_normal((5000, 3)).astype(np.float32)
    pts[7] = [np.nan, np.inf, -0.0]
    nrm = rng.standard_normal((5000, 3)).astype(np.float32)
    rgb = rng.integers(0, 0xFFFFFF, 5000, dtype=np.uint32)
    cloud = af.PointCloud(pts, normals=nrm, rgb=rgb, frame="camera")
    depth = rng.uniform(0.2, 2.0, (48, 64)).astype(np.float32)
    colour = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
    mm = rng.integers(0, 65535, (48, 64), dtype=np.uint16)
    fv = af.FeatureVector(rng.standard_normal(296).astype(np.float32), descriptor="x")
    record = {"tool": "rake3", "phi": -45.0, "trial": 2, "big": 2**62}
    graphs = {}
    for t in ("PointCloud", "Image", "FeatureVector", "Record"):
        graphs[t] = af.Graph.from_text(ROUND_TRIP.format(type=t), file=str(tmp_path / f"{t}.yaml"))
        assert graphs[t].ok, graphs[t].validate()
    for value, t in [(cloud, "PointCloud"), (pts, "PointCloud"), (af.Image(depth, frame="camera"), "Image"),
                     (af.Image(colour), "Image"), (af.Image(mm), "Image"),
                     (af.Image(mm, encoding="label16"), "Image"), (fv, "FeatureVector"), (record, "Record")]:
        r = graphs[t].run(threads=2, out=str(tmp_path / "run"), inputs={"value": [value, value]},
                  outputs=["value"])
        got = r.outputs["value"]
        assert len(got) == 2
        if isinstance(value, dict):
            assert got[0] == value and type(got[0]["trial"]) is int
        elif isinstance(value, np.ndarray):
            assert isinstance(got[0], af.PointCloud)
            assert got[0].points.tobytes() == value.tobytes()
        elif isinstance(value, af.PointCloud):
            assert got[0].points.tobytes() == pts.tobytes()
            assert got[0].normals.tobytes() == nrm.tobytes()
            assert got[0].rgb.tobytes() == rgb.tobytes() and got[0].frame == "camera"
        elif isinstance(value, af.Image):
            assert got[0].array.tobytes() == value.array.tobytes()
            assert got[0].encoding == value.encoding and got[0].array.dtype == value.array.dtype
        else:
            assert got[0].values.tobytes() == value.values.tobytes()


def test_arrays_out_of_the_engine_are_read_only_views():
    c = af.PointCloud(np.zeros((10, 3)), frame="hand")
    a, b = c.points, c.points
    assert not a.flags.writeable and a.dtype == np.float32 and a.shape == (10, 3)
    assert np.shares_memory(a, b)  # both views of the one C++ buffer
    with pytest.raises(ValueError):
        a[0, 0] = 1


def test_bad_arguments_are_python_exceptions_with_clear_messages(tmp_path):
    g = af.Graph.load("graphs/examples/omsegi_features.yaml")
    cloud = af.PointCloud(np.zeros((4, 3)), frame="hand")
    with pytest.raises(KeyError, match="no node 'normal'.*did you mean 'normals'"):
        g.run(out=str(tmp_path), inputs={"normal.in": [cloud]})
    with pytest.raises(KeyError, match="no input 'inn'.*did you mean 'in'"):
        g.run(out=str(tmp_path), inputs={"normals.inn": [cloud]})
    with pytest.raises(KeyError, match="no output 'feature'"):
        g.run(out=str(tmp_path), outputs=["omsegi.feature"])
    with pytest.raises(TypeError, match=r"inputs\['normals.in'\]\[0\].*Image"):
        g.run(out=str(tmp_path), inputs={"normals.in": [af.Image(np.zeros((2, 2), np.uint8))]})
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), not \(4, 2\)"):
        af.PointCloud(np.zeros((4, 2)))
    with pytest.raises(TypeError, match="array of numbers"):
        af.PointCloud("not an array")
    with pytest.raises(ValueError, match="3 normals for 4 points"):
        af.PointCloud(np.zeros((4, 3)), normals=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="unknown encoding 'rgb16'"):
        af.Image(np.zeros((2, 2), np.uint16), encoding="rgb16")
    with pytest.raises(ValueError, match="timestamps must increase"):
        g.run(out=str(tmp_path), inputs={"normals.in": [(5, cloud), (5, cloud)]})
    with pytest.raises(ValueError, match="threads"):
        g.run(threads=-1)
    with pytest.raises(af.GraphError, match="write outside"):
        af.Graph.load("graphs/examples/crop_clouds.yaml", set={"save.directory": "/tmp/elsewhere"}).run(out=str(tmp_path))


def test_a_graph_with_interface_inputs_needs_them_fed(tmp_path):
    g = af.Graph.from_text(ROUND_TRIP.format(type="PointCloud"), file=str(tmp_path / "g.yaml"))
    assert g.inputs == ["value"] and g.outputs == ["value"]
    with pytest.raises(ValueError, match="input 'value' is not fed"):
        g.run(out=str(tmp_path))


def test_the_gil_is_released_while_the_engine_runs(tmp_path):
    g = af.Graph.load("graphs/examples/ticker.yaml", set={"count": 20, "period_s": 0.05})
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    r = g.run(out=str(tmp_path))
    done.set()
    t.join()
    assert r.ok and r.wall_s >= 0.9
    assert ticks > 200  # about 1000 in the second the graph runs, if Python could run meanwhile


def test_node_types_lists_what_affordflow_nodes_lists(cli):
    listed = run_cli(cli, "nodes").stdout
    types = af.node_types()
    assert {"omsegi", "estimate_normals", "cloud_file_source", "csv_sink", "python"} <= {
        n["name"] for n in types}
    # Every C++ node type is the CLI's; the Python ones (category python) only Python has.
    cpp = [n for n in types if n["category"] != "python"]
    assert len(cpp) > 40
    for n in cpp:
        assert f"{n['name']}  [{n['category']}]" in listed, n["name"]


def test_set_keeps_each_list_item_whole():
    g = af.Graph.load("graphs/experiments/drag_affordances.yaml",
                      set={"learn.features": ["BALAN", "EGI, OCCUP"]})
    ds = g.validate()
    if g.ok:  # two items, the second as given (not split into EGI and OCCUP)
        learn = next(n for n in g.nodes if n["name"] == "learn")
        assert learn["params"]["features"] == '["BALAN", "EGI, OCCUP"]'
    else:
        assert any("EGI, OCCUP" in d.message for d in ds), ds


def test_a_port_type_without_a_python_class_is_a_type_error(tmp_path):
    g = af.Graph.from_text("""
name: pose
inputs:
  pose: {type: ToolPose, to: model.pose}
nodes:
  model: {type: tool_canonical_cloud}
""", file=str(tmp_path / "p.yaml"))
    assert g.ok, g.validate()
    with pytest.raises(TypeError, match="type ToolPose, which Python cannot feed"):
        g.run(out=str(tmp_path / "run"), inputs={"pose": [{"tool": "hook3"}]})
