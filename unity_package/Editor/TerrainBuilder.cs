using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using Sketch2Scene.Core;
using UnityEditor;
using UnityEngine;

namespace Sketch2Scene.Editor
{
    /// <summary>
    /// The thin Unity layer: turns a validated Bundle (pure core) into assets under a
    /// target Assets/ folder and objects in the open scene. Re-importing the same
    /// bundle updates the existing root object instead of duplicating it.
    /// </summary>
    public static class TerrainBuilder
    {
        public const string RootPrefix = "Sketch2Scene ";

        public static GameObject Import(string bundleRoot, string assetFolder, Action<string, float> progress = null)
        {
            progress = progress ?? ((s, f) => { });
            var bundle = BundleReader.Open(bundleRoot); // throws BundleException with every code
            EnsureFolder(assetFolder);
            progress("Copying files", 0.05f);
            CopyFiles(bundle, assetFolder);
            AssetDatabase.Refresh();

            progress("Terrain layers", 0.2f);
            var layers = bundle.Layers.Select(l => BuildLayer(l, assetFolder)).ToArray();

            progress("Heightmap", 0.3f);
            var dataPath = BundlePaths.ImportTarget(assetFolder, "TerrainData.asset");
            var data = AssetDatabase.LoadAssetAtPath<TerrainData>(dataPath);
            bool created = data == null;
            if (created) data = new TerrainData();
            else Undo.RecordObject(data, "Re-import Sketch2Scene bundle");
            // heightmapResolution must be set before size: setting it rescales the size.
            data.heightmapResolution = bundle.HeightmapResolution;
            data.size = new Vector3(bundle.Size[0], bundle.Size[1], bundle.Size[2]);
            data.SetHeights(0, 0, bundle.ReadHeights());

            progress("Splatmaps", 0.45f);
            data.alphamapResolution = bundle.AlphamapResolution;
            data.terrainLayers = layers; // layers before SetAlphamaps, or the maps are dropped
            data.SetAlphamaps(0, 0, bundle.ReadAlphamaps());

            progress("Trees", 0.6f);
            var prefabs = bundle.Assets.ToDictionary(a => a.Id, a => AssetDatabase.LoadAssetAtPath<GameObject>(BundlePaths.ImportTarget(assetFolder, a.Path)));
            foreach (var kv in prefabs.Where(kv => kv.Value == null))
                Debug.LogError($"{ErrorCodes.AssetNotGlb}: glTFast did not import asset '{kv.Key}'");
            var protoIndex = new Dictionary<string, int>();
            data.treePrototypes = bundle.TreePrototypes.Select((p, i) =>
            {
                protoIndex[p.Id] = i;
                return new TreePrototype { prefab = prefabs[p.Asset], bendFactor = p.BendFactor };
            }).ToArray();
            data.SetTreeInstances(bundle.Trees.Select(t =>
            {
                var n = bundle.NormalizedTreePosition(t);
                return new TreeInstance
                {
                    position = new Vector3(n[0], n[1], n[2]),
                    widthScale = t.WidthScale,
                    heightScale = t.HeightScale,
                    rotation = t.RotationRad,
                    color = new Color32((byte)(t.Color[0] * 255), (byte)(t.Color[1] * 255), (byte)(t.Color[2] * 255), 255),
                    lightmapColor = new Color32(255, 255, 255, 255),
                    prototypeIndex = protoIndex[t.Prototype],
                };
            }).ToArray(), false);

            progress("Details", 0.7f);
            if (bundle.Details.Count > 0)
            {
                int res = bundle.Details[0].Resolution;
                data.SetDetailScatterMode(DetailScatterMode.InstanceCountMode); // the bundle's density semantics
                data.SetDetailResolution(res, Math.Min(128, res));
                data.detailPrototypes = bundle.Details.Select(d => BuildDetail(d, assetFolder, prefabs)).ToArray();
                for (int i = 0; i < bundle.Details.Count; i++)
                    data.SetDetailLayer(0, 0, i, bundle.ReadDetailLayer(bundle.Details[i]));
            }
            if (created) AssetDatabase.CreateAsset(data, dataPath);
            EditorUtility.SetDirty(data);

            progress("Scene objects", 0.8f);
            var root = FindOrCreateRoot(bundle, assetFolder);
            var terrainGo = FindOrCreateChild(root, "Terrain", () => Terrain.CreateTerrainGameObject(data));
            terrainGo.transform.position = new Vector3(bundle.Position[0], bundle.Position[1], bundle.Position[2]);
            var terrain = terrainGo.GetComponent<Terrain>();
            terrain.terrainData = data;
            var collider = terrainGo.GetComponent<TerrainCollider>();
            if (collider != null) collider.terrainData = data;

            var prefabRoot = ReplaceChild(root, "Prefabs");
            foreach (var p in bundle.Prefabs)
            {
                if (!prefabs.TryGetValue(p.Asset, out var source) || source == null) continue;
                var go = (GameObject)PrefabUtility.InstantiatePrefab(source);
                go.name = p.Id;
                go.transform.SetParent(prefabRoot.transform, false);
                go.transform.position = new Vector3(p.Position[0], p.Position[1], p.Position[2]);
                go.transform.rotation = new Quaternion(p.Rotation[0], p.Rotation[1], p.Rotation[2], p.Rotation[3]);
                go.transform.localScale = new Vector3(p.Scale[0], p.Scale[1], p.Scale[2]);
            }
            var waterRoot = ReplaceChild(root, "Water");
            foreach (var w in bundle.Water) BuildWater(w, waterRoot, assetFolder);

            progress("Saving", 0.95f);
            AssetDatabase.SaveAssets();
            return root;
        }

