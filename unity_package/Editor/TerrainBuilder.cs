using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using Sketch2Scene.Core;
using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;
using UnityEngine.SceneManagement;
using Object = UnityEngine.Object;

namespace Sketch2Scene.Editor
{
    /// <summary>
    /// The thin Unity layer: turns a validated Bundle (pure core) into assets under a
    /// target Assets/ folder and objects in the open scene.
    ///
    /// A bundle is known by its manifest's hash (ImportRecord.KeyOf): its scene root is
    /// "Sketch2Scene NAME [KEY]". Importing into a folder again updates that folder's
    /// assets in place (the same objects, so references survive), deletes what the last
    /// import there wrote and this one does not (ImportRecord), and reuses the scene root
    /// of the bundle the folder held. Every scene and terrain change is one undo group.
    ///
    /// A tiled world (format 1.1) becomes a terrain group: under the root's "Terrain",
    /// one Terrain "Tile_I_J" per tile with its own TerrainData (tiles/I_J/TerrainData.asset,
    /// the tile's size and heights, its alphamaps, trees and details), the same
    /// TerrainLayer and prototype assets for all tiles, one groupingID, allowAutoConnect,
    /// and SetNeighbors wired. A re-import rebuilds only the TerrainData of the tiles
    /// whose key (ImportRecord.Tiles: the tile's record and trees, the world's shared
    /// settings) changed.
    /// </summary>
    public static class TerrainBuilder
    {
        public const string RootPrefix = "Sketch2Scene ";
        public const string UndoName = "Import Sketch2Scene bundle";
        /// <summary>A tree prefab's one LOD is culled below this share of the screen height (1%, the least the LODGroup inspector's slider sets: Editor/Mono/Inspector/LODGroupGUI.cs).</summary>
        public const float TreeCullScreenHeight = 0.01f;
        public const float WaterAlpha = 0.8f, WaterSmoothness = 0.9f;

        sealed class Ctx
        {
            public Bundle Bundle;
            public string Folder;
            public RenderPipelineKind Pipeline;
            public ImportRecord Record;
            public Dictionary<string, GameObject> Models;
        }

        /// <summary>What every terrain of the import shares: layers and prototypes, built once.</summary>
        sealed class Shared
        {
            public TerrainLayer[] Layers;
            public TreePrototype[] TreePrototypes;
            public Dictionary<string, int> TreeIndex;
            public List<DetailInfo> Details; // those kept (a mesh detail whose model failed is left out)
            public DetailPrototype[] DetailPrototypes;
        }

        public static GameObject Import(string bundleRoot, string assetFolder, Action<string, float> progress = null)
        {
            progress = progress ?? ((s, f) => { });
            BundlePaths.ImportTarget(assetFolder, "x"); // throws unless inside Assets/
            var bundle = BundleReader.Open(bundleRoot); // throws BundleException with every code
            var ctx = new Ctx
            {
                Bundle = bundle, Folder = assetFolder, Pipeline = RenderPipelines.Active(),
                Record = new ImportRecord { BundleKey = ImportRecord.KeyOf(bundleRoot) },
            };
            var previous = ImportRecord.Load(assetFolder);

            Undo.IncrementCurrentGroup();
            int group = Undo.GetCurrentGroup();
            Undo.SetCurrentGroupName(UndoName);
            try
            {
                EnsureFolder(assetFolder, null);
                progress("Copying files", 0.05f);
                CopyFiles(ctx);
                AssetDatabase.Refresh();
                ctx.Models = bundle.Assets.ToDictionary(a => a.Id, a => AssetDatabase.LoadAssetAtPath<GameObject>(Target(ctx, a.Path)));
                foreach (var kv in ctx.Models.Where(kv => kv.Value == null))
                    Debug.LogError($"{ErrorCodes.AssetNotGlb}: glTFast did not import asset '{kv.Key}'");

                GameObject root;
                if (bundle.IsWorld)
                {
                    progress("Terrain layers", 0.2f);
                    var shared = BuildShared(ctx);
                    var datas = new Dictionary<TileInfo, TerrainData>();
                    for (int n = 0; n < bundle.Tiles.Count; n++)
                    {
                        var tile = bundle.Tiles[n];
                        progress($"Tile {tile.I}, {tile.J}", 0.25f + 0.5f * n / bundle.Tiles.Count);
                        datas[tile] = BuildTile(ctx, tile, shared, previous);
                    }
                    progress("Scene objects", 0.75f);
                    root = BuildWorldScene(ctx, datas, previous);
                }
                else
                {
                    progress("Heightmap", 0.2f);
                    var data = TerrainDataAsset(ctx, "TerrainData.asset");
                    progress("Terrain layers", 0.3f);
                    var shared = BuildShared(ctx);
                    progress("Trees and details", 0.5f);
                    FillTerrainData(data, bundle, shared);
                    progress("Scene objects", 0.75f);
                    root = BuildScene(ctx, data, previous);
                }
                progress("Water", 0.85f);
                var waterRoot = ReplaceChild(root, "Water");
                foreach (var w in bundle.Water) BuildWater(ctx, w, waterRoot);

                progress("Saving", 0.95f);
                RemoveStale(ctx, previous);
                var recordPath = ImportRecord.PathIn(assetFolder);
                ctx.Record.Assets.Add(recordPath);
                ctx.Record.Save(assetFolder);
                AssetDatabase.ImportAsset(recordPath);
                AssetDatabase.SaveAssets();
                return root;
            }
            finally
            {
                Undo.CollapseUndoOperations(group);
            }
        }

