"""softgfx.obj: OBJ + MTL parsing, triangulation, normals, materials, textures and error reports."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from softgfx.obj import ObjError, ObjMaterial, ObjWarning, load_obj, load_texture_file

DATA = Path(__file__).parent / "data" / "obj"
CUBE = DATA / "cube.obj"

# The cube's faces as listed in cube.obj: (material, outward normal, corner positions).
CUBE_FACES = [
    ("painted", (0, 0, 1), [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]),
    ("painted", (1, 0, 0), [(1, -1, 1), (1, -1, -1), (1, 1, -1), (1, 1, 1)]),
    ("metal", (0, 0, -1), [(1, -1, -1), (-1, -1, -1), (-1, 1, -1), (1, 1, -1)]),
    ("metal", (-1, 0, 0), [(-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1)]),
    ("metal", (0, -1, 0), [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)]),
    ("painted", (0, 1, 0), [(-1, 1, 1), (1, 1, 1), (1, 1, -1), (-1, 1, -1)]),
]


def write(directory: Path, name: str, text: str, newline: str = "\n") -> Path:
    path = directory / name
    path.write_bytes(text.replace("\n", newline).encode("utf-8"))
    return path


def triangles(mesh) -> np.ndarray:
    """(T, 3, 3) corner positions of every triangle."""
    return mesh.positions[mesh.indices]


def face_normals(mesh) -> np.ndarray:
    t = triangles(mesh).astype(np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def assert_same_parts(a, b):
    assert [p.name for p in a] == [p.name for p in b]
    for pa, pb in zip(a, b):
        for field in ("positions", "normals", "uvs", "tangents", "indices"):
            np.testing.assert_array_equal(getattr(pa.mesh, field), getattr(pb.mesh, field))


# --------------------------------------------------------------------------------------------
# The hand-written cube: quads, two materials, textures
# --------------------------------------------------------------------------------------------

def test_cube_parts_one_per_material_in_order_of_first_use():
    parts = load_obj(CUBE, strict=True)
    assert [p.name for p in parts] == ["painted", "metal"]
    for part in parts:
        assert part.mesh.triangle_count == 6  # three quads each, two triangles per quad
        assert part.mesh.vertex_count == 12  # four distinct (v, vt, vn) corners per face
        assert part.material.name == part.name


def test_cube_triangles_cover_the_listed_faces_with_outward_winding():
    parts = {p.name: p for p in load_obj(CUBE)}
    for name in ("painted", "metal"):
        mesh = parts[name].mesh
        faces = [f for f in CUBE_FACES if f[0] == name]
        tris = triangles(mesh)
        normals = face_normals(mesh)
        for k, (_, outward, corners) in enumerate(faces):
            quad = np.array(corners, np.float32)
            # Fan triangulation in file order: (0, 1, 2), (0, 2, 3).
            np.testing.assert_array_equal(tris[2 * k], quad[[0, 1, 2]])
            np.testing.assert_array_equal(tris[2 * k + 1], quad[[0, 2, 3]])
            # Counter-clockwise seen from outside: the geometric normal points outward.
            np.testing.assert_allclose(normals[2 * k], outward, atol=1e-6)
            np.testing.assert_allclose(normals[2 * k + 1], outward, atol=1e-6)
            # And the file's vertex normals are carried over.
            np.testing.assert_allclose(mesh.normals[mesh.indices[2 * k]], [outward] * 3)


def test_cube_uvs_and_tangents():
    for part in load_obj(CUBE):
        mesh = part.mesh
        first_quad = mesh.uvs[mesh.indices[[0, 1]]].reshape(-1, 2)
        np.testing.assert_array_equal(first_quad, [[0, 0], [1, 0], [1, 1], [0, 0], [1, 1], [0, 1]])
        t = mesh.tangents[:, :3]
        np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-6)
        np.testing.assert_allclose((t * mesh.normals).sum(axis=1), 0.0, atol=1e-6)
        # +u runs along the first edge of every quad here, so the tangent is that edge direction.
        tris = triangles(mesh)[0::2]
        edge = tris[:, 1] - tris[:, 0]
        edge /= np.linalg.norm(edge, axis=1, keepdims=True)
        np.testing.assert_allclose(mesh.tangents[mesh.indices[0::2, 0], :3], edge, atol=1e-6)
        np.testing.assert_array_equal(mesh.tangents[:, 3], 1.0)


def test_cube_materials_from_mtl():
    parts = {p.name: p.material for p in load_obj(CUBE)}
    painted, metal = parts["painted"], parts["metal"]
    np.testing.assert_array_equal(painted.Ka, np.float32([0.1, 0.1, 0.1]))
    np.testing.assert_array_equal(painted.Kd, np.float32([0.9, 0.5, 0.25]))
    np.testing.assert_array_equal(painted.Ks, np.float32([0.5, 0.5, 0.5]))  # one value = grey
    assert painted.Ns == 96 and painted.d == 1.0
    assert painted.map_Ks is None and painted.map_Bump is None
    np.testing.assert_array_equal(metal.Ke, np.float32([0, 0, 0.5]))
    assert (metal.Ns, metal.d, metal.illum) == (300.0, 0.75, 2)
    assert metal.bump_multiplier == 0.5
    assert metal.map_files["map_Bump"] == DATA / "normal.png"
    assert metal.map_Kd is None


def test_textures_are_float_and_flipped_so_row_0_is_v_0():
    painted = {p.name: p.material for p in load_obj(CUBE)}["painted"]
    tex = painted.map_Kd
    assert tex.dtype == np.float32 and tex.shape == (2, 2, 3)
    # checker.png as a viewer sees it: top row red, green; bottom row blue, white.
    np.testing.assert_array_equal(tex[0], [[0, 0, 1], [1, 1, 1]])  # v = 0: the bottom row
    np.testing.assert_array_equal(tex[1], [[1, 0, 0], [0, 1, 0]])
    normal = load_texture_file(DATA / "normal.png")  # RGBA stays RGBA
    assert normal.shape == (1, 2, 4)
    np.testing.assert_allclose(normal[0, 0], np.array([200, 128, 230, 255]) / 255.0, rtol=1e-6)
    np.testing.assert_allclose(normal[0, 1, 3], 128 / 255.0, rtol=1e-6)


def test_sixteen_bit_and_grey_images(tmp_path):
    from PIL import Image
    grey16 = np.array([[0, 65535], [32768, 1000]], np.uint16)
    Image.fromarray(grey16).save(tmp_path / "g16.png")
    t = load_texture_file(tmp_path / "g16.png")
    assert t.shape == (2, 2, 3) and t.dtype == np.float32
    np.testing.assert_allclose(t[1, :, 0], [0.0, 1.0])  # top row of the file is v = 1
    np.testing.assert_allclose(t[0, 0], [32768 / 65535.0] * 3, rtol=1e-6)
    Image.fromarray(np.array([[10, 250]], np.uint8), "L").save(tmp_path / "g8.png")
    np.testing.assert_allclose(load_texture_file(tmp_path / "g8.png")[0, 1], [250 / 255.0] * 3)


# --------------------------------------------------------------------------------------------
# Face formats, indices, polygons, normals
# --------------------------------------------------------------------------------------------

TRIANGLE_HEAD = """v 0 0 0
v 1 0 0
v 0 1 0
vt 0.25 0.5
vt 0.75 0.5
vt 0.25 1.0
vn 0 0 2
"""


@pytest.mark.parametrize("face, has_uv", [
    ("f 1 2 3", False),
    ("f 1/1 2/2 3/3", True),
    ("f 1//1 2//1 3//1", False),
    ("f 1/1/1 2/2/1 3/3/1", True),
])
def test_every_face_index_format(tmp_path, face, has_uv):
    (part,) = load_obj(write(tmp_path, "t.obj", TRIANGLE_HEAD + face + "\n"))
    mesh = part.mesh
    assert part.name == "default" and isinstance(part.material, ObjMaterial)
    np.testing.assert_array_equal(mesh.positions[mesh.indices[0]],
                                  [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    # Given normals are normalised; missing ones are smooth normals, here the face normal too.
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 3, atol=1e-7)
    expected_uv = [[0.25, 0.5], [0.75, 0.5], [0.25, 1.0]] if has_uv else [[0, 0]] * 3
    np.testing.assert_array_equal(mesh.uvs[mesh.indices[0]], expected_uv)
    if has_uv:  # +u is +x
        np.testing.assert_allclose(mesh.tangents[:, :3], [[1, 0, 0]] * 3, atol=1e-6)
    else:  # any unit vector perpendicular to the normal
        np.testing.assert_allclose(np.linalg.norm(mesh.tangents[:, :3], axis=1), 1.0, atol=1e-6)
        np.testing.assert_allclose(mesh.tangents[:, 2], 0.0, atol=1e-6)


def test_negative_indices_equal_positive_ones(tmp_path):
    text = CUBE.read_text()
    positive = load_obj(CUBE)
    # Rewrite each face with relative indices: 8 vertices, 4 uvs and 6 normals come first.
    lines = []
    for line in text.splitlines():
        if line.startswith("f "):
            corners = []
            for token in line.split()[1:]:
                v, t, n = (int(x) for x in token.split("/"))
                corners.append(f"{v - 9}/{t - 5}/{n - 7}")
            line = "f " + " ".join(corners)
        lines.append(line)
    text = "\n".join(lines).replace("mtllib cube.mtl", f"mtllib {DATA}/cube.mtl")
    assert "f -4/-4/-2 -3/-3/-2 -2/-2/-2 -1/-1/-2" in text
    relative = load_obj(write(tmp_path, "neg.obj", text))
    assert_same_parts(positive, relative)


def test_relative_indices_refer_to_vertices_defined_so_far(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf -3 -2 -1\n"
    (part,) = load_obj(write(tmp_path, "rel.obj", text))
    np.testing.assert_array_equal(triangles(part.mesh)[1], [[5, 5, 5], [6, 5, 5], [5, 6, 5]])


def test_polygons_are_fan_triangulated(tmp_path):
    # A convex pentagon in the z = 0 plane, counter-clockwise.
    angles = np.arange(5) * 2 * np.pi / 5
    vs = "".join(f"v {np.cos(a):.6f} {np.sin(a):.6f} 0\n" for a in angles)
    (part,) = load_obj(write(tmp_path, "penta.obj", vs + "f 1 2 3 4 5\n"))
    mesh = part.mesh
    assert mesh.triangle_count == 3
    order = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    expected = np.array([[np.cos(a), np.sin(a), 0] for a in angles], np.float32)
    np.testing.assert_allclose(triangles(mesh), expected[order], atol=1e-6)
    np.testing.assert_allclose(face_normals(mesh), [[0, 0, 1]] * 3, atol=1e-6)


def test_missing_normals_are_area_weighted_smooth_normals(tmp_path):
    # A tent: two triangles of different areas sharing the edge 1-2.
    text = "v 0 0 0\nv 0 1 0\nv -1 0.5 0.5\nv 3 0.5 1\nf 1 2 3\nf 2 1 4\n"
    (part,) = load_obj(write(tmp_path, "tent.obj", text))
    p = np.array([[0, 0, 0], [0, 1, 0], [-1, 0.5, 0.5], [3, 0.5, 1]], np.float64)
    n1 = np.cross(p[1] - p[0], p[2] - p[0])  # |n| = twice the area
    n2 = np.cross(p[0] - p[1], p[3] - p[1])
    shared = (n1 + n2) / np.linalg.norm(n1 + n2)
    mesh = part.mesh
    for k, expected in ((0, shared), (1, shared), (2, n1 / np.linalg.norm(n1)),
                        (3, n2 / np.linalg.norm(n2))):
        row = np.flatnonzero((mesh.positions == p[k].astype(np.float32)).all(axis=1))
        np.testing.assert_allclose(mesh.normals[row], [expected] * len(row), atol=1e-6)


def test_smooth_normals_ignore_uv_seams(tmp_path):
    # The same two positions with different UVs on each triangle still share one smooth normal.
    text = ("v 0 0 0\nv 0 1 0\nv -1 0.5 1\nv 1 0.5 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
            "f 1/1 2/2 3/3\nf 2/3 1/4 4/1\n")
    (part,) = load_obj(write(tmp_path, "seam.obj", text))
    mesh = part.mesh
    assert mesh.vertex_count == 6
    on_edge = mesh.positions[:, 0] == 0
    np.testing.assert_allclose(mesh.normals[on_edge], [[0, 0, 1]] * 4, atol=1e-6)


def test_crlf_comments_blank_lines_groups_and_continuations_are_harmless(tmp_path):
    text = CUBE.read_text()
    reference = load_obj(CUBE)
    crlf = write(tmp_path, "crlf.obj", text.replace("mtllib cube.mtl", f"mtllib {DATA}/cube.mtl"),
                 newline="\r\n")
    assert_same_parts(reference, load_obj(crlf))
    noisy = ("# header\n\n\t\n" + text.replace("mtllib cube.mtl", f"mtllib {DATA}/cube.mtl")
             .replace("f 5/1/5 6/2/5 7/3/5 8/4/5", "f 5/1/5 6/2/5 \\\n 7/3/5 8/4/5   # a quad")
             .replace("s off", "s 1\no Other\ng a b c"))
    assert_same_parts(reference, load_obj(write(tmp_path, "noisy.obj", noisy, newline="\r\n")))


def test_faces_before_usemtl_and_vertex_extras(tmp_path):
    text = ("v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nvt 0.5\nf 1/1 2/1 3/1\n"
            "usemtl red\nf 3 2 1\n")
    with pytest.warns(ObjWarning, match="unknown material 'red'"):
        parts = load_obj(write(tmp_path, "pre.obj", text))
    assert [p.name for p in parts] == ["default", "red"]
    np.testing.assert_array_equal(parts[0].mesh.uvs, [[0.5, 0.0]] * 3)
    assert parts[1].material.name == "red"
    np.testing.assert_array_equal(parts[1].material.Kd, np.float32([0.8, 0.8, 0.8]))


def test_zero_length_normals_fall_back_to_smooth_ones(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 -3\nf 1//1 2//1 3//2\n"
    (part,) = load_obj(write(tmp_path, "zero.obj", text))
    np.testing.assert_allclose(part.mesh.normals, [[0, 0, 1], [0, 0, 1], [0, 0, -1]], atol=1e-7)


def test_empty_file_has_no_parts(tmp_path):
    assert load_obj(write(tmp_path, "empty.obj", "# nothing\nv 1 2 3\n")) == []


def test_unknown_statement_warns_once(tmp_path):
    text = TRIANGLE_HEAD + "f 1 2 3\nfoo 1\nfoo 2\n"
    with pytest.warns(ObjWarning, match="unknown statement 'foo'") as record:
        load_obj(write(tmp_path, "foo.obj", text))
    assert sum("foo" in str(w.message) for w in record) == 1


# --------------------------------------------------------------------------------------------
# Materials: several libraries, options, missing files
# --------------------------------------------------------------------------------------------

def test_several_material_libraries_and_texture_options(tmp_path):
    from PIL import Image
    Image.fromarray(np.full((2, 3, 3), 64, np.uint8)).save(tmp_path / "my tex.png")
    write(tmp_path, "a.mtl", "newmtl A\nKd 1 0 0\n")
    write(tmp_path, "b.mtl", "newmtl B\nTr 0.25\n"
                             "map_Kd -s 1 1 1 -o 0.5 0.5 -clamp on -mm 0 1 my tex.png\n"
                             "bump -bm 2.5 -imfchan l my tex.png\n")
    text = TRIANGLE_HEAD + "mtllib a.mtl b.mtl\nusemtl A\nf 1 2 3\nusemtl B\nf 3 2 1\n"
    a, b = load_obj(write(tmp_path, "libs.obj", text), strict=True)
    np.testing.assert_array_equal(a.material.Kd, np.float32([1, 0, 0]))
    assert b.material.d == 0.75
    assert b.material.map_Kd.shape == (2, 3, 3)
    np.testing.assert_allclose(b.material.map_Kd, 64 / 255.0)
    assert b.material.bump_multiplier == 2.5
    assert b.material.map_files["map_Kd"] == tmp_path / "my tex.png"


def test_missing_texture_warns_and_leaves_the_map_out(tmp_path):
    write(tmp_path, "m.mtl", "newmtl M\nmap_Kd nowhere.png\nmap_Ke -bm 1 also/gone.png\n"
                             "norm flat_missing.png\n")
    text = TRIANGLE_HEAD + "mtllib m.mtl\nusemtl M\nf 1 2 3\n"
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        (part,) = load_obj(write(tmp_path, "tex.obj", text), strict=True)
    messages = [str(w.message) for w in record if issubclass(w.category, ObjWarning)]
    for name in ("nowhere.png", "gone.png", "flat_missing.png"):
        assert any(name in m and "m.mtl" in m for m in messages), (name, messages)
    assert len(messages) == 3 and all("\n" not in m for m in messages)
    m = part.material
    # Left out: the material's scalars (or the flat normal) stand in for them, not a white image.
    assert m.map_Kd is None and m.map_Ke is None and m.map_Bump is None
    assert m.map_files["map_Kd"] == tmp_path / "nowhere.png"


def test_corrupt_texture_warns_and_falls_back(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"not a png at all")
    write(tmp_path, "m.mtl", "newmtl M\nKd 0.5 0.25 1\nmap_Kd bad.png\n")
    with pytest.warns(ObjWarning, match=r"bad\.png' unreadable .*; using Kd \(0\.5, 0\.25, 1\)"):
        (part,) = load_obj(write(tmp_path, "c.obj", TRIANGLE_HEAD + "mtllib m.mtl\nusemtl M\n"
                                                                    "f 1 2 3\n"))
    assert part.material.map_Kd is None


def test_missing_material_library_warns_and_uses_defaults_even_when_strict(tmp_path):
    text = TRIANGLE_HEAD + "mtllib gone.mtl\nusemtl shiny\nf 1 2 3\n"
    with pytest.warns(ObjWarning) as record:
        (part,) = load_obj(write(tmp_path, "nolib.obj", text), strict=True)
    messages = " | ".join(str(w.message) for w in record)
    assert "nolib.obj:8: material library" in messages and "gone.mtl" in messages
    assert "unknown material 'shiny'" in messages
    assert part.name == "shiny" and part.material.name == "shiny"
    np.testing.assert_array_equal(part.material.Kd, ObjMaterial().Kd)


# --------------------------------------------------------------------------------------------
# Malformed files: ObjError naming the file and the line
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("body, line, fragment", [
    ("v 0 0 0\nv 1 zero 0\n", 2, "not a number"),
    ("v 0 0\n", 1, "needs 3 to 7 numbers"),
    ("v 0 0 nan\n", 1, "finite"),
    ("vn 0 1\n", 1, "needs 3 numbers"),
    ("vt\n", 1, "needs 1 to 3 numbers"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n", 5, "vertex index 4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "at least 3 corners"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n", 4, "before the first"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", 5, "texture coordinate index 2"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", 4, "normal index 1 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n", 4, "bad index 'x'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", 4, "bad face corner"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2 3\n", 4, "bad face corner"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl\n", 4, "needs a material name"),
])
def test_malformed_obj_raises_with_file_and_line(tmp_path, body, line, fragment):
    path = write(tmp_path, "bad.obj", "# leading comment\n" + body)
    with pytest.raises(ObjError) as info:
        load_obj(path)
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert f"{path}:{line + 1}:" in message and fragment in message, message
    assert info.value.line == line + 1 and info.value.path == str(path)


def test_unknown_material_is_an_error_only_when_strict(tmp_path):
    write(tmp_path, "lib.mtl", "newmtl known\nKd 1 1 1\n")
    text = TRIANGLE_HEAD + "mtllib lib.mtl\nusemtl known\nf 1 2 3\nusemtl typo\nf 3 2 1\n"
    path = write(tmp_path, "typo.obj", text)
    with pytest.raises(ObjError, match=r"typo\.obj:11: usemtl names unknown material 'typo'"):
        load_obj(path, strict=True)
    with pytest.warns(ObjWarning, match="typo"):
        parts = load_obj(path)
    assert [p.name for p in parts] == ["known", "typo"]


@pytest.mark.parametrize("mtl, line, fragment", [
    ("newmtl m\nKd 1 one 1\n", 2, "not a number"),
    ("Kd 1 1 1\n", 1, "before any 'newmtl'"),
    ("newmtl m\nNs\n", 2, "needs 1 number"),
    ("newmtl m\nKd 1 1\n", 2, "1 or 3"),
    ("newmtl m\nmap_Kd -bm\n", 2, "has no file name"),
    ("newmtl m\nmap_Kd -bm tex.png\n", 2, "needs 1 argument"),
    ("newmtl m\nmap_Bump -bm big tex.png\n", 2, "not a number"),
    ("newmtl m\nillum 2.5\n", 2, "integer"),
])
def test_malformed_mtl_raises_naming_the_mtl_file(tmp_path, mtl, line, fragment):
    mtl_path = write(tmp_path, "bad.mtl", mtl)
    path = write(tmp_path, "ok.obj", TRIANGLE_HEAD + "mtllib bad.mtl\nusemtl m\nf 1 2 3\n")
    with pytest.raises(ObjError) as info:
        load_obj(path)
    message = str(info.value)
    assert f"{mtl_path}:{line}:" in message and fragment in message, message


def test_missing_obj_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_obj(tmp_path / "absent.obj")
