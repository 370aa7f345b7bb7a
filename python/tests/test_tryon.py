"""The Python package against the command line (issue 27): the same inputs
give the same answers, bit for bit where the command line writes exact
numbers; arrays have the documented dtypes and shapes and own their memory;
bad input raises tryon.InvalidInput with the command line's message.

Run by ctest (PYTHONPATH=<build>/python, TRYON_CLI=<build>/apps/tryon/tryon).
"""
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import tryon

CLI = os.environ.get("TRYON_CLI", "tryon")


def run_cli(*args, check=True):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode not in (0, 3):
        raise AssertionError(f"tryon {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
    return r


def need(path, what):
    """`path` if it exists; else a failure under CI (CI=true), a skip elsewhere (shown as a skip)."""
    if not os.path.exists(path):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{path} is missing ({what}); CI needs it")
        pytest.skip(f"{path} is missing ({what})")
    return path


@pytest.fixture(scope="session")
def dressed(tmp_path_factory):
    """The generated mannequin and suit (small), as files and arrays."""
    d = tmp_path_factory.mktemp("dressed")
    run_cli("-q", "generate", "--body", d / "body.obj", "--garment", "suit", "--garment-out", d / "suit.obj",
            "--faces", 4000, "--garment-faces", 3000)
    V, F = tryon.read_mesh(str(d / "body.obj"))
    GV, GF = tryon.read_mesh(str(d / "suit.obj"))
    return {"dir": d, "V": V, "F": F, "GV": GV, "GF": GF}


def shrunk_garment(dressed, d):
    """The suit pulled 2 cm towards the body's axis: it penetrates."""
    GV = dressed["GV"].copy()
    axis = dressed["V"].mean(axis=0)
    radial = GV - axis
    radial[:, 1] = 0
    GV -= 0.02 * radial / np.linalg.norm(radial, axis=1, keepdims=True)
    path = d / "shrunk.obj"
    tryon.write_mesh(str(path), GV, dressed["GF"])
    return GV, path


def test_read_mesh_gives_float64_positions_and_int32_faces_owning_their_memory(dressed):
    V, F = dressed["V"], dressed["F"]
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3
    assert F.dtype == np.int32 and F.ndim == 2 and F.shape[1] == 3
    assert V.flags["C_CONTIGUOUS"] and F.flags["C_CONTIGUOUS"]
    # Handed over from C++ without a copy: numpy does not own it, a capsule does.
    assert not V.flags["OWNDATA"] and V.base is not None
    info = json.loads(run_cli("info", dressed["dir"] / "body.obj", "--json").stdout)
    assert V.shape[0] == info["report"]["vertices"] and F.shape[0] == info["report"]["faces"]


def test_write_mesh_round_trips_exactly(dressed, tmp_path):
    tryon.write_mesh(str(tmp_path / "copy.obj"), dressed["V"], dressed["F"])
    V, F = tryon.read_mesh(str(tmp_path / "copy.obj"))
    assert np.array_equal(V, dressed["V"]) and np.array_equal(F, dressed["F"])
    # Any integer dtype and layout is accepted, converted once.
    tryon.write_mesh(str(tmp_path / "copy2.obj"), np.asfortranarray(dressed["V"]), dressed["F"].astype(np.int64))
    assert np.array_equal(tryon.read_mesh(str(tmp_path / "copy2.obj"))[0], dressed["V"])


def test_mesh_report_is_tryon_info_report(dressed):
    info = json.loads(run_cli("info", dressed["dir"] / "body.obj", "--json").stdout)
    assert tryon.mesh_report(dressed["V"], dressed["F"]) == info["report"]
    assert tryon.mesh_report(dressed["V"], dressed["F"])["closed"] is True


def without_timings(frame):
    frame = dict(frame)
    frame.pop("timings_ms", None)
    frame.pop("frame", None)  # the frame's name: "rest" on the command line
    return frame


@pytest.mark.parametrize("case", ["clean", "penetrating"])
def test_verify_gives_tryon_verify_frame(dressed, tmp_path, case):
    d = dressed["dir"]
    if case == "clean":
        GV, path = dressed["GV"], d / "suit.obj"
    else:
        GV, path = shrunk_garment(dressed, tmp_path)
    r = tryon.verify(dressed["V"], dressed["F"], GV, dressed["GF"])
    run_cli("-q", "verify", "--body", d / "body.obj", "--garment", path, "--report", tmp_path / "r.json")
    cli = json.loads((tmp_path / "r.json").read_text())["frames"][0]
    assert without_timings(r.to_dict()) == without_timings(cli)
    assert r.status == cli["status"]
    assert r.clean == (case == "clean")
    if case == "penetrating":
        assert r.status == "penetrating"
        assert r.inside_vertices.dtype == np.int32 and r.inside_vertices.size > 0
        assert r.depths.dtype == np.float64 and r.depths.shape == r.inside_vertices.shape
        assert np.all(r.depths >= 0)
        assert r.intersecting_pairs.ndim == 2 and r.intersecting_pairs.shape[1] == 2
        assert r.intersecting_pairs.shape[0] == cli["counts"]["intersecting_pairs"] > 0
        assert r.inside_vertices.size == cli["counts"]["inside_vertices"]
    else:
        assert r.inside_vertices.size == 0 and r.intersecting_pairs.shape == (0, 2)
        assert r.min_clearance > 0


def test_sequence_verifier_agrees_with_verify_frame_by_frame(dressed, tmp_path):
    GV_bad, _ = shrunk_garment(dressed, tmp_path)
    seq = tryon.SequenceVerifier(dressed["V"], dressed["F"], dressed["GV"], dressed["GF"])
    for GV in (dressed["GV"], GV_bad, dressed["GV"]):
        a = seq.verify(dressed["V"], GV)
        b = tryon.verify(dressed["V"], dressed["F"], GV, dressed["GF"])
        assert a.status == b.status
        assert np.array_equal(a.inside_vertices, b.inside_vertices)
        assert np.array_equal(a.intersecting_pairs, b.intersecting_pairs)


def test_bind_and_deform_give_tryon_deform_output(dressed, tmp_path):
    d = dressed["dir"]
    moved = dressed["V"] * np.array([1.03, 0.98, 1.05])  # a deformed body of the same faces
    tryon.write_mesh(str(tmp_path / "moved.obj"), moved, dressed["F"])
    for backend in ("aabb", "grid", "brute"):
        b = tryon.bind(dressed["V"], dressed["F"], dressed["GV"], m=8, backend=backend)
        run_cli("-q", "bind", "--body", d / "body.obj", "--garment", d / "suit.obj", "--backend", backend,
                "-o", tmp_path / f"{backend}.bind")
        run_cli("-q", "deform", "--binding", tmp_path / f"{backend}.bind", "--body", tmp_path / "moved.obj",
                "-o", tmp_path / f"{backend}.obj")
        cli, _ = tryon.read_mesh(str(tmp_path / f"{backend}.obj"))
        assert np.array_equal(b.deform(moved), cli), backend
        # The rest body gives the garment back (equation 1 at rest).
        assert np.abs(b.deform(dressed["V"]) - dressed["GV"]).max() < 1e-9
        n = dressed["GV"].shape[0]
        assert b.offsets.shape == (n + 1,) and b.offsets[0] == 0
        terms = b.offsets[-1]
        assert b.triangles.shape == (terms,) and b.weights.shape == (terms,) and b.barycentrics.shape == (terms, 3)
        sums = np.add.reduceat(b.weights, b.offsets[:-1])
        assert np.allclose(sums, 1.0)
        assert b.backend == backend


def test_nearest_triangles_backends_agree_bit_for_bit(dressed):
    rng = np.random.default_rng(7)
    lo, hi = dressed["V"].min(axis=0), dressed["V"].max(axis=0)
    points = rng.uniform(lo - 0.05, hi + 0.05, size=(2000, 3))
    results = {b: tryon.nearest_triangles(b, dressed["V"], dressed["F"], points, m=6, max_distance=0.1)
               for b in ("aabb", "grid", "brute")}
    faces, distances, build_ms, query_ms = results["brute"]
    assert faces.shape == (2000, 6) and faces.dtype == np.int32 and distances.dtype == np.float64
    assert build_ms >= 0 and query_ms > 0
    assert np.any(faces == -1) and np.all(np.isinf(distances[faces == -1]))
    found = np.isfinite(distances)
    assert np.all(np.diff(np.where(found, distances, 1e300), axis=1)[found[:, 1:]] >= 0)  # sorted
    for b in ("aabb", "grid"):
        assert np.array_equal(results[b][0], faces), b
        assert np.array_equal(results[b][1], distances), b


def test_threads_run_while_the_work_runs(dressed):
    # The GIL is released during the work: calls from several threads all finish and agree.
    out = [None] * 4

    def work(i):
        out[i] = tryon.verify(dressed["V"], dressed["F"], dressed["GV"], dressed["GF"]).status

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == ["clean"] * 4


def test_bad_input_raises_invalid_input_with_the_message(dressed, tmp_path):
    V, F = dressed["V"], dressed["F"]
    with pytest.raises(tryon.InvalidInput, match=r"shape \(n, 3\)"):
        tryon.verify(V[:, :2], F, dressed["GV"], dressed["GF"])
    bad = F.copy()
    bad[5, 1] = V.shape[0] + 10
    with pytest.raises(tryon.InvalidInput, match="vertex"):
        tryon.mesh_report(V, bad)
    nan = V.copy()
    nan[3, 0] = np.nan
    with pytest.raises(tryon.InvalidInput, match="row 3 is not finite"):
        tryon.verify(nan, F, dressed["GV"], dressed["GF"])
    with pytest.raises(tryon.InvalidInput, match="integer"):
        tryon.mesh_report(V, F.astype(np.float64))
    with pytest.raises(tryon.InvalidInput, match="backend"):
        tryon.bind(V, F, dressed["GV"], backend="octree")
    with pytest.raises(tryon.InvalidInput):
        tryon.bind(V, F, dressed["GV"], m=0)
    # A garment in centimetres on a body in metres is never clean: Undecided, "units?".
    r = tryon.verify(V, F, dressed["GV"] * 100, dressed["GF"])
    assert r.status == "undecided" and "unit" in r.reason
    with pytest.raises(tryon.Error):
        tryon.read_mesh(str(tmp_path / "missing.obj"))
    (tmp_path / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(tryon.InvalidInput, match="broken.obj"):
        tryon.read_mesh(str(tmp_path / "broken.obj"))
    assert issubclass(tryon.InvalidInput, tryon.Error)


def test_the_documented_example_runs(capsys):
    # docs/python.md's worked example, at small sizes, with the MakeHuman part when the data is there.
    import importlib.util
    here = os.path.dirname(__file__)
    spec = importlib.util.spec_from_file_location("compare_backends",
                                                  os.path.join(here, "..", "examples", "compare_backends.py"))
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    data = os.environ.get("TRYON_DATA_DIR") or os.environ.get("TRYON_DEFAULT_DATA_DIR")
    if os.environ.get("CI") == "true":
        need(os.path.join(data or "", "makehuman", "base.obj"), "the shared MakeHuman data")
    rows = example.main(CLI, data, sizes=(2000, 4000))
    assert {r["backend"] for r in rows} == {"grid", "aabb"}
    assert all(r["query_ms"] > 0 for r in rows)
    out = capsys.readouterr().out
    assert "backend" in out
    if data and os.path.exists(os.path.join(data, "makehuman", "base.obj")):
        assert "MakeHuman body breathing" in out


def test_rig_and_skin_give_tryon_rig_and_tryon_pose(dressed, tmp_path):
    d = dressed["dir"]
    r = tryon.rig(dressed["V"], dressed["F"])
    run_cli("-q", "rig", d / "body.obj", "-o", tmp_path / "rig")
    skeleton = json.loads((tmp_path / "rig" / "skeleton.json").read_text())
    assert r.joint_names == [j["name"] for j in skeleton["joints"]]
    assert np.array_equal(r.positions, np.array([j["position"] for j in skeleton["joints"]]))
    assert r.positions.shape == (20, 3) and r.parents[0] == -1
    assert r.joint.shape == r.weight.shape == (dressed["V"].shape[0], 4) and r.joint.dtype == np.int32
    assert np.allclose(r.dense_weights().sum(axis=1), 1.0)
    rotations = {"l_elbow": (0, -90, 0), "r_shoulder": (0, 0, -60), "l_knee": (45, 0, 0)}
    for dqs in (False, True):
        posed = tryon.skin(r, dressed["V"], dressed["F"], rotations, dqs=dqs)
        args = ["-q", "pose", tmp_path / "rig", d / "body.obj", "-o", tmp_path / "posed.obj"]
        for joint, (x, y, z) in rotations.items():
            args += ["--rotate", f"{joint}:{x},{y},{z}"]
        run_cli(*args, *(["--dqs"] if dqs else []))
        cli, _ = tryon.read_mesh(str(tmp_path / "posed.obj"))
        assert np.array_equal(posed, cli), dqs
        assert np.abs(posed - dressed["V"]).max() > 0.1  # the arm moved
    assert np.allclose(tryon.skin(r, dressed["V"], dressed["F"]), dressed["V"], rtol=0, atol=1e-8)  # no rotation: rest
    with pytest.raises(tryon.InvalidInput, match="no joint 'l_elbo'"):
        tryon.skin(r, dressed["V"], dressed["F"], {"l_elbo": (0, 0, 1)})
    with pytest.raises(tryon.InvalidInput):
        tryon.skin(r, dressed["V"][:-1], dressed["F"][:10])  # another body


def test_reshape_and_measure_give_tryon_reshape_and_tryon_measure(dressed, tmp_path):
    run_cli("-q", "train-model", "--mannequin", 10, "-o", tmp_path / "model.bin")
    model = tryon.ReshapeModel(str(tmp_path / "model.bin"))
    assert model.template == "mannequin" and model.training_bodies == 10
    params = {"height": 1.80, "shoulder_width": 0.42, "chest_girth": 0.98, "waist_girth": 0.84, "hip_girth": 1.0,
              "arm_length": 0.62, "leg_length": 0.86}
    (tmp_path / "p.json").write_text(json.dumps(params))
    body = model.reshape(params)
    run_cli("-q", "reshape", "--model", tmp_path / "model.bin", "--params", tmp_path / "p.json",
            "-o", tmp_path / "body.obj")
    V, F = tryon.read_mesh(str(tmp_path / "body.obj"))
    assert np.array_equal(body["V"], V) and np.array_equal(body["F"], F)
    assert body["requested"] == params
    cli = json.loads(run_cli("measure", tmp_path / "body.obj", "--json").stdout)
    measured = tryon.measure(body["V"], body["F"])
    assert measured["template"] == cli["template"] == "mannequin"
    assert measured["parameters"] == cli["parameters"] == body["measured"]
    assert abs(measured["parameters"]["height"] - 1.80) < 0.005
    with pytest.raises(tryon.InvalidInput, match="'hip_girth' is missing"):
        model.reshape({k: v for k, v in params.items() if k != "hip_girth"})
    with pytest.raises(tryon.InvalidInput, match="unknown key 'hips'"):
        model.reshape(dict(params, hips=1.0))
    with pytest.raises(tryon.InvalidInput):  # a 4 m adult is refused unless forced
        model.reshape(dict(params, height=4.0))
    with pytest.raises(tryon.InvalidInput, match="not a known template"):
        tryon.measure(dressed["V"], dressed["F"])  # a 4,000-face mannequin: no template of that size


def test_read_bvh_gives_tryon_motion_info():
    path = need("/usr/share/assimp/models/BVH/01_01.bvh", "Debian's assimp-testmodels")
    m = tryon.motion.read_bvh(path)
    info = json.loads(run_cli("motion", "info", path, "--json").stdout)
    assert m.num_frames == info["frames"] and m.frame_time == info["frame_time"]
    assert m.values.shape == (info["frames"], info["channels"]) and m.values.dtype == np.float64
    assert m.joint_names == [j["name"] for j in info["hierarchy"]]
    assert [" ".join(c) for c in m.channels] == [j["channels"] for j in info["hierarchy"]]
    assert np.array_equal(m.offsets, np.array([j["offset"] for j in info["hierarchy"]]))
    # The first frame's numbers are the file's first data line.
    lines = open(path).read().splitlines()
    first = [float(x) for x in lines[next(i for i, l in enumerate(lines) if l.startswith("Frame Time")) + 1].split()]
    assert np.array_equal(m.values[0], first)
    with pytest.raises(tryon.InvalidInput):
        tryon.motion.read_bvh(os.path.join(os.path.dirname(__file__), "test_tryon.py"))


def test_animate_gives_tryon_animate_report(tmp_path):
    config = {"body": {"faces": 3000}, "garments": [{"generate": "shirt"}],
              "motion": {"walk": {"duration_s": 0.5, "fps": 10}},
              "output": {"video": False, "glb": False, "width": 64, "height": 64, "strip_frames": 2, "worst_frames": 1}}
    report = tryon.animate(config, tmp_path / "py")
    (tmp_path / "c.json").write_text(json.dumps(config))
    run_cli("-q", "animate", "--config", tmp_path / "c.json", "--out", tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "report.json").read_text())
    assert report["verdict"] == cli["verdict"]
    assert [f["clean"] for f in report["frames"]] == [f["clean"] for f in cli["frames"]]
    assert len(report["frames"]) == 5  # 0.5 s at 10 fps
    assert (tmp_path / "py" / "report.html").exists()
    with pytest.raises(tryon.InvalidInput, match="/motion/fps"):
        tryon.animate(dict(config, motion={"fps": -1}), tmp_path / "bad")
    assert not (tmp_path / "bad" / "report.json").exists()
    assert tryon.reshape_model is tryon.ReshapeModel


def test_one_sequence_verifier_from_several_threads(dressed, tmp_path):
    GV_bad, _ = shrunk_garment(dressed, tmp_path)
    seq = tryon.SequenceVerifier(dressed["V"], dressed["F"], dressed["GV"], dressed["GF"])
    frames = [dressed["GV"], GV_bad] * 4
    out = [None] * len(frames)

    def work(i):
        out[i] = seq.verify(dressed["V"], frames[i]).status

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(frames))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == ["clean", "penetrating"] * 4
    with pytest.raises(tryon.InvalidInput, match="must be three angles"):
        tryon.skin(tryon.rig(dressed["V"], dressed["F"]), dressed["V"], dressed["F"], {"l_elbow": "up"})


def test_rig_sparse_weights_when_scipy_is_installed(dressed):
    pytest.importorskip("scipy", reason="scipy is optional (Debian python3-scipy)")
    r = tryon.rig(dressed["V"], dressed["F"])
    W = r.sparse_weights()
    assert W.shape == (dressed["V"].shape[0], len(r.joint_names))
    assert np.array_equal(W.toarray(), r.dense_weights())
