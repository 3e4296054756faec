using System;
using System.Collections.Generic;
using System.IO;
using System.IO.Compression;
using System.Linq;
using System.Security.Cryptography;
using System.Text;
using Newtonsoft.Json.Linq;
using NUnit.Framework;
using Sketch2Scene.Core;

namespace Sketch2Scene.Tests
{
    /// <summary>
    /// Tests of the pure core (no UnityEngine): they run in Unity's Test Runner and,
    /// outside Unity, under Mono's nunit-console in `make test`. Fixture bundles are
    /// written by code (TinyBundle), never checked in.
    /// </summary>
    [TestFixture]
    public class CoreTests
    {
        string dir;

        [SetUp]
        public void SetUp()
        {
            dir = Path.Combine(Path.GetTempPath(), "s2s-tests-" + Guid.NewGuid().ToString("N"));
            Directory.CreateDirectory(dir);
        }

        [TearDown]
        public void TearDown()
        {
            if (Directory.Exists(dir)) Directory.Delete(dir, true);
        }

        [TestCase("terrain/heightmap.r16", null)]
        [TestCase("/etc/passwd", "absolute path")]
        [TestCase("../secret", "'..' component")]
        [TestCase("a/../../b", "'..' component")]
        [TestCase("C:/Windows/x", "drive letter")]
        [TestCase("a\\b", "backslash in path")]
        [TestCase("./a", "empty or '.' component")]
        [TestCase("", "empty path")]
        public void UnsafePathsAreNamed(string rel, string reason)
        {
            Assert.AreEqual(reason, BundlePaths.UnsafeReason(rel));
        }

        [Test]
        public void ImportTargetsStayInsideAssets()
        {
            Assert.AreEqual("Assets/Island/textures/a.png", BundlePaths.ImportTarget("Assets/Island", "textures/a.png"));
            Assert.Throws<UnauthorizedAccessException>(() => BundlePaths.ImportTarget("Assets/Island", "../../ProjectSettings/x.asset"));
            Assert.Throws<UnauthorizedAccessException>(() => BundlePaths.ImportTarget("/tmp", "a.png"));
            Assert.Throws<UnauthorizedAccessException>(() => BundlePaths.ImportTarget("Assets/../Library", "a.png"));
            Assert.Throws<UnauthorizedAccessException>(() => BundlePaths.Resolve(dir, "../outside"));
        }

        [Test]
        public void PngRoundTripAndLimit()
        {
            var px = new byte[5 * 3 * 4];
            for (int i = 0; i < px.Length; i++) px[i] = (byte)(i * 7);
            var png = TinyBundle.EncodePng(5, 3, 4, px);
            var img = Png.Decode(png, 100);
            Assert.AreEqual(5, img.Width);
            Assert.AreEqual(3, img.Height);
            CollectionAssert.AreEqual(px, img.Pixels);
            Assert.Throws<InvalidDataException>(() => Png.Decode(png, 10)); // checked before allocating
        }

        [Test]
        public void ValidBundleReadsWithUnityAxisOrder()
        {
            TinyBundle.Write(dir, resolution: 33, alphamap: 16, layers: 5);
            Assert.IsEmpty(BundleReader.Validate(dir).Select(p => p.ToString()));
            var b = BundleReader.Open(dir);
            var h = b.ReadHeights();
            // TinyBundle encodes height = row / (R - 1): the first index is the z row (south = 0).
            Assert.AreEqual(0f, h[0, 32], 1e-4);
            Assert.AreEqual(1f, h[32, 0], 1e-4);
            Assert.AreEqual(0.5f, h[16, 7], 1e-3);
            var a = b.ReadAlphamaps();
            Assert.AreEqual(16, a.GetLength(0));
            Assert.AreEqual(5, a.GetLength(2));
            // Layer 0 covers the south half, layer 4 the north half (PNG rows are flipped).
            Assert.AreEqual(1f, a[0, 3, 0], 1e-6);
            Assert.AreEqual(1f, a[15, 3, 4], 1e-6);
            for (int y = 0; y < 16; y++)
                for (int x = 0; x < 16; x++)
                    Assert.AreEqual(1f, Enumerable.Range(0, 5).Sum(l => a[y, x, l]), 1e-5);
            var t = b.NormalizedTreePosition(b.Trees[0]);
            Assert.AreEqual(0.25f, t[0], 1e-5);
            Assert.AreEqual(0.75f, t[2], 1e-5);
        }

