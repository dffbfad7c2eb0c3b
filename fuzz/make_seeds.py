#!/usr/bin/env python3
"""Writes the hand-made seed files of fuzz/corpus/{gltf,glb}/ (the OBJ and TOML seeds are plain
text, edited by hand). Seeds named ok-* must load, bad-* must be refused with an error; the
corpus test (crates/lamina-core/tests/fuzz_corpus.rs) checks both. Run from the repository root:
python3 fuzz/make_seeds.py"""
import base64, copy, json, os, struct, zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def png(width, height, rgb_rows=None, claim=None):
    """An 8-bit RGB PNG; `claim` overrides the size written in IHDR (the data stays small)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    w, h = claim or (width, height)
    rows = rgb_rows or [bytes([255, 0, 0]) * width] * height
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def f32(*v):
    return struct.pack("<%df" % len(v), *v)


def u16(*v):
    return struct.pack("<%dH" % len(v), *v)


def pad4(b, fill=b"\0"):
    return b + fill * (-len(b) % 4)


TRI = f32(0, 0, 0, 1, 0, 0, 0, 1, 0)


def data_uri(b, mime="application/octet-stream"):
    return "data:%s;base64,%s" % (mime, base64.b64encode(b).decode())


def doc(bin_bytes, accessors, views, meshes, glb=False, byte_length=None, **extra):
    d = {"asset": {"version": "2.0"}}
    buf = {"byteLength": len(bin_bytes) if byte_length is None else byte_length}
    if not glb:
        buf["uri"] = data_uri(bin_bytes)
    d.update(copy.deepcopy({"buffers": [buf], "bufferViews": views, "accessors": accessors,
                            "meshes": meshes}))
    d.setdefault("nodes", [{"mesh": 0}])
    d.update(extra)
    return d


def glb_bytes(d, bin_bytes, bin_len=None):
    js = pad4(json.dumps(d, separators=(",", ":")).encode(), b" ")
    bn = pad4(bin_bytes)
    out = struct.pack("<I4s", len(js), b"JSON") + js
    if bin_bytes:
        out += struct.pack("<I4s", len(bn) if bin_len is None else bin_len, b"BIN\0") + bn
    return b"glTF" + struct.pack("<II", 2, 12 + len(out)) + out


def write(kind, name, data):
    if isinstance(data, dict):
        data = json.dumps(data, indent=1).encode()
    with open(os.path.join(ROOT, kind, name), "wb") as f:
        f.write(data)


POS = {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]}
ONE_PRIM = [{"primitives": [{"attributes": {"POSITION": 0}}]}]


def triangle(glb=False, **kw):
    return doc(TRI, [POS], [{"buffer": 0, "byteLength": 36}], ONE_PRIM, glb=glb, **kw)


def textured(glb):
    """Indexed triangle with UVs, a PNG base colour texture, blend + unlit, mask, points."""
    tex = png(2, 1, [bytes([255, 0, 0, 0, 128, 255])])
    b = TRI + u16(0, 1, 2) + b"\0\0" + f32(0, 0, 1, 0, 0, 1)
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
             {"buffer": 0, "byteOffset": 36, "byteLength": 6},
             {"buffer": 0, "byteOffset": 44, "byteLength": 24}]
    if glb:
        views.append({"buffer": 0, "byteOffset": len(b), "byteLength": len(tex)})
        image = {"bufferView": 3, "mimeType": "image/png"}
        b = pad4(b + tex)
    else:
        image = {"uri": data_uri(tex, "image/png")}
    acc = [POS, {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
           {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}]
    meshes = [{"name": "tri", "primitives": [
        {"attributes": {"POSITION": 0, "TEXCOORD_0": 2}, "indices": 1, "material": 0},
        {"attributes": {"POSITION": 0}, "material": 1},
        {"attributes": {"POSITION": 0}, "mode": 0}]}]
    d = doc(b, acc, views, meshes, glb=glb,
            extensionsUsed=["KHR_materials_unlit"], scene=0, scenes=[{"nodes": [0]}],
            nodes=[{"scale": [2, 2, 2], "children": [1]}, {"translation": [1, 0, 0], "mesh": 0}],
            materials=[{"alphaMode": "BLEND", "extensions": {"KHR_materials_unlit": {}},
                        "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 0.5],
                                                 "baseColorTexture": {"index": 0}}},
                       {"alphaMode": "MASK", "alphaCutoff": 0.3}],
            textures=[{"source": 0}], images=[image])
    return d, b


def interleaved():
    """Positions and normals interleaved (byteStride 24), u8 indices, strip and fan, a matrix."""
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)]
    b = b"".join(f32(*v) + f32(0, 0, 1) for v in verts) + bytes([0, 1, 2, 3])
    views = [{"buffer": 0, "byteLength": 96, "byteStride": 24},
             {"buffer": 0, "byteOffset": 96, "byteLength": 4}]
    acc = [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
            "min": [0, 0, 0], "max": [1, 1, 0]},
           {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 4, "type": "VEC3"},
           {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"}]
    meshes = [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "mode": 5},
                              {"attributes": {"POSITION": 0}, "indices": 2, "mode": 6}]}]
    m = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1]
    return doc(b, acc, views, meshes, nodes=[{"mesh": 0, "matrix": m}])


def normalized_uvs():
    """u16 normalised texture coordinates in set 1, used by the base colour texture."""
    tex = png(1, 1)
    b = TRI + u16(0, 0, 65535, 0, 0, 65535)
    views = [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}]
    acc = [POS, {"bufferView": 1, "componentType": 5123, "normalized": True, "count": 3,
                 "type": "VEC2"}]
    meshes = [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_1": 1}, "material": 0}]}]
    return doc(b, acc, views, meshes,
               materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}}],
               textures=[{"source": 0}], images=[{"uri": data_uri(tex, "image/png")}])


def with_material(material, images=(), **extra):
    """The normalised-UV triangle with one material, the given images (each its own texture)."""
    d = normalized_uvs()
    d["materials"] = [material]
    d["images"] = list(images) or d["images"]
    d["textures"] = [{"source": i} for i in range(len(d["images"]))]
    d.update(extra)
    return d


def vertex_colors():
    """COLOR_0 as normalised u16 RGBA on one primitive and float RGB on another."""
    b = TRI + u16(65535, 0, 0, 65535, 0, 65535, 0, 32768, 0, 0, 65535, 65535) + f32(1, 0, 0, 0, 1, 0, 0, 0, 1)
    views = [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
             {"buffer": 0, "byteOffset": 60, "byteLength": 36}]
    acc = [POS, {"bufferView": 1, "componentType": 5123, "normalized": True, "count": 3,
                 "type": "VEC4"},
           {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3"}]
    meshes = [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}},
                              {"attributes": {"POSITION": 0, "COLOR_0": 2}}]}]
    return doc(b, acc, views, meshes)


def extension_seeds():
    """The material and texture extensions Lamina reads or warns about (scene::gltf_loader)."""
    tex = {"index": 0, "texCoord": 1}
    write("gltf", "ok-ext-optional.gltf", with_material(
        {"extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}, "emissiveFactor": [1, 0, 0]},
        extensionsUsed=["KHR_materials_clearcoat", "EXT_meshopt_compression"]))
    write("gltf", "bad-ext-required.gltf", with_material(
        {}, extensionsUsed=["KHR_draco_mesh_compression"],
        extensionsRequired=["KHR_draco_mesh_compression"]))
    write("gltf", "ok-spec-gloss.gltf", with_material(
        {"extensions": {"KHR_materials_pbrSpecularGlossiness": {
            "diffuseFactor": [0.1, 0.2, 0.3, 0.4], "diffuseTexture": tex}}, "alphaMode": "BLEND"},
        extensionsUsed=["KHR_materials_pbrSpecularGlossiness"]))
    write("gltf", "ok-transmission-volume.gltf", with_material(
        {"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.8, 1, 1]}, "extensions": {
            "KHR_materials_transmission": {"transmissionFactor": 0.5, "transmissionTexture": tex},
            "KHR_materials_volume": {"thicknessFactor": 2, "attenuationDistance": 1,
                                     "attenuationColor": [0.25, 0.5, 1]}}},
        extensionsUsed=["KHR_materials_transmission", "KHR_materials_volume"]))
    write("gltf", "ok-texture-transform.gltf", with_material(
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 0, "extensions": {
            "KHR_texture_transform": {"offset": [0.5, 0], "scale": [2, 1], "rotation": 0.4,
                                      "texCoord": 1}}}}},
        extensionsUsed=["KHR_texture_transform"], extensionsRequired=["KHR_texture_transform"]))
    write("gltf", "ok-emissive-strength.gltf", with_material(
        {"emissiveFactor": [1, 0.5, 0],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5}}},
        extensionsUsed=["KHR_materials_emissive_strength"],
        extensionsRequired=["KHR_materials_emissive_strength"]))
    write("gltf", "ok-emissive-texture.gltf", with_material(
        {"emissiveFactor": [1, 1, 1], "emissiveTexture": tex}))
    write("gltf", "ok-vertex-colors.gltf", vertex_colors())
    ktx2 = bytes([0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A]) + bytes(16)
    write("gltf", "ok-ktx2-fallback.gltf", with_material(
        {"pbrMetallicRoughness": {"baseColorTexture": tex}},
        images=[{"uri": data_uri(ktx2, "image/ktx2"), "mimeType": "image/ktx2"}]))
    d = with_material({"pbrMetallicRoughness": {"baseColorTexture": tex}}, images=[
        {"bufferView": 2, "mimeType": "image/ktx2"}])
    b = TRI + u16(0, 0, 65535, 0, 0, 65535) + ktx2
    d["bufferViews"].append({"buffer": 0, "byteOffset": 48, "byteLength": len(ktx2)})
    del d["buffers"][0]["uri"]
    d["buffers"][0]["byteLength"] = len(b)
    write("glb", "ok-ktx2-fallback.glb", glb_bytes(d, b))


def main():
    extension_seeds()
    write("gltf", "ok-triangle.gltf", triangle())
    write("gltf", "ok-textured.gltf", textured(False)[0])
    write("gltf", "ok-interleaved-strip-fan.gltf", interleaved())
    write("gltf", "ok-normalized-uvs.gltf", normalized_uvs())
    write("gltf", "ok-trs-no-scene.gltf", triangle(nodes=[
        {"children": [1], "rotation": [0, 0.7071, 0, 0.7071]}, {"mesh": 0, "translation": [1, 2, 3]}]))
    # A buffer whose byteLength claims 4 GB while its data URI holds 36 bytes.
    write("gltf", "bad-bytelength-claim.gltf", triangle(byte_length=4000000000))
    # An accessor claiming a billion elements in a 36-byte view.
    huge = triangle()
    huge["accessors"][0]["count"] = 1000000000
    write("gltf", "bad-accessor-count.gltf", huge)
    # A 100-byte PNG whose header claims 100000 × 100000 texels.
    img = normalized_uvs()
    img["images"][0]["uri"] = data_uri(png(1, 1, claim=(100000, 100000)), "image/png")
    write("gltf", "bad-image-huge.gltf", img)
    # Shared children: 40 levels of two edges to the next node, 2^40 paths.
    dag = triangle(nodes=[{"children": [i + 1, i + 1]} for i in range(40)] + [{"mesh": 0}],
                   scenes=[{"nodes": [0]}], scene=0)
    write("gltf", "bad-dag.gltf", dag)
    # An external buffer (nothing to resolve it against in memory), %-escaped as invalid UTF-8.
    ext = triangle()
    ext["buffers"][0]["uri"] = "%ff%fe.bin"
    write("gltf", "bad-percent-uri.gltf", ext)
    write("gltf", "bad-cycle.gltf", triangle(nodes=[{"mesh": 0, "children": [0]}]))

    write("glb", "ok-triangle.glb", glb_bytes(triangle(glb=True), TRI))
    d, b = textured(True)
    write("glb", "ok-textured.glb", glb_bytes(d, b))
    write("glb", "ok-json-only.glb", glb_bytes(normalized_uvs(), b""))
    write("glb", "bad-bytelength-claim.glb", glb_bytes(triangle(glb=True, byte_length=4000000000), TRI))
    write("glb", "bad-bin-chunk-length.glb", glb_bytes(triangle(glb=True), TRI, bin_len=0xFFFFFFF0))
    short = glb_bytes(triangle(glb=True), TRI)
    write("glb", "bad-total-length.glb", short[:8] + struct.pack("<I", 0xFFFFFFFF) + short[12:])
    write("glb", "bad-truncated.glb", short[: len(short) // 2])
    d, b = textured(True)
    d["images"][0] = {"bufferView": 3, "mimeType": "image/png"}
    tex = png(1, 1, claim=(16385, 1))
    d["bufferViews"][3] = {"buffer": 0, "byteOffset": 68, "byteLength": len(tex)}
    b = pad4(b[:68] + tex)
    d["buffers"][0]["byteLength"] = len(b)
    write("glb", "bad-image-wide.glb", glb_bytes(d, b))


if __name__ == "__main__":
    main()
