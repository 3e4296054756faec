using System;
using System.Collections.Generic;
using System.IO;

namespace Sketch2Scene.Core
{
    // The bundle model of format sketch2scene.bundle/1 and of tiled worlds, format 1.1
    // (docs/bundle-format.md). World frame = Unity's: X east, Y up, Z north, meters.
    // Arrays that Unity's TerrainData takes are indexed [z row, x column], row 0 =
    // south, as SetHeights wants.

    /// <summary>The heightmap again in another encoding (manifest terrain.heightmap_copies):
    /// "png16" (the RAW's codes, 16-bit grayscale, top row north) or "exr32f" (world
    /// heights in meters, one float channel R, top row north).</summary>
    public sealed class HeightmapCopyInfo
    {
        public string Path, Encoding;
        public int Resolution;
    }

    public sealed class TerrainLayerInfo
    {
        public string Name, Category, Albedo, Normal;
        public float[] TileSize = new float[2], TileOffset = new float[2];
        public float NormalScale = 1f, Metallic, Smoothness;
    }

    public sealed class DetailInfo
    {
        public string Name, Category, RenderMode, Texture, Asset, DensityPath;
        public int Resolution, MaxPerCell;
        public float MinWidth, MaxWidth, MinHeight, MaxHeight, NoiseSpread;
        public float[] HealthyColor = new float[3], DryColor = new float[3];
    }

    public sealed class TreePrototypeInfo
    {
        public string Id, Asset;
        public float BendFactor;
    }

    public sealed class WaterInfo
    {
        public string Id;
        public float Level;
        public float[][] Outline; // [x, z] points, counter-clockwise from above
        public float[] Color = new float[3];
    }

    public sealed class AssetInfo
    {
        public string Id, Path, Category;
        public float[] BoundsMin = new float[3], BoundsMax = new float[3];
    }

    /// <summary>One tile of a world (format 1.1, manifest terrain.tiles): I counts east, J north, from 0.</summary>
    public sealed class TileInfo
    {
        public int I, J;
        public float[] Position = new float[3]; // south-west bottom corner
        public string HeightmapPath;
        public int HeightmapResolution;
        public List<string> SplatmapPaths = new List<string>();
        public List<string> DetailNames = new List<string>(), DetailPaths = new List<string>();
        public string RecordPath => $"tiles/{I}_{J}/tile.json";
    }

    public sealed class PrefabInfo
    {
        public int[] Tile; // [i, j] in a world, null in a single-terrain bundle
        public string Id, Asset, Category, Source;
        public float[] Position = new float[3], Rotation = new float[4], Scale = new float[3];
        public float[][] Footprint;
    }

    public sealed class TreeInfo
    {
        public int[] Tile; // [i, j] in a world, null in a single-terrain bundle
        public string Prototype;
        public float[] Position = new float[3], Color = new float[3];
        public float WidthScale, HeightScale, RotationRad;
    }

    /// <summary>
    /// A validated bundle: its manifest and placements, and decoders for its arrays. A
    /// tiled world (IsWorld) has Tiles instead of one heightmap and splat set; Tile(t)
    /// is tile t as a one-terrain bundle (its position, size and files, the trees and
    /// prefabs it holds), which every single-terrain reader and builder takes.
    /// </summary>
    public sealed class Bundle
    {
        public string Root;
        public string Format = "sketch2scene.bundle/1";
        public string GeneratorName, GeneratorVersion;
        public int[] TileCount = { 1, 1 }; // [N east, M north]
        public float[] TileSize = new float[2]; // [x, z] meters
        public int TileHeightmapResolution;
        public List<TileInfo> Tiles = new List<TileInfo>(); // j-major; empty in a single-terrain bundle
        public bool IsWorld => Tiles.Count > 0;
        public float[] Position = new float[3], Size = new float[3];
        public int HeightmapResolution, AlphamapResolution;
        public string HeightmapPath;
        public List<HeightmapCopyInfo> HeightmapCopies = new List<HeightmapCopyInfo>();
        public List<string> SplatmapPaths = new List<string>();
        public List<TerrainLayerInfo> Layers = new List<TerrainLayerInfo>();
        public List<DetailInfo> Details = new List<DetailInfo>();
        public List<TreePrototypeInfo> TreePrototypes = new List<TreePrototypeInfo>();
        public List<WaterInfo> Water = new List<WaterInfo>();
        public List<AssetInfo> Assets = new List<AssetInfo>();
        public List<PrefabInfo> Prefabs = new List<PrefabInfo>();
        public List<TreeInfo> Trees = new List<TreeInfo>();

        public string FullPath(string rel) => BundlePaths.Resolve(Root, rel);

