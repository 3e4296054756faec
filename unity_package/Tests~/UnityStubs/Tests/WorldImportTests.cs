using System;
using System.Collections.Generic;
using System.Linq;
using NUnit.Framework;
using Sketch2Scene.Core;
using Sketch2Scene.Editor;
using UnityEditor;
using UnityEngine;

namespace Sketch2Scene.StubTests
{
    /// <summary>
    /// A tiled world (format 1.1, written by the Python compiler's split_bundle in
    /// tests/unity_package/test_import_behaviour.py) imported as a terrain group: one
    /// Terrain per tile, shared layers, trees per tile, neighbours wired, and a re-import
    /// that rebuilds only the tile whose files changed.
    /// </summary>
    [TestFixture]
    public class WorldImportTests
    {
        const string Folder = "Assets/Sketch2Scene/World";

        [TearDown]
        public void TearDown() => FakeProject.Close();

        static Terrain Tile(GameObject root, int i, int j)
        {
            var t = root.transform.Find("Terrain").Find($"Tile_{i}_{j}");
            Assert.IsNotNull(t, $"Tile_{i}_{j} missing");
            return t.GetComponent<Terrain>();
        }

        [Test]
        public void AWorldBecomesATerrainGroupWithOneTerrainPerTile()
        {
            FakeProject.Open();
            var b = BundleReader.Open(FakeProject.Bundle("world"));
            var root = TerrainBuilder.Import(FakeProject.Bundle("world"), Folder);
            Assert.IsEmpty(FakeProject.Errors());
            var group = root.transform.Find("Terrain");
            Assert.IsNull(group.GetComponent<Terrain>());
            Assert.AreEqual(4, group.childCount);
            var first = Tile(root, 0, 0);
            var datas = new HashSet<TerrainData>();
            int treesSeen = 0;
            foreach (var tile in b.Tiles)
            {
                var terrain = Tile(root, tile.I, tile.J);
                var data = terrain.terrainData;
                Assert.AreEqual(33, data.heightmapResolution);
                Assert.AreEqual(b.TileSize[0], data.size.x, 1e-4);
                Assert.AreEqual(b.Size[1], data.size.y, 1e-4);
                Assert.AreEqual(b.TileSize[1], data.size.z, 1e-4);
                Assert.AreEqual(tile.Position[0], terrain.transform.position.x, 1e-4);
                Assert.AreEqual(tile.Position[2], terrain.transform.position.z, 1e-4);
                Assert.AreSame(data, terrain.GetComponent<TerrainCollider>().terrainData);
                datas.Add(data);
                // One set of layer assets for the whole world.
                Assert.AreEqual(b.Layers.Count, data.terrainLayers.Length);
                for (int k = 0; k < b.Layers.Count; k++) Assert.AreSame(first.terrainData.terrainLayers[k], data.terrainLayers[k]);
                Assert.AreEqual(first.groupingID, terrain.groupingID);
                Assert.AreNotEqual(0, terrain.groupingID);
                Assert.IsTrue(terrain.allowAutoConnect);
                // Trees of this tile, normalized to the tile: back in world meters they are the bundle's.
                var mine = b.Trees.Where(t => t.Tile[0] == tile.I && t.Tile[1] == tile.J).ToList();
                Assert.AreEqual(mine.Count, data.treeInstanceCount);
                for (int k = 0; k < mine.Count; k++)
                {
                    var n = data.treeInstances[k].position;
                    Assert.That(n.x, Is.InRange(0f, 1f));
                    Assert.That(n.z, Is.InRange(0f, 1f));
                    Assert.AreEqual(mine[k].Position[0], tile.Position[0] + n.x * b.TileSize[0], 1e-3);
                    Assert.AreEqual(mine[k].Position[2], tile.Position[2] + n.z * b.TileSize[1], 1e-3);
                }
                treesSeen += mine.Count;
                // The tile's own detail maps.
                Assert.AreEqual(b.Details.Count, data.detailPrototypes.Length);
            }
            Assert.AreEqual(4, datas.Count, "a TerrainData per tile");
            Assert.AreEqual(b.Trees.Count, treesSeen);
            Assert.Greater(treesSeen, 0);
            Assert.AreEqual(b.Prefabs.Count, root.transform.Find("Prefabs").childCount);
        }