        // ------------------------------------------------------------------ files

        static string Target(Ctx ctx, string rel) => BundlePaths.ImportTarget(ctx.Folder, rel);

        /// <summary>Creates `folder` and its parents in the asset database; those below the import folder are recorded as owned.</summary>
        static void EnsureFolder(string folder, Ctx ctx)
        {
            BundlePaths.ImportTarget(folder, "x"); // throws unless inside Assets/
            var parts = folder.Split('/');
            var current = parts[0];
            for (int i = 1; i < parts.Length; i++)
            {
                var next = current + "/" + parts[i];
                if (!AssetDatabase.IsValidFolder(next))
                {
                    if (Directory.Exists(Path.GetFullPath(next))) AssetDatabase.Refresh(); // on disk, not yet imported
                    if (!AssetDatabase.IsValidFolder(next)) AssetDatabase.CreateFolder(current, parts[i]);
                }
                if (ctx != null && next.Length > ctx.Folder.Length && next.StartsWith(ctx.Folder + "/", StringComparison.Ordinal)) ctx.Record.Folders.Add(next);
                current = next;
            }
        }

        static string FolderOf(string assetPath) => assetPath.Substring(0, assetPath.LastIndexOf('/'));

        static void CopyFiles(Ctx ctx)
        {
            var b = ctx.Bundle;
            var paths = b.Layers.Select(l => l.Albedo).Concat(b.Layers.Where(l => l.Normal != null).Select(l => l.Normal))
                .Concat(b.Details.Where(d => d.Texture != null).Select(d => d.Texture)).Concat(b.Assets.Select(a => a.Path)).Distinct();
            foreach (var rel in paths)
            {
                var target = Target(ctx, rel);
                EnsureFolder(FolderOf(target), ctx);
                var full = Path.GetFullPath(target);
                var source = b.FullPath(rel);
                // An unchanged file is not rewritten: Unity would re-import it for nothing.
                if (!File.Exists(full) || !File.ReadAllBytes(full).SequenceEqual(File.ReadAllBytes(source))) File.Copy(source, full, true);
                ctx.Record.Assets.Add(target);
            }
        }

        /// <summary>The native asset at `path`, created by `create` when missing, else recorded for undo and returned.</summary>
        static T NativeAsset<T>(Ctx ctx, string rel, Func<T> create) where T : Object
        {
            var path = Target(ctx, rel);
            EnsureFolder(FolderOf(path), ctx);
            ctx.Record.Assets.Add(path);
            var asset = AssetDatabase.LoadAssetAtPath<T>(path);
            if (asset != null)
            {
                Undo.RecordObject(asset, UndoName);
                return asset;
            }
            asset = create();
            AssetDatabase.CreateAsset(asset, path);
            return asset;
        }

        /// <summary>Deletes what the previous import into this folder owned and this one did not write.</summary>
        static void RemoveStale(Ctx ctx, ImportRecord previous)
        {
            if (previous == null) return;
            foreach (var path in previous.Assets.Where(p => !ctx.Record.Assets.Contains(p) && IsBelow(p, ctx.Folder)))
                AssetDatabase.DeleteAsset(path);
            foreach (var folder in previous.Folders.Where(f => !ctx.Record.Folders.Contains(f) && IsBelow(f, ctx.Folder)).OrderByDescending(f => f.Length))
            {
                var full = Path.GetFullPath(folder);
                if (Directory.Exists(full) && Directory.EnumerateFileSystemEntries(full).All(e => e.EndsWith(".meta", StringComparison.Ordinal)))
                    AssetDatabase.DeleteAsset(folder);
            }
        }

