using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using NUnit.Framework;
using Sketch2Scene.Core;
using Sketch2Scene.Editor;
using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;
using Object = UnityEngine.Object;

namespace Sketch2Scene.StubTests
{
    /// <summary>
    /// TerrainBuilder run against the behaving stubs on bundles the Python compiler
    /// wrote (tests/unity_package/test_import_behaviour.py names them): trees, details,
    /// water in each render pipeline, re-import, undo.
    /// </summary>
    [TestFixture]
    public class ImportBehaviourTests
    {
        const string Folder = "Assets/Sketch2Scene/Island";

        [TearDown]
        public void TearDown()
        {
            FakeGltfast.ClusterByLayout = false;
            FakeProject.Close();
        }

        static GameObject Import(string bundle, string folder = Folder) => TerrainBuilder.Import(FakeProject.Bundle(bundle), folder);
        static Bundle Read(string bundle) => BundleReader.Open(FakeProject.Bundle(bundle));
        static TerrainData Data(GameObject root) => root.transform.Find("Terrain").GetComponent<Terrain>().terrainData;
        static GameObject[] SketchRoots() => FakeProject.Roots().Where(r => r.name.StartsWith(TerrainBuilder.RootPrefix, StringComparison.Ordinal)).ToArray();

        // ------------------------------------------------------------------ trees

        [TestCase("a", false)]
        [TestCase("a", true)]
        [TestCase("compiled", false)]
        [TestCase("compiled", true)]
        public void EveryTreePrototypeDrawsAllItsPrimitivesAndItsRotation(string bundle, bool gltfastClustersByLayout)
        {
            FakeGltfast.ClusterByLayout = gltfastClustersByLayout;
            FakeProject.Open();
            var b = Read(bundle);
            var data = Data(Import(bundle));
            Assert.IsEmpty(FakeProject.Errors());
            Assert.AreEqual(b.TreePrototypes.Count, data.treePrototypes.Length);
            Assert.Greater(b.TreePrototypes.Count, 0);
            for (int i = 0; i < b.TreePrototypes.Count; i++)
            {
                var asset = b.Assets.First(a => a.Id == b.TreePrototypes[i].Asset);
                int primitives = FakeGltfast.PrimitiveCount(b.FullPath(asset.Path));
                Assert.Greater(primitives, 1, $"{asset.Path}: the fixture's trees have a trunk and a crown");
                var prefab = data.treePrototypes[i].prefab;
                Assert.IsTrue(AssetDatabase.GetAssetPath(prefab).EndsWith(".prefab", StringComparison.Ordinal), Dump.Ref(prefab));
                var lod = prefab.GetComponent<LODGroup>();
                Assert.IsNotNull(lod, $"{Dump.Ref(prefab)} has no LODGroup:\n{Dump.Hierarchy(prefab, "")}");
                CollectionAssert.AreEquivalent(prefab.GetComponentsInChildren<Renderer>(true), lod.GetLODs().SelectMany(l => l.renderers));
                // What the terrain draws covers every primitive of the .glb (one submesh each).
                int drawn = data.RenderedTreeRenderers(i).Sum(r => r.GetComponent<MeshFilter>().sharedMesh.subMeshCount);
                Assert.AreEqual(primitives, drawn, $"{asset.Path}:\n{Dump.Hierarchy(prefab, "")}");
            }
            Assert.IsTrue(data.treeInstances.Any(t => t.rotation != 0f));
            for (int t = 0; t < data.treeInstanceCount; t++) Assert.AreEqual(data.treeInstances[t].rotation, data.RenderedTreeRotation(t));
        }

        [Test]
        public void AModelGltfastDidNotImportLeavesOutItsTreesOnly()
        {
            FakeProject.Open();
            AssetDatabase.s_Importers[".glb"] = path => path.EndsWith("tree_palm.glb", StringComparison.Ordinal) ? new[] { new Object() } : FakeGltfast.Import(path);
            var b = Read("a");
            var data = Data(Import("a"));
            Assert.AreEqual(1, FakeProject.Errors().Count(e => e.Contains(ErrorCodes.AssetNotGlb) && e.Contains("tree_palm")), string.Join("\n", FakeProject.Errors()));
            Assert.AreEqual(b.TreePrototypes.Count - 1, data.treePrototypes.Length);
            Assert.AreEqual(b.Trees.Count(t => t.Prototype != "tree_palm"), data.treeInstanceCount);
            Assert.IsTrue(data.treePrototypes.All(p => p.prefab != null));
        }