        [Test]
        public void NeighboursAreWiredLeftTopRightBottomWithTopNorth()
        {
            FakeProject.Open();
            var root = TerrainBuilder.Import(FakeProject.Bundle("world"), Folder);
            Terrain sw = Tile(root, 0, 0), se = Tile(root, 1, 0), nw = Tile(root, 0, 1), ne = Tile(root, 1, 1);
            Assert.IsNull(sw.leftNeighbor); Assert.IsNull(sw.bottomNeighbor);
            Assert.AreSame(se, sw.rightNeighbor); Assert.AreSame(nw, sw.topNeighbor);
            Assert.AreSame(sw, se.leftNeighbor); Assert.AreSame(ne, se.topNeighbor);
            Assert.AreSame(sw, nw.bottomNeighbor); Assert.AreSame(ne, nw.rightNeighbor);
            Assert.AreSame(nw, ne.leftNeighbor); Assert.AreSame(se, ne.bottomNeighbor);
            Assert.IsNull(ne.topNeighbor); Assert.IsNull(ne.rightNeighbor);
            // North is +Z: the top neighbour lies a tile depth further north.
            Assert.Greater(sw.topNeighbor.transform.position.z, sw.transform.position.z);
        }

        [Test]
        public void SharedEdgesHaveEqualHeightsInNeighbouringTerrains()
        {
            FakeProject.Open();
            var root = TerrainBuilder.Import(FakeProject.Bundle("world"), Folder);
            var sw = Tile(root, 0, 0).terrainData.GetHeights(0, 0, 33, 33);
            var se = Tile(root, 1, 0).terrainData.GetHeights(0, 0, 33, 33);
            var nw = Tile(root, 0, 1).terrainData.GetHeights(0, 0, 33, 33);
            for (int k = 0; k < 33; k++)
            {
                Assert.AreEqual(sw[k, 32], se[k, 0]); // [z row, x column]: east edge of sw = west edge of se
                Assert.AreEqual(sw[32, k], nw[0, k]); // north edge of sw = south edge of nw
            }
        }

        [Test]
        public void AReimportRebuildsOnlyTheTileWhoseFilesChanged()
        {
            FakeProject.Open();
            var root = TerrainBuilder.Import(FakeProject.Bundle("world"), Folder);
            var before = new Dictionary<string, TerrainData>();
            var marker = new float[1, 1] { { 0.123f } };
            foreach (var n in new[] { "0_0", "1_0", "0_1", "1_1" })
            {
                var data = root.transform.Find("Terrain").Find("Tile_" + n).GetComponent<Terrain>().terrainData;
                before[n] = data;
                data.SetHeights(16, 16, marker); // an interior sample nobody else writes
            }
            var changed = BundleReader.Open(FakeProject.Bundle("world_tile_changed"));
            root = TerrainBuilder.Import(FakeProject.Bundle("world_tile_changed"), Folder);
            Assert.IsEmpty(FakeProject.Errors());
            foreach (var n in new[] { "0_0", "1_0", "0_1", "1_1" })
            {
                var data = root.transform.Find("Terrain").Find("Tile_" + n).GetComponent<Terrain>().terrainData;
                Assert.AreSame(before[n], data, n); // the same asset, updated in place or left
                float h = data.GetHeights(16, 16, 1, 1)[0, 0];
                if (n == "1_1")
                    Assert.AreEqual(changed.Tile(changed.TileAt(1, 1)).ReadHeights()[16, 16], h, 0f, "the changed tile is rebuilt");
                else
                    Assert.AreEqual(0.123f, h, 0f, $"tile {n} did not change and is left as it was");
            }
            var record = ImportRecord.Load(Folder);
            Assert.AreEqual(4, record.Tiles.Count);
            Assert.AreEqual(1, SketchRoots().Length);
        }

        [Test]
        public void AWorldAfterASingleTerrainInTheSameFolderReplacesItsTerrain()
        {
            FakeProject.Open();
            TerrainBuilder.Import(FakeProject.Bundle("a"), Folder);
            var root = TerrainBuilder.Import(FakeProject.Bundle("world"), Folder);
            Assert.AreEqual(1, SketchRoots().Length);
            Assert.IsNull(root.transform.Find("Terrain").GetComponent<Terrain>());
            Assert.AreEqual(4, root.transform.Find("Terrain").childCount);
            Assert.IsNull(AssetDatabase.LoadAssetAtPath<TerrainData>(Folder + "/TerrainData.asset"), "the single terrain's data was the last import's and goes");
            root = TerrainBuilder.Import(FakeProject.Bundle("a"), Folder);
            Assert.IsNotNull(root.transform.Find("Terrain").GetComponent<Terrain>());
            Assert.IsNull(AssetDatabase.LoadAssetAtPath<TerrainData>(Folder + "/tiles/0_0/TerrainData.asset"));
        }

        static GameObject[] SketchRoots() => FakeProject.Roots().Where(r => r.name.StartsWith(TerrainBuilder.RootPrefix, StringComparison.Ordinal)).ToArray();
    }
}
