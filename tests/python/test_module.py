"""The lightwarp Python module against the CLI it wraps, and its own promises (docs/python.md)."""
import ast
import math
import os
import pathlib
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import OpenImageIO as oiio
import pytest

import lightwarp

SIZE = dict(width=96, height=72)


def read_image(path, pixel_type):
    image = oiio.ImageInput.open(str(path))
    assert image, oiio.geterror()
    try:
        return image.read_image(format=pixel_type)
    finally:
        image.close()


def write_exr(path, array):
    spec = oiio.ImageSpec(array.shape[1], array.shape[0], array.shape[2], "float")
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec), out.geterror()
    assert out.write_image(np.ascontiguousarray(array, dtype=np.float32))
    out.close()


def as_png_bytes(image):
    """How the PNG writer quantizes a display value: round half up."""
    return np.floor(image.astype(np.float64) * 255.0 + 0.5).astype(np.uint8)


def run_cli(cli, *args):
    return subprocess.run([cli, "render", *args], capture_output=True, text=True, timeout=300)


def uv_sphere(stacks=12, slices=24, radius=1.0):
    """A tessellated sphere: positions, counter-clockwise triangles seen from outside, normals."""
    theta = np.linspace(0.0, np.pi, stacks + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, slices + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    normals = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    positions = radius * normals
    triangles = []
    for i in range(stacks):
        for j in range(slices):
            a, b = i * (slices + 1) + j, (i + 1) * (slices + 1) + j
            triangles += [(a, b, a + 1), (a + 1, b, b + 1)]
    indices = np.array(triangles, dtype=np.uint32)
    # Drop the degenerate triangles at the poles.
    area = np.linalg.norm(np.cross(positions[indices[:, 1]] - positions[indices[:, 0]],
                                   positions[indices[:, 2]] - positions[indices[:, 0]]), axis=1)
    return positions, indices[area > 1e-9], normals


def write_binary_ply(path, positions, indices, normals=None, colors=None):
    properties = ["x", "y", "z"] + (["nx", "ny", "nz"] if normals is not None else [])
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(positions)}"]
    header += [f"property float {name}" for name in properties]
    if colors is not None:
        header += [f"property uchar {c}" for c in ("red", "green", "blue")]
    header += [f"element face {len(indices)}", "property list uchar int vertex_indices", "end_header"]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode())
        for i, p in enumerate(positions):
            f.write(struct.pack("<3f", *p))
            if normals is not None:
                f.write(struct.pack("<3f", *normals[i]))
            if colors is not None:
                f.write(struct.pack("<3B", *colors[i]))
        for tri in indices:
            f.write(struct.pack("<B3i", 3, *tri))


# --- the same image as the CLI -------------------------------------------------------------

def test_render_equals_the_cli_png_and_exr_aovs(cli, tmp_path):
    aovs = ["color", "normal", "albedo", "curvature"]
    result = lightwarp.render("bumpy", width=SIZE["width"], height=SIZE["height"], frames=3, aovs=aovs, validation=True)
    args = ["--model", "bumpy", "--width", str(SIZE["width"]), "--height", str(SIZE["height"]), "--frames", "3",
            "--out", str(tmp_path / "out.png"), "--report", str(tmp_path / "report.json"), "--validation"]
    for name in aovs:
        args += ["--aov", f"{name}={tmp_path / name}.exr"]
    done = run_cli(cli, *args)
    assert done.returncode == 0, done.stderr

    assert result.image.shape == (SIZE["height"], SIZE["width"], 4) and result.image.dtype == np.float32
    png = read_image(tmp_path / "out.png", "uint8")
    assert np.array_equal(as_png_bytes(result.image), png)
    # The tone-mapped output is 8-bit on the GPU: the array holds exactly k / 255.
    assert np.array_equal(result.image, np.rint(result.image * 255.0) / np.float32(255.0))
    for name in aovs:
        exr = read_image(tmp_path / f"{name}.exr", "float")
        assert result.aovs[name].dtype == np.float32
        assert np.array_equal(result.aovs[name], exr), name
    assert result.compare is None
    assert result.report["frame_count"] == 3
    assert result.report["resolution"] == [SIZE["width"], SIZE["height"]]


