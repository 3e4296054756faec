using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Linq;
using System.Text;
using NUnit.Framework;
using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;
using Object = UnityEngine.Object;

namespace UnityEngine.Rendering.Universal
{
    /// <summary>URP's asset, by the type name the importer looks for; URP has shaders for every detail mode.</summary>
    public sealed class UniversalRenderPipelineAsset : RenderPipelineAsset
    {
        protected override RenderPipeline CreatePipeline() => null;
        public override Shader terrainDetailLitShader => Shader.Find("Hidden/TerrainEngine/Details/UniversalPipeline/Vertexlit");
        public override Shader terrainDetailGrassShader => Shader.Find("Hidden/TerrainEngine/Details/UniversalPipeline/WavingDoublePass");
        public override Shader terrainDetailGrassBillboardShader => Shader.Find("Hidden/TerrainEngine/Details/UniversalPipeline/BillboardWavingDoublePass");
    }
}

namespace UnityEngine.Rendering.HighDefinition
{
    /// <summary>HDRP's asset: no terrain detail shaders, so only instanced mesh details render.</summary>
    public sealed class HDRenderPipelineAsset : RenderPipelineAsset
    {
        protected override RenderPipeline CreatePipeline() => null;
    }

    /// <summary>
    /// HDRP's public HDMaterial.ValidateMaterial, reduced to what it derives for Lit from
    /// _SurfaceType, _BlendMode and _AlphaCutoffEnable (keywords and queue).
    /// </summary>
    public static class HDMaterial
    {
        public static int Calls;
        public static bool ValidateMaterial(Material material)
        {
            Calls++;
            if (material.shader.name != "HDRP/Lit") return false;
            material.shaderKeywords = null;
            bool transparent = material.GetFloat("_SurfaceType") == 1f;
            if (transparent)
            {
                material.EnableKeyword("_SURFACE_TYPE_TRANSPARENT");
                if (material.GetFloat("_BlendMode") == 0f) material.EnableKeyword("_BLENDMODE_ALPHA");
                material.SetFloat("_ZWrite", 0f);
            }
            if (material.GetFloat("_AlphaCutoffEnable") == 1f) material.EnableKeyword("_ALPHATEST_ON");
            if (material.GetFloat("_DoubleSidedEnable") == 1f) material.EnableKeyword("_DOUBLESIDED_ON");
            material.renderQueue = transparent ? (int)RenderQueue.Transparent : material.GetFloat("_AlphaCutoffEnable") == 1f ? (int)RenderQueue.AlphaTest : (int)RenderQueue.Geometry;
            return true;
        }
    }
}

namespace Sketch2Scene.StubTests
{
    public enum Pipeline { BuiltIn, Universal, HighDefinition }

    /// <summary>A fresh stub project per test: a temporary project folder as the working directory, an empty scene, the pipeline's shaders.</summary>
    public static class FakeProject
    {
        public static string GltfShaderName = "glTF/PbrMetallicRoughness";
        static string s_Dir, s_Previous;

        public static string Dir => s_Dir;

        public static void Open(Pipeline pipeline = Pipeline.BuiltIn)
        {
            Close();
            Fake.SceneObjects.Clear();
            Fake.Logs.Clear();
            Fake.Shaders.Clear();
            AssetDatabase.s_Assets.Clear();
            AssetDatabase.s_Folders.Clear();
            AssetDatabase.s_Folders.Add("Assets");
            AssetDatabase.s_Importers.Clear();
            AssetImporter.s_Importers.Clear();
            Undo.Reset();
            QualitySettings.renderPipeline = null;
            UnityEngine.Rendering.HighDefinition.HDMaterial.Calls = 0;
            s_Dir = Path.Combine(Path.GetTempPath(), "s2s-project-" + Guid.NewGuid().ToString("N"));
            Directory.CreateDirectory(Path.Combine(s_Dir, "Assets"));
            s_Previous = Environment.CurrentDirectory;
            Environment.CurrentDirectory = s_Dir;
            AssetDatabase.s_Importers[".glb"] = FakeGltfast.Import;
            SetPipeline(pipeline);
        }

