"""tryon: virtual try-on geometry with exact answers, from Python.

numpy in, numpy out: positions are float64 arrays of shape (n, 3) in metres,
faces int32 arrays of shape (n, 3). Every function computes what the
command line computes, with the same code (docs/python.md):

    V, F = tryon.read_mesh("base.obj", groups=["body"], scale=0.1)
    report = tryon.mesh_report(V, F)                # tryon info --json's "report"
    r = tryon.verify(V, F, GV, GF)                  # tryon verify: status, lists as arrays
    b = tryon.bind(V, F, GV, m=8, backend="grid")   # coat-to-mesh binding
    GV2 = b.deform(V2)                              # the garment on a deformed body
    r = tryon.rig(V, F)                             # our skeleton embedded, bone-heat weights
    P = tryon.skin(r, V, F, {"l_elbow": (0, -90, 0)})  # posed (tryon pose --rotate)
    body = tryon.ReshapeModel("model.bin").reshape({"height": 1.8, ...})  # the seven parameters
    tryon.measure(body["V"], body["F"])["parameters"]  # the tape measure
    m = tryon.motion.read_bvh("01_01.bvh")          # joints, channels, values (#frames x #channels)
    faces, dist, build_ms, query_ms = tryon.nearest_triangles("aabb", V, F, points, m=8)

Errors are exceptions with the command line's messages: tryon.InvalidInput
(bad input; a ValueError-like error of the caller's), tryon.IoError (a file
that cannot be read or written), both tryon.Error.
"""
import json as _json

from ._tryon import (  # noqa: F401
    Binding,
    Error,
    ReshapeModel,
    Rig,
    InvalidInput,
    IoError,
    SequenceVerifier,
    VerifyResult,
    bind,
    measure,
    nearest_triangles,
    read_mesh,
    rig,
    skin,
    verify,
    write_mesh,
)
from . import _tryon
from . import motion  # noqa: F401  (tryon.motion.read_bvh)

__all__ = [
    "Binding", "Error", "InvalidInput", "IoError", "ReshapeModel", "Rig", "SequenceVerifier", "VerifyResult",
    "animate", "bind", "measure", "mesh_report", "reshape_model", "nearest_triangles", "read_mesh", "rig", "skin", "verify", "write_mesh",
]


def mesh_report(V, F, self_intersections=True):
    """The mesh's validation report as a dict: what `tryon info --json` gives
    under "report" (closed, manifold, oriented, outward, genus, components,
    boundary loops, non-manifold and degenerate elements, self-intersecting
    face pairs when `self_intersections`)."""
    return _json.loads(_tryon.mesh_report_json(V, F, self_intersections))


def _result_to_dict(self, name="frame 0", max_listed=200):
    """The frame's record as `tryon verify --json` writes it under "frames"."""
    return _json.loads(self.to_json(name, max_listed))


VerifyResult.to_dict = _result_to_dict


reshape_model = ReshapeModel  # tryon.reshape_model(path).reshape(parameters)


def animate(config, out_dir):
    """Runs `tryon animate` with the configuration `config` (a dict in the
    JSON form of docs/pipeline.md; relative paths are taken from the current
    folder) into the folder `out_dir`, and returns report.json as a dict."""
    return _json.loads(_tryon.animate_json(_json.dumps(config), str(out_dir)))


def _sparse_weights(self):
    """The weights as a scipy.sparse CSR matrix (#V by #joints), when scipy is installed."""
    import numpy as np
    from scipy.sparse import csr_matrix
    used = self.joint >= 0
    rows = np.nonzero(used)[0]
    return csr_matrix((self.weight[used], (rows, self.joint[used])), shape=(self.joint.shape[0], len(self.joint_names)))


Rig.sparse_weights = _sparse_weights
