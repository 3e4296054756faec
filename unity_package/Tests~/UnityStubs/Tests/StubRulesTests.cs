using System;
using System.Linq;
using NUnit.Framework;
using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;
using Object = UnityEngine.Object;

namespace Sketch2Scene.StubTests
{
    /// <summary>
    /// The stubs keep Unity's rules that decide whether an import works (each test shows
    /// the rule bites), so the import tests cannot pass over them.
    /// </summary>
    [TestFixture]
    public class StubRulesTests
    {
        [SetUp] public void SetUp() => FakeProject.Open();
        [TearDown] public void TearDown() => FakeProject.Close();

        [Test]
        public void SetAlphamapsThrowsWhenTheLayerCountDiffers()
        {
            var d = new TerrainData { alphamapResolution = 16 };
            d.terrainLayers = new[] { new TerrainLayer(), new TerrainLayer() };
            var ex = Assert.Throws<Exception>(() => d.SetAlphamaps(0, 0, new float[16, 16, 3]));
            StringAssert.Contains("layers should be 2", ex.Message);
            d.SetAlphamaps(0, 0, new float[16, 16, 2]);
            Assert.AreEqual(1, d.alphamapTextureCount);
            d.terrainLayers = Enumerable.Range(0, 5).Select(_ => new TerrainLayer()).ToArray();
            Assert.AreEqual(2, d.alphamapTextureCount); // one RGBA texture per four layers
        }

        [TestCase(200, 128, 128)]
        [TestCase(1000, 128, 896)]
        [TestCase(1024, 32, 1024)]
        [TestCase(200, 25, 200)]
        public void SetDetailResolutionKeepsWholePatches(int asked, int perPatch, int kept)
        {
            var d = new TerrainData();
            d.SetDetailResolution(asked, perPatch);
            Assert.AreEqual(kept, d.detailResolution);
            d.detailPrototypes = new[] { new DetailPrototype() };
            var full = new int[asked, asked];
            full[asked - 1, asked - 1] = 3;
            d.SetDetailLayer(0, 0, 0, full);
            Assert.AreEqual(kept == asked ? 3 : 0, d.GetDetailLayer(0, 0, kept, kept, 0).Cast<int>().Sum()); // outside cells dropped
        }

        [Test]
        public void MeshesOverSixteenBitIndicesNeedUInt32()
        {
            var vertices = new Vector3[65536];
            var m = new Mesh();
            Assert.Throws<InvalidOperationException>(() => m.vertices = vertices);
            m.indexFormat = IndexFormat.UInt32;
            m.vertices = vertices;
            Assert.AreEqual(65536, m.vertexCount);
            Assert.Throws<InvalidOperationException>(() => m.indexFormat = IndexFormat.UInt16);
            Assert.Throws<ArgumentException>(() => m.triangles = new[] { 0, 1, 65536 });
        }

        [Test]
        public void TreesWithoutALodGroupDrawTheRootRendererOnlyAndIgnoreRotation()
        {
            var tree = new GameObject("tree");
            tree.AddComponent<MeshFilter>();
            var trunk = tree.AddComponent<MeshRenderer>();
            var crown = new GameObject("crown");
            crown.transform.SetParent(tree.transform, false);
            var crownRenderer = crown.AddComponent<MeshRenderer>();
            var d = new TerrainData { treePrototypes = new[] { new TreePrototype { prefab = tree } } };
            d.SetTreeInstances(new[] { new TreeInstance { rotation = 1.5f, prototypeIndex = 0 } }, false);
            CollectionAssert.AreEqual(new Renderer[] { trunk }, d.RenderedTreeRenderers(0));
            Assert.AreEqual(0f, d.RenderedTreeRotation(0));

            tree.AddComponent<LODGroup>().SetLODs(new[] { new LOD(0.01f, new Renderer[] { trunk, crownRenderer }) });
            CollectionAssert.AreEquivalent(new Renderer[] { trunk, crownRenderer }, d.RenderedTreeRenderers(0));
            Assert.AreEqual(1.5f, d.RenderedTreeRotation(0));
        }

        [Test]
        public void ColorToColor32Rounds()
        {
            Color32 c = new Color(0.85f, 0.5f, 1.2f, -0.1f);
            Assert.AreEqual(217, c.r); // 216.75
            Assert.AreEqual(128, c.g); // 127.5
            Assert.AreEqual(255, c.b);
            Assert.AreEqual(0, c.a);
        }

        [Test]
        public void DetailModesFollowThePipelinesShaders()
        {
            string msg;
            Assert.IsTrue(DetailPrototype.IsModeSupportedByRenderPipeline(DetailRenderMode.GrassBillboard, false, out msg));
            FakeProject.SetPipeline(Pipeline.HighDefinition);
            Assert.IsFalse(DetailPrototype.IsModeSupportedByRenderPipeline(DetailRenderMode.GrassBillboard, false, out msg));
            Assert.IsFalse(DetailPrototype.IsModeSupportedByRenderPipeline(DetailRenderMode.VertexLit, false, out msg));
            Assert.IsTrue(DetailPrototype.IsModeSupportedByRenderPipeline(DetailRenderMode.VertexLit, true, out msg));
            FakeProject.SetPipeline(Pipeline.Universal);
            Assert.IsTrue(DetailPrototype.IsModeSupportedByRenderPipeline(DetailRenderMode.GrassBillboard, false, out msg));
            Assert.IsFalse(new DetailPrototype { usePrototypeMesh = true, prototype = new GameObject("m"), renderMode = DetailRenderMode.GrassBillboard }.Validate(out msg));
        }

        [Test]
        public void UndoRevertsRecordedObjectsOnlyAndTerrainDataLeavesTheSplatToItsTextures()
        {
            var d = new TerrainData { alphamapResolution = 16 };
            d.terrainLayers = new[] { new TerrainLayer(), new TerrainLayer() };
            var before = d.GetAlphamaps(0, 0, 16, 16);
            Undo.IncrementCurrentGroup();
            Undo.RegisterCompleteObjectUndo(d, "x");
            var map = new float[16, 16, 2];
            map[3, 3, 1] = 1f;
            d.SetAlphamaps(0, 0, map);
            d.heightmapResolution = 65;
            Undo.PerformUndo();
            Assert.AreEqual(33, d.heightmapResolution);
            Assert.AreEqual(1f, d.GetAlphamaps(0, 0, 16, 16)[3, 3, 1]); // the texels were not recorded

            Undo.IncrementCurrentGroup();
            Undo.RegisterCompleteObjectUndo(new Object[] { d }.Concat(d.alphamapTextures).ToArray(), "x");
            d.SetAlphamaps(0, 0, before);
            d.SetAlphamaps(0, 0, map);
            Undo.PerformUndo();
            Assert.AreEqual(1f, d.GetAlphamaps(0, 0, 16, 16)[3, 3, 1]); // restored to the recorded state
        }

        [Test]
        public void CreateAssetOverAnExistingAssetReplacesTheObject()
        {
            AssetDatabase.CreateFolder("Assets", "x");
            var first = new Mesh();
            AssetDatabase.CreateAsset(first, "Assets/x/m.asset");
            AssetDatabase.CreateAsset(new Mesh(), "Assets/x/m.asset");
            Assert.IsTrue(first == null, "references to the old asset break");
            AssetDatabase.CreateFolder("Assets", "x");
            Assert.IsTrue(AssetDatabase.IsValidFolder("Assets/x 1"), "CreateFolder makes a unique name");
        }
    }
}