def test_compare_equals_the_cli_compare(cli, tmp_path):
    result = lightwarp.render("sphere", frames=2, compare=True, params={"lighting.strength": 1.5}, validation=True, **SIZE)
    done = run_cli(cli, "--model", "sphere", "--width", str(SIZE["width"]), "--height", str(SIZE["height"]), "--frames", "2",
                   "--compare", "--set", "lighting.strength=1.5", "--out", str(tmp_path / "compare.png"), "--report",
                   str(tmp_path / "report.json"), "--validation")
    assert done.returncode == 0, done.stderr
    import json
    report = json.loads((tmp_path / "report.json").read_text())
    assert result.compare == report["compare"]
    assert result.report["compare"] == report["compare"]
    png = read_image(tmp_path / "compare.png", "uint8")
    assert np.array_equal(as_png_bytes(result.image), png)


def test_a_list_of_techniques_equals_the_cli_techniques(cli, tmp_path):
    techniques = ["cavity", "unwarped", "radiance_scaling"]
    result = lightwarp.render("bumpy", compare=techniques, validation=True, **SIZE)
    done = run_cli(cli, "--model", "bumpy", "--width", str(SIZE["width"]), "--height", str(SIZE["height"]), "--frames", "1",
                   "--techniques", ",".join(techniques), "--out", str(tmp_path / "t.png"), "--report",
                   str(tmp_path / "report.json"), "--validation")
    assert done.returncode == 0, done.stderr
    import json
    report = json.loads((tmp_path / "report.json").read_text())
    assert list(result.compare) == ["cavity", "radiance_scaling"], "measured, in panel order, unwarped not against itself"
    assert result.compare == report["compare"]
    assert result.image.shape[1] == 3 * SIZE["width"]
    assert np.array_equal(as_png_bytes(result.image), read_image(tmp_path / "t.png", "uint8"))
    with pytest.raises(lightwarp.Error, match="unknown technique 'lit'"):
        lightwarp.render("bumpy", compare=["lit"], **SIZE)


def test_an_auto_strength_is_chosen_per_render_and_kept_while_accumulating():
    size = dict(width=200, height=150)
    with lightwarp.Session("bumpy", params={"lighting.strength": "auto"}, target_contrast=1.2, compare=True,
                           validation=True, **size) as session:
        first = session.render(frames=2)
        matched = first.report["matched"]
        assert matched["target_contrast"] == 1.2
        chosen = matched["techniques"]["warped"]
        assert chosen["reached"], matched
        assert session.get("lighting.strength") == chosen["strength"]
        assert abs(first.compare["warped"]["local_contrast"][1]["ratio"] / 1.2 - 1) < 0.005
        more = session.render(frames=1, accumulate=True)
        assert "matched" not in more.report, "accumulating keeps the strength"
        assert session.get("lighting.strength") == chosen["strength"]
        session.set("lighting.strength", 0.5)
        assert "matched" not in session.render(frames=1).report, "a value ends the auto"


def test_compensated_luminance_reaches_the_gain_of_a_technique_that_brightens():
    # The cavity brightens as it enhances: compensated, it reaches the target, and its panel's
    # ToneMap takes the offset -log2(luminance ratio), as `render --compensate-luminance` does.
    result = lightwarp.render("bumpy", frames=2, width=200, height=150, compare=["unwarped", "cavity"], matched=True,
                              compensate_luminance=True, validation=True)
    cavity = result.report["matched"]["techniques"]["cavity"]
    assert cavity["reached"], cavity
    assert abs(result.compare["cavity"]["local_contrast"][1]["ratio"] / 1.2 - 1) < 0.005
    assert cavity["compensation_ev"] == pytest.approx(-math.log2(cavity["luminance_ratio"]), abs=1e-12)
    assert cavity["compensation_ev"] < 0
    with pytest.raises(lightwarp.Error, match="--compensate-luminance needs --matched"):
        lightwarp.render("bumpy", width=64, height=48, compare=["unwarped", "cavity"], compensate_luminance=True)


def test_camera_options_and_graph_dict_equal_the_cli(cli, tmp_path):
    graph = subprocess.run([cli, "graph", "--json"], capture_output=True, text=True, check=True).stdout
    import json
    document = json.loads(graph)
    (tmp_path / "graph.json").write_text(graph)
    camera = dict(camera="ortho", eye=(0.3, 0.2, 4.0), target=(0.0, 0.1, 0.0), ortho_height=2.5)
    result = lightwarp.render("torus", graph=document, validation=True, **camera, **SIZE)
    done = run_cli(cli, "--model", "torus", "--graph", str(tmp_path / "graph.json"), "--camera", "ortho", "--eye", "0.3,0.2,4",
                   "--target", "0,0.1,0", "--ortho-height", "2.5", "--width", str(SIZE["width"]), "--height",
                   str(SIZE["height"]), "--frames", "1", "--out", str(tmp_path / "out.png"), "--validation")
    assert done.returncode == 0, done.stderr
    assert np.array_equal(as_png_bytes(result.image), read_image(tmp_path / "out.png", "uint8"))