        static bool IsBelow(string path, string folder) => path.StartsWith(folder + "/", StringComparison.Ordinal) && BundlePaths.UnsafeReason(path) == null;

        // ------------------------------------------------------------------ terrain

        static TerrainData TerrainDataAsset(Ctx ctx, string rel)
        {
            // Created (as Unity's Terrain menu does) before layers are set, so its alphamap
            // textures are saved inside it.
            var data = NativeAsset(ctx, rel, () => new TerrainData());
            // Unity's terrain tools record the alphamap textures with the data: the splat
            // weights live in those textures, not in the TerrainData's own state.
            Undo.RegisterCompleteObjectUndo(new Object[] { data }.Concat(data.alphamapTextures).ToArray(), UndoName);
            return data;
        }

        /// <summary>The layers, tree prototypes and detail prototypes every terrain of the import uses.</summary>
        static Shared BuildShared(Ctx ctx)
        {
            var b = ctx.Bundle;
            var shared = new Shared { Layers = b.Layers.Select((l, k) => BuildLayer(ctx, l, k)).ToArray(), TreeIndex = new Dictionary<string, int>() };
            var protos = new List<TreePrototype>();
            foreach (var p in b.TreePrototypes)
            {
                // A model glTFast did not import was logged (AssetNotGlb); its trees are left out.
                if (!ctx.Models.TryGetValue(p.Asset, out var model) || model == null) continue;
                shared.TreeIndex[p.Id] = protos.Count;
                protos.Add(new TreePrototype { prefab = TreePrefab(ctx, model, $"trees/{p.Id}.prefab"), bendFactor = p.BendFactor });
            }
            shared.TreePrototypes = protos.ToArray();
            // A mesh detail whose model glTFast did not import was logged (AssetNotGlb) and is left out.
            shared.Details = b.Details.Where(d => d.RenderMode != "mesh" || (ctx.Models.TryGetValue(d.Asset, out var m) && m != null)).ToList();
            shared.DetailPrototypes = shared.Details.Select(d => BuildDetail(ctx, d, b.Details.IndexOf(d))).ToArray();
            return shared;
        }

        /// <summary>One terrain's data from a one-terrain bundle (the bundle itself, or a world tile's view).</summary>
        static void FillTerrainData(TerrainData data, Bundle b, Shared shared)
        {
            data.heightmapResolution = b.HeightmapResolution; // before size: it keeps the scale, not the size
            data.size = new Vector3(b.Size[0], b.Size[1], b.Size[2]);
            data.SetHeights(0, 0, b.ReadHeights());
            data.alphamapResolution = b.AlphamapResolution;
            data.terrainLayers = shared.Layers; // layers before SetAlphamaps: it takes one weight per layer
            data.SetAlphamaps(0, 0, b.ReadAlphamaps());
            SetTrees(data, b, shared);
            SetDetails(data, b, shared);
            EditorUtility.SetDirty(data);
        }

        /// <summary>
        /// World tile `tile`'s TerrainData (tiles/I_J/TerrainData.asset): filled from the
        /// tile's files, or, when the previous import into this folder recorded the same
        /// tile key and the asset is there, left as it is.
        /// </summary>
        static TerrainData BuildTile(Ctx ctx, TileInfo tile, Shared shared, ImportRecord previous)
        {
            var rel = $"tiles/{tile.I}_{tile.J}/TerrainData.asset";
            var key = WorldTiles.TileKey(ctx.Bundle, tile);
            ctx.Record.Tiles[$"{tile.I}_{tile.J}"] = key;
            var existing = AssetDatabase.LoadAssetAtPath<TerrainData>(Target(ctx, rel));
            if (existing != null && previous != null && previous.Tiles.TryGetValue($"{tile.I}_{tile.J}", out var before) && before == key)
            {
                ctx.Record.Assets.Add(Target(ctx, rel));
                EnsureFolder(FolderOf(Target(ctx, rel)), ctx);
                return existing;
            }
            var data = TerrainDataAsset(ctx, rel);
            FillTerrainData(data, ctx.Bundle.Tile(tile), shared);
            return data;
        }