        static void EnsureFolder(string folder)
        {
            BundlePaths.ImportTarget(folder, "x"); // throws unless inside Assets/
            var parts = folder.Split('/');
            var current = parts[0];
            for (int i = 1; i < parts.Length; i++)
            {
                var next = current + "/" + parts[i];
                if (!AssetDatabase.IsValidFolder(next)) AssetDatabase.CreateFolder(current, parts[i]);
                current = next;
            }
        }

        static void CopyFiles(Bundle bundle, string assetFolder)
        {
            var paths = bundle.Layers.Select(l => l.Albedo).Concat(bundle.Layers.Where(l => l.Normal != null).Select(l => l.Normal))
                .Concat(bundle.Details.Where(d => d.Texture != null).Select(d => d.Texture)).Concat(bundle.Assets.Select(a => a.Path)).Distinct();
            foreach (var rel in paths)
            {
                var target = BundlePaths.ImportTarget(assetFolder, rel);
                var full = Path.GetFullPath(target);
                Directory.CreateDirectory(Path.GetDirectoryName(full));
                File.Copy(bundle.FullPath(rel), full, true);
            }
        }

        static TerrainLayer BuildLayer(TerrainLayerInfo info, string assetFolder)
        {
            var path = BundlePaths.ImportTarget(assetFolder, "layers/" + info.Name + ".terrainlayer");
            EnsureFolder(assetFolder + "/layers");
            var layer = AssetDatabase.LoadAssetAtPath<TerrainLayer>(path);
            bool created = layer == null;
            if (created) layer = new TerrainLayer();
            layer.diffuseTexture = AssetDatabase.LoadAssetAtPath<Texture2D>(BundlePaths.ImportTarget(assetFolder, info.Albedo));
            if (info.Normal != null)
            {
                var normalPath = BundlePaths.ImportTarget(assetFolder, info.Normal);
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
            if (created) AssetDatabase.CreateAsset(layer, path);
            EditorUtility.SetDirty(layer);
            return layer;
        }

        static DetailPrototype BuildDetail(DetailInfo d, string assetFolder, Dictionary<string, GameObject> prefabs)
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
                proto.usePrototypeMesh = true;
                proto.prototype = prefabs[d.Asset];
                proto.renderMode = DetailRenderMode.VertexLit;
            }
            else
            {
                proto.usePrototypeMesh = false;
                proto.prototypeTexture = AssetDatabase.LoadAssetAtPath<Texture2D>(BundlePaths.ImportTarget(assetFolder, d.Texture));
                proto.renderMode = DetailRenderMode.GrassBillboard;
            }
            return proto;
        }

        static void BuildWater(WaterInfo w, GameObject parent, string assetFolder)
        {
            var tris = Polygon.Triangulate(w.Outline);
            var mesh = new Mesh { name = w.Id };
            mesh.vertices = w.Outline.Select(p => new Vector3(p[0], w.Level, p[1])).ToArray();
            mesh.triangles = tris;
            mesh.RecalculateNormals();
            mesh.RecalculateBounds();
            var meshPath = BundlePaths.ImportTarget(assetFolder, "water/" + w.Id + ".asset");
            EnsureFolder(assetFolder + "/water");
            AssetDatabase.DeleteAsset(meshPath);
            AssetDatabase.CreateAsset(mesh, meshPath);
            var go = new GameObject(w.Id);
            go.transform.SetParent(parent.transform, false);
            go.AddComponent<MeshFilter>().sharedMesh = mesh;
            var material = new Material(Shader.Find("Standard")) { color = new Color(w.Color[0], w.Color[1], w.Color[2], 0.8f) };
            go.AddComponent<MeshRenderer>().sharedMaterial = material;
        }

        static GameObject FindOrCreateRoot(Bundle bundle, string assetFolder)
        {
            var name = RootPrefix + Path.GetFileName(assetFolder);
            var root = GameObject.Find(name);
            if (root == null)
            {
                root = new GameObject(name);
                Undo.RegisterCreatedObjectUndo(root, "Import Sketch2Scene bundle");
            }
            return root;
        }

        static GameObject FindOrCreateChild(GameObject root, string name, Func<GameObject> create)
        {
            var t = root.transform.Find(name);
            if (t != null) return t.gameObject;
            var go = create();
            go.name = name;
            go.transform.SetParent(root.transform, false);
            return go;
        }

        /// <summary>A fresh, empty child: re-imports replace prefabs and water instead of duplicating them.</summary>
        static GameObject ReplaceChild(GameObject root, string name)
        {
            var old = root.transform.Find(name);
            if (old != null) Undo.DestroyObjectImmediate(old.gameObject);
            var go = new GameObject(name);
            go.transform.SetParent(root.transform, false);
            Undo.RegisterCreatedObjectUndo(go, "Import Sketch2Scene bundle");
            return go;
        }
    }
}