# --- arrays in -----------------------------------------------------------------------------

def test_a_mesh_renders_as_the_same_mesh_read_from_a_ply_file(tmp_path):
    positions, indices, normals = uv_sphere()
    rng = np.random.default_rng(7)
    colors = rng.integers(0, 256, size=(len(positions), 3), dtype=np.uint8)
    for with_normals in (True, False):
        mesh = lightwarp.Mesh(positions, indices, normals=normals if with_normals else None, colors=colors)
        assert mesh.vertex_count == len(positions) and mesh.triangle_count == len(indices)
        ply = tmp_path / f"sphere_{with_normals}.ply"
        write_binary_ply(ply, positions.astype(np.float32), indices, normals.astype(np.float32) if with_normals else None,
                         colors)
        from_arrays = lightwarp.render(mesh, aovs=["albedo", "normal"], validation=True, **SIZE)
        from_file = lightwarp.render(str(ply), aovs=["albedo", "normal"], validation=True, **SIZE)
        assert np.array_equal(from_arrays.image, from_file.image)
        for name in ("albedo", "normal"):
            assert np.array_equal(from_arrays.aovs[name], from_file.aovs[name]), name


def test_mesh_colours_reach_the_albedo():
    positions, indices, normals = uv_sphere()
    red = np.tile(np.array([[200, 40, 10]], dtype=np.uint8), (len(positions), 1))
    plain = lightwarp.render(lightwarp.Mesh(positions, indices, normals), aovs=["albedo"], validation=True, **SIZE)
    coloured = lightwarp.render(lightwarp.Mesh(positions, indices, normals, colors=red), aovs=["albedo"], validation=True,
                                **SIZE)
    ignored = lightwarp.render(lightwarp.Mesh(positions, indices, normals, colors=red), aovs=["albedo"], vertex_colors=False,
                               validation=True, **SIZE)
    covered = plain.aovs["albedo"][..., 3] > 0
    assert covered.sum() > 1000
    albedo = coloured.aovs["albedo"][covered][:, :3]
    # sRGB-encoded bytes, decoded to linear by the G-buffer; the same float colours give the same.
    expected = np.array([200, 40, 10]) / 255.0
    expected = np.where(expected <= 0.04045, expected / 12.92, ((expected + 0.055) / 1.055) ** 2.4)
    assert np.allclose(albedo, expected, atol=2e-3), albedo[:3]
    floats = lightwarp.render(lightwarp.Mesh(positions, indices, normals, colors=red / 255.0), aovs=["albedo"],
                              validation=True, **SIZE)
    assert np.array_equal(floats.aovs["albedo"], coloured.aovs["albedo"])
    assert np.array_equal(ignored.aovs["albedo"], plain.aovs["albedo"])
    assert not np.array_equal(coloured.aovs["albedo"], plain.aovs["albedo"])


def test_an_environment_array_renders_as_the_same_map_from_a_file(tmp_path):
    rng = np.random.default_rng(3)
    env = rng.uniform(0.0, 4.0, size=(32, 64, 3)).astype(np.float32)
    write_exr(tmp_path / "env.exr", np.concatenate([env, np.ones((32, 64, 1), np.float32)], axis=-1))
    params = {"lighting.env_samples": 16}
    from_array = lightwarp.render("sphere", env=env, params=params, validation=True, **SIZE)
    from_file = lightwarp.render("sphere", env=tmp_path / "env.exr", params=params, validation=True, **SIZE)
    assert np.array_equal(from_array.image, from_file.image)
    default_sky = lightwarp.render("sphere", params=params, validation=True, **SIZE)
    assert not np.array_equal(from_array.image, default_sky.image)


# --- errors --------------------------------------------------------------------------------

