// Compile-only description of exactly the UnityEngine / UnityEditor members the
// Editor layer uses, so `make test` compiles that layer with Mono and a wrong call
// or a typo fails CI. Signatures follow Unity 2022.3's scripting reference and
// Unity-Technologies/UnityCsReference; each member names what it mirrors. Bodies
// are empty: nothing here runs. This folder ends in '~', so Unity never imports it.
#pragma warning disable CS0067, CS0649, CS0414
using System;

namespace UnityEngine
{
    public class Object // UnityEngine.Object
    {
        public string name { get; set; } // Object.name
    }

    public class Component : Object // UnityEngine.Component
    {
        public GameObject gameObject => null; // Component.gameObject
        public Transform transform => null; // Component.transform
        public T GetComponent<T>() => default(T); // Component.GetComponent<T>()
    }

    public class Behaviour : Component { } // UnityEngine.Behaviour
    public class ScriptableObject : Object { } // UnityEngine.ScriptableObject

    public sealed class GameObject : Object // UnityEngine.GameObject
    {
        public GameObject(string name) { } // GameObject(string name)
        public Transform transform => null; // GameObject.transform
        public T AddComponent<T>() where T : Component => null; // GameObject.AddComponent<T>()
        public T GetComponent<T>() => default(T); // GameObject.GetComponent<T>()
        public static GameObject Find(string name) => null; // GameObject.Find(string)
    }

    public class Transform : Component // UnityEngine.Transform
    {
        public Vector3 position { get; set; } // Transform.position
        public Quaternion rotation { get; set; } // Transform.rotation
        public Vector3 localScale { get; set; } // Transform.localScale
        public void SetParent(Transform parent, bool worldPositionStays) { } // Transform.SetParent(Transform, bool)
        public Transform Find(string n) => null; // Transform.Find(string)
    }