        /// <summary>Tile (i, j) of a world, or null.</summary>
        public TileInfo TileAt(int i, int j) => Tiles.Find(t => t.I == i && t.J == j);

        /// <summary>
        /// World tile `tile` as a one-terrain bundle: the tile's position, its extent with
        /// the world's height range, its heightmap, splatmaps and detail maps, and the
        /// trees and prefabs whose tile it is (water stays with the world: empty here).
        /// </summary>
        public Bundle Tile(TileInfo tile)
        {
            var view = new Bundle
            {
                Root = Root, Format = Format, GeneratorName = GeneratorName, GeneratorVersion = GeneratorVersion,
                Position = (float[])tile.Position.Clone(), Size = new[] { TileSize[0], Size[1], TileSize[1] },
                HeightmapResolution = tile.HeightmapResolution, AlphamapResolution = AlphamapResolution,
                HeightmapPath = tile.HeightmapPath, SplatmapPaths = new List<string>(tile.SplatmapPaths),
                Layers = Layers, TreePrototypes = TreePrototypes, Assets = Assets,
            };
            foreach (var d in Details)
            {
                int k = tile.DetailNames.IndexOf(d.Name);
                view.Details.Add(new DetailInfo
                {
                    Name = d.Name, Category = d.Category, RenderMode = d.RenderMode, Texture = d.Texture, Asset = d.Asset,
                    DensityPath = k >= 0 ? tile.DetailPaths[k] : null, Resolution = d.Resolution, MaxPerCell = d.MaxPerCell,
                    MinWidth = d.MinWidth, MaxWidth = d.MaxWidth, MinHeight = d.MinHeight, MaxHeight = d.MaxHeight,
                    NoiseSpread = d.NoiseSpread, HealthyColor = d.HealthyColor, DryColor = d.DryColor,
                });
            }
            view.Prefabs.AddRange(Prefabs.FindAll(p => p.Tile != null && p.Tile[0] == tile.I && p.Tile[1] == tile.J));
            view.Trees.AddRange(Trees.FindAll(t => t.Tile != null && t.Tile[0] == tile.I && t.Tile[1] == tile.J));
            return view;
        }

        /// <summary>RAW16 codes (R x R), row 0 = south.</summary>
        public ushort[] ReadHeightCodes()
        {
            var data = File.ReadAllBytes(FullPath(HeightmapPath));
            int r = HeightmapResolution;
            if (data.LongLength != (long)r * r * 2) throw new InvalidDataException("heightmap size changed since validation");
            var codes = new ushort[r * r];
            for (int i = 0; i < codes.Length; i++) codes[i] = (ushort)(data[2 * i] | data[2 * i + 1] << 8);
            return codes;
        }

        /// <summary>Heights normalized 0..1 as TerrainData.SetHeights takes them: [z row, x column], row 0 = south.</summary>
        public float[,] ReadHeights()
        {
            var codes = ReadHeightCodes();
            int r = HeightmapResolution;
            var h = new float[r, r];
            for (int y = 0; y < r; y++)
                for (int x = 0; x < r; x++)
                    h[y, x] = codes[y * r + x] / 65535f;
            return h;
        }

        /// <summary>Splat weights as bytes [z row, x column, layer], row 0 = south (PNG rows flipped).</summary>
        public byte[,,] ReadSplatBytes()
        {
            int a = AlphamapResolution, n = Layers.Count;
            var w = new byte[a, a, n];
            for (int k = 0; k < SplatmapPaths.Count; k++)
            {
                var png = Png.Decode(File.ReadAllBytes(FullPath(SplatmapPaths[k])), (long)a * a);
                if (png.Width != a || png.Height != a || png.Channels != 4) throw new InvalidDataException("splatmap changed since validation");
                for (int row = 0; row < a; row++)
                {
                    int y = a - 1 - row; // PNG top row = north edge
                    for (int x = 0; x < a; x++)
                        for (int c = 0; c < 4 && 4 * k + c < n; c++)
                            w[y, x, 4 * k + c] = png.Pixels[((long)row * a + x) * 4 + c];
                }
            }
            return w;
        }

        /// <summary>Alphamaps as TerrainData.SetAlphamaps takes them: [z row, x column, layer], 0..1.</summary>
        public float[,,] ReadAlphamaps()
        {
            var b = ReadSplatBytes();
            int a = AlphamapResolution, n = Layers.Count;
            var f = new float[a, a, n];
            for (int y = 0; y < a; y++)
                for (int x = 0; x < a; x++)
                    for (int l = 0; l < n; l++)
                        f[y, x, l] = b[y, x, l] / 255f;
            return f;
        }