@pytest.mark.parametrize("arguments, named", [
    (dict(positions=np.zeros((4, 2)), indices=[0, 1, 2]), "Mesh positions: shape (N, 3)"),
    (dict(positions=np.zeros((3, 3)), indices=np.array([0.0, 1.0, 2.0])), "Mesh indices: an integer array"),
    (dict(positions=np.zeros((3, 3)), indices=np.array([0, 1, 3])), "Mesh indices: entry 2 is 3"),
    (dict(positions=np.zeros((3, 3)), indices=np.array([0, -1, 2])), "Mesh indices: entry 1 is -1"),
    (dict(positions=np.zeros((3, 3)), indices=np.array([0, 1])), "Mesh indices: shape (M, 3) or (3M,)"),
    (dict(positions=np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]), indices=[0, 1, 2]), "Mesh positions: row 2"),
    (dict(positions=np.eye(3), indices=[0, 1, 2], normals=np.zeros((2, 3))), "Mesh normals: shape"),
    (dict(positions=np.eye(3), indices=[0, 1, 2], colors=np.full((3, 3), 1.5)), "Mesh colors: row 0 is not in [0, 1]"),
    (dict(positions="nope", indices=[0, 1, 2]), "Mesh positions: a numeric array"),
])
def test_bad_mesh_arrays_name_the_argument(arguments, named):
    with pytest.raises(lightwarp.Error, match=None) as raised:
        lightwarp.Mesh(**arguments)
    assert str(raised.value).startswith(named), str(raised.value)


def test_errors_carry_the_cli_line(cli, tmp_path):
    missing = str(tmp_path / "missing.ply")
    done = run_cli(cli, "--model", missing, "--out", str(tmp_path / "x.png"))
    assert done.returncode != 0
    with pytest.raises(lightwarp.Error) as raised:
        lightwarp.render(missing, **SIZE)
    assert isinstance(raised.value, RuntimeError)
    assert done.stderr.strip() == "lightwarp render: " + str(raised.value)
    for arguments, named in [
        (dict(params={"nonode.strength": 1}), "nonode"),
        (dict(params={"lighting.no_such_param": 1}), "no_such_param"),
        (dict(env=np.zeros((8, 8, 3))), "env"),
        (dict(env=np.zeros((8, 16))), "env: shape"),
        (dict(env=tmp_path / "none.hdr"), "none.hdr"),
        (dict(camera="fisheye"), "--camera"),
        (dict(eye=(1, 2)), "eye"),
        (dict(aovs=["no_such.slot"]), "no_such"),
        (dict(graph=tmp_path / "none.json"), "none.json"),
        (dict(graph={"nodes": 3}), "graph"),
    ]:
        with pytest.raises(lightwarp.Error) as raised:
            lightwarp.render("sphere", **SIZE, **arguments)
        assert named in str(raised.value), (arguments, str(raised.value))
        assert "\n" not in str(raised.value)


# --- sessions ------------------------------------------------------------------------------

def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_a_session_keeps_its_scene_and_graph_and_equals_fresh_renders():
    with lightwarp.Session("bumpy", validation=True, **SIZE) as session:
        first = session.render(frames=2, aovs=["color"])
        scene = session.stats["scene_id"]
        session.set("lighting.strength", 1.7)
        assert session.get("lighting.strength") == 1.7
        second = session.render(frames=2, aovs=["color"])
        # The still camera: the G-buffer and the analysis kept their outputs; no reload, no rebuild.
        assert "gbuffer" in second.report["cached_passes"]
        assert any(name.startswith("shape/") for name in second.report["cached_passes"])
        assert session.stats == {"renders": 2, "graph_builds": 1, "scene_id": scene}
        again = session.render(frames=2, aovs=["color"])
        more = session.render(frames=2, aovs=["color"], accumulate=True)
        camera = session.camera(eye=(0.5, 0.5, 3.5))
        assert camera["eye"] == pytest.approx((0.5, 0.5, 3.5))
        moved = session.render(frames=1)
        assert "gbuffer" not in moved.report["cached_passes"]
    assert session.closed
    fresh = lightwarp.render("bumpy", frames=2, aovs=["color"], params={"lighting.strength": 1.7}, validation=True, **SIZE)
    assert np.array_equal(second.image, fresh.image)
    assert np.array_equal(second.aovs["color"], fresh.aovs["color"])
    assert np.array_equal(again.aovs["color"], fresh.aovs["color"])  # accumulation started afresh
    assert not np.array_equal(more.aovs["color"], fresh.aovs["color"])  # four frames, not two
    assert not np.array_equal(first.aovs["color"], fresh.aovs["color"])
    with pytest.raises(lightwarp.Error, match="closed"):
        session.render()


def test_a_session_memory_stays_flat_over_200_renders():
    with lightwarp.Session("sphere", width=48, height=36) as session:
        for _ in range(20):
            session.render()
        before = resident_bytes()
        for i in range(180):
            session.set("lighting.strength", 1.0 + (i % 5) * 0.1)
            result = session.render()
        grown = resident_bytes() - before
        assert session.stats["graph_builds"] == 1 and session.stats["renders"] == 200
    assert result.image.shape == (36, 48, 4)
    assert grown < 8 << 20, f"resident memory grew by {grown / 2**20:.1f} MiB over 180 renders"