        /// <summary>Layer k's asset ("layers/layer_KK.terrainlayer": by index, so no layer name ever becomes a path).</summary>
        static TerrainLayer BuildLayer(Ctx ctx, TerrainLayerInfo info, int k)
        {
            var layer = NativeAsset(ctx, $"layers/layer_{k:D2}.terrainlayer", () => new TerrainLayer());
            layer.diffuseTexture = AssetDatabase.LoadAssetAtPath<Texture2D>(Target(ctx, info.Albedo));
            layer.normalMapTexture = null;
            layer.normalScale = 1f;
            if (info.Normal != null)
            {
                var normalPath = Target(ctx, info.Normal);
                if (AssetImporter.GetAtPath(normalPath) is TextureImporter importer && importer.textureType != TextureImporterType.NormalMap)
                {
                    importer.textureType = TextureImporterType.NormalMap;
                    importer.SaveAndReimport();
                }
                layer.normalMapTexture = AssetDatabase.LoadAssetAtPath<Texture2D>(normalPath);
                layer.normalScale = info.NormalScale;
            }
            layer.tileSize = new Vector2(info.TileSize[0], info.TileSize[1]);
            layer.tileOffset = new Vector2(info.TileOffset[0], info.TileOffset[1]);
            layer.metallic = info.Metallic;
            layer.smoothness = info.Smoothness;
            EditorUtility.SetDirty(layer);
            return layer;
        }

        // ------------------------------------------------------------------ trees

        static void SetTrees(TerrainData data, Bundle b, Shared shared)
        {
            var protoIndex = shared.TreeIndex;
            data.treePrototypes = shared.TreePrototypes;
            data.SetTreeInstances(b.Trees.Where(t => protoIndex.ContainsKey(t.Prototype)).Select(t =>
            {
                var n = b.NormalizedTreePosition(t); // to this terrain (a world tile's own origin and size)
                return new TreeInstance
                {
                    position = new Vector3(n[0], n[1], n[2]),
                    widthScale = t.WidthScale,
                    heightScale = t.HeightScale,
                    rotation = t.RotationRad,
                    color = new Color(t.Color[0], t.Color[1], t.Color[2], 1f), // Unity's Color -> Color32 rounds
                    lightmapColor = new Color32(255, 255, 255, 255),
                    prototypeIndex = protoIndex[t.Prototype],
                };
            }).ToArray(), false);
        }

        /// <summary>
        /// A prefab of the imported model whose root LODGroup holds every renderer. The tree
        /// painter draws only the root's MeshRenderer of a prefab without a LODGroup, and
        /// ignores its rotation; glTFast puts a mesh's further primitives (its trunk, its
        /// crown) on child objects.
        /// </summary>
        static GameObject TreePrefab(Ctx ctx, GameObject model, string rel)
        {
            var path = Target(ctx, rel);
            EnsureFolder(FolderOf(path), ctx);
            ctx.Record.Assets.Add(path);
            var instance = Object.Instantiate(model);
            try
            {
                instance.name = model.name;
                if (instance.GetComponent<LODGroup>() == null)
                {
                    var lod = instance.AddComponent<LODGroup>();
                    lod.SetLODs(new[] { new LOD(TreeCullScreenHeight, instance.GetComponentsInChildren<Renderer>(true)) });
                    lod.RecalculateBounds();
                }
                return PrefabUtility.SaveAsPrefabAsset(instance, path);
            }
            finally
            {
                Object.DestroyImmediate(instance);
            }
        }

        // ------------------------------------------------------------------ details

        static void SetDetails(TerrainData data, Bundle b, Shared shared)
        {
            if (b.Details.Count == 0)
            {
                // Unity's Terrain menu defaults, and no layers: nothing of a previous import stays.
                data.SetDetailResolution(1024, DetailMaps.PreferredPerPatch);
                data.SetDetailScatterMode(DetailScatterMode.InstanceCountMode);
                data.detailPrototypes = new DetailPrototype[0];
                return;
            }
            var kept = shared.Details.Select(d => b.Details.First(x => x.Name == d.Name)).ToList(); // this terrain's maps
            // Each layer has its own resolution; the terrain has one.
            DetailMaps.Choose(kept.Select(d => d.Resolution), out int resolution, out int perPatch);
            data.SetDetailResolution(resolution, perPatch);
            data.SetDetailScatterMode(DetailScatterMode.InstanceCountMode); // the bundle's density semantics
            data.detailPrototypes = shared.DetailPrototypes;
            for (int i = 0; i < kept.Count; i++)
                data.SetDetailLayer(0, 0, i, DetailMaps.Resample(b.ReadDetailLayer(kept[i]), resolution, kept[i].MaxPerCell));
        }

