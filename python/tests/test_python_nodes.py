"""Nodes written in Python, in graphs with C++ nodes."""
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import affordflow as af
from conftest import ROOT, tree_bytes

import pynodes_for_tests as nodes  # noqa: E402  (python/tests is on sys.path under pytest)

af.register_node(nodes.PassCloud, "py_pass_cloud")
af.register_node(nodes.CopyCloud, "py_copy_cloud")
af.register_node(nodes.Scale, "py_scale")
af.register_node(nodes.Countdown, "py_countdown")

# omsegi_features with one node between the reader and the normals: C++ pass_through, or a node
# written in Python (registered by name, or named by module and class).
CHAIN = """
name: chain
nodes:
  load: {{type: cloud_file_source, params: {{path: {data}, frame: hand}}}}
  middle: {middle}
  normals: {{type: estimate_normals}}
  omsegi: {{type: omsegi, params: {{preset: BALAN}}}}
  rows: {{type: feature_to_record}}
  table: {{type: csv_sink, params: {{path: omsegi.csv}}}}
  normal_stats: {{type: csv_sink, params: {{path: normals.csv}}}}
edges:
  - {{from: load.cloud, to: middle.in}}
  - {{from: middle.out, to: normals.in}}
  - {{from: normals.out, to: omsegi.cloud}}
  - {{from: normals.stats, to: normal_stats.record}}
  - {{from: omsegi.features, to: rows.features}}
  - {{from: rows.record, to: table.record}}
"""
DATA = str(ROOT / "graphs/examples/data")


def run_chain(tmp_path, name, middle):
    g = af.Graph.from_text(CHAIN.format(data=DATA, middle=middle), file=str(tmp_path / f"{name}.yaml"))
    assert g.ok, "\n".join(map(str, g.validate()))
    r = g.run(threads=2, out=str(tmp_path / name))
    assert r.ok, r.error
    return tree_bytes(tmp_path / name, skip=("summary.json", "graph.resolved.yaml"))


@pytest.mark.parametrize("middle", [
    "{type: py_pass_cloud}",
    "{type: py_copy_cloud}",
    "{type: python, params: {module: pynodes_for_tests, class: PassCloud, path: python/tests}}",
])
def test_a_python_node_among_cpp_nodes_on_two_threads_gives_the_cpp_result(tmp_path, middle):
    cpp = run_chain(tmp_path, "cpp", "{type: pass_through}")
    py = run_chain(tmp_path, "py", middle)
    assert sorted(py) == sorted(cpp) == ["normals.csv", "omsegi.csv"]
    assert py == cpp
    assert len(cpp["omsegi.csv"].splitlines()) == 4  # three tool clouds


def test_parameters_of_a_python_node_are_checked_and_used(tmp_path):
    ok = run_chain(tmp_path, "scaled", "{type: py_scale, params: {factor: 1.0}}")
    assert ok == run_chain(tmp_path, "cpp", "{type: pass_through}")
    g = af.Graph.from_text(CHAIN.format(data=DATA, middle="{type: py_scale, params: {factor: -1}}"),
                           file=str(tmp_path / "bad.yaml"))
    [d] = g.validate()
    assert d.code == "param-range" and "factor" in d.message and d.line == 5
    g = af.Graph.from_text(
        CHAIN.format(data=DATA, middle="{type: python, params: {module: pynodes_for_tests, class: Scale, "
                                       "path: python/tests, args: [factr=2]}}"),
        file=str(tmp_path / "bad2.yaml"))
    [d] = g.validate()
    assert "no parameter 'factr'" in d.message and "did you mean 'factor'" in d.message


def test_a_python_source_feeds_cpp_sinks(tmp_path):
    g = af.Graph.from_text("""
name: source
nodes:
  rows: {type: py_countdown, params: {n: 4}}
  table: {type: csv_sink, params: {path: rows.csv}}
edges:
  - {from: rows.record, to: table.record}
""", file=str(tmp_path / "s.yaml"))
    r = g.run(out=str(tmp_path / "run"), outputs=["rows.record"])
    assert r.ok
    assert [x["i"] for x in r.outputs["rows.record"]] == [0, 1, 2, 3]
    assert (tmp_path / "run/rows.csv").read_text().splitlines() == [
        "i,half,name", "0,0.0,row0", "1,0.5,row1", "2,1.0,row2", "3,1.5,row3"]


