using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Security.Cryptography;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Editor
{
    /// <summary>
    /// What one import wrote into its Assets/ folder: the bundle's key and every asset
    /// and folder it owns. The next import into the folder deletes what it owned and no
    /// longer writes, so a re-import leaves the assets a fresh import would; nothing it
    /// did not write (a user's own files in the folder) is touched.
    /// </summary>
    public sealed class ImportRecord
    {
        public const string FileName = "Sketch2SceneImport.json";

        public string BundleKey;
        public readonly SortedSet<string> Assets = new SortedSet<string>(StringComparer.Ordinal);
        public readonly SortedSet<string> Folders = new SortedSet<string>(StringComparer.Ordinal);
        /// <summary>A world's tiles ("I_J") and the key (WorldTiles.TileKey) their TerrainData was built from.</summary>
        public readonly SortedDictionary<string, string> Tiles = new SortedDictionary<string, string>(StringComparer.Ordinal);

        public static string PathIn(string assetFolder) => assetFolder + "/" + FileName;

        /// <summary>
        /// A bundle's identity: the manifest's SHA-256 (hex, first 16 digits). The manifest
        /// lists every other file with its hash (docs/bundle-format.md, `files`), so equal
        /// keys mean the same bundle, wherever its folder is and whatever it is called.
        /// </summary>
        public static string KeyOf(string bundleRoot)
        {
            using (var sha = SHA256.Create())
            {
                var digest = sha.ComputeHash(File.ReadAllBytes(Path.Combine(bundleRoot, "manifest.json")));
                return BitConverter.ToString(digest).Replace("-", "").ToLowerInvariant().Substring(0, 16);
            }
        }

        /// <summary>The record in `assetFolder`, or null when there is none or it is unreadable.</summary>
        public static ImportRecord Load(string assetFolder)
        {
            var path = Path.GetFullPath(PathIn(assetFolder));
            if (!File.Exists(path)) return null;
            try
            {
                var doc = JObject.Parse(File.ReadAllText(path));
                var record = new ImportRecord { BundleKey = (string)doc["bundle_key"] };
                foreach (var a in (JArray)doc["assets"] ?? new JArray()) record.Assets.Add((string)a);
                foreach (var f in (JArray)doc["folders"] ?? new JArray()) record.Folders.Add((string)f);
                foreach (var t in ((JObject)doc["tiles"] ?? new JObject()).Properties()) record.Tiles[t.Name] = (string)t.Value;
                return record;
            }
            catch (Exception)
            {
                return null; // hand-edited or truncated: nothing is deleted on its word
            }
        }

        public void Save(string assetFolder)
        {
            var doc = new JObject
            {
                ["bundle_key"] = BundleKey,
                ["assets"] = new JArray(Assets.ToArray()),
                ["folders"] = new JArray(Folders.ToArray()),
            };
            if (Tiles.Count > 0) doc["tiles"] = new JObject(Tiles.Select(kv => new JProperty(kv.Key, kv.Value)));
            File.WriteAllText(Path.GetFullPath(PathIn(assetFolder)), doc.ToString() + "\n");
        }
    }
}
