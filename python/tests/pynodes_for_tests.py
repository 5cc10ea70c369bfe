"""Node classes the tests load by module and class name (graph files: type: python)."""
import numpy as np

import affordflow as af


class PassCloud(af.Node):
    """Forwards every cloud it gets, as it got it."""

    doc = "forwards clouds"
    inputs = {"in": "PointCloud"}
    outputs = {"out": af.Port("PointCloud", "the same clouds", same_as="in")}

    def process(self, ctx):
        ctx.emit("out", ctx.get("in"))


class CopyCloud(af.Node):
    """Builds a new cloud from the numpy arrays of each it gets (a copy through numpy)."""

    inputs = {"in": af.Port("PointCloud", frame="hand")}
    outputs = {"out": af.Port("PointCloud", frame="hand")}

    def process(self, ctx):
        c = ctx.get("in")
        ctx.emit("out", af.PointCloud(np.array(c.points), normals=c.normals, rgb=c.rgb,
                                      frame=c.frame))


class Scale(af.Node):
    """Multiplies the coordinates by `factor`."""

    inputs = {"in": "PointCloud"}
    outputs = {"out": af.Port("PointCloud", same_as="in")}
    params = {"factor": af.Param(2.0, "the factor", min=0.0)}

    def process(self, ctx):
        c = ctx.get("in")
        ctx.emit("out", af.PointCloud(c.points * np.float32(self.factor), frame=c.frame))


class Fails(af.Node):
    """Raises on its second packet."""

    inputs = {"in": "any"}
    outputs = {"out": af.Port("any", same_as="in")}

    def open(self, env):
        self.seen = 0

    def process(self, ctx):
        self.seen += 1
        if self.seen == 2:
            return 1 / 0
        ctx.emit("out", ctx.get("in"))


class Countdown(af.Node):
    """A source: `n` records, then the end of its stream."""

    outputs = {"record": "Record"}
    params = {"n": 3}

    def open(self, env):
        self.i = 0

    def process(self, ctx):
        if self.i >= self.n:
            ctx.end_of_stream()
            return
        ctx.emit("record", {"i": self.i, "half": self.i / 2, "name": f"row{self.i}"},
                 timestamp=self.i)
        self.i += 1
