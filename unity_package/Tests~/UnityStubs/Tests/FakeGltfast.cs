using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Text;
using Newtonsoft.Json.Linq;
using UnityEngine;
using Object = UnityEngine.Object;

namespace Sketch2Scene.StubTests
{
    /// <summary>
    /// What glTFast's Editor importer makes of a .glb, for the stub asset database. From
    /// com.unity.cloud.gltfast's source:
    ///
    /// * Editor/Scripts/GltfImporter.cs: the default scene becomes the main object; with
    ///   one root node (SceneObjectCreation.WhenMultipleRootNodes) that node's GameObject,
    ///   else a scene GameObject holding the root nodes.
    /// * Runtime/Scripts/GltfImport.cs: a glTF mesh's primitives are clustered into Unity
    ///   meshes (one submesh per primitive): up to 6.9 only primitives with identical
    ///   attribute accessors share one (6.0.1: MeshPrimitiveBase.Equals compares the
    ///   accessor indices), from 6.10 those with the same vertex layout
    ///   (VertexBufferDescriptor).
    /// * Runtime/Scripts/GameObjectInstantiator.cs, AddPrimitive: the first Unity mesh goes
    ///   on the node's GameObject, every further one on a child GameObject named
    ///   "{mesh}_{n}", each with a MeshFilter and a MeshRenderer (one material per submesh).
    ///
    /// Coordinates: glTF's x is mirrored and the winding reversed (docs/bundle-format.md).
    /// </summary>
    public static class FakeGltfast
    {
        /// <summary>false: 6.0.1's clustering (identical accessors); true: 6.10+'s (identical vertex layout).</summary>
        public static bool ClusterByLayout;

        public static Object[] Import(string assetPath)
        {
            var bytes = File.ReadAllBytes(Path.GetFullPath(assetPath));
            if (bytes.Length < 20 || Encoding.ASCII.GetString(bytes, 0, 4) != "glTF") throw new InvalidDataException($"{assetPath}: not a .glb");
            int jsonLength = BitConverter.ToInt32(bytes, 12);
            var json = JObject.Parse(Encoding.UTF8.GetString(bytes, 20, jsonLength));
            int binStart = 20 + jsonLength + 8;
            var made = new List<Object>();

            var materials = ((JArray)json["materials"] ?? new JArray()).Select((m, i) =>
            {
                var mat = new Material(Shader.Find(FakeProject.GltfShaderName) ?? Shader.Find("Standard")) { name = (string)m["name"] ?? $"material_{i}" };
                made.Add(mat);
                return mat;
            }).ToArray();

            var meshes = new List<List<KeyValuePair<Mesh, Material[]>>>();
            var jsonMeshes = (JArray)json["meshes"] ?? new JArray();
            foreach (var jm in jsonMeshes)
            {
                var prims = ((JArray)jm["primitives"]).Cast<JObject>().ToList();
                var clusters = new List<List<JObject>>();
                var keys = new List<string>();
                foreach (var p in prims)
                {
                    var key = ClusterKey(p);
                    int at = keys.IndexOf(key);
                    if (at < 0) { keys.Add(key); clusters.Add(new List<JObject>()); at = keys.Count - 1; }
                    clusters[at].Add(p);
                }
                var results = new List<KeyValuePair<Mesh, Material[]>>();
                foreach (var cluster in clusters)
                {
                    var mesh = BuildMesh(json, bytes, binStart, cluster, (string)jm["name"]);
                    made.Add(mesh);
                    results.Add(new KeyValuePair<Mesh, Material[]>(mesh, cluster.Select(p => p["material"] != null ? materials[(int)p["material"]] : null).ToArray()));
                }
                meshes.Add(results);
            }

            var nodes = (JArray)json["nodes"] ?? new JArray();
            var scenes = (JArray)json["scenes"] ?? new JArray();
            if (json["scene"] == null || scenes.Count == 0)
                return new Object[] { new Object() }.Concat(made).ToArray(); // no default scene: nothing to instantiate
            var scene = scenes[(int)json["scene"]];
            var rootNodes = ((JArray)scene["nodes"] ?? new JArray()).Select(t => (int)t).ToList();
            var sceneGo = new GameObject((string)scene["name"] ?? "Scene");
            foreach (var n in rootNodes) BuildNode(nodes, meshes, n).transform.SetParent(sceneGo.transform, false);
            GameObject main = sceneGo;
            if (rootNodes.Count == 1)
            {
                main = sceneGo.transform.GetChild(0).gameObject;
                main.transform.SetParent(null, false);
                Object.DestroyImmediate(sceneGo);
            }
            return new Object[] { main }.Concat(made).ToArray();
        }

        static string ClusterKey(JObject primitive)
        {
            var attrs = ((JObject)primitive["attributes"]).Properties().OrderBy(p => p.Name, StringComparer.Ordinal).ToList();
            int targets = ((JArray)primitive["targets"])?.Count ?? 0;
            if (!ClusterByLayout) return string.Join(",", attrs.Select(a => a.Name + "=" + a.Value)) + "|" + (primitive["targets"]?.ToString() ?? "");
            // VertexBufferDescriptor: normals, tangents, texcoord count, colors, bones, morph target count.
            var names = new HashSet<string>(attrs.Select(a => a.Name));
            return $"{names.Contains("NORMAL")}|{names.Contains("TANGENT")}|{names.Count(a => a.StartsWith("TEXCOORD_", StringComparison.Ordinal))}|{names.Contains("COLOR_0")}|{names.Contains("JOINTS_0") && names.Contains("WEIGHTS_0")}|{targets}";
        }