        [Test]
        public void BrokenBundlesReportTheirCodes()
        {
            var cases = new Dictionary<string, Action<string>>
            {
                [ErrorCodes.ManifestMissing] = d => File.Delete(Path.Combine(d, "manifest.json")),
                [ErrorCodes.ManifestNotJson] = d => File.WriteAllText(Path.Combine(d, "manifest.json"), "{\"format\": 1, \"format\": 2}"),
                [ErrorCodes.UnsupportedFormat] = d => TinyBundle.EditManifest(d, m => m["format"] = "sketch2scene.bundle/2"),
                [ErrorCodes.UnsafePath] = d => TinyBundle.EditManifest(d, m => m["terrain"]["layers"][0]["albedo"] = "../../x.png"),
                [ErrorCodes.FileMissing] = d => File.Delete(Path.Combine(d, "textures", "l0.png")),
                [ErrorCodes.HashMismatch] = d => { var p = Path.Combine(d, "textures", "l0.png"); var x = File.ReadAllBytes(p); x[x.Length - 1] ^= 1; File.WriteAllBytes(p, x); },
                [ErrorCodes.FileUnlisted] = d => File.WriteAllText(Path.Combine(d, "stray.txt"), "x"),
                [ErrorCodes.HeightmapResolution] = d => TinyBundle.EditManifest(d, m => m["terrain"]["heightmap"]["resolution"] = 34),
                [ErrorCodes.DeclaredSizeTooLarge] = d => TinyBundle.EditManifest(d, m => m["terrain"]["heightmap"]["resolution"] = 1000000000),
                [ErrorCodes.SplatCount] = d => TinyBundle.EditManifest(d, m => ((JArray)m["terrain"]["layers"]).RemoveAt(4)),
                [ErrorCodes.PlacementOutside] = d => TinyBundle.EditPlacements(d, p => p["trees"][0]["position"][0] = 9999),
                [ErrorCodes.UnresolvedReference] = d => TinyBundle.EditPlacements(d, p => p["trees"][0]["prototype"] = "baobab"),
            };
            foreach (var kv in cases)
            {
                var d = Path.Combine(dir, kv.Key);
                Directory.CreateDirectory(d);
                TinyBundle.Write(d, 33, 16, 5);
                kv.Value(d);
                var codes = BundleReader.Validate(d).Select(p => p.Code).ToList();
                CollectionAssert.Contains(codes, kv.Key, kv.Key + ": " + string.Join(", ", codes));
                var ex = Assert.Throws<BundleException>(() => BundleReader.Open(d));
                Assert.IsTrue(ex.Problems.Any(p => p.Code == kv.Key));
            }
        }

        [Test]
        public void GlbChecks()
        {
            Assert.AreEqual(ErrorCodes.AssetNotGlb, Glb.Check(Encoding.ASCII.GetBytes("solid cube endsolid cube"), "a.glb").Code);
            Assert.IsNull(Glb.Check(TinyBundle.Glb("{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[]}]}"), "a.glb"));
            Assert.AreEqual(ErrorCodes.AssetNoScene, Glb.Check(TinyBundle.Glb("{\"asset\":{\"version\":\"2.0\"},\"scenes\":[]}"), "a.glb").Code);
        }
    }

