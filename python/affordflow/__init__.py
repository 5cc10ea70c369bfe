"""affordflow from Python: run graphs, get numpy arrays, call the algorithms, write nodes.

The C++ engine does the work; this package is a way in. Five lines::

    import affordflow as af
    g = af.Graph.load("graphs/examples/features_from_cloud.yaml")
    r = g.run(threads=2, out="runs/py", outputs=["omsegi.features"])
    v = r.outputs["omsegi.features"][0]          # an affordflow.FeatureVector
    print(v.descriptor, v.values[:8])             # a read-only float32 numpy view

Values on ports are Python objects: PointCloud (points (N, 3) float32 metres, normals, rgb,
frame), Image (array, encoding, frame), FeatureVector (values, names, descriptor), CameraView,
Dataset (columns() for pandas), a dict for a Record, and affordflow.Packet for the types Python
has no class for. Arrays that come out of the engine are read-only views of its buffers.

A node written in Python is a subclass of Node (below) registered with register_node(), or named
in a graph file as ``type: python`` with ``params: {module: ..., class: ...}``.
"""

from ._affordflow import (  # noqa: F401  (the public names of the compiled part)
    CameraView,
    Context,
    Dataset,
    Diagnostic,
    FeatureVector,
    Graph,
    GraphError,
    Image,
    Packet,
    PointCloud,
    RunError,
    RunResult,
    SourceLocation,
    __version__,
    node_types,
)
from . import _affordflow

try:  # the algorithms, in builds with the features, learning and simulator areas
    from ._affordflow import algorithms  # noqa: F401
except ImportError:  # pragma: no cover - a build without those areas
    algorithms = None


class Port:
    """A port of a Python node, where a plain type name is not enough.

    type: a port type name (PointCloud, Image, FeatureVector, Record, CameraView, Dataset,
    MarkerArray, any). Inputs: optional, collect (gather the whole stream; process() runs once at
    its end), fan_in, queue (capacity), frame and fields (what the input requires). Outputs:
    same_as (carry the type of that input: for type "any"), frame and fields (what it promises).
    """

    def __init__(self, type, doc="", *, optional=False, collect=False, fan_in=False, queue=None,
                 frame="", fields=None, same_as=""):
        self.type = type
        self.doc = doc
        self.optional = optional
        self.collect = collect
        self.fan_in = fan_in
        self.queue = queue
        self.frame = frame
        self.fields = fields
        self.same_as = same_as


class Param:
    """A parameter of a Python node with its documentation and limits.

    The kind is the default's: bool, int, float, str, a list of floats or of strs. min and max
    bound numbers (inclusive); choices lists the allowed strs. The loader checks values given in
    a graph file against them, as for every node.
    """

    def __init__(self, default, doc="", *, min=None, max=None, choices=None):
        self.default = default
        self.doc = doc
        self.min = min
        self.max = max
        self.choices = choices


class Node:
    """Base class of nodes written in Python.

    Class attributes: ``inputs`` and ``outputs`` (dicts of name: type name or Port), ``params``
    (dict of name: default or Param), ``doc``, ``category``, ``sync`` ("same_timestamp": fire
    with one packet of each connected input of one timestamp; "latest"; "merge"). Ports that
    depend on the parameters come from a classmethod ``ports(params) -> (inputs, outputs)``
    instead; a classmethod ``validate(params)`` may return a problem as text.

    The engine makes one instance per graph node, with the node's parameters as keyword
    arguments (set as attributes by this constructor), then calls ``open(env)`` once,
    ``process(ctx)`` per firing (for a source, until it calls ``ctx.end_of_stream()``) and
    ``finish(ctx)`` once. ``ctx.get(port)`` reads an input, ``ctx.emit(port, value)`` sends.
    An exception fails the run with its traceback and the node's name.
    """

    inputs = {}
    outputs = {}
    params = {}
    doc = ""
    category = "python"
    sync = "same_timestamp"

    def __init__(self, **params):
        for name, value in params.items():
            setattr(self, name, value)

    def open(self, env):
        """Called once before data flows; env: name, type, graph_dir, run_dir, threads."""

    def process(self, ctx):
        raise NotImplementedError(f"{type(self).__name__}.process(ctx)")

    def finish(self, ctx):
        """Called once after the last input (sources: after end_of_stream)."""


def register_node(cls, name=None):
    """Registers a Node subclass as a node type (``name``, else ``cls.type``, else the class's
    name), usable in graph files loaded afterwards. Registering the same class again does
    nothing; another class under a taken name is a ValueError. Returns the class, so it can be a
    decorator: ``@affordflow.register_node``."""
    if not (isinstance(cls, type) and issubclass(cls, Node)):
        raise TypeError("register_node takes a subclass of affordflow.Node")
    _affordflow._register_node(name or getattr(cls, "type", None) or cls.__name__, cls)
    return cls


__all__ = [
    "CameraView", "Context", "Dataset", "Diagnostic", "FeatureVector", "Graph", "GraphError",
    "Image", "Node", "Packet", "Param", "PointCloud", "Port", "RunError", "RunResult",
    "SourceLocation", "algorithms", "node_types", "register_node",
]
