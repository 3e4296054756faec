using System;
using System.Globalization;
using System.IO;
using System.Linq;
using System.Security.Cryptography;
using System.Text;

namespace Sketch2Scene.Core
{
    /// <summary>What the importer needs to know about a world's tiles beyond the reader.</summary>
    public static class WorldTiles
    {
        /// <summary>
        /// A tile's key (hex, 16 digits): the SHA-256 of its tile.json (which lists the
        /// sha256 of its heightmap, splat and detail maps), of the trees it holds, and of
        /// the world settings every tile's TerrainData takes (size, resolutions, layers,
        /// detail and tree prototypes). Equal keys: the tile's TerrainData would come out
        /// the same, so a re-import may leave it as it is.
        /// </summary>
        public static string TileKey(Bundle b, TileInfo tile)
        {
            var sb = new StringBuilder();
            Action<object> add = v => sb.Append(Convert.ToString(v, CultureInfo.InvariantCulture)).Append('|');
            Action<float[]> vec = a => { foreach (var v in a) add(v.ToString("R", CultureInfo.InvariantCulture)); };
            add(b.Format);
            vec(b.Position); vec(b.Size); vec(b.TileSize); vec(tile.Position);
            add(b.TileHeightmapResolution); add(b.AlphamapResolution);
            foreach (var l in b.Layers)
            {
                add(l.Name); add(l.Category); add(l.Albedo); add(l.Normal); vec(l.TileSize); vec(l.TileOffset);
                add(l.NormalScale.ToString("R", CultureInfo.InvariantCulture)); add(l.Metallic.ToString("R", CultureInfo.InvariantCulture));
                add(l.Smoothness.ToString("R", CultureInfo.InvariantCulture));
            }
            foreach (var d in b.Details)
            {
                add(d.Name); add(d.Category); add(d.RenderMode); add(d.Texture); add(d.Asset); add(d.Resolution); add(d.MaxPerCell);
                vec(new[] { d.MinWidth, d.MaxWidth, d.MinHeight, d.MaxHeight, d.NoiseSpread }); vec(d.HealthyColor); vec(d.DryColor);
            }
            foreach (var p in b.TreePrototypes) { add(p.Id); add(p.Asset); add(p.BendFactor.ToString("R", CultureInfo.InvariantCulture)); }
            // (The prototypes' prefabs and the layers' textures are assets of their own, updated
            // in place on every import: a tile left as it is still draws the new ones.)
            foreach (var t in b.Trees.Where(t => t.Tile != null && t.Tile[0] == tile.I && t.Tile[1] == tile.J))
            {
                add(t.Prototype); vec(t.Position); vec(t.Color);
                vec(new[] { t.WidthScale, t.HeightScale, t.RotationRad });
            }
            using (var sha = SHA256.Create())
            {
                var record = File.ReadAllBytes(b.FullPath(tile.RecordPath));
                var head = Encoding.UTF8.GetBytes(sb.ToString());
                var all = new byte[head.Length + record.Length];
                Buffer.BlockCopy(head, 0, all, 0, head.Length);
                Buffer.BlockCopy(record, 0, all, head.Length, record.Length);
                return BitConverter.ToString(sha.ComputeHash(all)).Replace("-", "").ToLowerInvariant().Substring(0, 16);
            }
        }

        /// <summary>The Terrain.groupingID of a world's tiles: from its bundle key (hex), positive, stable across re-imports of the same world.</summary>
        public static int GroupingId(string bundleKey) => 1 + (int)(Convert.ToUInt32(bundleKey.Substring(0, 7), 16) % 0x7FFFFFFE);
    }
}