        /// <summary>A detail layer as TerrainData.SetDetailLayer takes it: instance counts [z row, x column].</summary>
        public int[,] ReadDetailLayer(DetailInfo detail)
        {
            int d = detail.Resolution;
            var png = Png.Decode(File.ReadAllBytes(FullPath(detail.DensityPath)), (long)d * d);
            if (png.Width != d || png.Height != d || png.Channels != 1) throw new InvalidDataException("density map changed since validation");
            var m = new int[d, d];
            for (int row = 0; row < d; row++)
                for (int x = 0; x < d; x++)
                    m[d - 1 - row, x] = png.Pixels[(long)row * d + x];
            return m;
        }

        /// <summary>A tree position normalized to the terrain (TreeInstance.position): each axis 0..1.</summary>
        public float[] NormalizedTreePosition(TreeInfo tree)
        {
            return new[]
            {
                (tree.Position[0] - Position[0]) / Size[0],
                (tree.Position[1] - Position[1]) / Size[1],
                (tree.Position[2] - Position[2]) / Size[2],
            };
        }
    }

    /// <summary>Path safety: never read outside the bundle, never write outside the target folder.</summary>
    public static class BundlePaths
    {
        /// <summary>Why a bundle-relative path is unsafe, or null when it is safe.</summary>
        public static string UnsafeReason(string rel)
        {
            if (string.IsNullOrEmpty(rel)) return "empty path";
            if (rel.IndexOf('\\') >= 0) return "backslash in path";
            if (rel.StartsWith("/", StringComparison.Ordinal)) return "absolute path";
            if (rel.Length >= 2 && rel[1] == ':' && char.IsLetter(rel[0])) return "drive letter";
            if (rel.IndexOf('\0') >= 0) return "NUL byte in path";
            foreach (var part in rel.Split('/'))
            {
                if (part == "..") return "'..' component";
                if (part.Length == 0 || part == ".") return "empty or '.' component";
            }
            return null;
        }

        /// <summary>The absolute path of a safe relative path under root (throws otherwise).</summary>
        public static string Resolve(string root, string rel)
        {
            var reason = UnsafeReason(rel);
            if (reason != null) throw new UnauthorizedAccessException($"unsafe path '{rel}': {reason}");
            var full = Path.GetFullPath(Path.Combine(root, rel.Replace('/', Path.DirectorySeparatorChar)));
            var rootFull = Path.GetFullPath(root).TrimEnd(Path.DirectorySeparatorChar) + Path.DirectorySeparatorChar;
            if (!full.StartsWith(rootFull, StringComparison.Ordinal)) throw new UnauthorizedAccessException($"path '{rel}' leaves '{root}'");
            return full;
        }

        /// <summary>True when any component of rel under root is a symbolic link (reparse point).</summary>
        public static bool ThroughLink(string root, string rel)
        {
            var current = root;
            foreach (var part in rel.Split('/'))
            {
                current = Path.Combine(current, part);
                if (!File.Exists(current) && !Directory.Exists(current)) return false;
                if ((File.GetAttributes(current) & FileAttributes.ReparsePoint) != 0) return true;
            }
            return false;
        }

        /// <summary>
        /// A path for writing an imported file: inside targetFolder (e.g. "Assets/Sketch2Scene/Island"),
        /// named after the bundle-relative path. Throws for anything that would escape.
        /// </summary>
        public static string ImportTarget(string targetFolder, string rel)
        {
            if (!(targetFolder == "Assets" || targetFolder.StartsWith("Assets/", StringComparison.Ordinal)) || UnsafeReason(targetFolder) != null)
                throw new UnauthorizedAccessException($"import folder '{targetFolder}' is not inside Assets/");
            var reason = UnsafeReason(rel);
            if (reason != null) throw new UnauthorizedAccessException($"unsafe path '{rel}': {reason}");
            return targetFolder + "/" + rel;
        }
    }
}

namespace Sketch2Scene.Core
{
    /// <summary>sRGB colours 0..1 -> bytes, rounded to the nearest as Unity's Color -> Color32 conversion does.</summary>
    public static class ColorBytes
    {
        /// <summary>round(clamp01(v) * 255), as UnityEngine.Color32's implicit conversion (Mathf.Round = Math.Round).</summary>
        public static byte FromUnit(float v)
        {
            float c = v < 0f ? 0f : v > 1f ? 1f : v;
            return (byte)Math.Round(c * 255f);
        }

        /// <summary>The three bytes of an [r, g, b] colour.</summary>
        public static byte[] FromRgb(float[] rgb) => new[] { FromUnit(rgb[0]), FromUnit(rgb[1]), FromUnit(rgb[2]) };
    }
}