    public struct Vector2 { public float x, y; public Vector2(float x, float y) { this.x = x; this.y = y; } } // Vector2(float, float)
    public struct Vector3 { public float x, y, z; public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; } } // Vector3(float, float, float)
    public struct Quaternion { public float x, y, z, w; public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; } } // Quaternion(float, float, float, float)
    public struct Color { public float r, g, b, a; public Color(float r, float g, float b, float a) { this.r = r; this.g = g; this.b = b; this.a = a; } } // Color(float, float, float, float)
    public struct Color32 { public byte r, g, b, a; public Color32(byte r, byte g, byte b, byte a) { this.r = r; this.g = g; this.b = b; this.a = a; } } // Color32(byte, byte, byte, byte)

    public class Texture : Object { } // UnityEngine.Texture
    public sealed class Texture2D : Texture { } // UnityEngine.Texture2D
    public sealed class Shader : Object { public static Shader Find(string name) => null; } // Shader.Find(string)
    public class Material : Object // UnityEngine.Material
    {
        public Material(Shader shader) { } // Material(Shader)
        public Color color { get; set; } // Material.color
    }

    public sealed class Mesh : Object // UnityEngine.Mesh
    {
        public Vector3[] vertices { get; set; } // Mesh.vertices
        public int[] triangles { get; set; } // Mesh.triangles
        public void RecalculateNormals() { } // Mesh.RecalculateNormals()
        public void RecalculateBounds() { } // Mesh.RecalculateBounds()
    }

    public sealed class MeshFilter : Component { public Mesh sharedMesh { get; set; } } // MeshFilter.sharedMesh
    public class Renderer : Component { public Material sharedMaterial { get; set; } } // Renderer.sharedMaterial
    public sealed class MeshRenderer : Renderer { } // UnityEngine.MeshRenderer

    public static class Debug // UnityEngine.Debug
    {
        public static void Log(object message) { } // Debug.Log(object)
        public static void LogWarning(object message) { } // Debug.LogWarning(object)
        public static void LogError(object message) { } // Debug.LogError(object)
    }

    public enum DetailRenderMode { GrassBillboard, VertexLit, Grass } // UnityEngine.DetailRenderMode
    public enum DetailScatterMode { CoverageMode, InstanceCountMode } // UnityEngine.DetailScatterMode (2022.2+)

    public sealed class TerrainLayer : Object // UnityEngine.TerrainLayer
    {
        public TerrainLayer() { } // TerrainLayer()
        public Texture2D diffuseTexture { get; set; } // TerrainLayer.diffuseTexture
        public Texture2D normalMapTexture { get; set; } // TerrainLayer.normalMapTexture
        public float normalScale { get; set; } // TerrainLayer.normalScale
        public Vector2 tileSize { get; set; } // TerrainLayer.tileSize
        public Vector2 tileOffset { get; set; } // TerrainLayer.tileOffset
        public float metallic { get; set; } // TerrainLayer.metallic
        public float smoothness { get; set; } // TerrainLayer.smoothness
    }

    public sealed class TreePrototype // UnityEngine.TreePrototype
    {
        public GameObject prefab { get; set; } // TreePrototype.prefab
        public float bendFactor { get; set; } // TreePrototype.bendFactor
    }

    public struct TreeInstance // UnityEngine.TreeInstance
    {
        public Vector3 position; // TreeInstance.position (normalized 0..1)
        public float widthScale; // TreeInstance.widthScale
        public float heightScale; // TreeInstance.heightScale
        public float rotation; // TreeInstance.rotation (radians)
        public Color32 color; // TreeInstance.color
        public Color32 lightmapColor; // TreeInstance.lightmapColor
        public int prototypeIndex; // TreeInstance.prototypeIndex
    }

    public sealed class DetailPrototype // UnityEngine.DetailPrototype
    {
        public GameObject prototype { get; set; } // DetailPrototype.prototype
        public Texture2D prototypeTexture { get; set; } // DetailPrototype.prototypeTexture
        public float minWidth { get; set; } // DetailPrototype.minWidth
        public float maxWidth { get; set; } // DetailPrototype.maxWidth
        public float minHeight { get; set; } // DetailPrototype.minHeight
        public float maxHeight { get; set; } // DetailPrototype.maxHeight
        public float noiseSpread { get; set; } // DetailPrototype.noiseSpread
        public Color healthyColor { get; set; } // DetailPrototype.healthyColor
        public Color dryColor { get; set; } // DetailPrototype.dryColor
        public DetailRenderMode renderMode { get; set; } // DetailPrototype.renderMode
        public bool usePrototypeMesh { get; set; } // DetailPrototype.usePrototypeMesh
    }

    public sealed class TerrainData : Object // UnityEngine.TerrainData
    {
        public TerrainData() { } // TerrainData()
        public int heightmapResolution { get; set; } // TerrainData.heightmapResolution
        public Vector3 size { get; set; } // TerrainData.size
        public void SetHeights(int xBase, int yBase, float[,] heights) { } // TerrainData.SetHeights(int, int, float[,])
        public float[,] GetHeights(int xBase, int yBase, int width, int height) => null; // TerrainData.GetHeights(int, int, int, int)
        public float[,,] GetAlphamaps(int x, int y, int width, int height) => null; // TerrainData.GetAlphamaps(int, int, int, int)
        public int alphamapResolution { get; set; } // TerrainData.alphamapResolution
        public TerrainLayer[] terrainLayers { get; set; } // TerrainData.terrainLayers
        public void SetAlphamaps(int x, int y, float[,,] map) { } // TerrainData.SetAlphamaps(int, int, float[,,])
        public TreePrototype[] treePrototypes { get; set; } // TerrainData.treePrototypes
        public void SetTreeInstances(TreeInstance[] instances, bool snapToHeightmap) { } // TerrainData.SetTreeInstances(TreeInstance[], bool)
        public DetailPrototype[] detailPrototypes { get; set; } // TerrainData.detailPrototypes
        public void SetDetailResolution(int detailResolution, int resolutionPerPatch) { } // TerrainData.SetDetailResolution(int, int)
        public void SetDetailScatterMode(DetailScatterMode scatterMode) { } // TerrainData.SetDetailScatterMode(DetailScatterMode)
        public void SetDetailLayer(int xBase, int yBase, int layer, int[,] details) { } // TerrainData.SetDetailLayer(int, int, int, int[,])
    }

    public sealed class Terrain : Behaviour // UnityEngine.Terrain
    {
        public TerrainData terrainData { get; set; } // Terrain.terrainData
        public static GameObject CreateTerrainGameObject(TerrainData assignTerrain) => null; // Terrain.CreateTerrainGameObject(TerrainData)
    }

    public sealed class TerrainCollider : Component { public TerrainData terrainData { get; set; } } // TerrainCollider.terrainData

    public sealed class GUILayoutOption { } // UnityEngine.GUILayoutOption
    public static class GUILayout // UnityEngine.GUILayout
    {
        public static bool Button(string text, params GUILayoutOption[] options) => false; // GUILayout.Button(string, params GUILayoutOption[])
        public static GUILayoutOption Width(float width) => null; // GUILayout.Width(float)
    }
}