def test_ctrl_c_stops_a_render_at_the_next_frame():
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        lightwarp.render("sphere", frames=1_000_000, **SIZE)
    assert time.monotonic() - start < 60
    timer.join()
    # The module works on afterwards.
    assert lightwarp.render("sphere", **SIZE).image.shape == (SIZE["height"], SIZE["width"], 4)


def test_the_gil_is_released_while_the_gpu_works():
    done = threading.Event()
    counted = []

    def count():
        n = 0
        while not done.is_set():
            n += 1
            time.sleep(0.001)
        counted.append(n)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    lightwarp.render("bumpy", frames=20, width=160, height=120)
    elapsed = time.monotonic() - start
    done.set()
    counter.join()
    # A thread blocked on the GIL for the whole render would have counted almost nothing.
    assert counted[0] > 0.2 * elapsed / 0.002, (counted, elapsed)


# --- what the module tells -----------------------------------------------------------------

def test_nodes_are_the_cli_node_types(cli):
    listing = subprocess.run([cli, "graph", "--nodes"], capture_output=True, text=True, check=True).stdout
    cli_types = [line.split(":")[0] for line in listing.splitlines() if line and not line.startswith(" ")]
    types = lightwarp.nodes()
    assert [t["type"] for t in types] == cli_types
    shape = next(t for t in types if t["type"] == "ShapeAnalysis")
    assert any(p["name"] == "scale" and p["type"] == "float" for p in shape["params"])
    for t in types:
        for p in t["params"]:
            assert f"  param {p['name']:<14} {p['type']}" in listing


def test_docstrings_and_the_stub_cover_the_api():
    assert "aovs" in lightwarp.render.__doc__ and "KeyboardInterrupt" in lightwarp.render.__doc__
    stub = pathlib.Path(lightwarp.__file__).with_name("lightwarp.pyi")
    tree = ast.parse(stub.read_text())
    declared = {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    public = {name for name in dir(lightwarp) if not name.startswith("_")}
    assert declared == public
    session = next(node for node in tree.body if isinstance(node, ast.ClassDef) and node.name == "Session")
    methods = {node.name for node in session.body if isinstance(node, ast.FunctionDef)}
    assert {name for name in dir(lightwarp.Session) if not name.startswith("_")} <= methods


def test_the_installed_module_imports_and_uses_the_installed_shaders(tmp_path):
    binary_dir = os.environ.get("LIGHTWARP_BINARY_DIR")
    if not binary_dir:
        pytest.skip("LIGHTWARP_BINARY_DIR is not set (ctest sets it)")
    prefix = tmp_path / "prefix"
    subprocess.run([os.environ.get("LIGHTWARP_CMAKE", "cmake"), "--install", binary_dir, "--prefix", str(prefix)],
                   check=True, capture_output=True)
    modules = list(prefix.glob("lib/python3*/*-packages/lightwarp*.so"))
    assert len(modules) == 1, list(prefix.rglob("*"))
    assert modules[0].with_name("lightwarp.pyi").is_file()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LIGHTWARP_SHADER_PATH")}
    env["PYTHONPATH"] = str(modules[0].parent)
    script = ("import lightwarp, sys; print(lightwarp.__file__); print(lightwarp._shader_paths()[0]);"
              "r = lightwarp.render('sphere', width=32, height=24); print(r.image.shape)")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    module_file, shaders, shape = done.stdout.split("\n")[:3]
    assert pathlib.Path(module_file).resolve() == modules[0].resolve()
    assert pathlib.Path(shaders).resolve() == (prefix / "share" / "lightwarp" / "shaders").resolve()
    assert shape == "(24, 32, 4)"


def test_a_session_used_by_two_threads_at_once_refuses_the_second():
    refusals, errors = [], []
    with lightwarp.Session("sphere", **SIZE) as session:
        def long_render():
            try:
                session.render(frames=300)
            except lightwarp.Error as error:
                refusals.append(str(error))
        worker = threading.Thread(target=long_render)
        worker.start()
        while worker.is_alive():
            try:
                session.render()
            except lightwarp.Error as error:
                refusals.append(str(error))
            except Exception as error:  # anything else is a bug
                errors.append(error)
        worker.join()
        assert session.render().image.shape == (SIZE["height"], SIZE["width"], 4)
    assert not errors
    assert refusals and all("in use by another thread" in text for text in refusals)
