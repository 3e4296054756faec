using System;
using System.Collections.Generic;
using System.Linq;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// The tiled world's rules (format 1.1), with the codes of rules.py's WorldGridRule,
    /// WorldTerrainRule and tile_assignment: every tile once, in order, at its place, the
    /// grid's R everywhere, the layout's paths, a tile.json agreeing with the manifest,
    /// each tile's files as a single terrain's, shared edges equal bit for bit
    /// (TileSeam) and splat weights continuous across them (SplatSeam, a warning).
    /// One tile is decoded at a time; only its edges are kept.
    /// </summary>
    public static partial class BundleReader
    {
        public static string TileDir(int i, int j) => $"tiles/{i}_{j}";

        static bool Near(double got, double want, double rel, double abs) => Math.Abs(got - want) <= rel * Math.Max(1.0, Math.Abs(want)) + abs;

        static void CheckWorld(Ctx ctx, Bundle b)
        {
            var layerNames = new HashSet<string>();
            for (int k = 0; k < b.Layers.Count; k++)
                if (!layerNames.Add(b.Layers[k].Name.ToLowerInvariant()))
                    ctx.Add(ErrorCodes.DuplicateId, $"layer name '{b.Layers[k].Name}' used twice (names are compared without case)", "manifest.json", $"/terrain/layers/{k}/name");
            int n = b.TileCount[0], m = b.TileCount[1], r = b.TileHeightmapResolution, a = b.AlphamapResolution;
            if (!IsPow2(r - 1))
                ctx.Add(ErrorCodes.TileResolution, $"the grid's heightmap resolution {r} is not 2^n+1", "manifest.json", "/terrain/tile_grid/heightmap_resolution");
            bool alphaOk = a >= 16 && IsPow2(a);
            if (!alphaOk)
                ctx.Add(ErrorCodes.SplatResolution, $"alphamap resolution {a} is not a power of two in 16..4096", "manifest.json", "/terrain/alphamap_resolution");
            double tw = (double)b.Size[0] / n, td = (double)b.Size[2] / m;
            if (!Near(b.TileSize[0], tw, 1e-6, 1e-6) || !Near(b.TileSize[1], td, 1e-6, 1e-6))
                ctx.Add(ErrorCodes.TileGrid, $"tile_size [{b.TileSize[0]}, {b.TileSize[1]}] times the grid count is not the world's size", "manifest.json", "/terrain/tile_grid/tile_size");
            int nMaps = (b.Layers.Count + 3) / 4;
            var detailNames = b.Details.Select(d => d.Name).ToList();
            var seen = new HashSet<long>();
            var heightEdges = new Dictionary<long, ushort[][]>();
            var splatEdges = new Dictionary<long, SplatEdges>();
            var firstFile = new Dictionary<long, string[]>();
            for (int k = 0; k < b.Tiles.Count; k++)
            {
                var t = b.Tiles[k];
                var ptr = $"/terrain/tiles/{k}";
                long key = (long)t.J * 65536 + t.I;
                if (t.I >= n || t.J >= m)
                {
                    ctx.Add(ErrorCodes.TileGrid, $"tile [{t.I}, {t.J}] lies outside the {n} x {m} grid", "manifest.json", ptr + "/index");
                    continue;
                }
                if (!seen.Add(key))
                {
                    ctx.Add(ErrorCodes.TileGrid, $"tile [{t.I}, {t.J}] is listed twice", "manifest.json", ptr + "/index");
                    continue;
                }
                if (k < n * m && (t.I != k % n || t.J != k / n))
                    ctx.Add(ErrorCodes.TileGrid, "tiles are not listed j-major (j = 0: i = 0..N-1, then j = 1, ...)", "manifest.json", ptr + "/index");
                double wx = (double)b.Position[0] + t.I * tw, wy = b.Position[1], wz = (double)b.Position[2] + t.J * td;
                if (!Near(t.Position[0], wx, 1e-5, 0) || !Near(t.Position[1], wy, 1e-5, 0) || !Near(t.Position[2], wz, 1e-5, 0))
                    ctx.Add(ErrorCodes.TileGrid, $"tile [{t.I}, {t.J}] is not at its place in the grid", "manifest.json", ptr + "/position");
                if (t.HeightmapResolution != r)
                    ctx.Add(ErrorCodes.TileResolution, $"tile [{t.I}, {t.J}]'s heightmap resolution {t.HeightmapResolution} differs from the grid's {r}", "manifest.json", ptr + "/heightmap/resolution");
                var dir = TileDir(t.I, t.J);
                if (t.SplatmapPaths.Count != nMaps)
                    ctx.Add(ErrorCodes.TileLayout, $"tile [{t.I}, {t.J}] has {t.SplatmapPaths.Count} splatmaps, not ceil(layers / 4)", "manifest.json", ptr + "/splatmaps");
                else if (!t.DetailNames.SequenceEqual(detailNames))
                    ctx.Add(ErrorCodes.TileLayout, $"tile [{t.I}, {t.J}]'s detail maps are not the world's detail layers, in order", "manifest.json", ptr + "/details");
                else if (t.HeightmapPath != dir + "/heightmap.r16"
                         || Enumerable.Range(0, nMaps).Any(q => t.SplatmapPaths[q] != $"{dir}/splat_{q}.png")
                         || Enumerable.Range(0, detailNames.Count).Any(q => t.DetailPaths[q] != $"{dir}/details/{detailNames[q]}.png"))
                    ctx.Add(ErrorCodes.TileLayout, $"tile [{t.I}, {t.J}]'s paths do not follow the world's layout", "manifest.json", ptr);
                CheckTileRecord(ctx, t);
                firstFile[key] = new[] { t.HeightmapPath, t.SplatmapPaths.Count > 0 ? t.SplatmapPaths[0] : t.HeightmapPath };

                // The tile's files, as a single terrain's.
                var hm = t.HeightmapPath == null ? null : ctx.Files[t.HeightmapPath];
                if (hm != null && (long)hm["bytes"] != (long)t.HeightmapResolution * t.HeightmapResolution * 2)
                {
                    ctx.Add(ErrorCodes.HeightmapByteCount, $"heightmap RAW has {(long)hm["bytes"]} bytes, expected {(long)t.HeightmapResolution * t.HeightmapResolution * 2}", t.HeightmapPath);
                    ctx.Bad.Add(t.HeightmapPath);
                }
                var raw = ctx.Get(t.HeightmapPath);
                if (raw != null && t.HeightmapResolution == r && raw.LongLength == (long)r * r * 2)
                    heightEdges[key] = HeightEdges(raw, r);
                if (alphaOk)
                {
                    var weights = CheckSplatSet(ctx, t.SplatmapPaths, a, b.Layers.Count, ptr + "/splatmaps");
                    if (weights != null) splatEdges[key] = new SplatEdges(weights);
                }
                for (int q = 0; q < t.DetailNames.Count; q++)
                {
                    var d = b.Details.FirstOrDefault(x => x.Name == t.DetailNames[q]);
                    if (d != null) CheckDensity(ctx, t.DetailPaths[q], d.Resolution, d.MaxPerCell);
                }
            }
            for (int j = 0; j < m; j++)
                for (int i = 0; i < n; i++)
                    if (!seen.Contains((long)j * 65536 + i))
                        ctx.Add(ErrorCodes.TileGrid, $"tile [{i}, {j}] of the {n} x {m} grid is missing", "manifest.json", "/terrain/tiles");
            Seams(ctx, n, m, heightEdges, splatEdges, firstFile);
        }

        /// <summary>tiles/i_j/tile.json is listed and names the same files and hashes as the manifest's entry (what a resumed build trusts).</summary>
        static void CheckTileRecord(Ctx ctx, TileInfo t)
        {
            var rel = t.RecordPath;
            if (ctx.Files[rel] == null)
            {
                ctx.Add(ErrorCodes.TileIncomplete, $"tile [{t.I}, {t.J}] has no tile.json listed in manifest.files", rel);
                return;
            }
            var data = ctx.Get(rel);
            if (data == null) return;
            var record = StrictJson.Parse(data, rel, ErrorCodes.ManifestNotJson, ctx.Problems) as JObject;
            if (record == null) return;
            var index = record["index"] as JArray;
            var files = record["files"] as JObject;
            if (index == null || index.Count != 2 || index[0].Type != JTokenType.Integer || index[1].Type != JTokenType.Integer
                || (long)index[0] != t.I || (long)index[1] != t.J || files == null)
            {
                ctx.Add(ErrorCodes.TileIncomplete, "tile.json is not this tile's record", rel);
                return;
            }
            var mine = new HashSet<string>(new[] { t.HeightmapPath }.Concat(t.SplatmapPaths).Concat(t.DetailPaths).Where(p => p != null));
            if (!new HashSet<string>(files.Properties().Select(p => p.Name)).SetEquals(mine))
            {
                ctx.Add(ErrorCodes.TileIncomplete, "tile.json lists other files than the manifest's tile entry", rel);
                return;
            }
            foreach (var path in mine.OrderBy(x => x, StringComparer.Ordinal))
                if (!JToken.DeepEquals(files[path], ctx.Files[path]))
                    ctx.Add(ErrorCodes.TileIncomplete, "tile.json's hash of a file differs from manifest.files", rel, "/files/" + path.Replace("~", "~0").Replace("/", "~1"));
        }

        /// <summary>West, east (columns, south to north), south, north (rows, west to east) edge codes of an R x R RAW16.</summary>
        static ushort[][] HeightEdges(byte[] raw, int r)
        {
            Func<int, int, ushort> at = (y, x) => (ushort)(raw[2 * ((long)y * r + x)] | raw[2 * ((long)y * r + x) + 1] << 8);
            var e = new ushort[4][];
            for (int q = 0; q < 4; q++) e[q] = new ushort[r];
            for (int k = 0; k < r; k++)
            {
                e[0][k] = at(k, 0);
                e[1][k] = at(k, r - 1);
                e[2][k] = at(0, k);
                e[3][k] = at(r - 1, k);
            }
            return e;
        }

        /// <summary>Edge texel columns/rows of a tile's splat weights and the largest neighbour difference just inside each edge.</summary>
        sealed class SplatEdges
        {
            public readonly byte[][,] Edge = new byte[4][,]; // west, east, south, north: [texel along the edge, layer]
            public readonly int[] Inner = new int[4];

            public SplatEdges(byte[,,] w)
            {
                int a = w.GetLength(0), l = w.GetLength(2);
                for (int q = 0; q < 4; q++) Edge[q] = new byte[a, l];
                for (int k = 0; k < a; k++)
                    for (int c = 0; c < l; c++)
                    {
                        Edge[0][k, c] = w[k, 0, c];
                        Edge[1][k, c] = w[k, a - 1, c];
                        Edge[2][k, c] = w[0, k, c];
                        Edge[3][k, c] = w[a - 1, k, c];
                        Inner[0] = Math.Max(Inner[0], Math.Abs(w[k, 0, c] - w[k, 1, c]));
                        Inner[1] = Math.Max(Inner[1], Math.Abs(w[k, a - 1, c] - w[k, a - 2, c]));
                        Inner[2] = Math.Max(Inner[2], Math.Abs(w[0, k, c] - w[1, k, c]));
                        Inner[3] = Math.Max(Inner[3], Math.Abs(w[a - 1, k, c] - w[a - 2, k, c]));
                    }
            }
        }

        /// <summary>TileSeam for every shared edge whose vertices differ; SplatSeam where the splat weights jump across one.</summary>
        static void Seams(Ctx ctx, int n, int m, Dictionary<long, ushort[][]> heights, Dictionary<long, SplatEdges> splats, Dictionary<long, string[]> files)
        {
            for (int j = 0; j < m; j++)
                for (int i = 0; i < n; i++)
                    foreach (var east in new[] { true, false })
                    {
                        int i2 = east ? i + 1 : i, j2 = east ? j : j + 1;
                        if (i2 >= n || j2 >= m) continue;
                        long a = (long)j * 65536 + i, b = (long)j2 * 65536 + i2;
                        string edge = east ? "east" : "north", opposite = east ? "west" : "south";
                        int mine = east ? 1 : 3, theirs = east ? 0 : 2;
                        if (heights.TryGetValue(a, out var ha) && heights.TryGetValue(b, out var hb) && ha[mine].Length == hb[theirs].Length)
                        {
                            int differ = 0, max = 0, first = -1;
                            for (int k = 0; k < ha[mine].Length; k++)
                            {
                                int d = Math.Abs(ha[mine][k] - hb[theirs][k]);
                                if (d > 0) { differ++; if (first < 0) first = k; }
                                max = Math.Max(max, d);
                            }
                            if (differ > 0)
                                ctx.Add(ErrorCodes.TileSeam, $"tiles [{i}, {j}] and [{i2}, {j2}] differ along their shared edge ({edge} edge of [{i}, {j}], {opposite} edge of [{i2}, {j2}]) "
                                        + $"at {differ} of {ha[mine].Length} vertices; max code difference {max}, first at vertex {first}", files[a][0], edge + " edge");
                        }
                        if (splats.TryGetValue(a, out var sa) && splats.TryGetValue(b, out var sb) && sa.Edge[mine].Length == sb.Edge[theirs].Length)
                        {
                            int jump = 0;
                            var ea = sa.Edge[mine];
                            var eb = sb.Edge[theirs];
                            for (int k = 0; k < ea.GetLength(0); k++)
                                for (int c = 0; c < ea.GetLength(1); c++)
                                    jump = Math.Max(jump, Math.Abs(ea[k, c] - eb[k, c]));
                            int inside = Math.Max(sa.Inner[mine], sb.Inner[theirs]);
                            if (jump > SplatJumpFactor * inside + SplatJumpMargin)
                                ctx.Add(ErrorCodes.SplatSeam, $"splat weights jump by {jump} (of 255) across the edge between tiles [{i}, {j}] and [{i2}, {j2}] ({edge} edge of [{i}, {j}]); "
                                        + $"inside the tiles neighbours differ by at most {inside}", files[a][1], edge + " edge");
                        }
                    }
        }

        /// <summary>The instance's tile when it names a tile of the grid whose area holds its position (1 mm past a shared edge, 0.5 m past the world's); else TileAssignment, and null.</summary>
        static int[] TileAssignment(Ctx ctx, Bundle b, string rel, string ptr, float[] pos, JArray tile)
        {
            if (tile == null || tile.Count != 2) return null;
            int i = (int)(double)tile[0], j = (int)(double)tile[1], n = b.TileCount[0], m = b.TileCount[1];
            if (i < 0 || j < 0 || i >= n || j >= m)
            {
                ctx.Add(ErrorCodes.TileAssignment, $"tile [{i}, {j}] is outside the {n} x {m} grid", rel, ptr + "/tile");
                return null;
            }
            if (pos.Any(v => float.IsNaN(v) || float.IsInfinity(v))) return new[] { i, j };
            double tw = b.TileSize[0], td = b.TileSize[1], x = pos[0], z = pos[2], x0 = b.Position[0], z0 = b.Position[2];
            Func<int, int, double> lo = (k, last) => k == 0 ? PlacementToleranceM : TileEdgeToleranceM;
            Func<int, int, double> hi = (k, last) => k == last ? PlacementToleranceM : TileEdgeToleranceM;
            bool insideX = x0 + i * tw - lo(i, n - 1) <= x && x <= x0 + (i + 1) * tw + hi(i, n - 1);
            bool insideZ = z0 + j * td - lo(j, m - 1) <= z && z <= z0 + (j + 1) * td + hi(j, m - 1);
            if (!(insideX && insideZ))
            {
                int wi = Math.Min(Math.Max((int)Math.Floor((x - x0) / tw), 0), n - 1), wj = Math.Min(Math.Max((int)Math.Floor((z - z0) / td), 0), m - 1);
                ctx.Add(ErrorCodes.TileAssignment, $"the instance at x {x}, z {z} lies in tile [{wi}, {wj}], not in the tile [{i}, {j}] it names", rel, ptr + "/tile");
            }
            return new[] { i, j };
        }
    }
}