        [Test]
        public void TreeColoursAreRoundedToBytes()
        {
            FakeProject.Open();
            var b = Read("a");
            var trees = Data(Import("a")).treeInstances;
            Func<float, byte> unity = c => (byte)Math.Round(Math.Min(1f, Math.Max(0f, c)) * 255f);
            Assert.IsTrue(b.Trees.Any(t => t.Color.Any(c => unity(c) != (byte)(c * 255))), "fixture: a colour where rounding and truncation differ");
            for (int i = 0; i < trees.Length; i++)
            {
                Assert.AreEqual(unity(b.Trees[i].Color[0]), trees[i].color.r);
                Assert.AreEqual(unity(b.Trees[i].Color[1]), trees[i].color.g);
                Assert.AreEqual(unity(b.Trees[i].Color[2]), trees[i].color.b);
            }
        }

        // ------------------------------------------------------------------ details

        [TestCase(Pipeline.BuiltIn)]
        [TestCase(Pipeline.Universal)]
        [TestCase(Pipeline.HighDefinition)]
        public void DetailsRenderInEveryPipeline(Pipeline pipeline)
        {
            FakeProject.Open(pipeline);
            var b = Read("a");
            var data = Data(Import("a"));
            Assert.IsEmpty(FakeProject.Errors());
            var protos = data.detailPrototypes;
            Assert.AreEqual(b.Details.Count, protos.Length);
            Assert.IsTrue(b.Details.Any(d => d.RenderMode == "mesh") && b.Details.Any(d => d.RenderMode == "grass_billboard"), "fixture: both kinds");
            for (int i = 0; i < protos.Length; i++)
            {
                var p = protos[i];
                string msg;
                Assert.IsTrue(p.Validate(out msg), $"{b.Details[i].Name}: {msg}");
                Assert.IsTrue(DetailPrototype.IsModeSupportedByRenderPipeline(p.renderMode, p.useInstancing, out msg), $"{b.Details[i].Name} in {pipeline}: {msg}");
                var texturePath = b.Details[i].Texture == null ? null : Folder + "/" + b.Details[i].Texture;
                if (b.Details[i].RenderMode == "mesh")
                {
                    // Instanced: the prefab's own material is drawn.
                    Assert.IsTrue(p.usePrototypeMesh && p.useInstancing && p.renderMode == DetailRenderMode.VertexLit, Dump.Terrain(data));
                    Assert.AreEqual(Folder + "/" + b.Assets.First(a => a.Id == b.Details[i].Asset).Path, AssetDatabase.GetAssetPath(p.prototype));
                }
                else if (pipeline != Pipeline.HighDefinition)
                {
                    Assert.IsTrue(!p.usePrototypeMesh && !p.useInstancing && p.renderMode == DetailRenderMode.GrassBillboard, Dump.Terrain(data));
                    Assert.AreEqual(texturePath, AssetDatabase.GetAssetPath(p.prototypeTexture));
                }
                else
                {
                    // No billboard shader in HDRP: the texture on instanced crossed quads.
                    Assert.IsTrue(p.usePrototypeMesh && p.useInstancing && p.renderMode == DetailRenderMode.VertexLit, Dump.Terrain(data));
                    var renderer = p.prototype.GetComponent<MeshRenderer>();
                    Assert.AreEqual(texturePath, AssetDatabase.GetAssetPath(renderer.sharedMaterial.GetTexture("_BaseColorMap")));
                    Assert.AreEqual("HDRenderPipeline", renderer.sharedMaterial.GetTag("RenderPipeline", false));
                    Assert.IsTrue(renderer.sharedMaterial.IsKeywordEnabled("_ALPHATEST_ON"));
                    Assert.IsTrue(AssetDatabase.Contains(renderer.sharedMaterial) && AssetDatabase.Contains(p.prototype.GetComponent<MeshFilter>().sharedMesh));
                    Assert.AreEqual(16, p.prototype.GetComponent<MeshFilter>().sharedMesh.vertexCount);
                }
            }
        }