        /// <summary>The pipeline asset and the shaders of its package (the built-in ones are always there).</summary>
        public static void SetPipeline(Pipeline pipeline)
        {
            Fake.Shaders.Clear();
            Fake.AddShader("Standard", "");
            switch (pipeline)
            {
                case Pipeline.BuiltIn:
                    GraphicsSettings.defaultRenderPipeline = null;
                    GltfShaderName = "glTF/PbrMetallicRoughness";
                    Fake.AddShader(GltfShaderName, "");
                    break;
                case Pipeline.Universal:
                    GraphicsSettings.defaultRenderPipeline = ScriptableObject.CreateInstance<UnityEngine.Rendering.Universal.UniversalRenderPipelineAsset>();
                    Fake.AddShader("Universal Render Pipeline/Lit", "UniversalPipeline", "_BaseColor", "_BaseMap");
                    foreach (var d in new[] { "Vertexlit", "WavingDoublePass", "BillboardWavingDoublePass" })
                        Fake.AddShader("Hidden/TerrainEngine/Details/UniversalPipeline/" + d, "UniversalPipeline");
                    GltfShaderName = "Shader Graphs/glTF-pbrMetallicRoughness";
                    Fake.AddShader(GltfShaderName, "UniversalPipeline", "_BaseColor", "_BaseMap");
                    break;
                default:
                    GraphicsSettings.defaultRenderPipeline = ScriptableObject.CreateInstance<UnityEngine.Rendering.HighDefinition.HDRenderPipelineAsset>();
                    Fake.AddShader("HDRP/Lit", "HDRenderPipeline", "_BaseColor", "_BaseColorMap");
                    GltfShaderName = "Shader Graphs/glTF-pbrMetallicRoughness";
                    Fake.AddShader(GltfShaderName, "HDRenderPipeline", "_BaseColor", "_BaseColorMap");
                    break;
            }
        }

        public static void Close()
        {
            if (s_Dir == null) return;
            Environment.CurrentDirectory = s_Previous;
            try { Directory.Delete(s_Dir, true); } catch (IOException) { }
            s_Dir = null;
        }

        /// <summary>A fixture bundle written by the Python compiler (tests/unity_package/test_import_behaviour.py).</summary>
        public static string Bundle(string name)
        {
            var root = Environment.GetEnvironmentVariable("S2S_TEST_BUNDLES");
            if (string.IsNullOrEmpty(root))
                Assert.Fail("S2S_TEST_BUNDLES is not set: run these tests through tests/unity_package/test_import_behaviour.py, which writes the bundles");
            var dir = Path.Combine(root, name);
            Assert.IsTrue(File.Exists(Path.Combine(dir, "manifest.json")), $"fixture bundle '{name}' missing under {root}");
            return dir;
        }

        public static GameObject[] Roots() => UnityEngine.SceneManagement.SceneManager.GetActiveScene().GetRootGameObjects();

        public static string[] Errors() => Fake.Logs.Where(l => l.StartsWith("Error", StringComparison.Ordinal)).ToArray();
    }

    /// <summary>Text dumps of the project's assets, the scene and a terrain, to compare whole states.</summary>
    public static class Dump
    {
        static string F(float v) => v.ToString("0.#####", CultureInfo.InvariantCulture);
        static string V(Vector3 v) => $"({F(v.x)},{F(v.y)},{F(v.z)})";
        static string Q(Quaternion q) => $"({F(q.x)},{F(q.y)},{F(q.z)},{F(q.w)})";
        static string C(Color c) => $"({F(c.r)},{F(c.g)},{F(c.b)},{F(c.a)})";

        /// <summary>An object by its asset path (what a scene or asset reference resolves to), or what it is when not an asset.</summary>
        public static string Ref(Object o)
        {
            if (ReferenceEquals(o, null)) return "none";
            if (o == null) return "MISSING";
            var path = AssetDatabase.GetAssetPath(o);
            return path.Length > 0 ? $"{path}#{o.GetType().Name}:{o.name}" : $"<{o.GetType().Name} {o.name}>";
        }

        static string Hash(IEnumerable<float> values)
        {
            unchecked
            {
                ulong h = 1469598103934665603UL;
                foreach (var v in values) { h ^= (ulong)(long)Math.Round(v * 1e5); h *= 1099511628211UL; }
                return h.ToString("x16");
            }
        }

        public static string Assets()
        {
            var sb = new StringBuilder();
            foreach (var path in AssetDatabase.AllAssetPaths())
            {
                var e = AssetDatabase.s_Assets[path];
                sb.Append(path).Append(' ').Append(e.Main.GetType().Name).Append(' ').Append(Describe(e.Main)).Append('\n');
            }
            foreach (var f in AssetDatabase.AllFolders()) sb.Append("folder ").Append(f).Append('\n');
            return sb.ToString();
        }

