"""Readers for bodyspace artifacts, for the notebooks of notebooks_docs/.

Each reader checks what the C++ readers of io/ check where it matters to a figure (format
tags, headers, sizes, SHA-256 of artifact files) and fails with one line naming the file and
the problem. Units are SI as in the files: metres, radians, seconds, world frame with its
origin on the tray surface and z up.

The notebooks find the pipeline's outputs through BODYSPACE_RUN (set by `make docs`, i.e.
.ci/docs; default ../docs_out/run) and write their PNG figures to BODYSPACE_FIGURES (default
../docs_out/figures).
"""

import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REFERENCE_CELL = REPO / "hw" / "data" / "reference_cell" / "cell.json"

# The paper's numbers (Bhat & Mohan 2018) the results page compares with.
PAPER = {
    "neurons": {"tx90l": 478, "rx130b": 476},
    "babbling_points": 10000,
    "body_rmse_mm": 0.04,
}

# The default reward field (learn/reward_field.h: sigma_R = 0.5 m, R_c = 1).
REWARD_SIGMA_M = 0.5
REWARD_RC = 1.0

ARM_COLOURS = {"rx130b": "tab:red", "tx90l": "tab:blue"}


class ArtifactError(RuntimeError):
    """A file that is missing or does not hold what its format says."""


def _fail(where, problem):
    raise ArtifactError(f"{where}: {problem}")


def run_dir():
    """The pipeline output directory the notebooks read."""
    d = Path(os.environ.get("BODYSPACE_RUN", REPO / "docs_out" / "run"))
    if not d.is_dir():
        _fail(d, "no such directory; run `make docs` (or set BODYSPACE_RUN to a pipeline's output)")
    return d