        [Test]
        public void DetailLayersKeepTheirDensityAtTheTerrainsOneResolution()
        {
            FakeProject.Open();
            var b = Read("a");
            var data = Data(Import("a"));
            var resolutions = b.Details.Select(d => d.Resolution).ToArray();
            Assert.Greater(resolutions.Distinct().Count(), 1, "fixture: layers of different resolutions");
            Assert.IsTrue(resolutions.Any(r => r % 128 != 0), "fixture: a resolution Unity would truncate at 128 per patch");
            int res = data.detailResolution;
            Assert.AreEqual(0, res % data.detailResolutionPerPatch);
            Assert.AreEqual(resolutions.Max(), res);
            Assert.AreEqual(DetailScatterMode.InstanceCountMode, data.detailScatterMode);
            for (int i = 0; i < b.Details.Count; i++)
            {
                var source = b.ReadDetailLayer(b.Details[i]);
                int d = b.Details[i].Resolution;
                var got = data.GetDetailLayer(0, 0, res, res, i);
                if (d == res) { CollectionAssert.AreEqual(source, got, b.Details[i].Name); continue; }
                // Instances per quarter of the terrain (where they are, not only how many).
                for (int qy = 0; qy < 2; qy++)
                    for (int qx = 0; qx < 2; qx++)
                    {
                        double want = Sum(source, qy * d / 2, qx * d / 2, d / 2);
                        double have = Sum(got, qy * res / 2, qx * res / 2, res / 2);
                        Assert.Greater(want, 50, "fixture: a dense enough layer");
                        Assert.AreEqual(want, have, Math.Max(2.0, 0.02 * want), $"{b.Details[i].Name} quarter ({qx}, {qy})");
                    }
            }
        }

        static double Sum(int[,] m, int y0, int x0, int n)
        {
            double s = 0;
            for (int y = y0; y < y0 + n; y++)
                for (int x = x0; x < x0 + n; x++)
                    s += m[y, x];
            return s;
        }

        [TestCase(new[] { 200, 64 }, 200)]
        [TestCase(new[] { 1000 }, 1000)]
        [TestCase(new[] { 1024, 512 }, 1024)]
        [TestCase(new[] { 211 }, 224)]
        [TestCase(new[] { 4096 }, 4048)]
        public void TheDetailResolutionIsAMultipleOfThePatch(int[] layers, int expected)
        {
            DetailMaps.Choose(layers, out int res, out int perPatch);
            Assert.AreEqual(expected, res);
            Assert.AreEqual(0, res % perPatch);
            Assert.That(perPatch, Is.InRange(DetailMaps.MinPerPatch, DetailMaps.MaxPerPatch));
            var d = new TerrainData();
            d.SetDetailResolution(res, perPatch);
            Assert.AreEqual(res, d.detailResolution, "Unity keeps it whole");
        }

        [Test]
        public void ResamplingKeepsInstancesPerArea()
        {
            var rng = new System.Random(5);
            var m = new int[64, 64];
            for (int y = 0; y < 64; y++) for (int x = 0; x < 64; x++) m[y, x] = rng.Next(0, 4);
            double total = m.Cast<int>().Sum();
            var up = DetailMaps.Resample(m, 200, 16);
            Assert.AreEqual(total, up.Cast<int>().Sum(), 1.0); // sparse cells diffuse instead of rounding to zero
            var down = DetailMaps.Resample(m, 32, 16);
            Assert.AreEqual(m[0, 0] + m[0, 1] + m[1, 0] + m[1, 1], down[0, 0]);
            CollectionAssert.AreEqual(m, DetailMaps.Resample(m, 64, 16));
        }

        // ------------------------------------------------------------------ water

