"""glTF 2.0 binary parser: .glb bytes -> plain data (meshes with their world
transforms in the glTF frame, PBR factors, embedded base-color images).

Only what exporters need; coordinates stay in glTF's right-handed Y-up frame."""
from __future__ import annotations

import hashlib
import math
import struct
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..errors import Problem, S2SError
from ..frame import quat_to_matrix

_COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}

# Limits, checked on the JSON before any buffer is touched (docs/trust-model.md).
MAX_NODES = 65_536
MAX_ITEMS = 65_536  # accessors, bufferViews, meshes, materials, textures, images each
MAX_PRIMITIVES = 65_536
MAX_ACCESSOR_COUNT = 1 << 24  # elements in one accessor
MAX_NODE_DEPTH = 64
MAX_IMAGE_SIDE = 8192
MAX_GLB_BYTES = 2 * 1024**3


def _index(value, n: int) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < n


def _finite_list(value, length: int) -> bool:
    return (isinstance(value, list) and len(value) == length
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))


def image_size(data: bytes) -> tuple[str, int, int] | None:
    """(mime, width, height) from a PNG or baseline/progressive JPEG header; None when
    the bytes are neither (nothing is decoded)."""
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24 and data[12:16] == b"IHDR":
        w, h = struct.unpack(">II", data[16:24])
        return "image/png", w, h
    if data[:2] == b"\xff\xd8":
        i = 2
        while i + 9 < len(data):
            if data[i] != 0xFF:
                return None
            marker = data[i + 1]
            if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
                i += 2
                continue
            length = struct.unpack(">H", data[i + 2:i + 4])[0]
            if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
                h, w = struct.unpack(">HH", data[i + 5:i + 9])
                return "image/jpeg", w, h
            i += 2 + length
    return None