        static DetailPrototype BuildDetail(Ctx ctx, DetailInfo d, int k)
        {
            var proto = new DetailPrototype
            {
                minWidth = d.MinWidth, maxWidth = d.MaxWidth, minHeight = d.MinHeight, maxHeight = d.MaxHeight,
                healthyColor = new Color(d.HealthyColor[0], d.HealthyColor[1], d.HealthyColor[2], 1f),
                dryColor = new Color(d.DryColor[0], d.DryColor[1], d.DryColor[2], 1f),
                noiseSpread = d.NoiseSpread,
            };
            if (d.RenderMode == "mesh")
            {
                // Instanced: draws the prefab's own materials, and is the one mesh mode that
                // every pipeline renders (HDRP has no shader for non-instanced VertexLit).
                proto.usePrototypeMesh = true;
                proto.prototype = ctx.Models[d.Asset];
                proto.renderMode = DetailRenderMode.VertexLit;
                proto.useInstancing = true;
                return proto;
            }
            var texture = AssetDatabase.LoadAssetAtPath<Texture2D>(Target(ctx, d.Texture));
            if (RenderPipelines.SupportsBillboardDetails())
            {
                proto.usePrototypeMesh = false;
                proto.useInstancing = false;
                proto.prototypeTexture = texture;
                proto.renderMode = DetailRenderMode.GrassBillboard;
                return proto;
            }
            // No billboard shader (HDRP): the texture on two crossed quads, instanced.
            proto.usePrototypeMesh = true;
            proto.prototype = BillboardPrefab(ctx, k, texture);
            proto.renderMode = DetailRenderMode.VertexLit;
            proto.useInstancing = true;
            return proto;
        }

        static GameObject BillboardPrefab(Ctx ctx, int k, Texture2D texture)
        {
            var stem = $"details/detail_{k:D2}";
            var mesh = NativeAsset(ctx, stem + "_quads.asset", () => new Mesh());
            mesh.Clear();
            CrossedQuads(mesh);
            var shader = RenderPipelines.LitShader(ctx.Pipeline);
            var material = NativeAsset(ctx, stem + ".mat", () => new Material(shader));
            material.shader = shader;
            material.shaderKeywords = new string[0];
            RenderPipelines.ConfigureCutout(material, ctx.Pipeline, texture, Color.white);
            EditorUtility.SetDirty(mesh);
            EditorUtility.SetDirty(material);
            var path = Target(ctx, stem + ".prefab");
            ctx.Record.Assets.Add(path);
            var go = new GameObject(Path.GetFileNameWithoutExtension(path));
            try
            {
                go.AddComponent<MeshFilter>().sharedMesh = mesh;
                go.AddComponent<MeshRenderer>().sharedMaterial = material;
                return PrefabUtility.SaveAsPrefabAsset(go, path);
            }
            finally
            {
                Object.DestroyImmediate(go);
            }
        }

        /// <summary>Two vertical unit quads crossed at right angles, base at y = 0, both faces (front faces clockwise seen from outside).</summary>
        static void CrossedQuads(Mesh mesh)
        {
            var v = new List<Vector3>();
            var uv = new List<Vector2>();
            var tris = new List<int>();
            foreach (var axis in new[] { new Vector3(0.5f, 0, 0), new Vector3(0, 0, 0.5f) })
                foreach (var side in new[] { 1f, -1f })
                {
                    int b = v.Count;
                    var a = axis * side;
                    v.Add(new Vector3(-a.x, 0, -a.z)); v.Add(new Vector3(-a.x, 1, -a.z)); v.Add(new Vector3(a.x, 1, a.z)); v.Add(new Vector3(a.x, 0, a.z));
                    uv.Add(new Vector2(0, 0)); uv.Add(new Vector2(0, 1)); uv.Add(new Vector2(1, 1)); uv.Add(new Vector2(1, 0));
                    tris.AddRange(new[] { b, b + 1, b + 2, b, b + 2, b + 3 });
                }
            mesh.name = "crossed quads";
            mesh.vertices = v.ToArray();
            mesh.uv = uv.ToArray();
            mesh.triangles = tris.ToArray();
            mesh.RecalculateNormals();
            mesh.RecalculateBounds();
        }