        [TestCase(Pipeline.BuiltIn)]
        [TestCase(Pipeline.Universal)]
        [TestCase(Pipeline.HighDefinition)]
        public void WaterIsTransparentWithAShaderOfTheActivePipelineAndSaved(Pipeline pipeline)
        {
            FakeProject.Open(pipeline);
            var b = Read("a");
            var water = Import("a").transform.Find("Water");
            Assert.AreEqual(b.Water.Count, water.childCount);
            Assert.Greater(b.Water.Count, 0);
            for (int i = 0; i < water.childCount; i++)
            {
                var go = water.GetChild(i).gameObject;
                var m = go.GetComponent<MeshRenderer>().sharedMaterial;
                var mesh = go.GetComponent<MeshFilter>().sharedMesh;
                Assert.IsTrue(AssetDatabase.Contains(m), "the material is an asset");
                Assert.IsTrue(AssetDatabase.Contains(mesh), "the mesh is an asset");
                Assert.AreEqual(IndexFormat.UInt16, mesh.indexFormat);
                Assert.IsTrue(mesh.normals.All(n => n.y > 0.99f), "front faces up");
                string material = Dump.Ref(m) + " " + string.Join(",", m.shaderKeywords);
                switch (pipeline)
                {
                    case Pipeline.BuiltIn:
                        Assert.AreEqual("Standard", m.shader.name);
                        Assert.AreEqual("", m.GetTag("RenderPipeline", false));
                        // StandardShaderGUI's Transparent mode.
                        Assert.AreEqual((float)BlendMode.One, m.GetFloat("_SrcBlend"), material);
                        Assert.AreEqual((float)BlendMode.OneMinusSrcAlpha, m.GetFloat("_DstBlend"), material);
                        Assert.IsTrue(m.IsKeywordEnabled("_ALPHAPREMULTIPLY_ON"), material);
                        Assert.Less(m.GetColor("_Color").a, 1f);
                        break;
                    case Pipeline.Universal:
                        Assert.AreEqual("UniversalPipeline", m.GetTag("RenderPipeline", false), material);
                        Assert.AreEqual(1f, m.GetFloat("_Surface"), material);
                        Assert.IsTrue(m.IsKeywordEnabled("_SURFACE_TYPE_TRANSPARENT"), material);
                        Assert.AreEqual((float)BlendMode.SrcAlpha, m.GetFloat("_SrcBlend"), material);
                        Assert.AreEqual((float)BlendMode.OneMinusSrcAlpha, m.GetFloat("_DstBlend"), material);
                        Assert.Less(m.GetColor("_BaseColor").a, 1f);
                        Assert.Less(m.color.a, 1f);
                        break;
                    default:
                        Assert.AreEqual("HDRenderPipeline", m.GetTag("RenderPipeline", false), material);
                        Assert.AreEqual(1f, m.GetFloat("_SurfaceType"), material);
                        Assert.Greater(UnityEngine.Rendering.HighDefinition.HDMaterial.Calls, 0, "HDRP validated the material");
                        Assert.IsTrue(m.IsKeywordEnabled("_SURFACE_TYPE_TRANSPARENT"), material);
                        Assert.Less(m.GetColor("_BaseColor").a, 1f);
                        break;
                }
                Assert.AreEqual(0f, m.GetFloat("_ZWrite"), material);
                Assert.AreEqual((int)RenderQueue.Transparent, m.renderQueue, material);
            }
        }

        [Test]
        public void OutlinesBeyondSixteenBitIndicesGetThirtyTwoBitIndices()
        {
            FakeProject.Open();
            var b = Read("bigwater");
            int n = b.Water[0].Outline.Length;
            Assert.Greater(n, 65535, "fixture");
            var mesh = Import("bigwater").transform.Find("Water").GetChild(0).GetComponent<MeshFilter>().sharedMesh;
            Assert.AreEqual(IndexFormat.UInt32, mesh.indexFormat);
            Assert.AreEqual(n, mesh.vertexCount);
            Assert.AreEqual(3 * (n - 2), mesh.triangles.Length);
            Assert.IsTrue(mesh.normals.All(v => v.y > 0.99f));
        }

        // ------------------------------------------------------------------ re-import

        [Test]
        public void ASecondImportOfTheSameBundleLeavesTheSameAssetsAndObjects()
        {
            FakeProject.Open();
            Import("a");
            string assets = Dump.Assets(), scene = Dump.Scene();
            Import("a");
            Assert.AreEqual(assets, Dump.Assets());
            Assert.AreEqual(scene, Dump.Scene());
            Assert.AreEqual(1, SketchRoots().Length);
        }

        [Test]
        public void ImportingAnotherBundleIntoTheFolderLeavesWhatAFreshImportWould()
        {
            FakeProject.Open();
            Import("a");
            // A file of the user's in the import folder is not the import's to delete.
            File.WriteAllText(Path.GetFullPath(Folder + "/notes.txt"), "mine");
            AssetDatabase.Refresh();
            var root = Import("b");
            Assert.IsTrue(File.Exists(Path.GetFullPath(Folder + "/notes.txt")));
            AssetDatabase.DeleteAsset(Folder + "/notes.txt");
            string assets = Dump.Assets(), scene = Dump.Scene();
            var data = Data(root);
            Assert.AreEqual(0, data.detailPrototypes.Length, "old details removed");
            Assert.AreEqual(1, SketchRoots().Length);

            FakeProject.Open();
            Import("b");
            Assert.AreEqual(Dump.Assets(), assets, "no orphans: the same assets as a fresh import");
            Assert.AreEqual(Dump.Scene(), scene);
        }