def gltf_problems(doc: dict, blob_len: int, rel: str) -> list[Problem]:
    """Structural checks of a glTF JSON document (already strict-parsed) against its
    binary chunk of `blob_len` bytes: every index in range, every accessor and
    bufferView inside its buffer, component types and strides valid, the node graph a
    forest of bounded depth, counts under the limits. Stops at the first problem of
    each kind; an empty list means every reader here may index without checks."""
    out: list[Problem] = []

    def bad(code: str, message: str, pointer: str, actual=None) -> None:
        out.append(Problem(code, message, file=rel, pointer=pointer, actual=actual))

    def arr(key: str) -> list:
        v = doc.get(key, [])
        return v if isinstance(v, list) else []

    for key in ("accessors", "bufferViews", "buffers", "meshes", "materials", "textures", "images", "samplers", "scenes"):
        if key in doc and not isinstance(doc[key], list):
            bad("S2S-E042", f"{key} is not a list", f"/{key}")
        elif len(arr(key)) > MAX_ITEMS:
            bad("S2S-E066", f"too many {key}", f"/{key}", len(arr(key)))
    nodes = arr("nodes")
    if len(nodes) > MAX_NODES:
        bad("S2S-E066", "too many nodes", "/nodes", len(nodes))
    if out:
        return out
    buffers, views, accessors = arr("buffers"), arr("bufferViews"), arr("accessors")
    meshes, materials, textures, images = arr("meshes"), arr("materials"), arr("textures"), arr("images")
    buf_len = []
    for k, b in enumerate(buffers):
        if not isinstance(b, dict) or not isinstance(b.get("byteLength"), int) or b["byteLength"] < 0:
            bad("S2S-E063", "buffer needs a non-negative byteLength", f"/buffers/{k}")
            return out
        if k == 0 and "uri" not in b:
            if b["byteLength"] > blob_len:
                bad("S2S-E063", "buffer is longer than the binary chunk", f"/buffers/{k}/byteLength", b["byteLength"])
                return out
            buf_len.append(b["byteLength"])
        else:
            buf_len.append(None)  # external or data: URIs are not read from a .glb
    for k, v in enumerate(views):
        ptr = f"/bufferViews/{k}"
        if not isinstance(v, dict) or not _index(v.get("buffer"), len(buffers)):
            bad("S2S-E062", "bufferView.buffer is out of range", ptr + "/buffer", v.get("buffer") if isinstance(v, dict) else v)
            return out
        off, length, stride = v.get("byteOffset", 0), v.get("byteLength"), v.get("byteStride")
        if buf_len[v["buffer"]] is None:
            bad("S2S-E063", "bufferView refers to a buffer that is not the .glb's binary chunk", ptr + "/buffer")
            return out
        if not (isinstance(off, int) and isinstance(length, int) and off >= 0 and length >= 0 and off + length <= buf_len[v["buffer"]]):
            bad("S2S-E063", "bufferView reaches past its buffer", ptr, [off, length])
            return out
        if stride is not None and not (isinstance(stride, int) and 4 <= stride <= 252 and stride % 4 == 0):
            bad("S2S-E063", "byteStride must be a multiple of 4 in 4..252", ptr + "/byteStride", stride)
            return out
    for k, a in enumerate(accessors):
        ptr = f"/accessors/{k}"
        if not isinstance(a, dict):
            bad("S2S-E042", "accessor is not an object", ptr)
            return out
        ctype, kind, count = a.get("componentType"), a.get("type"), a.get("count")
        if not _index(ctype, 1 << 16) or ctype not in _COMPONENT or not isinstance(kind, str) or kind not in _COUNT:
            bad("S2S-E064", "invalid componentType or type", ptr, [ctype, kind])
            return out
        if not (isinstance(count, int) and 1 <= count <= MAX_ACCESSOR_COUNT):
            bad("S2S-E066" if isinstance(count, int) and count > MAX_ACCESSOR_COUNT else "S2S-E063",
                f"accessor count must be 1..{MAX_ACCESSOR_COUNT}", ptr + "/count", count)
            return out
        if "sparse" in a:
            bad("S2S-E064", "sparse accessors are not supported", ptr + "/sparse")
            return out
        if a.get("bufferView") is None:
            continue  # all zeros (glTF 2.0 5.1.1)
        if not _index(a["bufferView"], len(views)):
            bad("S2S-E062", "accessor.bufferView is out of range", ptr + "/bufferView", a["bufferView"])
            return out
        view = views[a["bufferView"]]
        item = np.dtype(_COMPONENT[ctype]).itemsize
        elem = item * _COUNT[kind]
        stride = view.get("byteStride") or elem
        off = a.get("byteOffset", 0)
        if not (isinstance(off, int) and off >= 0) or stride < elem or off % item:
            bad("S2S-E063", "accessor byteOffset or stride is invalid", ptr, [off, stride])
            return out
        if off + stride * (count - 1) + elem > view["byteLength"]:
            bad("S2S-E063", "accessor reaches past its bufferView", ptr, [off, stride, count])
            return out
    n_prims = 0
    for m, mesh in enumerate(meshes):
        prims = mesh.get("primitives") if isinstance(mesh, dict) else None
        if not isinstance(prims, list) or not prims:
            bad("S2S-E042", "mesh needs a non-empty primitives list", f"/meshes/{m}")
            return out
        n_prims += len(prims)
        if n_prims > MAX_PRIMITIVES:
            bad("S2S-E066", "too many primitives", f"/meshes/{m}", n_prims)
            return out
        for k, p in enumerate(prims):
            ptr = f"/meshes/{m}/primitives/{k}"
            attrs = p.get("attributes") if isinstance(p, dict) else None
            if not isinstance(attrs, dict) or "POSITION" not in attrs:
                bad("S2S-E042", "primitive needs attributes with POSITION", ptr)
                return out
            for name, idx in [*attrs.items(), *([("indices", p["indices"])] if p.get("indices") is not None else [])]:
                if not _index(idx, len(accessors)):
                    bad("S2S-E062", f"{name} accessor is out of range", f"{ptr}/attributes/{name}", idx)
                    return out
            count = accessors[attrs["POSITION"]]["count"]
            for name, types, kinds in (("POSITION", (5126,), ("VEC3",)), ("NORMAL", (5126,), ("VEC3",)),
                                       ("TEXCOORD_0", (5126, 5121, 5123), ("VEC2",))):
                if name in attrs:
                    acc = accessors[attrs[name]]
                    if acc["componentType"] not in types or acc["type"] not in kinds:
                        bad("S2S-E064", f"{name} must be {kinds[0]} of componentType {types}", f"{ptr}/attributes/{name}",
                            [acc["componentType"], acc["type"]])
                        return out
                    if acc["count"] != count:
                        bad("S2S-E063", f"{name} count differs from POSITION's", f"{ptr}/attributes/{name}", acc["count"])
                        return out
            if p.get("indices") is not None:
                acc = accessors[p["indices"]]
                if acc["componentType"] not in (5121, 5123, 5125) or acc["type"] != "SCALAR":
                    bad("S2S-E064", "indices must be SCALAR unsigned integers", ptr + "/indices", [acc["componentType"], acc["type"]])
                    return out
            if p.get("material") is not None and not _index(p["material"], len(materials)):
                bad("S2S-E062", "primitive material is out of range", ptr + "/material", p["material"])
                return out
    for k, mat in enumerate(materials):
        pbr = mat.get("pbrMetallicRoughness") if isinstance(mat, dict) else None
        tex = pbr.get("baseColorTexture") if isinstance(pbr, dict) else None
        if isinstance(tex, dict) and not _index(tex.get("index"), len(textures)):
            bad("S2S-E062", "baseColorTexture index is out of range", f"/materials/{k}/pbrMetallicRoughness/baseColorTexture/index", tex.get("index"))
            return out
    for k, t in enumerate(textures):
        if isinstance(t, dict) and t.get("source") is not None and not _index(t["source"], len(images)):
            bad("S2S-E062", "texture source is out of range", f"/textures/{k}/source", t.get("source"))
            return out
        if isinstance(t, dict) and t.get("sampler") is not None and not _index(t["sampler"], len(arr("samplers"))):
            bad("S2S-E062", "texture sampler is out of range", f"/textures/{k}/sampler", t.get("sampler"))
            return out
    for k, img in enumerate(images):
        if isinstance(img, dict) and img.get("bufferView") is not None and not _index(img["bufferView"], len(views)):
            bad("S2S-E062", "image bufferView is out of range", f"/images/{k}/bufferView", img.get("bufferView"))
            return out
    parent = [-1] * len(nodes)
    for k, node in enumerate(nodes):
        ptr = f"/nodes/{k}"
        if not isinstance(node, dict):
            bad("S2S-E042", "node is not an object", ptr)
            return out
        if node.get("mesh") is not None and not _index(node["mesh"], len(meshes)):
            bad("S2S-E062", "node mesh is out of range", ptr + "/mesh", node["mesh"])
            return out
        for key, length in (("matrix", 16), ("translation", 3), ("rotation", 4), ("scale", 3)):
            if key in node and not _finite_list(node[key], length):
                bad("S2S-E042", f"node {key} must be {length} finite numbers", f"{ptr}/{key}")
                return out
        children = node.get("children", [])
        if not isinstance(children, list):
            bad("S2S-E042", "node children is not a list", ptr + "/children")
            return out
        for c in children:
            if not _index(c, len(nodes)):
                bad("S2S-E062", "child node is out of range", ptr + "/children", c)
                return out
            if parent[c] != -1 or c == k:
                bad("S2S-E065", "node has two parents or is its own child (the graph must be a forest)", f"/nodes/{c}", c)
                return out
            parent[c] = k
    # Every node has at most one parent: walking up from a node ends at a root, at a
    # node already measured, or back on the walk itself (a cycle). No recursion.
    depth = [0] * len(nodes)  # 0: not measured yet
    on_walk = [False] * len(nodes)
    for k in range(len(nodes)):
        chain, n = [], k
        while n != -1 and depth[n] == 0:
            if on_walk[n]:
                bad("S2S-E065", "the node graph has a cycle", f"/nodes/{n}")
                return out
            on_walk[n] = True
            chain.append(n)
            n = parent[n]
        base = 0 if n == -1 else depth[n]
        for j, m in enumerate(reversed(chain)):
            on_walk[m] = False
            depth[m] = base + j + 1
            if depth[m] > MAX_NODE_DEPTH:
                bad("S2S-E065", f"the node hierarchy is deeper than {MAX_NODE_DEPTH} levels", f"/nodes/{m}", depth[m])
                return out
    for s_idx, scene in enumerate(arr("scenes")):
        sn = scene.get("nodes", []) if isinstance(scene, dict) else None
        if not isinstance(sn, list) or not all(_index(n, len(nodes)) for n in sn):
            bad("S2S-E062", "scene node is out of range", f"/scenes/{s_idx}/nodes")
            return out
        if any(parent[n] != -1 for n in sn):
            bad("S2S-E065", "a scene root node is also a child", f"/scenes/{s_idx}/nodes")
            return out
    return out