    /// <summary>Writes small valid bundles from code, for tests that must not depend on Python.</summary>
    public static class TinyBundle
    {
        public static void Write(string dir, int resolution, int alphamap, int layers)
        {
            var files = new Dictionary<string, byte[]>();
            var raw = new byte[resolution * resolution * 2];
            for (int y = 0; y < resolution; y++)
                for (int x = 0; x < resolution; x++)
                {
                    int v = (int)Math.Round(y / (double)(resolution - 1) * 65535);
                    raw[2 * (y * resolution + x)] = (byte)v;
                    raw[2 * (y * resolution + x) + 1] = (byte)(v >> 8);
                }
            files["terrain/heightmap.r16"] = raw;
            var maps = new JArray();
            for (int k = 0; k < (layers + 3) / 4; k++)
            {
                var px = new byte[alphamap * alphamap * 4];
                for (int row = 0; row < alphamap; row++)
                {
                    bool north = row < alphamap / 2; // PNG top rows are the north edge
                    int layer = north ? layers - 1 : 0;
                    for (int x = 0; x < alphamap; x++)
                        if (layer / 4 == k) px[(row * alphamap + x) * 4 + layer % 4] = 255;
                }
                files[$"terrain/splat_{k}.png"] = EncodePng(alphamap, alphamap, 4, px);
                maps.Add(new JObject { ["path"] = $"terrain/splat_{k}.png" });
            }
            var layerArr = new JArray();
            for (int l = 0; l < layers; l++)
            {
                files[$"textures/l{l}.png"] = EncodePng(2, 2, 3, new byte[12]);
                layerArr.Add(new JObject
                {
                    ["name"] = $"l{l}", ["category"] = "grass", ["albedo"] = $"textures/l{l}.png",
                    ["tile_size"] = new JArray(4, 4), ["tile_offset"] = new JArray(0, 0), ["metallic"] = 0, ["smoothness"] = 0.1,
                });
            }
            files["assets/tree.glb"] = Glb("{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[]}]}");
            files["placements.json"] = Encoding.UTF8.GetBytes(new JObject
            {
                ["format"] = "sketch2scene.placements/1",
                ["prefabs"] = new JArray(),
                ["trees"] = new JArray(new JObject
                {
                    ["prototype"] = "tree", ["position"] = new JArray(-50 + 25, 3, -50 + 75), ["width_scale"] = 1, ["height_scale"] = 1,
                    ["rotation_rad"] = 0, ["color"] = new JArray(1, 1, 1),
                }),
            }.ToString());
            files["build-report.json"] = Encoding.UTF8.GetBytes("{}");
            var listing = new JObject();
            using (var sha = SHA256.Create())
                foreach (var kv in files.OrderBy(k => k.Key, StringComparer.Ordinal))
                    listing[kv.Key] = new JObject { ["sha256"] = BitConverter.ToString(sha.ComputeHash(kv.Value)).Replace("-", "").ToLowerInvariant(), ["bytes"] = kv.Value.Length };
            var manifest = new JObject
            {
                ["format"] = "sketch2scene.bundle/1",
                ["generator"] = new JObject { ["name"] = "TinyBundle", ["version"] = "1" },
                ["coordinate_system"] = new JObject { ["handedness"] = "left", ["up"] = "+Y", ["north"] = "+Z", ["east"] = "+X", ["units"] = "meters" },
                ["terrain"] = new JObject
                {
                    ["position"] = new JArray(-50, 0, -50), ["size"] = new JArray(100, 10, 100),
                    ["heightmap"] = new JObject { ["path"] = "terrain/heightmap.r16", ["resolution"] = resolution, ["encoding"] = "r16le" },
                    ["alphamap_resolution"] = alphamap, ["splatmaps"] = maps, ["layers"] = layerArr,
                },
                ["details"] = new JArray(),
                ["trees"] = new JObject { ["prototypes"] = new JArray(new JObject { ["id"] = "tree", ["asset"] = "tree", ["bend_factor"] = 0 }) },
                ["water"] = new JArray(),
                ["assets"] = new JArray(new JObject { ["id"] = "tree", ["path"] = "assets/tree.glb", ["category"] = "tree", ["bounds"] = new JObject { ["min"] = new JArray(-1, 0, -1), ["max"] = new JArray(1, 5, 1) } }),
                ["placements"] = "placements.json", ["report"] = "build-report.json", ["files"] = listing,
            };
            foreach (var kv in files)
            {
                var p = Path.Combine(dir, kv.Key.Replace('/', Path.DirectorySeparatorChar));
                Directory.CreateDirectory(Path.GetDirectoryName(p));
                File.WriteAllBytes(p, kv.Value);
            }
            File.WriteAllText(Path.Combine(dir, "manifest.json"), manifest.ToString());
        }