        static string Describe(Object o)
        {
            if (o is TerrainLayer l)
                return $"diffuse={Ref(l.diffuseTexture)} normal={Ref(l.normalMapTexture)} scale={F(l.normalScale)} tile={F(l.tileSize.x)},{F(l.tileSize.y)} offset={F(l.tileOffset.x)},{F(l.tileOffset.y)} metallic={F(l.metallic)} smooth={F(l.smoothness)}";
            if (o is Material m)
                return $"shader={m.shader.name} queue={m.renderQueue} keywords={string.Join(",", m.shaderKeywords)} floats={string.Join(",", m.m_Floats.OrderBy(k => k.Key, StringComparer.Ordinal).Select(k => k.Key + "=" + F(k.Value)))} colors={string.Join(",", m.m_Colors.OrderBy(k => k.Key, StringComparer.Ordinal).Select(k => k.Key + "=" + C(k.Value)))} textures={string.Join(",", m.m_Textures.OrderBy(k => k.Key, StringComparer.Ordinal).Select(k => k.Key + "=" + Ref(k.Value)))}";
            if (o is Mesh mesh)
                return $"vertices={mesh.vertexCount} index={mesh.indexFormat} submeshes={mesh.subMeshCount} tris={mesh.triangles.Length} hash={Hash(mesh.vertices.SelectMany(v => new[] { v.x, v.y, v.z }))}";
            if (o is GameObject go) return "\n" + Hierarchy(go, "  ");
            if (o is TerrainData td) return "\n" + Terrain(td);
            if (o is TextAsset t) return t.text.Replace("\n", " ");
            return "";
        }

        public static string Scene()
        {
            var sb = new StringBuilder();
            foreach (var root in FakeProject.Roots()) sb.Append(Hierarchy(root, ""));
            return sb.ToString();
        }

        public static string Hierarchy(GameObject go, string indent)
        {
            var sb = new StringBuilder();
            var t = go.transform;
            sb.Append($"{indent}{go.name} active={go.activeSelf} pos={V(t.localPosition)} rot={Q(t.localRotation)} scale={V(t.localScale)}\n");
            foreach (var c in go.m_Components.Where(c => !(c is Transform) && !c.m_Destroyed))
            {
                sb.Append($"{indent}  [{c.GetType().Name}]");
                if (c is MeshFilter mf) sb.Append(' ').Append(Ref(mf.sharedMesh));
                else if (c is Renderer r) sb.Append(' ').Append(string.Join(" ", r.sharedMaterials.Select(Ref)));
                else if (c is Terrain tr) sb.Append(' ').Append(Ref(tr.terrainData));
                else if (c is TerrainCollider tc) sb.Append(' ').Append(Ref(tc.terrainData));
                else if (c is LODGroup lod) sb.Append(' ').Append(string.Join(" | ", lod.GetLODs().Select(l => F(l.screenRelativeTransitionHeight) + ":" + string.Join(",", l.renderers.Select(x => x == null ? "MISSING" : x.gameObject.name)))));
                sb.Append('\n');
            }
            for (int i = 0; i < t.childCount; i++) sb.Append(Hierarchy(t.GetChild(i).gameObject, indent + "  "));
            return sb.ToString();
        }

        public static string Terrain(TerrainData d)
        {
            var sb = new StringBuilder();
            int r = d.heightmapResolution, a = d.alphamapResolution;
            sb.Append($"heightmap={r} size={V(d.size)} heights={Hash(d.GetHeights(0, 0, r, r).Cast<float>())}\n");
            sb.Append($"alphamap={a} layers={string.Join(" ", d.terrainLayers.Select(Ref))} weights={(d.alphamapLayers == 0 ? "-" : Hash(d.GetAlphamaps(0, 0, a, a).Cast<float>()))}\n");
            sb.Append($"trees={string.Join(" ", d.treePrototypes.Select(p => Ref(p.prefab) + "/" + F(p.bendFactor)))} instances={d.treeInstanceCount} {Hash(d.treeInstances.SelectMany(t => new[] { t.position.x, t.position.y, t.position.z, t.widthScale, t.heightScale, t.rotation, t.color.r, t.color.g, t.color.b, t.prototypeIndex }))}\n");
            sb.Append($"details={d.detailResolution}/{d.detailResolutionPerPatch} mode={d.detailScatterMode}\n");
            var protos = d.detailPrototypes;
            for (int i = 0; i < protos.Length; i++)
            {
                var p = protos[i];
                sb.Append($"  detail {i}: mesh={p.usePrototypeMesh} {Ref(p.prototype)} tex={Ref(p.prototypeTexture)} mode={p.renderMode} instanced={p.useInstancing} w={F(p.minWidth)}-{F(p.maxWidth)} h={F(p.minHeight)}-{F(p.maxHeight)} healthy={C(p.healthyColor)} dry={C(p.dryColor)} noise={F(p.noiseSpread)} counts={Hash(d.GetDetailLayer(0, 0, d.detailResolution, d.detailResolution, i).Cast<int>().Select(v => (float)v))}\n");
            }
            return sb.ToString();
        }
    }
}
