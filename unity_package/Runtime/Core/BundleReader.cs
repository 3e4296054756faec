using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Security.Cryptography;
using System.Text;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// Reads and validates a bundle with the rules and error codes of
    /// `sketch2scene validate`: every problem is collected with its file and JSON
    /// pointer; sizes are checked before anything large is read or allocated.
    /// </summary>
    public static partial class BundleReader
    {
        public const string Format = "sketch2scene.bundle/1";
        public const string PlacementsFormat = "sketch2scene.placements/1";
        /// <summary>A tiled world (docs/bundle-format.md, Tiled worlds).</summary>
        public const string WorldFormat = "sketch2scene.bundle/1.1";
        public const string WorldPlacementsFormat = "sketch2scene.placements/1.1";
        /// <summary>A placement on a shared tile edge may name either tile within this distance.</summary>
        public const double TileEdgeToleranceM = 1e-3;
        /// <summary>Splat continuity (S2S-W070): a jump across an edge above this factor times the tiles' own neighbour differences, plus the margin.</summary>
        public const double SplatJumpFactor = 2.0, SplatJumpMargin = 4.0;
        public const int MaxHeightmapResolution = 4097;
        public const int MaxAlphamapResolution = 4096;
        public const long MaxFileBytes = 16L * 1024 * 1024 * 1024;
        public const double PlacementToleranceM = 0.5;

        /// <summary>Validate and load; throws BundleException listing every error.</summary>
        public static Bundle Open(string root)
        {
            var problems = new List<Problem>();
            var bundle = Read(root, problems);
            var errors = problems.Where(p => p.IsError).ToList();
            if (errors.Count > 0) throw new BundleException(errors);
            return bundle;
        }

        /// <summary>Every problem of the bundle (empty when valid).</summary>
        public static List<Problem> Validate(string root)
        {
            var problems = new List<Problem>();
            Read(root, problems);
            return problems;
        }

        static readonly Lazy<JsonSchema> ManifestSchema = new Lazy<JsonSchema>(() => new JsonSchema(BundleSchemas.Manifest));
        static readonly Lazy<JsonSchema> PlacementsSchema = new Lazy<JsonSchema>(() => new JsonSchema(BundleSchemas.Placements));
        const int MaxSchemaProblems = 200;

        /// <summary>
        /// The code of a manifest schema violation, as compiler/sketch2scene/validate/rules.py
        /// gives it: limits are DeclaredSizeTooLarge, the terrain size TerrainSize, a name
        /// or path that breaks its pattern and is an unsafe path UnsafePath, the rest
        /// SchemaViolation.
        /// </summary>
        public static string ManifestSchemaCode(SchemaError e)
        {
            if (e.Keyword == "maximum" || e.Keyword == "maxItems" || e.Keyword == "maxProperties" || e.Keyword == "maxLength")
                return ErrorCodes.DeclaredSizeTooLarge;
            if (e.Path.Count >= 2 && Equals(e.Path[0], "terrain") && Equals(e.Path[1], "size")) return ErrorCodes.TerrainSize;
            if ((e.Keyword == "pattern" || e.Keyword == "propertyNames") && e.Instance.Type == JTokenType.String
                && BundlePaths.UnsafeReason((string)e.Instance) != null)
                return ErrorCodes.UnsafePath;
            return ErrorCodes.SchemaViolation;
        }

        /// <summary>Placements' schema violations are all SchemaViolation (as in Python).</summary>
        public static string PlacementsSchemaCode(SchemaError e) => ErrorCodes.SchemaViolation;

        /// <summary>Adds every violation (at most 200, ordered by location) with its code; true when there was one.</summary>
        static bool SchemaProblems(JsonSchema schema, JToken doc, string file, Func<SchemaError, string> code, List<Problem> problems)
        {
            var errors = schema.Validate(doc)
                .OrderBy(e => e.Path.Select(p => Convert.ToString(p, System.Globalization.CultureInfo.InvariantCulture)).ToArray(), PathOrder.Instance)
                .ThenBy(e => e.Message, StringComparer.Ordinal)
                .Take(MaxSchemaProblems).ToList();
            foreach (var e in errors) problems.Add(new Problem(code(e), e.Message, file, e.Pointer));
            return errors.Count > 0;
        }

        /// <summary>Locations compared segment by segment, as Python sorts lists of strings.</summary>
        sealed class PathOrder : IComparer<string[]>
        {
            public static readonly PathOrder Instance = new PathOrder();
            public int Compare(string[] a, string[] b)
            {
                for (int i = 0; i < Math.Min(a.Length, b.Length); i++)
                {
                    int c = string.CompareOrdinal(a[i], b[i]);
                    if (c != 0) return c;
                }
                return a.Length.CompareTo(b.Length);
            }
        }

        sealed class Ctx
        {
            public string Root;
            public List<Problem> Problems;
            public JObject Files;
            public readonly HashSet<string> Bad = new HashSet<string>();
            public readonly Dictionary<string, byte[]> Bytes = new Dictionary<string, byte[]>();
            public void Add(string code, string message, string file = null, string pointer = null) => Problems.Add(new Problem(code, message, file, pointer));
            public byte[] Get(string rel) => rel != null && !Bad.Contains(rel) && Bytes.TryGetValue(rel, out var b) ? b : null;
        }

        static Bundle Read(string root, List<Problem> problems)
        {
            var ctx = new Ctx { Root = root, Problems = problems };
            var manifestPath = Path.Combine(root, "manifest.json");
            if (Directory.Exists(root) && Directory.Exists(manifestPath) && (File.GetAttributes(manifestPath) & FileAttributes.ReparsePoint) == 0)
            {
                ctx.Add(ErrorCodes.NotRegularFile, "manifest.json is a folder, not a regular file; it was not opened", "manifest.json");
                return null;
            }
            if (!Directory.Exists(root) || !File.Exists(manifestPath))
            {
                ctx.Add(ErrorCodes.ManifestMissing, "manifest.json is missing", "manifest.json");
                return null;
            }
            if ((File.GetAttributes(manifestPath) & FileAttributes.ReparsePoint) != 0)
            {
                ctx.Add(ErrorCodes.SymlinkEscape, "manifest.json is a symbolic link", "manifest.json");
                return null;
            }
            var manifestKind = FileKind.NotRegular(manifestPath);
            if (manifestKind != null)
            {
                // A FIFO would block the read, /dev/zero never end: refused before opening.
                ctx.Add(ErrorCodes.NotRegularFile, $"manifest.json is {manifestKind}, not a regular file; it was not opened", "manifest.json");
                return null;
            }
            if (new FileInfo(manifestPath).Length > StrictJson.MaxBytes)
            {
                ctx.Add(ErrorCodes.DeclaredSizeTooLarge, "manifest.json too large", "manifest.json");
                return null;
            }
            var m = StrictJson.Parse(File.ReadAllBytes(manifestPath), "manifest.json", ErrorCodes.ManifestNotJson, problems) as JObject;
            if (m == null)
            {
                if (problems.Count == 0) ctx.Add(ErrorCodes.SchemaViolation, "manifest is not a JSON object", "manifest.json", "/");
                return null;
            }
            var format = m["format"]?.Type == JTokenType.String ? (string)m["format"] : null;
            if (format != null && format != Format && format != WorldFormat && format.StartsWith("sketch2scene.bundle/", StringComparison.Ordinal))
            {
                ctx.Add(ErrorCodes.UnsupportedFormat, $"unsupported bundle format version '{format}', expected '{Format}' or '{WorldFormat}'", "manifest.json", "/format");
                return null;
            }
            // The JSON Schema first, as the Python validator: nothing else is checked
            // (and no name becomes an asset path) while the manifest breaks it.
            if (SchemaProblems(ManifestSchema.Value, m, "manifest.json", ManifestSchemaCode, problems)) return null;
            var b = new Bundle { Root = root, Format = format };
            var s = new Shape(ctx, "manifest.json");
            ParseManifest(m, b, s);
            if (problems.Any(p => p.IsError)) return null;
            ctx.Files = (JObject)m["files"];
            CheckFiles(ctx, b, m);
            if (b.IsWorld) CheckWorld(ctx, b);
            else CheckTerrain(ctx, b);
            CheckDetails(ctx, b);
            CheckWater(ctx, b);
            CheckAssets(ctx, b);
            CheckPlacements(ctx, b, (string)m["placements"]);
            var report = (string)m["report"];
            var rb = ctx.Get(report);
            if (rb != null) StrictJson.Parse(rb, report, ErrorCodes.ManifestNotJson, problems);
            return b;
        }

        // ------------------------------------------------------------------ structure

        /// <summary>Typed field access that records a schema problem instead of throwing.</summary>
        sealed class Shape
        {
            readonly Ctx ctx;
            readonly string file;
            public Shape(Ctx ctx, string file) { this.ctx = ctx; this.file = file; }

            public void Add(string code, string message, string ptr) => ctx.Add(code, message, file, ptr);

            public JToken Field(JToken o, string key, string ptr, JTokenType type)
            {
                var v = o is JObject jo ? jo[key] : null;
                // A number where a number is wanted; 33.0 is an integer, as in JSON Schema.
                bool ok = v != null && (v.Type == type || (type == JTokenType.Float && v.Type == JTokenType.Integer)
                                        || (type == JTokenType.Integer && v.Type == JTokenType.Float && Math.Floor((double)v) == (double)v));
                if (!ok)
                {
                    ctx.Add(ErrorCodes.SchemaViolation, $"'{key}' is missing or not {type.ToString().ToLowerInvariant()}", file, ptr + "/" + key);
                    return null;
                }
                return v;
            }

            public string Str(JToken o, string key, string ptr) => (string)Field(o, key, ptr, JTokenType.String);

            public string Path(JToken o, string key, string ptr)
            {
                var p = Str(o, key, ptr);
                if (p != null && BundlePaths.UnsafeReason(p) != null)
                {
                    ctx.Add(ErrorCodes.UnsafePath, $"unsafe path ({BundlePaths.UnsafeReason(p)}): '{p}'", file, ptr + "/" + key);
                    return null;
                }
                return p;
            }

            public float Num(JToken o, string key, string ptr)
            {
                var v = Field(o, key, ptr, JTokenType.Float);
                return v == null ? 0f : (float)(double)v;
            }

            public int Int(JToken o, string key, string ptr, long max)
            {
                var v = Field(o, key, ptr, JTokenType.Integer);
                if (v == null) return 0;
                long n = (long)v;
                if (n > max)
                {
                    ctx.Add(ErrorCodes.DeclaredSizeTooLarge, $"'{key}' = {n} exceeds {max}; nothing was allocated", file, ptr + "/" + key);
                    return 0;
                }
                return (int)n;
            }

            public float[] Vec(JToken o, string key, string ptr, int n)
            {
                var a = Field(o, key, ptr, JTokenType.Array) as JArray;
                var r = new float[n];
                if (a == null) return r;
                if (a.Count != n || a.Any(t => t.Type != JTokenType.Float && t.Type != JTokenType.Integer))
                {
                    ctx.Add(ErrorCodes.SchemaViolation, $"'{key}' must be {n} numbers", file, ptr + "/" + key);
                    return r;
                }
                for (int i = 0; i < n; i++) r[i] = (float)(double)a[i];
                return r;
            }

            public JArray Arr(JToken o, string key, string ptr, long maxItems)
            {
                var a = Field(o, key, ptr, JTokenType.Array) as JArray;
                if (a != null && a.Count > maxItems)
                {
                    ctx.Add(ErrorCodes.DeclaredSizeTooLarge, $"'{key}' has {a.Count} items, more than {maxItems}", file, ptr + "/" + key);
                    return null;
                }
                return a;
            }
        }

        static void ParseManifest(JObject m, Bundle b, Shape s)
        {
            var gen = s.Field(m, "generator", "", JTokenType.Object);
            if (gen != null) { b.GeneratorName = s.Str(gen, "name", "/generator"); b.GeneratorVersion = s.Str(gen, "version", "/generator"); }
            s.Field(m, "coordinate_system", "", JTokenType.Object);
            var t = s.Field(m, "terrain", "", JTokenType.Object);
            if (t != null)
            {
                b.Position = s.Vec(t, "position", "/terrain", 3);
                b.Size = s.Vec(t, "size", "/terrain", 3);
                var hm = t["heightmap"] != null || t["tiles"] == null ? s.Field(t, "heightmap", "/terrain", JTokenType.Object) : null;
                if (hm != null)
                {
                    b.HeightmapPath = s.Path(hm, "path", "/terrain/heightmap");
                    b.HeightmapResolution = s.Int(hm, "resolution", "/terrain/heightmap", MaxHeightmapResolution);
                    if (s.Str(hm, "encoding", "/terrain/heightmap") is string enc && enc != "r16le")
                        s.Add(ErrorCodes.SchemaViolation, $"heightmap encoding '{enc}' is not r16le", "/terrain/heightmap/encoding");
                }
                if (t["heightmap_copies"] != null)
                {
                    var copies = s.Arr(t, "heightmap_copies", "/terrain", 2);
                    if (copies != null)
                        for (int k = 0; k < copies.Count; k++)
                        {
                            var p = $"/terrain/heightmap_copies/{k}";
                            b.HeightmapCopies.Add(new HeightmapCopyInfo
                            {
                                Path = s.Path(copies[k], "path", p), Encoding = s.Str(copies[k], "encoding", p),
                                Resolution = s.Int(copies[k], "resolution", p, MaxHeightmapResolution),
                            });
                        }
                }
                b.AlphamapResolution = s.Int(t, "alphamap_resolution", "/terrain", MaxAlphamapResolution);
                var maps = t["splatmaps"] != null || t["tiles"] == null ? s.Arr(t, "splatmaps", "/terrain", 8) : null;
                if (maps != null)
                    for (int k = 0; k < maps.Count; k++) b.SplatmapPaths.Add(s.Path(maps[k], "path", $"/terrain/splatmaps/{k}"));
                if (t["tiles"] != null) ParseTiles(t, b, s);
                var layers = s.Arr(t, "layers", "/terrain", 32);
                if (layers != null)
                    for (int k = 0; k < layers.Count; k++)
                    {
                        var l = layers[k];
                        var p = $"/terrain/layers/{k}";
                        var info = new TerrainLayerInfo
                        {
                            Name = s.Str(l, "name", p), Category = s.Str(l, "category", p), Albedo = s.Path(l, "albedo", p),
                            TileSize = s.Vec(l, "tile_size", p, 2), TileOffset = s.Vec(l, "tile_offset", p, 2),
                            Metallic = s.Num(l, "metallic", p), Smoothness = s.Num(l, "smoothness", p),
                        };
                        if (l["normal"] != null) { info.Normal = s.Path(l, "normal", p); info.NormalScale = l["normal_scale"] != null ? s.Num(l, "normal_scale", p) : 1f; }
                        b.Layers.Add(info);
                    }
            }
            var details = s.Arr(m, "details", "", 64);
            if (details != null)
                for (int k = 0; k < details.Count; k++)
                {
                    var d = details[k];
                    var p = $"/details/{k}";
                    var dens = s.Field(d, "density", p, JTokenType.Object);
                    var info = new DetailInfo
                    {
                        Name = s.Str(d, "name", p), Category = s.Str(d, "category", p), RenderMode = s.Str(d, "render_mode", p),
                        MinWidth = s.Num(d, "min_width", p), MaxWidth = s.Num(d, "max_width", p),
                        MinHeight = s.Num(d, "min_height", p), MaxHeight = s.Num(d, "max_height", p),
                        HealthyColor = s.Vec(d, "healthy_color", p, 3), DryColor = s.Vec(d, "dry_color", p, 3),
                        NoiseSpread = s.Num(d, "noise_spread", p),
                    };
                    if (dens != null)
                    {
                        if (dens["path"] != null || !b.IsWorld) info.DensityPath = s.Path(dens, "path", p + "/density");
                        info.Resolution = s.Int(dens, "resolution", p + "/density", 4096);
                        info.MaxPerCell = s.Int(dens, "max_per_cell", p + "/density", 255);
                    }
                    if (d["texture"] != null) info.Texture = s.Path(d, "texture", p);
                    if (d["asset"] != null) info.Asset = s.Str(d, "asset", p);
                    b.Details.Add(info);
                }
            var trees = s.Field(m, "trees", "", JTokenType.Object);
            var protos = trees != null ? s.Arr(trees, "prototypes", "/trees", 256) : null;
            if (protos != null)
                for (int k = 0; k < protos.Count; k++)
                    b.TreePrototypes.Add(new TreePrototypeInfo { Id = s.Str(protos[k], "id", $"/trees/prototypes/{k}"), Asset = s.Str(protos[k], "asset", $"/trees/prototypes/{k}"), BendFactor = s.Num(protos[k], "bend_factor", $"/trees/prototypes/{k}") });
            var water = s.Arr(m, "water", "", 4096);
            if (water != null)
                for (int k = 0; k < water.Count; k++)
                {
                    var w = water[k];
                    var p = $"/water/{k}";
                    var outline = s.Arr(w, "outline", p, 100000);
                    b.Water.Add(new WaterInfo
                    {
                        Id = s.Str(w, "id", p), Level = s.Num(w, "level", p), Color = s.Vec(w, "color", p, 3),
                        Outline = outline == null ? new float[0][] : outline.Select((pt, i) => s.Vec(new JObject { ["pt"] = pt }, "pt", $"{p}/outline/{i}", 2)).ToArray(),
                    });
                }
            var assets = s.Arr(m, "assets", "", 100000);
            if (assets != null)
                for (int k = 0; k < assets.Count; k++)
                {
                    var a = assets[k];
                    var p = $"/assets/{k}";
                    var bounds = s.Field(a, "bounds", p, JTokenType.Object);
                    b.Assets.Add(new AssetInfo
                    {
                        Id = s.Str(a, "id", p), Path = s.Path(a, "path", p), Category = s.Str(a, "category", p),
                        BoundsMin = bounds != null ? s.Vec(bounds, "min", p + "/bounds", 3) : new float[3],
                        BoundsMax = bounds != null ? s.Vec(bounds, "max", p + "/bounds", 3) : new float[3],
                    });
                }
            s.Path(m, "placements", "");
            s.Path(m, "report", "");
        }

        static void ParseTiles(JToken t, Bundle b, Shape s)
        {
            var grid = s.Field(t, "tile_grid", "/terrain", JTokenType.Object);
            if (grid != null)
            {
                var count = s.Field(grid, "count", "/terrain/tile_grid", JTokenType.Array) as JArray;
                if (count != null && count.Count == 2) b.TileCount = new[] { (int)(double)count[0], (int)(double)count[1] };
                b.TileSize = s.Vec(grid, "tile_size", "/terrain/tile_grid", 2);
                b.TileHeightmapResolution = s.Int(grid, "heightmap_resolution", "/terrain/tile_grid", MaxHeightmapResolution);
            }
            var tiles = s.Arr(t, "tiles", "/terrain", 65536);
            if (tiles == null) return;
            for (int k = 0; k < tiles.Count; k++)
            {
                var e = tiles[k];
                var p = $"/terrain/tiles/{k}";
                var index = s.Field(e, "index", p, JTokenType.Array) as JArray;
                var hm = s.Field(e, "heightmap", p, JTokenType.Object);
                var info = new TileInfo
                {
                    I = index != null && index.Count == 2 ? (int)(double)index[0] : -1,
                    J = index != null && index.Count == 2 ? (int)(double)index[1] : -1,
                    Position = s.Vec(e, "position", p, 3),
                    HeightmapPath = hm != null ? s.Path(hm, "path", p + "/heightmap") : null,
                    HeightmapResolution = hm != null ? s.Int(hm, "resolution", p + "/heightmap", MaxHeightmapResolution) : 0,
                };
                var maps = s.Arr(e, "splatmaps", p, 8);
                if (maps != null)
                    for (int q = 0; q < maps.Count; q++) info.SplatmapPaths.Add(s.Path(maps[q], "path", $"{p}/splatmaps/{q}"));
                var details = s.Arr(e, "details", p, 64);
                if (details != null)
                    for (int q = 0; q < details.Count; q++)
                    {
                        info.DetailNames.Add(s.Str(details[q], "name", $"{p}/details/{q}"));
                        info.DetailPaths.Add(s.Path(details[q], "path", $"{p}/details/{q}"));
                    }
                b.Tiles.Add(info);
            }
        }

        // ------------------------------------------------------------------ files

        static IEnumerable<KeyValuePair<string, string>> Referenced(Bundle b, JObject m)
        {
            if (b.HeightmapPath != null) yield return new KeyValuePair<string, string>(b.HeightmapPath, "/terrain/heightmap/path");
            for (int n = 0; n < b.Tiles.Count; n++)
            {
                var t = b.Tiles[n];
                yield return new KeyValuePair<string, string>(t.HeightmapPath, $"/terrain/tiles/{n}/heightmap/path");
                for (int k = 0; k < t.SplatmapPaths.Count; k++) yield return new KeyValuePair<string, string>(t.SplatmapPaths[k], $"/terrain/tiles/{n}/splatmaps/{k}/path");
                for (int k = 0; k < t.DetailPaths.Count; k++) yield return new KeyValuePair<string, string>(t.DetailPaths[k], $"/terrain/tiles/{n}/details/{k}/path");
            }
            for (int k = 0; k < b.HeightmapCopies.Count; k++)
                yield return new KeyValuePair<string, string>(b.HeightmapCopies[k].Path, $"/terrain/heightmap_copies/{k}/path");
            for (int k = 0; k < b.SplatmapPaths.Count; k++) yield return new KeyValuePair<string, string>(b.SplatmapPaths[k], $"/terrain/splatmaps/{k}/path");
            for (int k = 0; k < b.Layers.Count; k++)
            {
                yield return new KeyValuePair<string, string>(b.Layers[k].Albedo, $"/terrain/layers/{k}/albedo");
                if (b.Layers[k].Normal != null) yield return new KeyValuePair<string, string>(b.Layers[k].Normal, $"/terrain/layers/{k}/normal");
            }
            for (int k = 0; k < b.Details.Count; k++)
            {
                if (b.Details[k].DensityPath != null) yield return new KeyValuePair<string, string>(b.Details[k].DensityPath, $"/details/{k}/density/path");
                if (b.Details[k].Texture != null) yield return new KeyValuePair<string, string>(b.Details[k].Texture, $"/details/{k}/texture");
            }
            for (int k = 0; k < b.Assets.Count; k++) yield return new KeyValuePair<string, string>(b.Assets[k].Path, $"/assets/{k}/path");
            yield return new KeyValuePair<string, string>((string)m["placements"], "/placements");
            yield return new KeyValuePair<string, string>((string)m["report"], "/report");
        }

        static bool CheckPath(Ctx ctx, string rel, string ptr)
        {
            // Paths the schema's pattern lets through but that are still unsafe ("./a", "a//b", "a/").
            var reason = BundlePaths.UnsafeReason(rel);
            if (reason != null)
            {
                ctx.Add(ErrorCodes.UnsafePath, $"unsafe path ({reason}): '{rel}'", "manifest.json", ptr);
                return false;
            }
            if (BundlePaths.ThroughLink(ctx.Root, rel))
            {
                ctx.Add(ErrorCodes.SymlinkEscape, "path goes through a symbolic link", rel, ptr);
                return false;
            }
            var full = Path.Combine(ctx.Root, rel.Replace('/', Path.DirectorySeparatorChar));
            if (!File.Exists(full) && !Directory.Exists(full))
            {
                ctx.Add(ErrorCodes.FileMissing, "file does not exist", rel, ptr);
                return false;
            }
            var kind = FileKind.NotRegular(full);
            if (kind != null)
            {
                ctx.Add(ErrorCodes.NotRegularFile, $"path is {kind}, not a regular file; it was not opened", rel, ptr);
                return false;
            }
            if (ctx.Files[rel] == null)
            {
                ctx.Add(ErrorCodes.FileNotListed, "file is not listed in manifest.files", rel, ptr);
                return false;
            }
            return true;
        }

        static void CheckFiles(Ctx ctx, Bundle b, JObject m)
        {
            foreach (var f in ctx.Files.Properties())
                if (!CheckPath(ctx, f.Name, "/files/" + f.Name.Replace("~", "~0").Replace("/", "~1"))) ctx.Bad.Add(f.Name);
            foreach (var item in Referenced(b, m))
                if (item.Key != null && !ctx.Bad.Contains(item.Key) && !CheckPath(ctx, item.Key, item.Value)) ctx.Bad.Add(item.Key);
            using (var sha = SHA256.Create())
                foreach (var f in ctx.Files.Properties().OrderBy(p => p.Name, StringComparer.Ordinal))
                {
                    if (ctx.Bad.Contains(f.Name)) continue;
                    var full = Path.Combine(ctx.Root, f.Name.Replace('/', Path.DirectorySeparatorChar));
                    long size = new FileInfo(full).Length, expected = (long)f.Value["bytes"];
                    if (size != expected)
                    {
                        ctx.Add(ErrorCodes.SizeMismatch, $"byte count {size} differs from manifest.files ({expected})", f.Name);
                        ctx.Bad.Add(f.Name);
                        continue;
                    }
                    if (size > MaxFileBytes)
                    {
                        ctx.Add(ErrorCodes.DeclaredSizeTooLarge, "file too large", f.Name);
                        ctx.Bad.Add(f.Name);
                        continue;
                    }
                    var data = File.ReadAllBytes(full);
                    var digest = BitConverter.ToString(sha.ComputeHash(data)).Replace("-", "").ToLowerInvariant();
                    if (digest != (string)f.Value["sha256"])
                    {
                        ctx.Add(ErrorCodes.HashMismatch, "sha256 differs from manifest.files", f.Name);
                        ctx.Bad.Add(f.Name);
                        continue;
                    }
                    ctx.Bytes[f.Name] = data;
                }
            var listed = new HashSet<string>(ctx.Files.Properties().Select(p => p.Name)) { "manifest.json" };
            var folders = new HashSet<string>();
            var files = new List<string>();
            WalkFolder(ctx, folders, files);
            foreach (var rel in files.OrderBy(x => x, StringComparer.Ordinal))
                if (!listed.Contains(rel) && !IsUnityMeta(rel, listed, folders))
                    ctx.Add(ErrorCodes.FileUnlisted, "file in the bundle folder is not listed in manifest.files", rel);
        }

        public const int MaxFolderDepth = 32;
        public const int MaxFolderEntries = 100000;

        /// <summary>
        /// The bundle folder's folders and regular files, without following links and
        /// without recursion: a link anywhere is SymlinkEscape, a FIFO, device or socket
        /// NotRegularFile, more than MaxFolderDepth levels or MaxFolderEntries entries
        /// FolderTooDeep (as `sketch2scene validate`).
        /// </summary>
        static void WalkFolder(Ctx ctx, HashSet<string> folders, List<string> files)
        {
            var stack = new Stack<KeyValuePair<string, int>>();
            stack.Push(new KeyValuePair<string, int>("", 0));
            int seen = 0;
            while (stack.Count > 0)
            {
                var item = stack.Pop();
                var here = item.Key == "" ? ctx.Root : Path.Combine(ctx.Root, item.Key.Replace('/', Path.DirectorySeparatorChar));
                string[] entries;
                try { entries = Directory.GetFileSystemEntries(here); }
                catch (Exception e) when (e is IOException || e is UnauthorizedAccessException)
                {
                    ctx.Add(ErrorCodes.FileMissing, $"folder cannot be listed: {e.Message}", item.Key == "" ? "." : item.Key);
                    continue;
                }
                Array.Sort(entries, StringComparer.Ordinal);
                foreach (var full in entries)
                {
                    if (++seen > MaxFolderEntries)
                    {
                        ctx.Add(ErrorCodes.FolderTooDeep, $"the bundle folder holds more than {MaxFolderEntries} entries");
                        return;
                    }
                    var rel = (item.Key == "" ? "" : item.Key + "/") + Path.GetFileName(full);
                    FileAttributes attrs;
                    try { attrs = File.GetAttributes(full); }
                    catch (Exception e) when (e is IOException || e is UnauthorizedAccessException) { continue; }
                    if ((attrs & FileAttributes.ReparsePoint) != 0)
                        ctx.Add(ErrorCodes.SymlinkEscape, "the bundle folder holds a symbolic link (bundles hold regular files only)", rel);
                    else if ((attrs & FileAttributes.Directory) != 0)
                    {
                        if (item.Value + 1 >= MaxFolderDepth)
                        {
                            ctx.Add(ErrorCodes.FolderTooDeep, $"the bundle folder is nested more than {MaxFolderDepth} levels", rel);
                            continue;
                        }
                        folders.Add(rel);
                        stack.Push(new KeyValuePair<string, int>(rel, item.Value + 1));
                    }
                    else if (FileKind.NotRegular(full) is string kind)
                        ctx.Add(ErrorCodes.NotRegularFile, $"the bundle folder holds {kind}", rel);
                    else
                        files.Add(rel);
                }
            }
        }

        /// <summary>
        /// A `.meta` file Unity wrote beside a bundle file or folder (a bundle under
        /// Assets/ gets one for each): not part of the bundle, ignored. Any other
        /// unlisted file, a `.meta` beside nothing included, is still reported.
        /// </summary>
        public static bool IsUnityMeta(string rel, ICollection<string> listed, ICollection<string> folders)
        {
            if (!rel.EndsWith(UnityMetaSuffix, StringComparison.Ordinal)) return false;
            var of = rel.Substring(0, rel.Length - UnityMetaSuffix.Length);
            return listed.Contains(of) || folders.Contains(of);
        }

        public const string UnityMetaSuffix = ".meta";

        // ------------------------------------------------------------------ terrain

        static bool IsPow2(long n) => n > 0 && (n & (n - 1)) == 0;

        static void CheckTerrain(Ctx ctx, Bundle b)
        {
            // Layer names become asset file names (<name>.terrainlayer), which Windows and
            // macOS compare without case.
            var layerNames = new HashSet<string>();
            for (int k = 0; k < b.Layers.Count; k++)
                if (!layerNames.Add(b.Layers[k].Name.ToLowerInvariant()))
                    ctx.Add(ErrorCodes.DuplicateId, $"layer name '{b.Layers[k].Name}' used twice (names are compared without case)", "manifest.json", $"/terrain/layers/{k}/name");
            int r = b.HeightmapResolution;
            if (r < 33 || !IsPow2(r - 1))
                ctx.Add(ErrorCodes.HeightmapResolution, $"heightmap resolution {r} is not 2^n+1 in 33..4097", "manifest.json", "/terrain/heightmap/resolution");
            var hm = ctx.Files[b.HeightmapPath];
            if (hm != null && (long)hm["bytes"] != (long)r * r * 2)
            {
                ctx.Add(ErrorCodes.HeightmapByteCount, $"heightmap RAW has {(long)hm["bytes"]} bytes, expected {(long)r * r * 2}", b.HeightmapPath);
                ctx.Bad.Add(b.HeightmapPath);
            }
            CheckHeightmapCopies(ctx, b);
            int a = b.AlphamapResolution;
            if (a < 16 || !IsPow2(a))
            {
                ctx.Add(ErrorCodes.SplatResolution, $"alphamap resolution {a} is not a power of two in 16..4096", "manifest.json", "/terrain/alphamap_resolution");
                return;
            }
            CheckSplatSet(ctx, b.SplatmapPaths, a, b.Layers.Count, "/terrain/splatmaps");
        }

        /// <summary>
        /// One terrain's splat set, as rules.py's check_splatmaps: ceil(L/4) maps, each an
        /// A x A 8-bit RGBA PNG, no weight in a channel without a layer, weights summing to
        /// 255. The weights [z row, x column, layer] (row 0 = south) when every check passed, else null.
        /// </summary>
        static byte[,,] CheckSplatSet(Ctx ctx, List<string> paths, int a, int nLayers, string pointer)
        {
            int expected = (nLayers + 3) / 4;
            if (paths.Count != expected)
            {
                ctx.Add(ErrorCodes.SplatCount, $"{paths.Count} splatmaps for {nLayers} layers, expected {expected}", "manifest.json", pointer);
                return null;
            }
            var total = new int[(long)a * a];
            var weights = new byte[a, a, nLayers];
            for (int k = 0; k < paths.Count; k++)
            {
                var rel = paths[k];
                var data = ctx.Get(rel);
                if (data == null) return null;
                int w, h, depth, color, interlace;
                try { Png.ReadHeader(data, out w, out h, out depth, out color, out interlace); }
                catch (InvalidDataException ex) { ctx.Add(ErrorCodes.SplatUnreadable, "not a readable PNG: " + ex.Message, rel); return null; }
                if (w != a || h != a) { ctx.Add(ErrorCodes.SplatResolution, $"splatmap is {w}x{h}, expected {a}x{a}", rel); return null; }
                if (color != 6 || depth != 8) { ctx.Add(ErrorCodes.SplatMode, $"splatmap is not 8-bit RGBA (color type {color}, depth {depth})", rel); return null; }
                PngImage png;
                try { png = Png.Decode(data, (long)a * a); }
                catch (Exception ex) when (ex is InvalidDataException || ex is IOException) { ctx.Add(ErrorCodes.SplatUnreadable, "PNG pixel data is corrupt: " + ex.Message, rel); return null; }
                int used = Math.Min(4, nLayers - 4 * k);
                bool reported = false;
                for (long i = 0; i < total.LongLength; i++)
                {
                    for (int c = 0; c < 4; c++)
                    {
                        int v = png.Pixels[i * 4 + c];
                        if (c < used)
                        {
                            total[i] += v;
                            weights[a - 1 - i / a, i % a, 4 * k + c] = (byte)v; // PNG top row = north
                        }
                        else if (v != 0 && !reported)
                        {
                            ctx.Add(ErrorCodes.SplatUnusedChannel, $"a channel with no layer carries weight at pixel ({i % a}, {i / a})", rel, $"pixel ({i % a}, {i / a})");
                            reported = true;
                        }
                    }
                }
            }
            long bad = 0, first = -1;
            for (long i = 0; i < total.LongLength; i++)
                if (total[i] != 255) { bad++; if (first < 0) first = i; }
            if (bad > 0)
            {
                ctx.Add(ErrorCodes.SplatSum, $"splat weights do not sum to 255 at {bad} texels; first at pixel ({first % a}, {first / a}) with {total[first]}",
                        paths[0], $"pixel ({first % a}, {first / a})");
                return null;
            }
            return weights;
        }

        /// <summary>
        /// Heightmap copies, as rules.py checks them: each encoding once, the heightmap's
        /// resolution, a 16-bit grayscale PNG holding the RAW's codes (decoded and compared),
        /// or a scanline EXR whose header has one FLOAT channel R and an R x R data window.
        /// (The EXR's compressed pixels are compared with the RAW by the Python validator
        /// only: the core carries no EXR decompressor.)
        /// </summary>
        static void CheckHeightmapCopies(Ctx ctx, Bundle b)
        {
            int r = b.HeightmapResolution;
            ushort[] codes = null;
            var raw = r >= 33 && IsPow2(r - 1) ? ctx.Get(b.HeightmapPath) : null;
            if (raw != null && raw.LongLength == (long)r * r * 2)
            {
                codes = new ushort[r * r];
                for (int i = 0; i < codes.Length; i++) codes[i] = (ushort)(raw[2 * i] | raw[2 * i + 1] << 8);
            }
            var seen = new HashSet<string>();
            for (int k = 0; k < b.HeightmapCopies.Count; k++)
            {
                var c = b.HeightmapCopies[k];
                var ptr = $"/terrain/heightmap_copies/{k}";
                if (c.Encoding == null) continue;
                if (!seen.Add(c.Encoding))
                {
                    ctx.Add(ErrorCodes.HeightmapCopyTwice, $"heightmap copy encoding '{c.Encoding}' listed twice", "manifest.json", ptr + "/encoding");
                    continue;
                }
                if (c.Resolution != r)
                {
                    ctx.Add(ErrorCodes.HeightmapCopySize, $"heightmap copy resolution {c.Resolution} differs from the heightmap's {r}", "manifest.json", ptr + "/resolution");
                    continue;
                }
                var data = ctx.Get(c.Path);
                if (data == null) continue;
                if (c.Encoding == "png16")
                {
                    int w, h, depth, color, interlace;
                    try { Png.ReadHeader(data, out w, out h, out depth, out color, out interlace); }
                    catch (InvalidDataException ex) { ctx.Add(ErrorCodes.HeightmapPng16, "not a readable PNG: " + ex.Message, c.Path); continue; }
                    if (w != r || h != r) { ctx.Add(ErrorCodes.HeightmapCopySize, $"heightmap copy is {w}x{h}, expected {r}x{r}", c.Path); continue; }
                    if (color != 0 || depth != 16) { ctx.Add(ErrorCodes.HeightmapPng16, $"not a 16-bit grayscale PNG (color type {color}, depth {depth})", c.Path); continue; }
                    ushort[] values;
                    try { values = Png.DecodeGray16(data, (long)r * r); }
                    catch (Exception ex) when (ex is InvalidDataException || ex is IOException) { ctx.Add(ErrorCodes.HeightmapPng16, "PNG pixel data is corrupt: " + ex.Message, c.Path); continue; }
                    if (codes == null) continue;
                    long bad = 0, first = -1;
                    for (int y = 0; y < r; y++)
                        for (int x = 0; x < r; x++)
                            if (values[(long)(r - 1 - y) * r + x] != codes[(long)y * r + x]) { bad++; if (first < 0) first = (long)(r - 1 - y) * r + x; }
                    if (bad > 0)
                        ctx.Add(ErrorCodes.HeightmapCopyValues, $"heightmap copy differs from the RAW at {bad} samples; first at pixel ({first % r}, {first / r}) (top = north)",
                                c.Path, $"pixel ({first % r}, {first / r})");
                }
                else if (c.Encoding == "exr32f")
                {
                    int w, h;
                    string why = Exr.CheckSingleFloatChannel(data, "R", out w, out h);
                    if (why != null) { ctx.Add(ErrorCodes.HeightmapExr, why, c.Path); continue; }
                    if (w != r || h != r) ctx.Add(ErrorCodes.HeightmapCopySize, $"heightmap copy is {w}x{h}, expected {r}x{r}", c.Path);
                }
            }
        }

        static void CheckDetails(Ctx ctx, Bundle b)
        {
            var names = new HashSet<string>();
            var assets = new HashSet<string>(b.Assets.Select(x => x.Id));
            for (int k = 0; k < b.Details.Count; k++)
            {
                var d = b.Details[k];
                // Detail names become file names (details/<name>.png): compared without case.
                if (!names.Add(d.Name.ToLowerInvariant()))
                    ctx.Add(ErrorCodes.DuplicateId, $"detail name '{d.Name}' used twice (names are compared without case)", "manifest.json", $"/details/{k}/name");
                if (d.Asset != null && !assets.Contains(d.Asset)) ctx.Add(ErrorCodes.UnresolvedReference, $"detail asset '{d.Asset}' refers to no asset", "manifest.json", $"/details/{k}/asset");
                if (d.DensityPath != null) CheckDensity(ctx, d.DensityPath, d.Resolution, d.MaxPerCell); // a world's maps: CheckWorld
            }
        }

        /// <summary>A detail density map: resolution^2 8-bit gray PNG, values at most max_per_cell.</summary>
        static void CheckDensity(Ctx ctx, string rel, int resolution, int maxPerCell)
        {
            var data = ctx.Get(rel);
            if (data == null) return;
            try
            {
                var png = Png.Decode(data, (long)resolution * resolution);
                if (png.Width != resolution || png.Height != resolution || png.Channels != 1)
                {
                    ctx.Add(ErrorCodes.DetailDensity, $"density map is {png.Width}x{png.Height}x{png.Channels}, expected {resolution}x{resolution} gray", rel);
                    return;
                }
                for (long i = 0; i < png.Pixels.LongLength; i++)
                    if (png.Pixels[i] > maxPerCell)
                    {
                        ctx.Add(ErrorCodes.DetailDensity, $"density {png.Pixels[i]} exceeds max_per_cell {maxPerCell}", rel, $"pixel ({i % resolution}, {i / resolution})");
                        break;
                    }
            }
            catch (InvalidDataException ex)
            {
                ctx.Add(ErrorCodes.DetailDensity, "density map is not a readable PNG: " + ex.Message, rel);
            }
        }

        static bool Inside(Bundle b, double x, double z, double tol = PlacementToleranceM) =>
            x >= b.Position[0] - tol && x <= b.Position[0] + b.Size[0] + tol && z >= b.Position[2] - tol && z <= b.Position[2] + b.Size[2] + tol;

        static void CheckWater(Ctx ctx, Bundle b)
        {
            var ids = new HashSet<string>();
            for (int k = 0; k < b.Water.Count; k++)
            {
                var w = b.Water[k];
                if (!ids.Add(w.Id)) ctx.Add(ErrorCodes.DuplicateId, $"water id '{w.Id}' used twice", "manifest.json", $"/water/{k}/id");
                double area = 0;
                for (int i = 0; i < w.Outline.Length; i++)
                {
                    var p = w.Outline[i];
                    var q = w.Outline[(i + 1) % w.Outline.Length];
                    area += p[0] * q[1] - q[0] * p[1];
                }
                if (w.Outline.Length < 3 || Math.Abs(area) <= 0) ctx.Add(ErrorCodes.WaterOutline, "water outline has zero area", "manifest.json", $"/water/{k}/outline");
                for (int i = 0; i < w.Outline.Length; i++)
                    if (!Inside(b, w.Outline[i][0], w.Outline[i][1]))
                    {
                        ctx.Add(ErrorCodes.WaterOutline, "water outline point outside the terrain", "manifest.json", $"/water/{k}/outline/{i}");
                        break;
                    }
            }
        }

        static void CheckAssets(Ctx ctx, Bundle b)
        {
            var ids = new HashSet<string>();
            for (int k = 0; k < b.Assets.Count; k++)
            {
                var a = b.Assets[k];
                if (!ids.Add(a.Id)) ctx.Add(ErrorCodes.DuplicateId, $"asset id '{a.Id}' used twice", "manifest.json", $"/assets/{k}/id");
                var data = ctx.Get(a.Path);
                if (data == null) continue;
                var problem = Glb.Check(data, a.Path);
                if (problem != null) ctx.Problems.Add(problem);
            }
            var protos = new HashSet<string>();
            for (int k = 0; k < b.TreePrototypes.Count; k++)
            {
                var p = b.TreePrototypes[k];
                if (!protos.Add(p.Id)) ctx.Add(ErrorCodes.DuplicateId, $"tree prototype id '{p.Id}' used twice", "manifest.json", $"/trees/prototypes/{k}/id");
                if (!ids.Contains(p.Asset)) ctx.Add(ErrorCodes.UnresolvedReference, $"tree prototype asset '{p.Asset}' refers to no asset", "manifest.json", $"/trees/prototypes/{k}/asset");
            }
        }

        static void CheckPlacements(Ctx ctx, Bundle b, string rel)
        {
            var data = ctx.Get(rel);
            if (data == null) return;
            var doc = StrictJson.Parse(data, rel, ErrorCodes.ManifestNotJson, ctx.Problems);
            if (doc == null) return;
            if (SchemaProblems(PlacementsSchema.Value, doc, rel, PlacementsSchemaCode, ctx.Problems)) return;
            var want = b.IsWorld ? WorldPlacementsFormat : PlacementsFormat;
            if ((string)doc["format"] != want)
            {
                ctx.Add(ErrorCodes.UnsupportedFormat, $"placements format '{(string)doc["format"]}' does not match the bundle's, expected '{want}'", rel, "/format");
                return;
            }
            var s = new Shape(ctx, rel);
            var assets = new HashSet<string>(b.Assets.Select(x => x.Id));
            var protos = new HashSet<string>(b.TreePrototypes.Select(x => x.Id));
            var ids = new HashSet<string>();
            int before = ctx.Problems.Count;
            var prefabs = s.Arr(doc, "prefabs", "", 1000000);
            var trees = s.Arr(doc, "trees", "", 10000000);
            if (prefabs != null)
                for (int k = 0; k < prefabs.Count; k++)
                {
                    var p = prefabs[k];
                    var ptr = $"/prefabs/{k}";
                    var info = new PrefabInfo
                    {
                        Id = s.Str(p, "id", ptr), Asset = s.Str(p, "asset", ptr), Category = s.Str(p, "category", ptr),
                        Position = s.Vec(p, "position", ptr, 3), Rotation = s.Vec(p, "rotation", ptr, 4), Scale = s.Vec(p, "scale", ptr, 3),
                        Source = p["source"]?.Type == JTokenType.String ? (string)p["source"] : null,
                    };
                    var fp = s.Arr(p, "footprint", ptr, 4096);
                    info.Footprint = fp == null ? new float[0][] : fp.Select((pt, i) => s.Vec(new JObject { ["pt"] = pt }, "pt", $"{ptr}/footprint/{i}", 2)).ToArray();
                    if (info.Id != null && !ids.Add(info.Id)) ctx.Add(ErrorCodes.DuplicateId, $"prefab id '{info.Id}' used twice", rel, ptr + "/id");
                    if (info.Asset != null && !assets.Contains(info.Asset)) ctx.Add(ErrorCodes.UnresolvedReference, $"prefab asset '{info.Asset}' refers to no asset", rel, ptr + "/asset");
                    Pose(ctx, b, rel, ptr, info.Position, info.Rotation, info.Scale, 0f);
                    if (b.IsWorld) info.Tile = TileAssignment(ctx, b, rel, ptr, info.Position, p["tile"] as JArray);
                    b.Prefabs.Add(info);
                }
            if (trees != null)
                for (int k = 0; k < trees.Count; k++)
                {
                    var t = trees[k];
                    var ptr = $"/trees/{k}";
                    var info = new TreeInfo
                    {
                        Prototype = s.Str(t, "prototype", ptr), Position = s.Vec(t, "position", ptr, 3),
                        WidthScale = s.Num(t, "width_scale", ptr), HeightScale = s.Num(t, "height_scale", ptr),
                        RotationRad = s.Num(t, "rotation_rad", ptr), Color = s.Vec(t, "color", ptr, 3),
                    };
                    if (info.Prototype != null && !protos.Contains(info.Prototype)) ctx.Add(ErrorCodes.UnresolvedReference, $"tree prototype '{info.Prototype}' refers to no prototype", rel, ptr + "/prototype");
                    Pose(ctx, b, rel, ptr, info.Position, null, new[] { info.WidthScale, info.HeightScale, info.WidthScale }, info.RotationRad);
                    if (b.IsWorld) info.Tile = TileAssignment(ctx, b, rel, ptr, info.Position, t["tile"] as JArray);
                    b.Trees.Add(info);
                }
        }

        static void Pose(Ctx ctx, Bundle b, string rel, string ptr, float[] pos, float[] rot, float[] scale, float rotRad)
        {
            var all = pos.Concat(rot ?? new float[0]).Concat(scale).Concat(new[] { rotRad });
            if (all.Any(v => float.IsNaN(v) || float.IsInfinity(v)))
            {
                ctx.Add(ErrorCodes.NonFinite, "placement has a non-finite number", rel, ptr);
                return;
            }
            if (!Inside(b, pos[0], pos[2])) ctx.Add(ErrorCodes.PlacementOutside, $"placement ({pos[0]}, {pos[2]}) outside the terrain", rel, ptr + "/position");
            if (rot != null && Math.Abs(Math.Sqrt(rot.Sum(q => (double)q * q)) - 1.0) > 1e-3) ctx.Add(ErrorCodes.BadRotation, "rotation is not a unit quaternion", rel, ptr + "/rotation");
            if (scale.Min() <= 0) ctx.Add(ErrorCodes.BadScale, "scale is not positive", rel, ptr + "/scale");
        }
    }

    /// <summary>glTF binary checks that need no glTF library: header, JSON chunk, default scene.</summary>
    public static class Glb
    {
        public static Problem Check(byte[] data, string rel)
        {
            if (data.Length < 20) return new Problem(ErrorCodes.AssetNotGlb, "too short for a glTF binary", rel);
            if (data[0] != 'g' || data[1] != 'l' || data[2] != 'T' || data[3] != 'F' || BitConverter.ToUInt32(data, 4) != 2)
                return new Problem(ErrorCodes.AssetNotGlb, "not a glTF 2.0 binary (bad magic or version)", rel);
            if (BitConverter.ToUInt32(data, 8) != data.Length)
                return new Problem(ErrorCodes.AssetNotGlb, "glTF header length differs from the file size", rel);
            uint len = BitConverter.ToUInt32(data, 12), type = BitConverter.ToUInt32(data, 16);
            if (type != 0x4E4F534A || 20L + len > data.Length) return new Problem(ErrorCodes.AssetNotGlb, "first chunk is not a complete JSON chunk", rel);
            var problems = new List<Problem>();
            var json = StrictJson.Parse(data.Skip(20).Take((int)len).ToArray(), rel, ErrorCodes.AssetNotGlb, problems) as JObject;
            if (json == null) return problems.Count > 0 ? problems[0] : new Problem(ErrorCodes.AssetNotGlb, "JSON chunk is not an object", rel);
            if ((string)json["asset"]?["version"] != "2.0") return new Problem(ErrorCodes.AssetNotGlb, "asset.version is not 2.0", rel);
            long binOffset = 20 + ((len + 3) & ~3L), binLength = 0, binStart = 0;
            if (binOffset + 8 <= data.Length && BitConverter.ToUInt32(data, (int)binOffset + 4) == 0x004E4942)
            {
                binLength = BitConverter.ToUInt32(data, (int)binOffset);
                binStart = binOffset + 8;
                if (binStart + binLength > data.Length) return new Problem(ErrorCodes.AssetNotGlb, "BIN chunk reaches past the end of the file", rel);
            }
            var structure = GlbStructure.Check(json, binLength, data, binStart, rel);
            if (structure != null) return structure;
            var scene = json["scene"];
            var scenes = json["scenes"] as JArray;
            if (scene == null || scene.Type != JTokenType.Integer || scenes == null || (long)scene < 0 || (long)scene >= scenes.Count)
                return new Problem(ErrorCodes.AssetNoScene, "glTF has no default scene (glTFast would instantiate nothing)", rel);
            return null;
        }
    }
}