namespace UnityEditor
{
    using UnityEngine;

    [AttributeUsage(AttributeTargets.Method, AllowMultiple = true)]
    public sealed class MenuItem : Attribute { public MenuItem(string itemName) { } } // MenuItem(string)

    public class EditorWindow : ScriptableObject // UnityEditor.EditorWindow
    {
        public static T GetWindow<T>(bool utility, string title, bool focus) where T : EditorWindow => null; // EditorWindow.GetWindow<T>(bool, string, bool)
    }

    public static class EditorGUILayout // UnityEditor.EditorGUILayout
    {
        public static void LabelField(string label, params GUILayoutOption[] options) { } // EditorGUILayout.LabelField(string, params GUILayoutOption[])
        public static void BeginHorizontal(params GUILayoutOption[] options) { } // EditorGUILayout.BeginHorizontal(params GUILayoutOption[]) (returns Rect in Unity; unused here)
        public static void EndHorizontal() { } // EditorGUILayout.EndHorizontal()
        public static string TextField(string text, params GUILayoutOption[] options) => text; // EditorGUILayout.TextField(string, params GUILayoutOption[])
        public static string TextField(string label, string text, params GUILayoutOption[] options) => text; // EditorGUILayout.TextField(string, string, params GUILayoutOption[])
    }

    public static class EditorUtility // UnityEditor.EditorUtility
    {
        public static string OpenFolderPanel(string title, string folder, string defaultName) => ""; // EditorUtility.OpenFolderPanel(string, string, string)
        public static void DisplayProgressBar(string title, string info, float progress) { } // EditorUtility.DisplayProgressBar(string, string, float)
        public static void ClearProgressBar() { } // EditorUtility.ClearProgressBar()
        public static void SetDirty(Object target) { } // EditorUtility.SetDirty(Object)
    }

    public static class AssetDatabase // UnityEditor.AssetDatabase
    {
        public static T LoadAssetAtPath<T>(string assetPath) where T : Object => null; // AssetDatabase.LoadAssetAtPath<T>(string)
        public static void CreateAsset(Object asset, string path) { } // AssetDatabase.CreateAsset(Object, string)
        public static bool DeleteAsset(string path) => false; // AssetDatabase.DeleteAsset(string)
        public static void Refresh() { } // AssetDatabase.Refresh()
        public static void SaveAssets() { } // AssetDatabase.SaveAssets()
        public static bool IsValidFolder(string path) => false; // AssetDatabase.IsValidFolder(string)
        public static string CreateFolder(string parentFolder, string newFolderName) => ""; // AssetDatabase.CreateFolder(string, string)
    }

    public class AssetImporter : Object // UnityEditor.AssetImporter
    {
        public static AssetImporter GetAtPath(string path) => null; // AssetImporter.GetAtPath(string)
        public void SaveAndReimport() { } // AssetImporter.SaveAndReimport()
    }

    public enum TextureImporterType { Default = 0, NormalMap = 1 } // UnityEditor.TextureImporterType

    public sealed class TextureImporter : AssetImporter { public TextureImporterType textureType { get; set; } } // TextureImporter.textureType

    public static class Undo // UnityEditor.Undo
    {
        public static void RecordObject(Object objectToUndo, string name) { } // Undo.RecordObject(Object, string)
        public static void RegisterCreatedObjectUndo(Object objectToUndo, string name) { } // Undo.RegisterCreatedObjectUndo(Object, string)
        public static void DestroyObjectImmediate(Object objectToUndo) { } // Undo.DestroyObjectImmediate(Object)
    }

    public static class PrefabUtility { public static Object InstantiatePrefab(Object assetComponentOrGameObject) => null; } // PrefabUtility.InstantiatePrefab(Object)

    public static class Selection { public static GameObject activeGameObject { get; set; } } // Selection.activeGameObject
}
