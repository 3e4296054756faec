// Runs in Unity's Test Runner only (UNITY_2022_3_OR_NEWER is defined by Unity, not by
// the Mono build of `make test`, which compile-checks this file against the Unity
// API description instead). It was not run here: there is no Unity Editor in CI.
#if UNITY_2022_3_OR_NEWER
using System;
using System.IO;
using NUnit.Framework;
using Sketch2Scene.Core;
using UnityEngine;

namespace Sketch2Scene.Tests
{
    [TestFixture]
    public class TerrainDataTests
    {
        [Test]
        public void HeightsAndAlphamapsKeepTheBundleAxisOrder()
        {
            var dir = Path.Combine(Path.GetTempPath(), "s2s-td-" + Guid.NewGuid().ToString("N"));
            Directory.CreateDirectory(dir);
            try
            {
                TinyBundle.Write(dir, 33, 16, 5);
                var b = BundleReader.Open(dir);
                var data = new TerrainData();
                data.heightmapResolution = b.HeightmapResolution;
                data.size = new Vector3(b.Size[0], b.Size[1], b.Size[2]);
                data.SetHeights(0, 0, b.ReadHeights());
                // A 3 x 5 window: first index = z row (south = 0), second = x column.
                var h = data.GetHeights(0, 0, 5, 3);
                Assert.AreEqual(3, h.GetLength(0));
                Assert.AreEqual(5, h.GetLength(1));
                Assert.AreEqual(2f / 32f, h[2, 4], 1e-3);
                Assert.AreEqual(0f, h[0, 4], 1e-3);
                data.alphamapResolution = b.AlphamapResolution;
                data.terrainLayers = new TerrainLayer[5] { new TerrainLayer(), new TerrainLayer(), new TerrainLayer(), new TerrainLayer(), new TerrainLayer() };
                data.SetAlphamaps(0, 0, b.ReadAlphamaps());
                var a = data.GetAlphamaps(0, 0, 4, 2);
                Assert.AreEqual(2, a.GetLength(0));
                Assert.AreEqual(4, a.GetLength(1));
                Assert.AreEqual(1f, a[0, 3, 0], 1e-3); // south rows: layer 0
            }
            finally
            {
                Directory.Delete(dir, true);
            }
        }
    }
}
#endif
