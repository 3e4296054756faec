using System;
using System.Collections.Generic;
using System.Linq;
using System.Security.Cryptography;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// The same deterministic summary as `sketch2scene info --json` computes in Python
    /// (compiler/sketch2scene/summary.py), so the two readers can be compared.
    /// </summary>
    public static class BundleSummary
    {
        /// <summary>
        /// A tiled world's summary, as summary.py's world_summary: the grid and, per tile
        /// (j-major), its heights and splat checksums, detail sums, and which trees (their
        /// indices in placements.json) and prefabs (ids) it holds.
        /// </summary>
        public static Dictionary<string, object> OfWorld(Bundle b)
        {
            var tiles = new List<Dictionary<string, object>>();
            foreach (var t in b.Tiles)
            {
                var view = b.Tile(t);
                var one = Of(view);
                tiles.Add(new Dictionary<string, object>
                {
                    ["index"] = new[] { t.I, t.J },
                    ["heights_sha256"] = one["heights_sha256"],
                    ["splat_sha256"] = one["splat_sha256"],
                    ["details"] = one["details"],
                    ["trees"] = Enumerable.Range(0, b.Trees.Count).Where(k => b.Trees[k].Tile[0] == t.I && b.Trees[k].Tile[1] == t.J).ToList(),
                    ["prefabs"] = b.Prefabs.Where(p => p.Tile[0] == t.I && p.Tile[1] == t.J).Select(p => p.Id).ToList(),
                });
            }
            return new Dictionary<string, object>
            {
                ["format"] = b.Format,
                ["generator"] = b.GeneratorName + " " + b.GeneratorVersion,
                ["tile_count"] = b.TileCount,
                ["heightmap_resolution"] = b.TileHeightmapResolution,
                ["alphamap_resolution"] = b.AlphamapResolution,
                ["layers"] = b.Layers.Count,
                ["trees"] = b.Trees.Count,
                ["prefabs"] = b.Prefabs.Count,
                ["water_bodies"] = b.Water.Count,
                ["tiles"] = tiles,
            };
        }

        public static Dictionary<string, object> Of(Bundle b)
        {
            if (b.IsWorld) return OfWorld(b);
            var codes = b.ReadHeightCodes();
            var raw = new byte[codes.Length * 2];
            for (int i = 0; i < codes.Length; i++) { raw[2 * i] = (byte)codes[i]; raw[2 * i + 1] = (byte)(codes[i] >> 8); }
            var splat = b.ReadSplatBytes();
            int a = b.AlphamapResolution, n = b.Layers.Count;
            var flat = new byte[(long)a * a * n];
            long k = 0;
            for (int y = 0; y < a; y++)
                for (int x = 0; x < a; x++)
                    for (int l = 0; l < n; l++)
                        flat[k++] = splat[y, x, l];
            var details = new Dictionary<string, object>();
            foreach (var d in b.Details)
            {
                var m = b.ReadDetailLayer(d);
                long sum = 0;
                foreach (var v in m) sum += v;
                details[d.Name] = sum;
            }
            return new Dictionary<string, object>
            {
                ["generator"] = b.GeneratorName + " " + b.GeneratorVersion,
                ["heightmap_resolution"] = b.HeightmapResolution,
                ["alphamap_resolution"] = b.AlphamapResolution,
                ["heights_sha256"] = Hex(raw),
                ["splat_sha256"] = Hex(flat),
                ["layers"] = b.Layers.Count,
                ["details"] = details,
                ["tree_prototypes"] = b.TreePrototypes.Count,
                ["trees"] = b.Trees.Count,
                ["prefabs"] = b.Prefabs.Count,
                ["water_bodies"] = b.Water.Count,
                ["assets"] = b.Assets.Count,
                ["first_prefab"] = b.Prefabs.Count > 0 ? b.Prefabs[0].Position : null,
                ["last_prefab"] = b.Prefabs.Count > 0 ? b.Prefabs[b.Prefabs.Count - 1].Position : null,
                ["first_tree"] = b.Trees.Count > 0 ? b.Trees[0].Position : null,
                ["last_tree"] = b.Trees.Count > 0 ? b.Trees[b.Trees.Count - 1].Position : null,
            };
        }

        static string Hex(byte[] data)
        {
            using (var sha = SHA256.Create())
                return BitConverter.ToString(sha.ComputeHash(data)).Replace("-", "").ToLowerInvariant();
        }
    }
}