        public static void EditManifest(string dir, Action<JObject> edit)
        {
            var p = Path.Combine(dir, "manifest.json");
            var m = JObject.Parse(File.ReadAllText(p));
            edit(m);
            File.WriteAllText(p, m.ToString());
        }

        public static void EditPlacements(string dir, Action<JObject> edit)
        {
            var p = Path.Combine(dir, "placements.json");
            var doc = JObject.Parse(File.ReadAllText(p));
            edit(doc);
            var data = Encoding.UTF8.GetBytes(doc.ToString());
            File.WriteAllBytes(p, data);
            EditManifest(dir, m =>
            {
                using (var sha = SHA256.Create())
                    m["files"]["placements.json"] = new JObject { ["sha256"] = BitConverter.ToString(sha.ComputeHash(data)).Replace("-", "").ToLowerInvariant(), ["bytes"] = data.Length };
            });
        }

        public static byte[] Glb(string json)
        {
            var j = Encoding.UTF8.GetBytes(json);
            int pad = (4 - j.Length % 4) % 4;
            var chunk = j.Concat(Enumerable.Repeat((byte)' ', pad)).ToArray();
            var ms = new MemoryStream();
            var w = new BinaryWriter(ms);
            w.Write(0x46546C67u); w.Write(2u); w.Write((uint)(12 + 8 + chunk.Length));
            w.Write((uint)chunk.Length); w.Write(0x4E4F534Au); w.Write(chunk);
            return ms.ToArray();
        }

        /// <summary>An 8-bit PNG (filter 0 rows, zlib-wrapped deflate) for test fixtures.</summary>
        public static byte[] EncodePng(int width, int height, int channels, byte[] pixels)
        {
            var rawRows = new MemoryStream();
            for (int y = 0; y < height; y++)
            {
                rawRows.WriteByte(0);
                rawRows.Write(pixels, y * width * channels, width * channels);
            }
            var raw = rawRows.ToArray();
            var z = new MemoryStream();
            z.WriteByte(0x78); z.WriteByte(0x01);
            using (var d = new DeflateStream(z, CompressionMode.Compress, true)) d.Write(raw, 0, raw.Length);
            uint s1 = 1, s2 = 0;
            foreach (var b in raw) { s1 = (s1 + b) % 65521; s2 = (s2 + s1) % 65521; }
            uint adler = s2 << 16 | s1;
            z.Write(new[] { (byte)(adler >> 24), (byte)(adler >> 16), (byte)(adler >> 8), (byte)adler }, 0, 4);
            var png = new MemoryStream();
            png.Write(new byte[] { 137, 80, 78, 71, 13, 10, 26, 10 }, 0, 8);
            var ihdr = new byte[13];
            BE(ihdr, 0, (uint)width); BE(ihdr, 4, (uint)height);
            ihdr[8] = 8; ihdr[9] = (byte)(channels == 1 ? 0 : channels == 3 ? 2 : 6);
            Chunk(png, "IHDR", ihdr);
            Chunk(png, "IDAT", z.ToArray());
            Chunk(png, "IEND", new byte[0]);
            return png.ToArray();
        }

        static void Chunk(Stream s, string type, byte[] data)
        {
            var len = new byte[4];
            BE(len, 0, (uint)data.Length);
            s.Write(len, 0, 4);
            var td = Encoding.ASCII.GetBytes(type).Concat(data).ToArray();
            s.Write(td, 0, td.Length);
            var crc = new byte[4];
            BE(crc, 0, Crc32(td));
            s.Write(crc, 0, 4);
        }

        static void BE(byte[] b, int o, uint v) { b[o] = (byte)(v >> 24); b[o + 1] = (byte)(v >> 16); b[o + 2] = (byte)(v >> 8); b[o + 3] = (byte)v; }

        static uint Crc32(byte[] data)
        {
            uint c = 0xFFFFFFFF;
            foreach (var b in data)
            {
                c ^= b;
                for (int k = 0; k < 8; k++) c = (c & 1) != 0 ? 0xEDB88320 ^ (c >> 1) : c >> 1;
            }
            return c ^ 0xFFFFFFFF;
        }
    }
}