        static Mesh BuildMesh(JObject json, byte[] bytes, int binStart, List<JObject> cluster, string name)
        {
            var vertices = new List<Vector3>();
            var submeshes = new List<int[]>();
            var accessorBase = new Dictionary<int, int>(); // POSITION accessor -> first vertex in the Unity mesh
            foreach (var p in cluster)
            {
                int posAccessor = (int)p["attributes"]["POSITION"];
                if (!accessorBase.TryGetValue(posAccessor, out int baseVertex))
                {
                    baseVertex = vertices.Count;
                    accessorBase[posAccessor] = baseVertex;
                    var pos = ReadFloats(json, bytes, binStart, posAccessor);
                    for (int i = 0; i < pos.Length; i += 3) vertices.Add(new Vector3(-pos[i], pos[i + 1], pos[i + 2]));
                }
                var idx = ReadIndices(json, bytes, binStart, (int)p["indices"]);
                var tris = new int[idx.Length];
                for (int i = 0; i < idx.Length; i += 3)
                {
                    tris[i] = baseVertex + idx[i];
                    tris[i + 1] = baseVertex + idx[i + 2]; // mirrored frame: winding reversed
                    tris[i + 2] = baseVertex + idx[i + 1];
                }
                submeshes.Add(tris);
            }
            var mesh = new Mesh { name = name ?? "Primitive" };
            if (vertices.Count > 65535) mesh.indexFormat = UnityEngine.Rendering.IndexFormat.UInt32;
            mesh.vertices = vertices.ToArray();
            mesh.subMeshCount = submeshes.Count;
            for (int s = 0; s < submeshes.Count; s++) mesh.SetTriangles(submeshes[s], s);
            return mesh;
        }

        static GameObject BuildNode(JArray nodes, List<List<KeyValuePair<Mesh, Material[]>>> meshes, int index)
        {
            var node = (JObject)nodes[index];
            var go = new GameObject();
            var t = (JArray)node["translation"];
            if (t != null) go.transform.localPosition = new Vector3(-(float)t[0], (float)t[1], (float)t[2]);
            var r = (JArray)node["rotation"];
            if (r != null) go.transform.localRotation = new Quaternion((float)r[0], -(float)r[1], -(float)r[2], (float)r[3]);
            var s = (JArray)node["scale"];
            if (s != null) go.transform.localScale = new Vector3((float)s[0], (float)s[1], (float)s[2]);
            string meshName = null;
            if (node["mesh"] != null)
            {
                var results = meshes[(int)node["mesh"]];
                meshName = results.Count > 0 ? results[0].Key.name : null;
                for (int n = 0; n < results.Count; n++)
                {
                    var meshGo = go;
                    if (n > 0)
                    {
                        meshGo = new GameObject($"{results[n].Key.name}_{n}");
                        meshGo.transform.SetParent(go.transform, false);
                    }
                    meshGo.AddComponent<MeshFilter>().sharedMesh = results[n].Key;
                    meshGo.AddComponent<MeshRenderer>().sharedMaterials = results[n].Value;
                }
            }
            go.name = (string)node["name"] ?? meshName ?? $"Node-{index}";
            foreach (var child in (JArray)node["children"] ?? new JArray())
                BuildNode(nodes, meshes, (int)child).transform.SetParent(go.transform, false);
            return go;
        }

        /// <summary>The number of primitives of every mesh the default scene uses (what a renderer set must cover).</summary>
        public static int PrimitiveCount(string diskPath)
        {
            var bytes = File.ReadAllBytes(diskPath);
            var json = JObject.Parse(Encoding.UTF8.GetString(bytes, 20, BitConverter.ToInt32(bytes, 12)));
            var nodes = (JArray)json["nodes"];
            var scene = json["scenes"][(int)json["scene"]];
            int count = 0;
            var stack = new Stack<int>(((JArray)scene["nodes"]).Select(t => (int)t));
            while (stack.Count > 0)
            {
                var node = nodes[stack.Pop()];
                if (node["mesh"] != null) count += ((JArray)json["meshes"][(int)node["mesh"]]["primitives"]).Count;
                foreach (var c in (JArray)node["children"] ?? new JArray()) stack.Push((int)c);
            }
            return count;
        }

        static float[] ReadFloats(JObject json, byte[] bytes, int binStart, int accessor)
        {
            var acc = json["accessors"][accessor];
            var view = json["bufferViews"][(int)acc["bufferView"]];
            int comps = (string)acc["type"] == "VEC3" ? 3 : (string)acc["type"] == "VEC2" ? 2 : 1;
            int start = binStart + ((int?)view["byteOffset"] ?? 0) + ((int?)acc["byteOffset"] ?? 0);
            var f = new float[(int)acc["count"] * comps];
            for (int i = 0; i < f.Length; i++) f[i] = BitConverter.ToSingle(bytes, start + 4 * i);
            return f;
        }

        static int[] ReadIndices(JObject json, byte[] bytes, int binStart, int accessor)
        {
            var acc = json["accessors"][accessor];
            var view = json["bufferViews"][(int)acc["bufferView"]];
            int start = binStart + ((int?)view["byteOffset"] ?? 0) + ((int?)acc["byteOffset"] ?? 0);
            int type = (int)acc["componentType"], count = (int)acc["count"];
            var idx = new int[count];
            for (int i = 0; i < count; i++)
                idx[i] = type == 5125 ? (int)BitConverter.ToUInt32(bytes, start + 4 * i) : type == 5123 ? BitConverter.ToUInt16(bytes, start + 2 * i) : bytes[start + i];
            return idx;
        }
    }
}