def image_problem(data: bytes, rel: str, pointer: str) -> Problem | None:
    """An embedded image must be a PNG or JPEG of at most MAX_IMAGE_SIDE a side."""
    info = image_size(data)
    if info is None:
        return Problem("S2S-E067", "embedded image is not a PNG or JPEG", file=rel, pointer=pointer)
    mime, w, h = info
    if not (1 <= w <= MAX_IMAGE_SIDE and 1 <= h <= MAX_IMAGE_SIDE):
        return Problem("S2S-E067", f"embedded image must be 1..{MAX_IMAGE_SIDE} px a side", file=rel, pointer=pointer, actual=[w, h])
    return None


def parse_glb(data: bytes, rel: str = "asset.glb") -> tuple[dict, bytes]:
    """The strict-parsed JSON document and the binary chunk of a .glb; raises S2SError
    (S2S-E042 for the container, S2S-E062..E067 for its structure)."""
    from ..jsonio import parse_json

    if len(data) < 20:
        raise S2SError(Problem("S2S-E042", "too short for a glTF binary", file=rel, actual=len(data)))
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise S2SError(Problem("S2S-E042", "not a glTF 2.0 binary (magic, version or length)", file=rel))
    chunk_len, chunk_type = struct.unpack_from("<II", data, 12)
    if chunk_type != 0x4E4F534A or 20 + chunk_len > len(data):
        raise S2SError(Problem("S2S-E042", "first chunk is not a complete JSON chunk", file=rel))
    doc = parse_json(data[20:20 + chunk_len], file=rel, code="S2S-E042")
    if not isinstance(doc, dict):
        raise S2SError(Problem("S2S-E042", "glTF JSON is not an object", file=rel))
    blob = b""
    pos = 20 + ((chunk_len + 3) & ~3)
    if pos + 8 <= len(data):
        bin_len, bin_type = struct.unpack_from("<II", data, pos)
        if bin_type == 0x004E4942:
            if pos + 8 + bin_len > len(data):
                raise S2SError(Problem("S2S-E042", "BIN chunk reaches past the end of the file", file=rel))
            blob = data[pos + 8:pos + 8 + bin_len]
    problems = gltf_problems(doc, len(blob), rel)
    if problems:
        raise S2SError(problems)
    for k, img in enumerate(doc.get("images", [])):
        if isinstance(img, dict) and img.get("bufferView") is not None:
            v = doc["bufferViews"][img["bufferView"]]
            off = v.get("byteOffset", 0)
            problem = image_problem(blob[off:off + v["byteLength"]], rel, f"/images/{k}")
            if problem:
                raise S2SError(problem)
    return doc, blob