def test_an_exception_in_a_python_node_stops_the_run_with_its_traceback_and_name(tmp_path):
    middle = "{type: python, params: {module: pynodes_for_tests, class: Fails, path: python/tests}}"
    g = af.Graph.from_text(CHAIN.format(data=DATA, middle=middle), file=str(tmp_path / "f.yaml"))
    with pytest.raises(af.RunError) as e:
        g.run(threads=2, out=str(tmp_path / "run"))
    text = str(e.value)
    assert "'middle'" in text  # the node's name
    assert "Traceback" in text and "ZeroDivisionError" in text and "pynodes_for_tests.py" in text
    assert not e.value.result.ok
    r = g.run(threads=2, out=str(tmp_path / "run2"), check=False)
    assert not r.ok and "ZeroDivisionError" in r.error


def test_declarations_are_checked_when_a_class_is_registered():
    class NoPorts(af.Node):
        inputs = {"in": "Cloud"}

        def process(self, ctx):
            pass

    with pytest.raises(ValueError, match="unknown port type 'Cloud'"):
        af.register_node(NoPorts, "py_bad_ports")

    class BadDefault(af.Node):
        params = {"x": object()}

        def process(self, ctx):
            pass

    with pytest.raises(TypeError, match="default"):
        af.register_node(BadDefault, "py_bad_default")
    with pytest.raises(ValueError, match="already a node type"):
        af.register_node(nodes.PassCloud, "omsegi")
    with pytest.raises(ValueError, match="already registered"):
        af.register_node(nodes.CopyCloud, "py_pass_cloud")
    af.register_node(nodes.PassCloud, "py_pass_cloud")  # the same again: fine
    with pytest.raises(TypeError):
        af.register_node(object, "py_object")


def test_a_python_node_type_is_listed_with_its_ports_and_params():
    [t] = [n for n in af.node_types() if n["name"] == "py_scale"]
    assert t["inputs"] == [("in", "PointCloud", "")]
    assert t["params"][0][:3] == ("factor", "double", "2.0")


def test_ctrl_c_stops_a_run_cleanly_and_raises_keyboard_interrupt(tmp_path):
    script = textwrap.dedent(f"""
        import affordflow as af, sys, time
        g = af.Graph.load("graphs/examples/ticker.yaml", set={{"count": 0, "period_s": 0.01}})
        print("running", flush=True)
        try:
            g.run(out={str(tmp_path / "run")!r})
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(7)
    """)
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "running"
    import time
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=20)
    assert p.returncode == 7, err
    assert "interrupted" in out
    import json
    summary = json.loads((tmp_path / "run/summary.json").read_text())
    assert summary["interrupted"] is True
    rows = (tmp_path / "run/ticks.csv").read_text().splitlines()
    assert len(rows) > 10  # the table was flushed on the way out


def test_a_graph_that_runs_while_its_own_node_module_is_imported_does_not_hang(tmp_path):
    # The module runs a graph naming one of its own classes at import time: the class is found
    # when the graph loads (on this thread), not imported again on the engine's thread, which
    # would wait for this import's lock for ever.
    (tmp_path / "selfnodes.py").write_text(textwrap.dedent(f"""
        import numpy as np
        import affordflow as af

        class Pass(af.Node):
            inputs = {{"in": "PointCloud"}}
            outputs = {{"out": af.Port("PointCloud", same_as="in")}}

            def process(self, ctx):
                ctx.emit("out", ctx.get("in"))

        g = af.Graph.from_text('''
        name: self
        inputs:
          cloud: {{type: PointCloud, to: p.in}}
        outputs:
          cloud: {{type: PointCloud, from: p.out}}
        nodes:
          p: {{type: python, params: {{module: selfnodes, class: Pass, path: {str(tmp_path)!r}}}}}
        ''', file="self.yaml")
        r = g.run(out={str(tmp_path / "run")!r}, inputs={{"cloud": [np.zeros((3, 3), np.float32)]}},
                  outputs=["cloud"])
        print("ran", r.ok, len(r.outputs["cloud"][0]))
    """))
    p = subprocess.run([sys.executable, "-c", "import selfnodes"], cwd=tmp_path, timeout=60,
                       capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(
                           [os.environ.get("PYTHONPATH", ""), str(tmp_path)])))
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "ran True 3"


def test_graph_files_cannot_use_the_runs_own_feed_and_collect_nodes(tmp_path):
    g = af.Graph.from_text("""
name: steal
nodes:
  rows: {type: py_countdown, params: {n: 2}}
  grab: {type: python_collect, params: {slot: 1}}
edges:
  - {from: rows.record, to: grab.in}
""", file=str(tmp_path / "s.yaml"))
    with pytest.raises(af.RunError, match="slot 1 is not one of a run's"):
        g.run(out=str(tmp_path / "run"), outputs=["rows.record"])