        [Test]
        public void BundlesAreKnownByTheirManifestNotTheirFolderName()
        {
            FakeProject.Open();
            var x = Import("island_x/island", "Assets/A/Island");
            var y = Import("island_y/island", "Assets/B/Island");
            Assert.AreEqual(2, SketchRoots().Length, string.Join("\n", SketchRoots().Select(r => r.name)));
            Assert.IsTrue(x != null && y != null && x != y);
            Assert.AreEqual("Assets/A/Island/TerrainData.asset", AssetDatabase.GetAssetPath(Data(x)));
            Assert.AreEqual("Assets/B/Island/TerrainData.asset", AssetDatabase.GetAssetPath(Data(y)));
            Assert.AreNotEqual(x.name, y.name);

            // The same bundle under another folder name is the same bundle.
            var again = Import("a_renamed/copy", "Assets/A/Island");
            var first = Import("a", "Assets/A/Island");
            Assert.AreEqual(again, first);
            Assert.AreEqual(2, SketchRoots().Length);
        }

        // ------------------------------------------------------------------ undo

        [Test]
        public void OneUndoRestoresThePreviousImportWhole()
        {
            FakeProject.Open();
            var root = Import("a");
            var data = Data(root);
            string scene = Dump.Scene(), terrain = Dump.Terrain(data), assets = NativeAssets();
            int groups = Undo.Groups().Length;

            Import("b_undo");
            Assert.AreEqual(groups + 1, Undo.Groups().Length, "one undo group");
            Assert.AreNotEqual(terrain, Dump.Terrain(data));
            Assert.AreNotEqual(scene, Dump.Scene());

            Undo.PerformUndo();
            Assert.AreEqual(terrain, Dump.Terrain(data), "heights, splatmaps, layers, trees, details");
            Assert.AreEqual(scene, Dump.Scene(), "transform, names, prefabs, water");
            // The second import's new layer assets stay (Unity does not undo asset creation).
            var paths = new HashSet<string>(assets.Split('\n').Select(l => l.Split(' ')[0]));
            Assert.AreEqual(assets, NativeAssets(paths), "the first import's layer and water assets");
        }

        // The assets an import edits in place (what undo restores); files it copies are not undoable in Unity.
        static string NativeAssets(HashSet<string> only = null) => string.Join("\n", Dump.Assets().Split('\n')
            .Where(l => l.StartsWith(Folder + "/layers/", StringComparison.Ordinal) || l.StartsWith(Folder + "/water/", StringComparison.Ordinal))
            .Where(l => only == null || only.Contains(l.Split(' ')[0])));

        [Test]
        public void UndoingAFirstImportRemovesItsObjects()
        {
            FakeProject.Open();
            Import("a");
            Assert.AreEqual(1, SketchRoots().Length);
            Undo.PerformUndo();
            Assert.IsEmpty(FakeProject.Roots());
        }

        // ------------------------------------------------------------------ menus

        [Test]
        public void MenuPathsHaveNoStraySubmenus()
        {
            var items = new[] { typeof(ImportWindow), typeof(ImportDemo) }
                .SelectMany(t => t.GetMethods(System.Reflection.BindingFlags.Public | System.Reflection.BindingFlags.NonPublic | System.Reflection.BindingFlags.Static))
                .SelectMany(m => m.GetCustomAttributes(typeof(MenuItem), false).Cast<MenuItem>().Select(a => new { Type = m.DeclaringType, a.menuItem }))
                .ToList();
            Assert.AreEqual(2, items.Count);
            foreach (var item in items)
            {
                var parts = item.menuItem.Split('/');
                Assert.AreEqual("Tools/Sketch2Scene", string.Join("/", parts.Take(2)), item.menuItem);
                Assert.IsTrue(parts.All(p => p.Length > 0 && p == p.Trim() && p != "." && p != ".."), item.menuItem);
                Assert.AreEqual(item.Type == typeof(ImportDemo) ? 4 : 3, parts.Length, item.menuItem);
            }
        }
    }
}