@dataclass
class GltfImage:
    """An image a .glb embeds."""

    data: bytes
    mime_type: str  # "image/png" or "image/jpeg"


@dataclass
class GltfPrimitive:
    """One triangle primitive of a .glb with its material's color and texture."""

    name: str
    points: np.ndarray  # float32 (N, 3), glTF frame, node transform applied
    normals: np.ndarray | None  # float32 (N, 3)
    uvs: np.ndarray | None  # float32 (N, 2), glTF convention (v down)
    indices: np.ndarray  # int32 (F, 3), counter-clockwise front faces
    base_color: tuple[float, float, float, float]  # linear RGBA factor
    metallic: float
    roughness: float
    base_color_image: int | None  # index into GltfAsset.images


@dataclass
class GltfAsset:
    """A .glb read into triangle primitives and images (read_glb)."""

    primitives: list[GltfPrimitive]
    images: list[GltfImage]


def _matrix(node) -> np.ndarray:
    if node.matrix:
        return np.array(node.matrix, dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    if node.scale:
        m = m @ np.diag([*node.scale, 1.0])
    if node.rotation:
        r = quat_to_matrix(node.rotation)
        rm = np.eye(4)
        rm[:3, :3] = r
        m = rm @ m
    if node.translation:
        t = np.eye(4)
        t[:3, 3] = node.translation
        m = t @ m
    return m


# pygltflib documents already parsed, by the SHA-256 of their bytes: a build reads
# each catalog asset for the previews and again to validate the bundle, and
# pygltflib's dataclass decoding costs tens of milliseconds per asset. Readers only
# read the documents. Bounded by the bytes they were parsed from.
_PARSED: OrderedDict[bytes, tuple[int, object]] = OrderedDict()
_PARSED_MAX_BYTES = 64 * 1024**2
_parsed_bytes = 0


def load_pygltflib(data: bytes, rel: str):
    """pygltflib's document (shared between callers given the same bytes: read it, do
    not change it); its field conversions (a null in a color, a string for a number)
    raise many kinds of errors, all S2S-E042 naming the asset."""
    global _parsed_bytes
    import pygltflib

    key = hashlib.sha256(data).digest()
    if key in _PARSED:
        _PARSED.move_to_end(key)
        return _PARSED[key][1]
    try:
        gltf = pygltflib.GLTF2.load_from_bytes(data)
    except Exception as exc:  # dataclasses_json raises TypeError, ValueError, KeyError, ...
        raise S2SError(Problem("S2S-E042", f"glTF does not parse: {type(exc).__name__}: {str(exc)[:200]}", file=rel)) from None
    if len(data) <= _PARSED_MAX_BYTES:
        _PARSED[key] = (len(data), gltf)
        _parsed_bytes += len(data)
        while _parsed_bytes > _PARSED_MAX_BYTES:
            size, _ = _PARSED.popitem(last=False)[1]
            _parsed_bytes -= size
    return gltf


def read_glb(data: bytes, rel: str = "asset.glb") -> GltfAsset:
    """Meshes and images of a .glb, every index and range checked first (parse_glb):
    raises S2SError naming `rel` for a broken asset."""
    parse_glb(data, rel)  # structure checked before pygltflib's objects are indexed
    gltf = load_pygltflib(data, rel)
    blob = gltf.binary_blob() or b""

    def accessor(i: int) -> np.ndarray:
        acc = gltf.accessors[i]
        dtype = np.dtype(_COMPONENT[acc.componentType]).newbyteorder("<")
        n = _COUNT[acc.type]
        if acc.bufferView is None:
            arr = np.zeros((acc.count, n), dtype)
        else:
            view = gltf.bufferViews[acc.bufferView]
            start = (view.byteOffset or 0) + (acc.byteOffset or 0)
            stride = view.byteStride or dtype.itemsize * n
            # Bounds were proven by parse_glb; a strided view is one array, not a loop.
            arr = np.ndarray((acc.count, n), dtype, buffer=blob, offset=start, strides=(stride, dtype.itemsize)).copy()
        return arr.astype(np.float32) if dtype.kind == "f" else arr

    images = []
    for img in gltf.images or []:
        if img.bufferView is None:
            continue
        view = gltf.bufferViews[img.bufferView]
        images.append(GltfImage(blob[(view.byteOffset or 0) : (view.byteOffset or 0) + view.byteLength], img.mimeType or "image/png"))

    prims: list[GltfPrimitive] = []

    def visit(node_index: int, parent: np.ndarray) -> None:
        node = gltf.nodes[node_index]
        m = parent @ _matrix(node)
        if node.mesh is not None:
            mesh = gltf.meshes[node.mesh]
            normal_m = np.linalg.inv(m[:3, :3]).T
            for k, p in enumerate(mesh.primitives):
                if p.mode not in (None, 4):  # triangles only
                    continue
                pts = accessor(p.attributes.POSITION).astype(np.float64)
                pts = pts @ m[:3, :3].T + m[:3, 3]
                nrm = None
                if p.attributes.NORMAL is not None:
                    nrm = accessor(p.attributes.NORMAL).astype(np.float64) @ normal_m.T
                    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
                uvs = accessor(p.attributes.TEXCOORD_0) if p.attributes.TEXCOORD_0 is not None else None
                idx = accessor(p.indices).reshape(-1) if p.indices is not None else np.arange(len(pts))
                if idx.size % 3 or (idx.size and int(idx.max()) >= len(pts)):
                    raise S2SError(Problem("S2S-E062", "triangle indices are out of range or not a multiple of 3",
                                           file=rel, pointer=f"/meshes/{node.mesh}/primitives/{k}/indices"))
                if np.linalg.det(m[:3, :3]) < 0:  # a mirroring node flips the winding
                    idx = idx.reshape(-1, 3)[:, ::-1].reshape(-1)
                color, metal, rough, image = (1.0, 1.0, 1.0, 1.0), 1.0, 1.0, None
                if p.material is not None:
                    pbr = gltf.materials[p.material].pbrMetallicRoughness
                    if pbr is not None:
                        color = tuple(pbr.baseColorFactor or (1, 1, 1, 1))
                        metal = 1.0 if pbr.metallicFactor is None else pbr.metallicFactor
                        rough = 1.0 if pbr.roughnessFactor is None else pbr.roughnessFactor
                        if pbr.baseColorTexture is not None:
                            tex = gltf.textures[pbr.baseColorTexture.index]
                            image = tex.source
                prims.append(GltfPrimitive(f"{mesh.name or 'mesh'}_{k}", pts.astype(np.float32),
                                           None if nrm is None else nrm.astype(np.float32), uvs,
                                           idx.reshape(-1, 3).astype(np.int32), color, float(metal), float(rough), image))
        for child in node.children or []:
            visit(child, m)

    scene = gltf.scenes[gltf.scene if gltf.scene is not None else 0]
    for n in scene.nodes or []:
        visit(n, np.eye(4))
    return GltfAsset(prims, images)


def glb_problem(data: bytes, rel: str) -> Problem | None:
    """Parse a .glb (header, strict JSON chunk, every index, range and type, node
    graph, embedded images) and check its default scene; None when it is sound."""
    if len(data) > MAX_GLB_BYTES:
        return Problem("S2S-E050", "asset too large", file=rel, actual=len(data), expected=f"<= {MAX_GLB_BYTES}")
    try:
        doc, _ = parse_glb(data, rel)
        load_pygltflib(data, rel)  # what export-usd and the previews read it with
    except S2SError as exc:
        return exc.problems[0]
    scene, scenes = doc.get("scene"), doc.get("scenes") or []
    if not (isinstance(scene, int) and not isinstance(scene, bool) and 0 <= scene < len(scenes)):
        return Problem("S2S-E043", "glTF has no default scene (glTFast would instantiate nothing)", file=rel, actual=scene)
    return None