def figures_dir():
    d = Path(os.environ.get("BODYSPACE_FIGURES", REPO / "docs_out" / "figures"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def save_figure(fig, name):
    """Writes the figure as PNG into the figures directory (atomically) and returns its path."""
    path = figures_dir() / name
    tmp = path.with_name(path.name + ".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    os.replace(tmp, path)
    return path


def read_json(path, fmt=None):
    path = Path(path)
    try:
        with open(path) as f:
            j = json.load(f)
    except FileNotFoundError:
        _fail(path, "no such file")
    except json.JSONDecodeError as e:
        _fail(path, f"not JSON: {e}")
    if fmt is not None and (not isinstance(j, dict) or j.get("format") != fmt):
        got = j.get("format") if isinstance(j, dict) else None
        _fail(path, f"format: expected {fmt}, got {got!r}")
    return j


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_manifest(artifact, kind=None, verify=True):
    """manifest.json of an artifact directory (bodyspace.manifest/1); with `verify` every listed
    file's size and SHA-256 are checked, as io::ReadAndVerifyArtifact does."""
    artifact = Path(artifact)
    m = read_json(artifact / "manifest.json", "bodyspace.manifest/1")
    if kind is not None and m.get("kind") != kind:
        _fail(artifact / "manifest.json", f"kind: expected {kind}, got {m.get('kind')!r}")
    if verify:
        for f in m.get("files", []):
            p = artifact / f["name"]
            if not p.is_file():
                _fail(p, "listed in the manifest but missing")
            if p.stat().st_size != f["bytes"]:
                _fail(p, f"{p.stat().st_size} bytes, the manifest says {f['bytes']}")
            if _sha256(p) != f["sha256"]:
                _fail(p, "SHA-256 differs from the manifest's (corrupted or edited)")
    return m


def read_cell(path=REFERENCE_CELL):
    """The cell (bodyspace.cell/1): arms with base positions, the tray, the camera."""
    return read_json(path, "bodyspace.cell/1")


def arm_base_y(cell, arm):
    for a in cell["arms"]:
        if a["name"] == arm:
            return float(a["base"]["position"][1])
    _fail("cell", f"no arm {arm!r}")


BABBLE_HEADER = ["t", "q1", "q2", "q3", "q4", "q5", "q6", "tcp_x", "tcp_y", "tcp_z",
                 "flange_x", "flange_y", "flange_z"]


def read_babble(artifact_or_csv):
    """A babbling log (babble.csv): dict of t (N,), q (N,6) rad, tcp (N,3) m, flange (N,3) m."""
    p = Path(artifact_or_csv)
    if p.is_dir():
        read_manifest(p, "babble")
        p = p / "babble.csv"
    with open(p) as f:
        header = f.readline().strip().split(",")
    if header != BABBLE_HEADER:
        _fail(p, f"header: expected {','.join(BABBLE_HEADER)}")
    data = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != 13:
        _fail(p, f"{data.shape[1]} columns, expected 13")
    if not np.all(np.isfinite(data)):
        _fail(p, "non-finite numbers")
    if np.any(np.diff(data[:, 0]) < 0):
        _fail(p, "time goes backwards")
    return {"t": data[:, 0], "q": data[:, 1:7], "tcp": data[:, 7:10], "flange": data[:, 10:13]}


def read_space_map(artifact):
    """A space-map artifact: nodes (N,3) m and edges (E,3) of 0-based (a, b, age)."""
    artifact = Path(artifact)
    m = read_manifest(artifact, "space-map")
    if m.get("metrics", {}).get("format") != "bodyspace.space-map/1":
        _fail(artifact / "manifest.json", "metrics.format: expected bodyspace.space-map/1")
    nodes_csv = artifact / "nodes.csv"
    with open(nodes_csv) as f:
        if f.readline().strip() != "x,y,z":
            _fail(nodes_csv, "header: expected x,y,z")
    nodes = np.loadtxt(nodes_csv, delimiter=",", skiprows=1, ndmin=2)
    if nodes.shape[1] != 3 or len(nodes) == 0 or not np.all(np.isfinite(nodes)):
        _fail(nodes_csv, "expected one or more rows of 3 finite numbers")
    mtx = artifact / "edges.mtx"
    with open(mtx) as f:
        banner = f.readline().split()
        if banner[:2] != ["%%MatrixMarket", "matrix"] or "coordinate" not in banner \
                or "symmetric" not in banner:
            _fail(mtx, "banner: expected %%MatrixMarket matrix coordinate ... symmetric")
        line = f.readline()
        while line.startswith("%"):
            line = f.readline()
        rows, cols, count = (int(v) for v in line.split())
        if rows != len(nodes) or cols != len(nodes):
            _fail(mtx, f"size {rows} x {cols}, but nodes.csv has {len(nodes)} neurons")
        entries = np.loadtxt(f, ndmin=2) if count else np.zeros((0, 3))
    if len(entries) != count:
        _fail(mtx, f"{len(entries)} entries, the size line says {count}")
    edges = entries.astype(int)
    edges[:, :2] -= 1  # Matrix Market is 1-based
    if count and (edges[:, :2].min() < 0 or edges[:, :2].max() >= len(nodes)):
        _fail(mtx, "an edge names a neuron beyond the map")
    return {"nodes": nodes, "edges": edges, "metrics": m["metrics"]}


def median_edge_length(space):
    e = space["edges"]
    n = space["nodes"]
    return float(np.median(np.linalg.norm(n[e[:, 0]] - n[e[:, 1]], axis=1)))


def shared_mask(own, other):
    """Neurons of `own` where `other` also represents space: within the other map's median
    edge length of its nearest neuron (learn/space_shared.h's default)."""
    radius = median_edge_length(other)
    d = np.sqrt(((own["nodes"][:, None, :] - other["nodes"][None, :, :]) ** 2).sum(-1)).min(1)
    return d <= radius


def default_reward(nodes, robot_y, sigma=REWARD_SIGMA_M, rc=REWARD_RC):
    """The paper's default reward R_i = (exp(-(y_i - Y)^2 / 2 sigma^2) + R_c) / Z, sum R_i = 1."""
    r = np.exp(-((nodes[:, 1] - robot_y) ** 2) / (2.0 * sigma * sigma)) + rc
    return r / r.sum()


def read_scene(path):
    """A scene (bodyspace.scene/1): list of objects with id, kind, position (m), yaw (rad)."""
    s = read_json(path, "bodyspace.scene/1")
    if s.get("frame") != "world":
        _fail(path, "frame: expected world")
    ids = set()
    for i, o in enumerate(s["objects"]):
        for key in ("id", "kind", "position", "yaw"):
            if key not in o:
                _fail(path, f"objects[{i}]: no {key}")
        if o["id"] in ids:
            _fail(path, f"objects[{i}]: duplicate id {o['id']}")
        ids.add(o["id"])
        if len(o["position"]) != 3 or not all(math.isfinite(v) for v in o["position"]):
            _fail(path, f"objects[{i}].position: expected 3 finite numbers")
    return s["objects"]


# The default catalogue (io/catalogue.cc), for footprints and holes in the figures.
CATALOGUE = {
    "fuse-14x51": {"shape": "cylinder", "diameter": 0.014, "height": 0.051},
    "fuse-10x38": {"shape": "cylinder", "diameter": 0.010, "height": 0.038},
    "stand-3x14": {"shape": "box", "length": 0.150, "width": 0.050, "height": 0.040,
                   "holes": [-0.045, 0.0, 0.045]},
    "stand-4x10": {"shape": "box", "length": 0.160, "width": 0.040, "height": 0.035,
                   "holes": [-0.054, -0.018, 0.018, 0.054]},
}


def hole_position(scene, hole):
    """World xy of a hole "<stand>/h<k>" (k = 1.. from the stand's local -x)."""
    stand_id, k = hole.split("/h")
    stand = next(o for o in scene if o["id"] == stand_id)
    x = CATALOGUE[stand["kind"]]["holes"][int(k) - 1]
    c, s = math.cos(stand["yaw"]), math.sin(stand["yaw"])
    return np.array([stand["position"][0] + c * x, stand["position"][1] + s * x])


def draw_scene(ax, scene, filled=(), alpha=1.0, labels=True):
    """Top view of a scene's objects (stands as boxes with their holes, fuses as discs)."""
    import matplotlib.patches as patches
    import matplotlib.transforms as transforms
    for o in scene:
        k = CATALOGUE.get(o["kind"])
        x, y = o["position"][0], o["position"][1]
        if k is None:
            ax.plot(x, y, "kx")
            continue
        if k["shape"] == "box":
            rect = patches.Rectangle((-k["length"] / 2, -k["width"] / 2), k["length"], k["width"],
                                     facecolor="0.8", edgecolor="0.3", alpha=alpha)
            rect.set_transform(transforms.Affine2D().rotate(o["yaw"]).translate(x, y)
                               + ax.transData)
            ax.add_patch(rect)
            for i, _ in enumerate(k["holes"]):
                hole = f"{o['id']}/h{i + 1}"
                hx, hy = hole_position(scene, hole)
                full = hole in filled or hole in o.get("filled", [])
                ax.add_patch(patches.Circle((hx, hy), 0.0075, facecolor="k" if full else "w",
                                            edgecolor="k", alpha=alpha))
        else:
            ax.add_patch(patches.Circle((x, y), k["diameter"] / 2 + 0.004, facecolor="goldenrod",
                                        edgecolor="k", alpha=alpha))
        if labels:
            ax.annotate(o["id"], (x, y), xytext=(4, 4), textcoords="offset points", fontsize=7,
                        alpha=alpha)


def draw_tray(ax, cell):
    import matplotlib.patches as patches
    lo, hi = cell["tray"]["min_xy"], cell["tray"]["max_xy"]
    ax.add_patch(patches.Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], fill=False,
                                   edgecolor="0.5", linestyle="--"))


def draw_map(ax, space, colour, alpha=0.6, mask=None, size=6):
    """A map's neurons and lateral connections, top view (x, y)."""
    from matplotlib.collections import LineCollection
    n, e = space["nodes"], space["edges"]
    ax.add_collection(LineCollection(n[e[:, :2]][:, :, :2], colors=colour, linewidths=0.4,
                                     alpha=alpha * 0.6))
    ax.scatter(n[:, 0], n[:, 1], s=size, c=colour, alpha=alpha, linewidths=0)
    if mask is not None:
        ax.scatter(n[mask, 0], n[mask, 1], s=size * 2.5, facecolors="none", edgecolors="k",
                   linewidths=0.5)


def read_program(path):
    """A program (bodyspace.program/1): arms with home, steps (move trajectories, grasp,
    release, wait)."""
    p = read_json(path, "bodyspace.program/1")
    names = [a["name"] for a in p["arms"]]
    if len(set(names)) != len(names):
        _fail(path, "arms: duplicate names")
    for a in p["arms"]:
        for i, s in enumerate(a["steps"]):
            if s["index"] != i:
                _fail(path, f"{a['name']}.steps[{i}]: index {s['index']}")
            if s["type"] == "move":
                t, q = s["trajectory"]["t"], s["trajectory"]["q"]
                if len(t) != len(q) or len(t) < 2 or any(len(r) != 6 for r in q):
                    _fail(path, f"{a['name']}.steps[{i}].trajectory: sizes")
    return p


class BodyModel:
    """A learnt body model (bodyspace.body-model/1): q (rad) -> tcp [and flange] (m)."""

    def __init__(self, path):
        path = Path(path)
        if path.is_dir():
            read_manifest(path, "body-model")
            path = path / "body_model.txt"
        lines = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
        if not lines or lines[0] != ["bodyspace.body-model/1"]:
            _fail(path, "first line: expected bodyspace.body-model/1")
        it = iter(lines[1:])
        fields = {}
        self.layers = []
        for rec in it:
            key = rec[0]
            if key in ("input_offset", "input_scale", "output_offset", "output_scale",
                       "domain_lower", "domain_upper"):
                fields[key] = np.array([float(v) for v in rec[1:]])
            elif key in ("arm", "inputs", "outputs", "layers"):
                fields[key] = rec[1:]
            elif key == "layer":
                act, units, inputs = rec[2], int(rec[3]), int(rec[4])
                w = np.array([[float(v) for v in next(it)] for _ in range(units)])
                b = next(it)
                if b[0] != "biases" or int(b[1]) != units:
                    _fail(path, f"layer {rec[1]}: expected biases {units}")
                if w.shape != (units, inputs):
                    _fail(path, f"layer {rec[1]}: weights are not {units} x {inputs}")
                self.layers.append((act, w, np.array([float(v) for v in b[2:]])))
            elif key == "end":
                break
            else:
                _fail(path, f"unknown record {key!r}")
        self.arm = fields.get("arm", [""])[0]
        self.outputs = fields["outputs"][1:]
        self.in_off, self.in_scale = fields["input_offset"], fields["input_scale"]
        self.out_off, self.out_scale = fields["output_offset"], fields["output_scale"]
        if len(self.layers) != int(fields["layers"][0]):
            _fail(path, "layer count differs from the layers record")

    def __call__(self, q):
        """Outputs (N, len(outputs)) for joint angles q (N, 6) rad."""
        a = (np.atleast_2d(q) - self.in_off) / self.in_scale
        for act, w, b in self.layers:
            a = a @ w.T + b
            if act == "tanh":
                a = np.tanh(a)
        return self.out_off + self.out_scale * a

    def tcp(self, q):
        return self(q)[:, :3]