        // ------------------------------------------------------------------ scene

        /// <summary>The scene root of this bundle (or of the bundle the folder held), with its terrain and prefabs.</summary>
        static GameObject BuildScene(Ctx ctx, TerrainData data, ImportRecord previous)
        {
            var root = SceneRoot(ctx, previous);
            var b = ctx.Bundle;
            var terrainT = root.transform.Find("Terrain");
            if (terrainT != null && terrainT.GetComponent<Terrain>() == null)
            {
                Undo.DestroyObjectImmediate(terrainT.gameObject); // a world's terrain group: this bundle is one terrain
                terrainT = null;
            }
            PlaceTerrain(root.transform, terrainT, "Terrain", data, b.Position);
            BuildPrefabs(ctx, root);
            return root;
        }

        /// <summary>The world's scene: a group of one Terrain per tile, grouped and connected to its neighbours.</summary>
        static GameObject BuildWorldScene(Ctx ctx, Dictionary<TileInfo, TerrainData> datas, ImportRecord previous)
        {
            var root = SceneRoot(ctx, previous);
            var b = ctx.Bundle;
            var groupT = root.transform.Find("Terrain");
            if (groupT != null && groupT.GetComponent<Terrain>() != null)
            {
                Undo.DestroyObjectImmediate(groupT.gameObject); // a single terrain before: this bundle is a world
                groupT = null;
            }
            if (groupT == null)
            {
                var group = new GameObject("Terrain");
                group.transform.SetParent(root.transform, false);
                Undo.RegisterCreatedObjectUndo(group, UndoName);
                groupT = group.transform;
            }
            // The tiles of an earlier, larger grid go.
            var names = new HashSet<string>(b.Tiles.Select(t => TileName(t.I, t.J)));
            var children = Enumerable.Range(0, groupT.childCount).Select(groupT.GetChild).ToList();
            foreach (var child in children)
                if (!names.Contains(child.name)) Undo.DestroyObjectImmediate(child.gameObject);
            int groupingId = WorldTiles.GroupingId(ctx.Record.BundleKey);
            var terrains = new Dictionary<long, Terrain>();
            foreach (var t in b.Tiles)
            {
                var terrain = PlaceTerrain(groupT, groupT.Find(TileName(t.I, t.J)), TileName(t.I, t.J), datas[t], t.Position);
                terrain.groupingID = groupingId;
                terrain.allowAutoConnect = true;
                terrains[(long)t.J * 65536 + t.I] = terrain;
            }
            Func<int, int, Terrain> at = (i, j) => terrains.TryGetValue((long)j * 65536 + i, out var x) ? x : null;
            foreach (var t in b.Tiles)
            {
                // Terrain.SetNeighbors(left, top, right, bottom): top is +Z (north), bottom -Z, as
                // TerrainUtility.AutoConnect wires tiles (UnityCsReference Modules/Terrain/Public/TerrainUtility.cs).
                at(t.I, t.J).SetNeighbors(at(t.I - 1, t.J), at(t.I, t.J + 1), at(t.I + 1, t.J), at(t.I, t.J - 1));
            }
            BuildPrefabs(ctx, root);
            return root;
        }

        static string TileName(int i, int j) => $"Tile_{i}_{j}";

        /// <summary>The Terrain object `name` under `parent` (the one at `existing`, or a new one), holding `data`, at `position`.</summary>
        static Terrain PlaceTerrain(Transform parent, Transform existing, string name, TerrainData data, float[] position)
        {
            GameObject terrainGo;
            if (existing == null)
            {
                terrainGo = Terrain.CreateTerrainGameObject(data);
                terrainGo.name = name;
                terrainGo.transform.SetParent(parent, false);
                Undo.RegisterCreatedObjectUndo(terrainGo, UndoName);
            }
            else
            {
                terrainGo = existing.gameObject;
                Undo.RecordObject(terrainGo.transform, UndoName);
            }
            terrainGo.transform.position = new Vector3(position[0], position[1], position[2]);
            // Explicit null tests: in the Editor a missing component is a "fake null" that ?? keeps.
            var terrain = terrainGo.GetComponent<Terrain>();
            if (terrain == null) terrain = Undo.AddComponent<Terrain>(terrainGo);
            Undo.RecordObject(terrain, UndoName);
            terrain.terrainData = data;
            var collider = terrainGo.GetComponent<TerrainCollider>();
            if (collider == null) collider = Undo.AddComponent<TerrainCollider>(terrainGo);
            Undo.RecordObject(collider, UndoName);
            collider.terrainData = data;
            return terrain;
        }

