using System;
using System.Collections.Generic;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// Structural checks of a .glb's JSON against its binary chunk, the same rules and
    /// order as `sketch2scene validate` (assets/gltf_read.py gltf_problems): every index
    /// in range, every bufferView and accessor inside its buffer, component types,
    /// strides, a node forest of bounded depth (no recursion), counts under the limits,
    /// embedded images PNG or JPEG of bounded size. The first problem is returned.
    /// </summary>
    public static class GlbStructure
    {
        public const int MaxNodes = 65536, MaxItems = 65536, MaxPrimitives = 65536, MaxNodeDepth = 64, MaxImageSide = 8192;
        public const long MaxAccessorCount = 1L << 24;

        static readonly Dictionary<long, int> ComponentSize = new Dictionary<long, int>
        {
            {5120, 1}, {5121, 1}, {5122, 2}, {5123, 2}, {5125, 4}, {5126, 4},
        };

        static readonly Dictionary<string, int> TypeCount = new Dictionary<string, int>
        {
            {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16},
        };

        static bool Int(JToken v, out long x)
        {
            x = 0;
            if (v == null || v.Type != JTokenType.Integer) return false;
            x = (long)v;
            return true;
        }

        static bool Index(JToken v, int n) => Int(v, out var x) && x >= 0 && x < n;

        static JArray Arr(JObject doc, string key) => doc[key] as JArray ?? new JArray();

        static bool FiniteList(JToken v, int length)
        {
            var a = v as JArray;
            if (a == null || a.Count != length) return false;
            foreach (var x in a)
            {
                if (x.Type == JTokenType.Integer) continue;
                if (x.Type != JTokenType.Float || double.IsNaN((double)x) || double.IsInfinity((double)x)) return false;
            }
            return true;
        }

        static long Get(JObject o, string key, long fallback) => Int(o[key], out var x) ? x : (o[key] == null ? fallback : long.MinValue);

        public static Problem Check(JObject doc, long blobLength, byte[] blob, long blobOffset, string rel)
        {
            Func<string, string, string, Problem> Bad = (code, message, pointer) => new Problem(code, message, rel, pointer);
            foreach (var key in new[] { "accessors", "bufferViews", "buffers", "meshes", "materials", "textures", "images", "samplers", "scenes" })
            {
                if (doc[key] != null && !(doc[key] is JArray)) return Bad(ErrorCodes.AssetNotGlb, $"{key} is not a list", "/" + key);
                if (Arr(doc, key).Count > MaxItems) return Bad(ErrorCodes.GltfTooLarge, $"too many {key}", "/" + key);
            }
            var nodes = Arr(doc, "nodes");
            if (nodes.Count > MaxNodes) return Bad(ErrorCodes.GltfTooLarge, "too many nodes", "/nodes");
            JArray buffers = Arr(doc, "buffers"), views = Arr(doc, "bufferViews"), accessors = Arr(doc, "accessors");
            JArray meshes = Arr(doc, "meshes"), materials = Arr(doc, "materials"), textures = Arr(doc, "textures"), images = Arr(doc, "images");
            var bufLen = new List<long>();
            for (int k = 0; k < buffers.Count; k++)
            {
                var b = buffers[k] as JObject;
                if (b == null || !Int(b["byteLength"], out var len) || len < 0)
                    return Bad(ErrorCodes.GltfAccessorBounds, "buffer needs a non-negative byteLength", $"/buffers/{k}");
                if (k == 0 && b["uri"] == null)
                {
                    if (len > blobLength) return Bad(ErrorCodes.GltfAccessorBounds, "buffer is longer than the binary chunk", $"/buffers/{k}/byteLength");
                    bufLen.Add(len);
                }
                else bufLen.Add(-1);
            }
            for (int k = 0; k < views.Count; k++)
            {
                var ptr = $"/bufferViews/{k}";
                var v = views[k] as JObject;
                if (v == null || !Index(v["buffer"], buffers.Count)) return Bad(ErrorCodes.GltfIndex, "bufferView.buffer is out of range", ptr + "/buffer");
                long off = Get(v, "byteOffset", 0), length = Get(v, "byteLength", long.MinValue);
                var blen = bufLen[(int)(long)v["buffer"]];
                if (blen < 0) return Bad(ErrorCodes.GltfAccessorBounds, "bufferView refers to a buffer that is not the .glb's binary chunk", ptr + "/buffer");
                if (!(off >= 0 && length >= 0 && off + length <= blen)) return Bad(ErrorCodes.GltfAccessorBounds, "bufferView reaches past its buffer", ptr);
                var stride = v["byteStride"];
                if (stride != null && stride.Type != JTokenType.Null && !(Int(stride, out var s) && s >= 4 && s <= 252 && s % 4 == 0))
                    return Bad(ErrorCodes.GltfAccessorBounds, "byteStride must be a multiple of 4 in 4..252", ptr + "/byteStride");
            }
            for (int k = 0; k < accessors.Count; k++)
            {
                var ptr = $"/accessors/{k}";
                var a = accessors[k] as JObject;
                if (a == null) return Bad(ErrorCodes.AssetNotGlb, "accessor is not an object", ptr);
                var typeName = a["type"]?.Type == JTokenType.String ? (string)a["type"] : null;
                if (!Int(a["componentType"], out var ctype) || !ComponentSize.ContainsKey(ctype) || typeName == null || !TypeCount.ContainsKey(typeName))
                    return Bad(ErrorCodes.GltfComponentType, "invalid componentType or type", ptr);
                bool countIsInt = Int(a["count"], out var count);
                if (!(countIsInt && count >= 1 && count <= MaxAccessorCount))
                    return Bad(countIsInt && count > MaxAccessorCount ? ErrorCodes.GltfTooLarge : ErrorCodes.GltfAccessorBounds,
                               $"accessor count must be 1..{MaxAccessorCount}", ptr + "/count");
                if (a["sparse"] != null) return Bad(ErrorCodes.GltfComponentType, "sparse accessors are not supported", ptr + "/sparse");
                if (a["bufferView"] == null || a["bufferView"].Type == JTokenType.Null) continue;
                if (!Index(a["bufferView"], views.Count)) return Bad(ErrorCodes.GltfIndex, "accessor.bufferView is out of range", ptr + "/bufferView");
                var view = (JObject)views[(int)(long)a["bufferView"]];
                int item = ComponentSize[ctype];
                long elem = item * TypeCount[typeName];
                long vstride = Int(view["byteStride"], out var vs) && vs != 0 ? vs : elem;
                long aoff = Get(a, "byteOffset", 0);
                if (aoff < 0 || vstride < elem || aoff % item != 0) return Bad(ErrorCodes.GltfAccessorBounds, "accessor byteOffset or stride is invalid", ptr);
                if (aoff + vstride * (count - 1) + elem > (long)view["byteLength"]) return Bad(ErrorCodes.GltfAccessorBounds, "accessor reaches past its bufferView", ptr);
            }
            int nPrims = 0;
            for (int m = 0; m < meshes.Count; m++)
            {
                var prims = (meshes[m] as JObject)?["primitives"] as JArray;
                if (prims == null || prims.Count == 0) return Bad(ErrorCodes.AssetNotGlb, "mesh needs a non-empty primitives list", $"/meshes/{m}");
                nPrims += prims.Count;
                if (nPrims > MaxPrimitives) return Bad(ErrorCodes.GltfTooLarge, "too many primitives", $"/meshes/{m}");
                for (int k = 0; k < prims.Count; k++)
                {
                    var ptr = $"/meshes/{m}/primitives/{k}";
                    var p = prims[k] as JObject;
                    var attrs = p?["attributes"] as JObject;
                    if (attrs == null || attrs["POSITION"] == null) return Bad(ErrorCodes.AssetNotGlb, "primitive needs attributes with POSITION", ptr);
                    foreach (var attr in attrs.Properties())
                        if (!Index(attr.Value, accessors.Count)) return Bad(ErrorCodes.GltfIndex, $"{attr.Name} accessor is out of range", $"{ptr}/attributes/{attr.Name}");
                    var indices = p["indices"];
                    bool hasIndices = indices != null && indices.Type != JTokenType.Null;
                    if (hasIndices && !Index(indices, accessors.Count)) return Bad(ErrorCodes.GltfIndex, "indices accessor is out of range", $"{ptr}/attributes/indices");
                    var count = (long)accessors[(int)(long)attrs["POSITION"]]["count"];
                    foreach (var rule in new[] { Tuple.Create("POSITION", new long[] { 5126 }, "VEC3"), Tuple.Create("NORMAL", new long[] { 5126 }, "VEC3"),
                                                 Tuple.Create("TEXCOORD_0", new long[] { 5126, 5121, 5123 }, "VEC2") })
                    {
                        if (attrs[rule.Item1] == null) continue;
                        var acc = (JObject)accessors[(int)(long)attrs[rule.Item1]];
                        if (Array.IndexOf(rule.Item2, (long)acc["componentType"]) < 0 || (string)acc["type"] != rule.Item3)
                            return Bad(ErrorCodes.GltfComponentType, $"{rule.Item1} must be {rule.Item3}", $"{ptr}/attributes/{rule.Item1}");
                        if ((long)acc["count"] != count) return Bad(ErrorCodes.GltfAccessorBounds, $"{rule.Item1} count differs from POSITION's", $"{ptr}/attributes/{rule.Item1}");
                    }
                    if (hasIndices)
                    {
                        var acc = (JObject)accessors[(int)(long)indices];
                        var ct = (long)acc["componentType"];
                        if ((ct != 5121 && ct != 5123 && ct != 5125) || (string)acc["type"] != "SCALAR")
                            return Bad(ErrorCodes.GltfComponentType, "indices must be SCALAR unsigned integers", ptr + "/indices");
                    }
                    var mat = p["material"];
                    if (mat != null && mat.Type != JTokenType.Null && !Index(mat, materials.Count)) return Bad(ErrorCodes.GltfIndex, "primitive material is out of range", ptr + "/material");
                }
            }
            for (int k = 0; k < materials.Count; k++)
            {
                var tex = ((materials[k] as JObject)?["pbrMetallicRoughness"] as JObject)?["baseColorTexture"] as JObject;
                if (tex != null && !Index(tex["index"], textures.Count))
                    return Bad(ErrorCodes.GltfIndex, "baseColorTexture index is out of range", $"/materials/{k}/pbrMetallicRoughness/baseColorTexture/index");
            }
            int nSamplers = Arr(doc, "samplers").Count;
            for (int k = 0; k < textures.Count; k++)
            {
                var t = textures[k] as JObject;
                if (t == null) continue;
                if (t["source"] != null && t["source"].Type != JTokenType.Null && !Index(t["source"], images.Count))
                    return Bad(ErrorCodes.GltfIndex, "texture source is out of range", $"/textures/{k}/source");
                if (t["sampler"] != null && t["sampler"].Type != JTokenType.Null && !Index(t["sampler"], nSamplers))
                    return Bad(ErrorCodes.GltfIndex, "texture sampler is out of range", $"/textures/{k}/sampler");
            }
            for (int k = 0; k < images.Count; k++)
            {
                var img = images[k] as JObject;
                if (img != null && img["bufferView"] != null && img["bufferView"].Type != JTokenType.Null && !Index(img["bufferView"], views.Count))
                    return Bad(ErrorCodes.GltfIndex, "image bufferView is out of range", $"/images/{k}/bufferView");
            }
            var parent = new int[nodes.Count];
            for (int k = 0; k < parent.Length; k++) parent[k] = -1;
            for (int k = 0; k < nodes.Count; k++)
            {
                var ptr = $"/nodes/{k}";
                var node = nodes[k] as JObject;
                if (node == null) return Bad(ErrorCodes.AssetNotGlb, "node is not an object", ptr);
                if (node["mesh"] != null && node["mesh"].Type != JTokenType.Null && !Index(node["mesh"], meshes.Count)) return Bad(ErrorCodes.GltfIndex, "node mesh is out of range", ptr + "/mesh");
                foreach (var kv in new[] { Tuple.Create("matrix", 16), Tuple.Create("translation", 3), Tuple.Create("rotation", 4), Tuple.Create("scale", 3) })
                    if (node[kv.Item1] != null && !FiniteList(node[kv.Item1], kv.Item2))
                        return Bad(ErrorCodes.AssetNotGlb, $"node {kv.Item1} must be {kv.Item2} finite numbers", $"{ptr}/{kv.Item1}");
                var children = node["children"];
                if (children == null) continue;
                if (!(children is JArray)) return Bad(ErrorCodes.AssetNotGlb, "node children is not a list", ptr + "/children");
                foreach (var c in (JArray)children)
                {
                    if (!Index(c, nodes.Count)) return Bad(ErrorCodes.GltfIndex, "child node is out of range", ptr + "/children");
                    int ci = (int)(long)c;
                    if (parent[ci] != -1 || ci == k) return Bad(ErrorCodes.GltfNodeGraph, "node has two parents or is its own child (the graph must be a forest)", $"/nodes/{ci}");
                    parent[ci] = k;
                }
            }
            var depth = new int[nodes.Count];
            var onWalk = new bool[nodes.Count];
            for (int k = 0; k < nodes.Count; k++)
            {
                var chain = new List<int>();
                int n = k;
                while (n != -1 && depth[n] == 0)
                {
                    if (onWalk[n]) return Bad(ErrorCodes.GltfNodeGraph, "the node graph has a cycle", $"/nodes/{n}");
                    onWalk[n] = true;
                    chain.Add(n);
                    n = parent[n];
                }
                int baseDepth = n == -1 ? 0 : depth[n];
                for (int j = 0; j < chain.Count; j++)
                {
                    int m = chain[chain.Count - 1 - j];
                    onWalk[m] = false;
                    depth[m] = baseDepth + j + 1;
                    if (depth[m] > MaxNodeDepth) return Bad(ErrorCodes.GltfNodeGraph, $"the node hierarchy is deeper than {MaxNodeDepth} levels", $"/nodes/{m}");
                }
            }
            var scenes = Arr(doc, "scenes");
            for (int s = 0; s < scenes.Count; s++)
            {
                var sn = scenes[s] is JObject so ? (so["nodes"] ?? new JArray()) : null;
                if (!(sn is JArray)) return Bad(ErrorCodes.GltfIndex, "scene node is out of range", $"/scenes/{s}/nodes");
                foreach (var n in (JArray)sn)
                    if (!Index(n, nodes.Count)) return Bad(ErrorCodes.GltfIndex, "scene node is out of range", $"/scenes/{s}/nodes");
                foreach (var n in (JArray)sn)
                    if (parent[(int)(long)n] != -1) return Bad(ErrorCodes.GltfNodeGraph, "a scene root node is also a child", $"/scenes/{s}/nodes");
            }
            for (int k = 0; k < images.Count; k++)
            {
                var img = images[k] as JObject;
                if (img == null || img["bufferView"] == null || img["bufferView"].Type == JTokenType.Null) continue;
                var v = (JObject)views[(int)(long)img["bufferView"]];
                long off = Get(v, "byteOffset", 0), len = (long)v["byteLength"];
                var problem = ImageProblem(blob, blobOffset + off, len, rel, $"/images/{k}");
                if (problem != null) return problem;
            }
            return null;
        }

        static int Be16(byte[] d, long i) => (d[i] << 8) | d[i + 1];
        static long Be32(byte[] d, long i) => ((long)d[i] << 24) | ((long)d[i + 1] << 16) | ((long)d[i + 2] << 8) | d[i + 3];

        /// <summary>PNG or JPEG, 1..MaxImageSide a side, from the header only.</summary>
        static Problem ImageProblem(byte[] d, long start, long length, string rel, string pointer)
        {
            long end = start + length, w = -1, h = -1;
            var png = new byte[] { 0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A };
            bool isPng = length >= 24;
            for (int i = 0; isPng && i < 8; i++) isPng = d[start + i] == png[i];
            if (isPng && d[start + 12] == 'I' && d[start + 13] == 'H' && d[start + 14] == 'D' && d[start + 15] == 'R')
            {
                w = Be32(d, start + 16);
                h = Be32(d, start + 20);
            }
            else if (length >= 2 && d[start] == 0xFF && d[start + 1] == 0xD8)
            {
                long i = start + 2;
                while (i + 9 < end && w < 0)
                {
                    if (d[i] != 0xFF) break;
                    int marker = d[i + 1];
                    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) { i += 2; continue; }
                    int len = Be16(d, i + 2);
                    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC)
                    {
                        h = Be16(d, i + 5);
                        w = Be16(d, i + 7);
                        break;
                    }
                    i += 2 + len;
                }
            }
            if (w < 0) return new Problem(ErrorCodes.GltfImage, "embedded image is not a PNG or JPEG", rel, pointer);
            if (w < 1 || w > MaxImageSide || h < 1 || h > MaxImageSide)
                return new Problem(ErrorCodes.GltfImage, $"embedded image must be 1..{MaxImageSide} px a side ({w} x {h})", rel, pointer);
            return null;
        }
    }
}