        /// <summary>The scene root of this bundle (or of the bundle the folder held), named for this bundle.</summary>
        static GameObject SceneRoot(Ctx ctx, ImportRecord previous)
        {
            var b = ctx.Bundle;
            var name = $"{RootPrefix}{Path.GetFileName(Path.GetFullPath(b.Root).TrimEnd(Path.DirectorySeparatorChar))} [{ctx.Record.BundleKey}]";
            var root = FindRoot(ctx.Record.BundleKey);
            if (root == null && previous?.BundleKey != null) root = FindRoot(previous.BundleKey);
            if (root == null)
            {
                root = new GameObject(name);
                Undo.RegisterCreatedObjectUndo(root, UndoName);
            }
            else if (root.name != name)
            {
                Undo.RecordObject(root, UndoName);
                root.name = name;
            }

            return root;
        }

        static void BuildPrefabs(Ctx ctx, GameObject root)
        {
            var b = ctx.Bundle;
            var prefabRoot = ReplaceChild(root, "Prefabs");
            foreach (var p in b.Prefabs)
            {
                if (!ctx.Models.TryGetValue(p.Asset, out var source) || source == null) continue;
                var go = (GameObject)PrefabUtility.InstantiatePrefab(source);
                go.name = p.Id;
                go.transform.SetParent(prefabRoot.transform, false);
                go.transform.position = new Vector3(p.Position[0], p.Position[1], p.Position[2]);
                go.transform.rotation = new Quaternion(p.Rotation[0], p.Rotation[1], p.Rotation[2], p.Rotation[3]);
                go.transform.localScale = new Vector3(p.Scale[0], p.Scale[1], p.Scale[2]);
            }
        }

        /// <summary>The scene root (active or not) of the bundle with `key`.</summary>
        static GameObject FindRoot(string key)
        {
            var suffix = $" [{key}]";
            return SceneManager.GetActiveScene().GetRootGameObjects()
                .FirstOrDefault(g => g.name.StartsWith(RootPrefix, StringComparison.Ordinal) && g.name.EndsWith(suffix, StringComparison.Ordinal));
        }

        /// <summary>A fresh, empty child: re-imports replace prefabs and water instead of duplicating them.</summary>
        static GameObject ReplaceChild(GameObject root, string name)
        {
            var old = root.transform.Find(name);
            if (old != null) Undo.DestroyObjectImmediate(old.gameObject);
            var go = new GameObject(name);
            go.transform.SetParent(root.transform, false);
            Undo.RegisterCreatedObjectUndo(go, UndoName);
            return go;
        }

        // ------------------------------------------------------------------ water

        static void BuildWater(Ctx ctx, WaterInfo w, GameObject parent)
        {
            var mesh = NativeAsset(ctx, $"water/{w.Id}.asset", () => new Mesh());
            mesh.Clear();
            mesh.name = w.Id;
            var vertices = w.Outline.Select(p => new Vector3(p[0], w.Level, p[1])).ToArray();
            // 16-bit indices address 65,535 vertices; outlines may have 100,000 points.
            mesh.indexFormat = vertices.Length > 65535 ? IndexFormat.UInt32 : IndexFormat.UInt16;
            mesh.vertices = vertices;
            mesh.triangles = Polygon.Triangulate(w.Outline);
            mesh.RecalculateNormals();
            mesh.RecalculateBounds();
            EditorUtility.SetDirty(mesh);

            var shader = RenderPipelines.LitShader(ctx.Pipeline);
            var material = NativeAsset(ctx, $"water/{w.Id}.mat", () => new Material(shader));
            material.shader = shader;
            material.shaderKeywords = new string[0];
            RenderPipelines.ConfigureWater(material, ctx.Pipeline, new Color(w.Color[0], w.Color[1], w.Color[2], 1f), WaterAlpha, WaterSmoothness);
            EditorUtility.SetDirty(material);

            var go = new GameObject(w.Id);
            go.transform.SetParent(parent.transform, false);
            go.AddComponent<MeshFilter>().sharedMesh = mesh;
            go.AddComponent<MeshRenderer>().sharedMaterial = material;
        }
    }
}
