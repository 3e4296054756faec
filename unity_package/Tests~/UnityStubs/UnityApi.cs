// The UnityEngine / UnityEditor members the Editor layer uses, with in-memory
// behaviour, so that `make test` compiles that layer with Mono (a wrong call or a
// typo fails CI) and runs it (tests/unity_package/test_import_behaviour.py).
//
// Signatures follow Unity 2022.3's scripting reference and
// Unity-Technologies/UnityCsReference (branch 2022.3); each member names what it
// mirrors. Where Unity has a rule that decides whether an import works, the stub
// reproduces it and names the file it comes from; where the rule lives in native
// code (no C# source), the comment says so and the stub throws where Unity logs,
// so that a test cannot pass over it. Everything else is plain storage.
//
// Test-only inspection (what the terrain would draw, the asset database's listing,
// the undo stack, the logs) is `internal`, visible to the stub-backed test
// assembly only, so the Editor layer cannot call what Unity does not have.
// This folder ends in '~', so Unity never imports it.
#pragma warning disable CS0067, CS0649, CS0414, CS0660, CS0661
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Runtime.CompilerServices;

[assembly: InternalsVisibleTo("Sketch2Scene.StubTests")]

namespace UnityEngine
{
    public enum HideFlags { None = 0 } // UnityEngine.HideFlags (unused values left out)

    public class Object // UnityEngine.Object
    {
        static int s_NextId;
        internal readonly int m_InstanceId = ++s_NextId;
        internal bool m_Destroyed;
        internal string m_AssetPath; // non-null: a persistent object (an asset or part of one)

        public string name { get; set; } // Object.name
        public HideFlags hideFlags { get; set; } // Object.hideFlags
        public int GetInstanceID() => m_InstanceId; // Object.GetInstanceID()

        // Unity's "fake null": a destroyed object compares equal to null (Object.op_Equality).
        internal static bool IsNull(Object o) => ReferenceEquals(o, null) || o.m_Destroyed;
        public static bool operator ==(Object x, Object y) // Object.operator ==
        {
            bool xn = IsNull(x), yn = IsNull(y);
            return xn || yn ? xn && yn : ReferenceEquals(x, y);
        }
        public static bool operator !=(Object x, Object y) => !(x == y); // Object.operator !=
        public static implicit operator bool(Object exists) => !IsNull(exists); // Object.operator bool
        public override bool Equals(object other) => other is Object o ? this == o : other == null && IsNull(this);
        public override int GetHashCode() => m_InstanceId;
        public override string ToString() => $"{name} ({GetType().Name})";

        public static void DestroyImmediate(Object obj) => DestroyImmediate(obj, false); // Object.DestroyImmediate(Object)
        public static void DestroyImmediate(Object obj, bool allowDestroyingAssets) // Object.DestroyImmediate(Object, bool)
        {
            if (IsNull(obj)) return;
            // Unity refuses ("Destroying assets is not permitted to avoid data loss") and logs; the stub throws.
            if (obj.m_AssetPath != null && !allowDestroyingAssets)
                throw new InvalidOperationException($"Destroying assets is not permitted to avoid data loss: {obj}");
            obj.DestroyNow();
        }

        public static T Instantiate<T>(T original) where T : Object // Object.Instantiate<T>(T)
        {
            if (original is GameObject go) return (T)(Object)Fake.CloneHierarchy(go, null);
            if (original is Component c) return (T)(Object)Fake.CloneHierarchy(c.gameObject, null).GetComponent(c.GetType());
            var copy = (T)original.CloneObject();
            copy.name = original.name + "(Clone)";
            return copy;
        }

        internal virtual void DestroyNow() { m_Destroyed = true; }
        internal virtual Object CloneObject() => (Object)MemberwiseClone();

        // Undo: the serialized state of the object. Unity records every serialized
        // property; the stubs record what the importer changes.
        internal virtual object CaptureState() => name;
        internal virtual void RestoreState(object state) { name = (string)state; }
    }

    public class Component : Object // UnityEngine.Component
    {
        internal GameObject m_GameObject;
        public GameObject gameObject => m_GameObject; // Component.gameObject
        public Transform transform => m_GameObject.transform; // Component.transform
        public T GetComponent<T>() => m_GameObject.GetComponent<T>(); // Component.GetComponent<T>()
        public T[] GetComponentsInChildren<T>(bool includeInactive) => m_GameObject.GetComponentsInChildren<T>(includeInactive); // Component.GetComponentsInChildren<T>(bool)
        internal override void DestroyNow()
        {
            base.DestroyNow();
            if (!ReferenceEquals(m_GameObject, null)) m_GameObject.m_Components.Remove(this);
        }
        // Copies the component's fields onto `copy` (same type), remapping references inside the cloned hierarchy.
        internal virtual void CopyTo(Component copy, Dictionary<Object, Object> map) { }
    }

    public class Behaviour : Component // UnityEngine.Behaviour
    {
        public bool enabled { get; set; } = true; // Behaviour.enabled
    }

    public class ScriptableObject : Object // UnityEngine.ScriptableObject
    {
        public static T CreateInstance<T>() where T : ScriptableObject => (T)Activator.CreateInstance(typeof(T), true); // ScriptableObject.CreateInstance<T>()
    }

    public sealed class TextAsset : Object // UnityEngine.TextAsset
    {
        internal string m_Text;
        public string text => m_Text; // TextAsset.text
    }

    public sealed class GameObject : Object // UnityEngine.GameObject
    {
        internal readonly List<Component> m_Components = new List<Component>();
        internal bool m_ActiveSelf = true;

        public GameObject() : this("New Game Object") { } // GameObject()
        public GameObject(string name) // GameObject(string name): created in the active scene
        {
            this.name = name;
            var t = new Transform { m_GameObject = this };
            m_Components.Add(t);
            Fake.SceneObjects.Add(this);
        }

        public Transform transform => (Transform)m_Components[0]; // GameObject.transform
        public bool activeSelf => m_ActiveSelf; // GameObject.activeSelf
        public void SetActive(bool value) { m_ActiveSelf = value; } // GameObject.SetActive(bool)
        public int layer { get; set; } // GameObject.layer
        public SceneManagement.Scene scene => new SceneManagement.Scene(); // GameObject.scene

        public T AddComponent<T>() where T : Component => (T)AddComponent(typeof(T)); // GameObject.AddComponent<T>()
        public Component AddComponent(Type componentType) // GameObject.AddComponent(Type)
        {
            if (componentType == typeof(Transform)) throw new InvalidOperationException("a GameObject has exactly one Transform");
            var c = (Component)Activator.CreateInstance(componentType, true);
            c.m_GameObject = this;
            c.m_AssetPath = m_AssetPath;
            m_Components.Add(c);
            return c;
        }
        public T GetComponent<T>() => m_Components.Where(c => !c.m_Destroyed).OfType<T>().FirstOrDefault(); // GameObject.GetComponent<T>()
        public Component GetComponent(Type type) => m_Components.FirstOrDefault(c => !c.m_Destroyed && type.IsInstanceOfType(c)); // GameObject.GetComponent(Type)
        public T[] GetComponentsInChildren<T>(bool includeInactive) // GameObject.GetComponentsInChildren<T>(bool)
        {
            var found = new List<T>();
            Collect(this, includeInactive, found);
            return found.ToArray();
        }
        public T[] GetComponentsInChildren<T>() => GetComponentsInChildren<T>(false); // GameObject.GetComponentsInChildren<T>()
        static void Collect<T>(GameObject go, bool includeInactive, List<T> found)
        {
            if (!includeInactive && !go.m_ActiveSelf) return;
            found.AddRange(go.m_Components.Where(c => !c.m_Destroyed).OfType<T>());
            foreach (var child in go.transform.m_Children) Collect(child.gameObject, includeInactive, found);
        }

        public static GameObject Find(string name) // GameObject.Find(string): active scene objects only
            => Fake.SceneObjects.Where(g => !g.m_Destroyed && g.m_AssetPath == null && g.activeInHierarchy).FirstOrDefault(g => g.name == name);

        internal bool activeInHierarchy => m_ActiveSelf && (transform.m_Parent == null || transform.m_Parent.gameObject.activeInHierarchy);

        internal override void DestroyNow()
        {
            foreach (var child in transform.m_Children.ToList()) child.gameObject.DestroyNow();
            foreach (var c in m_Components.ToList()) c.m_Destroyed = true;
            if (transform.m_Parent != null) transform.m_Parent.m_Children.Remove(transform);
            m_Destroyed = true;
        }

        internal override object CaptureState() => Tuple.Create(name, m_ActiveSelf, layer);
        internal override void RestoreState(object state)
        {
            var s = (Tuple<string, bool, int>)state;
            name = s.Item1;
            m_ActiveSelf = s.Item2;
            layer = s.Item3;
        }
    }

    public class Transform : Component // UnityEngine.Transform
    {
        internal Transform m_Parent;
        internal readonly List<Transform> m_Children = new List<Transform>();
        public Vector3 localPosition { get; set; } // Transform.localPosition
        public Quaternion localRotation { get; set; } = Quaternion.identity; // Transform.localRotation
        public Vector3 localScale { get; set; } = Vector3.one; // Transform.localScale

        public Transform parent { get => m_Parent; set => SetParent(value, true); } // Transform.parent
        public int childCount => m_Children.Count; // Transform.childCount
        public Transform GetChild(int index) => m_Children[index]; // Transform.GetChild(int)

        public Vector3 position // Transform.position (world)
        {
            get => m_Parent == null ? localPosition : m_Parent.TransformPoint(localPosition);
            set => localPosition = m_Parent == null ? value : m_Parent.InverseTransformPoint(value);
        }
        public Quaternion rotation // Transform.rotation (world)
        {
            get => m_Parent == null ? localRotation : m_Parent.rotation * localRotation;
            set => localRotation = m_Parent == null ? value : Quaternion.Inverse(m_Parent.rotation) * value;
        }
        public Vector3 lossyScale => m_Parent == null ? localScale : Vector3.Scale(m_Parent.lossyScale, localScale); // Transform.lossyScale (no shear)

        public Vector3 TransformPoint(Vector3 p) => position + rotation * Vector3.Scale(lossyScale, p); // Transform.TransformPoint(Vector3)
        public Vector3 InverseTransformPoint(Vector3 p) // Transform.InverseTransformPoint(Vector3)
        {
            var s = lossyScale;
            var q = Quaternion.Inverse(rotation) * (p - position);
            return new Vector3(q.x / s.x, q.y / s.y, q.z / s.z);
        }

        public void SetParent(Transform parent) => SetParent(parent, true); // Transform.SetParent(Transform)
        public void SetParent(Transform parent, bool worldPositionStays) // Transform.SetParent(Transform, bool)
        {
            Vector3 wp = position;
            Quaternion wr = rotation;
            if (m_Parent != null) m_Parent.m_Children.Remove(this);
            m_Parent = parent;
            if (parent != null) parent.m_Children.Add(this);
            if (worldPositionStays) { position = wp; rotation = wr; }
        }

        public Transform Find(string n) // Transform.Find(string): a direct child, or a path of names
        {
            Transform current = this;
            foreach (var part in n.Split('/'))
            {
                current = current.m_Children.FirstOrDefault(c => !c.m_Destroyed && c.gameObject.name == part);
                if (current == null) return null;
            }
            return current;
        }

        internal override object CaptureState() => Tuple.Create(localPosition, localRotation, localScale, m_Parent, m_Parent == null ? -1 : m_Parent.m_Children.IndexOf(this));
        internal override void RestoreState(object state)
        {
            var s = (Tuple<Vector3, Quaternion, Vector3, Transform, int>)state;
            if (m_Parent != s.Item4)
            {
                if (m_Parent != null) m_Parent.m_Children.Remove(this);
                m_Parent = s.Item4;
                if (m_Parent != null) m_Parent.m_Children.Insert(Math.Min(s.Item5, m_Parent.m_Children.Count), this);
            }
            localPosition = s.Item1;
            localRotation = s.Item2;
            localScale = s.Item3;
        }
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map)
        {
            var t = (Transform)copy;
            t.localPosition = localPosition;
            t.localRotation = localRotation;
            t.localScale = localScale;
        }
    }

    public struct Vector2 // UnityEngine.Vector2
    {
        public float x, y;
        public Vector2(float x, float y) { this.x = x; this.y = y; } // Vector2(float, float)
        public override string ToString() => $"({x}, {y})";
    }

    public struct Vector3 // UnityEngine.Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; } // Vector3(float, float, float)
        public static Vector3 zero => new Vector3(0, 0, 0); // Vector3.zero
        public static Vector3 one => new Vector3(1, 1, 1); // Vector3.one
        public static Vector3 up => new Vector3(0, 1, 0); // Vector3.up
        public static Vector3 operator +(Vector3 a, Vector3 b) => new Vector3(a.x + b.x, a.y + b.y, a.z + b.z);
        public static Vector3 operator -(Vector3 a, Vector3 b) => new Vector3(a.x - b.x, a.y - b.y, a.z - b.z);
        public static Vector3 operator *(Vector3 a, float d) => new Vector3(a.x * d, a.y * d, a.z * d);
        public static Vector3 Scale(Vector3 a, Vector3 b) => new Vector3(a.x * b.x, a.y * b.y, a.z * b.z); // Vector3.Scale
        public static Vector3 Cross(Vector3 a, Vector3 b) => new Vector3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); // Vector3.Cross
        public Vector3 normalized { get { var m = (float)Math.Sqrt(x * x + y * y + z * z); return m > 1e-12f ? new Vector3(x / m, y / m, z / m) : zero; } } // Vector3.normalized
        public override string ToString() => $"({x}, {y}, {z})";
    }

    public struct Quaternion // UnityEngine.Quaternion
    {
        public float x, y, z, w;
        public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; } // Quaternion(float, float, float, float)
        public static Quaternion identity => new Quaternion(0, 0, 0, 1); // Quaternion.identity
        public static Quaternion Inverse(Quaternion q) => new Quaternion(-q.x, -q.y, -q.z, q.w); // Quaternion.Inverse (unit quaternions)
        public static Quaternion operator *(Quaternion a, Quaternion b) => new Quaternion(
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
            a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x,
            a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
        public static Vector3 operator *(Quaternion q, Vector3 v)
        {
            var p = q * new Quaternion(v.x, v.y, v.z, 0) * Inverse(q);
            return new Vector3(p.x, p.y, p.z);
        }
        public override string ToString() => $"({x}, {y}, {z}, {w})";
    }

    public struct Color // UnityEngine.Color
    {
        public float r, g, b, a;
        public Color(float r, float g, float b, float a) { this.r = r; this.g = g; this.b = b; this.a = a; } // Color(float, float, float, float)
        public Color(float r, float g, float b) : this(r, g, b, 1f) { } // Color(float, float, float)
        public static Color white => new Color(1, 1, 1, 1); // Color.white
        public override string ToString() => $"RGBA({r}, {g}, {b}, {a})";
    }

    public struct Color32 // UnityEngine.Color32
    {
        public byte r, g, b, a;
        public Color32(byte r, byte g, byte b, byte a) { this.r = r; this.g = g; this.b = b; this.a = a; } // Color32(byte, byte, byte, byte)
        // Runtime/Export/Math/Color32.cs: rounds, after clamping to 0..1 (Mathf.Round is Math.Round).
        public static implicit operator Color32(Color c) => new Color32(To8(c.r), To8(c.g), To8(c.b), To8(c.a)); // Color32.implicit operator Color32(Color)
        public static implicit operator Color(Color32 c) => new Color(c.r / 255f, c.g / 255f, c.b / 255f, c.a / 255f); // Color32.implicit operator Color(Color32)
        static byte To8(float v) => (byte)(float)Math.Round(Math.Min(1f, Math.Max(0f, v)) * 255f);
    }

    public struct Bounds // UnityEngine.Bounds
    {
        public Vector3 center, size;
        public Bounds(Vector3 center, Vector3 size) { this.center = center; this.size = size; } // Bounds(Vector3, Vector3)
    }

    public class Texture : Object // UnityEngine.Texture
    {
        public virtual int width { get; set; } // Texture.width
        public virtual int height { get; set; } // Texture.height
    }

    public sealed class Texture2D : Texture // UnityEngine.Texture2D
    {
        internal float[] m_Rgba; // alphamap textures only: A x A x 4 weights
        public Texture2D(int width, int height) { this.width = width; this.height = height; } // Texture2D(int, int)
        internal Texture2D() { }
        // The alphamap texel data is the texture's serialized state (Undo.RegisterCompleteObjectUndo(alphamapTextures)).
        internal override object CaptureState() => Tuple.Create(name, width, height, m_Rgba == null ? null : (float[])m_Rgba.Clone());
        internal override void RestoreState(object state)
        {
            var s = (Tuple<string, int, int, float[]>)state;
            name = s.Item1; width = s.Item2; height = s.Item3;
            m_Rgba = s.Item4 == null ? null : (float[])s.Item4.Clone();
        }
    }

    public sealed class Shader : Object // UnityEngine.Shader
    {
        internal string m_PipelineTag; // SubShader tag "RenderPipeline": "" for the built-in shaders
        internal string m_MainColor = "_Color"; // the [MainColor] property (Material.color)
        internal string m_MainTexture = "_MainTex"; // the [MainTexture] property (Material.mainTexture)
        internal int m_RenderQueue = 2000;
        public int renderQueue => m_RenderQueue; // Shader.renderQueue
        public bool isSupported => true; // Shader.isSupported
        public static Shader Find(string name) // Shader.Find(string): null unless the shader is in the project
            => Fake.Shaders.TryGetValue(name, out var s) ? s : null;
    }

    public class Material : Object // UnityEngine.Material
    {
        internal readonly Dictionary<string, float> m_Floats = new Dictionary<string, float>();
        internal readonly Dictionary<string, Color> m_Colors = new Dictionary<string, Color>();
        internal readonly Dictionary<string, Texture> m_Textures = new Dictionary<string, Texture>();
        internal readonly HashSet<string> m_Keywords = new HashSet<string>();
        internal readonly Dictionary<string, string> m_Tags = new Dictionary<string, string>();
        internal readonly HashSet<string> m_DisabledPasses = new HashSet<string>();
        int m_RenderQueue = -1;

        public Material(Shader shader) { this.shader = shader; } // Material(Shader)
        public Material(Material source) // Material(Material)
        {
            shader = source.shader;
            CopyFrom(source);
        }
        public Shader shader { get; set; } // Material.shader
        public Color color { get => GetColor(shader.m_MainColor); set => SetColor(shader.m_MainColor, value); } // Material.color ([MainColor])
        public Texture mainTexture { get => GetTexture(shader.m_MainTexture); set => SetTexture(shader.m_MainTexture, value); } // Material.mainTexture ([MainTexture])
        public int renderQueue { get => m_RenderQueue < 0 ? shader.m_RenderQueue : m_RenderQueue; set => m_RenderQueue = value; } // Material.renderQueue (-1: the shader's)
        public bool enableInstancing { get; set; } // Material.enableInstancing
        public bool HasProperty(string name) => true; // Material.HasProperty(string): the stub shaders declare every property
        public void SetFloat(string name, float value) => m_Floats[name] = value; // Material.SetFloat(string, float)
        public float GetFloat(string name) => m_Floats.TryGetValue(name, out var v) ? v : 0f; // Material.GetFloat(string)
        public void SetInt(string name, int value) => m_Floats[name] = value; // Material.SetInt(string, int) (stored as a float, as Unity does)
        public int GetInt(string name) => (int)GetFloat(name); // Material.GetInt(string)
        public void SetColor(string name, Color value) => m_Colors[name] = value; // Material.SetColor(string, Color)
        public Color GetColor(string name) => m_Colors.TryGetValue(name, out var v) ? v : new Color(0, 0, 0, 0); // Material.GetColor(string)
        public void SetTexture(string name, Texture value) => m_Textures[name] = value; // Material.SetTexture(string, Texture)
        public Texture GetTexture(string name) => m_Textures.TryGetValue(name, out var v) ? v : null; // Material.GetTexture(string)
        public void EnableKeyword(string keyword) => m_Keywords.Add(keyword); // Material.EnableKeyword(string)
        public void DisableKeyword(string keyword) => m_Keywords.Remove(keyword); // Material.DisableKeyword(string)
        public bool IsKeywordEnabled(string keyword) => m_Keywords.Contains(keyword); // Material.IsKeywordEnabled(string)
        public string[] shaderKeywords { get => m_Keywords.OrderBy(k => k, StringComparer.Ordinal).ToArray(); set { m_Keywords.Clear(); if (value != null) m_Keywords.UnionWith(value); } } // Material.shaderKeywords
        public void SetOverrideTag(string tag, string val) { if (string.IsNullOrEmpty(val)) m_Tags.Remove(tag); else m_Tags[tag] = val; } // Material.SetOverrideTag(string, string)
        public string GetTag(string tag, bool searchFallbacks) // Material.GetTag(string, bool): an override, else the shader's tag
        {
            if (m_Tags.TryGetValue(tag, out var v)) return v;
            return tag == "RenderPipeline" && shader != null ? shader.m_PipelineTag : "";
        }
        public void SetShaderPassEnabled(string passName, bool enabled) { if (enabled) m_DisabledPasses.Remove(passName); else m_DisabledPasses.Add(passName); } // Material.SetShaderPassEnabled(string, bool)
        public bool GetShaderPassEnabled(string passName) => !m_DisabledPasses.Contains(passName); // Material.GetShaderPassEnabled(string)

        void CopyFrom(Material m)
        {
            name = m.name;
            m_Floats.Clear(); foreach (var kv in m.m_Floats) m_Floats[kv.Key] = kv.Value;
            m_Colors.Clear(); foreach (var kv in m.m_Colors) m_Colors[kv.Key] = kv.Value;
            m_Textures.Clear(); foreach (var kv in m.m_Textures) m_Textures[kv.Key] = kv.Value;
            m_Keywords.Clear(); m_Keywords.UnionWith(m.m_Keywords);
            m_Tags.Clear(); foreach (var kv in m.m_Tags) m_Tags[kv.Key] = kv.Value;
            m_DisabledPasses.Clear(); m_DisabledPasses.UnionWith(m.m_DisabledPasses);
            m_RenderQueue = m.m_RenderQueue;
            enableInstancing = m.enableInstancing;
        }
        internal override Object CloneObject() => new Material(this);
        internal override object CaptureState() { var copy = new Material(this); return copy; }
        internal override void RestoreState(object state) { var m = (Material)state; shader = m.shader; CopyFrom(m); }
    }

    public sealed class Mesh : Object // UnityEngine.Mesh
    {
        internal Vector3[] m_Vertices = new Vector3[0];
        internal Vector3[] m_Normals = new Vector3[0];
        internal Vector2[] m_Uv = new Vector2[0];
        internal List<int[]> m_SubMeshes = new List<int[]> { new int[0] };
        Rendering.IndexFormat m_IndexFormat = Rendering.IndexFormat.UInt16;

        public Mesh() { } // Mesh()
        public void Clear() { m_Vertices = new Vector3[0]; m_Normals = new Vector3[0]; m_Uv = new Vector2[0]; m_SubMeshes = new List<int[]> { new int[0] }; } // Mesh.Clear() (keeps indexFormat)

        // Runtime/Export/Graphics/Mesh.bindings.cs declares indexFormat; the 65,535-vertex
        // limit of 16-bit indices is checked natively, where Unity logs "Mesh.vertices is too
        // large" and keeps the old vertices. The stub throws.
        public Rendering.IndexFormat indexFormat // Mesh.indexFormat
        {
            get => m_IndexFormat;
            set
            {
                if (value == Rendering.IndexFormat.UInt16 && m_Vertices.Length > 65535)
                    throw new InvalidOperationException($"Mesh '{name}': {m_Vertices.Length} vertices do not fit 16-bit indices");
                m_IndexFormat = value;
            }
        }
        public int vertexCount => m_Vertices.Length; // Mesh.vertexCount
        public Vector3[] vertices // Mesh.vertices
        {
            get => (Vector3[])m_Vertices.Clone();
            set
            {
                if (m_IndexFormat == Rendering.IndexFormat.UInt16 && value.Length > 65535)
                    throw new InvalidOperationException($"Mesh.vertices is too large: {value.Length} vertices with 16-bit indices (mesh '{name}'; set indexFormat = UInt32 first)");
                m_Vertices = (Vector3[])value.Clone();
            }
        }
        public Vector3[] normals { get => (Vector3[])m_Normals.Clone(); set => m_Normals = (Vector3[])value.Clone(); } // Mesh.normals
        public Vector2[] uv { get => (Vector2[])m_Uv.Clone(); set => m_Uv = (Vector2[])value.Clone(); } // Mesh.uv
        public int subMeshCount // Mesh.subMeshCount
        {
            get => m_SubMeshes.Count;
            set { while (m_SubMeshes.Count < value) m_SubMeshes.Add(new int[0]); while (m_SubMeshes.Count > value) m_SubMeshes.RemoveAt(m_SubMeshes.Count - 1); }
        }
        public int[] triangles // Mesh.triangles (all submeshes; setting makes one submesh)
        {
            get => m_SubMeshes.SelectMany(s => s).ToArray();
            set { subMeshCount = 1; SetTriangles(value, 0); }
        }
        public void SetTriangles(int[] triangles, int submesh) // Mesh.SetTriangles(int[], int)
        {
            // Mesh.cs checks the submesh index (CheckCanAccessSubmeshTriangles); the native side
            // refuses "Some indices are referencing out of bounds vertices".
            if (submesh < 0 || submesh >= m_SubMeshes.Count) throw new IndexOutOfRangeException($"submesh {submesh} of {m_SubMeshes.Count}");
            if (triangles.Length % 3 != 0) throw new ArgumentException("triangle index count must be a multiple of 3");
            if (triangles.Any(i => i < 0 || i >= m_Vertices.Length))
                throw new ArgumentException($"Failed setting triangles. Some indices are referencing out of bounds vertices (mesh '{name}', {m_Vertices.Length} vertices)");
            m_SubMeshes[submesh] = (int[])triangles.Clone();
        }
        public int[] GetTriangles(int submesh) => (int[])m_SubMeshes[submesh].Clone(); // Mesh.GetTriangles(int)
        public void RecalculateNormals() // Mesh.RecalculateNormals(): area-weighted face normals
        {
            var n = new Vector3[m_Vertices.Length];
            foreach (var tris in m_SubMeshes)
                for (int i = 0; i < tris.Length; i += 3)
                {
                    var f = Vector3.Cross(m_Vertices[tris[i + 1]] - m_Vertices[tris[i]], m_Vertices[tris[i + 2]] - m_Vertices[tris[i]]);
                    for (int k = 0; k < 3; k++) n[tris[i + k]] = n[tris[i + k]] + f;
                }
            m_Normals = n.Select(v => v.normalized).ToArray();
        }
        public Bounds bounds { get; set; } // Mesh.bounds
        public void RecalculateBounds() // Mesh.RecalculateBounds()
        {
            if (m_Vertices.Length == 0) { bounds = new Bounds(); return; }
            float x0 = m_Vertices.Min(v => v.x), x1 = m_Vertices.Max(v => v.x), y0 = m_Vertices.Min(v => v.y), y1 = m_Vertices.Max(v => v.y), z0 = m_Vertices.Min(v => v.z), z1 = m_Vertices.Max(v => v.z);
            bounds = new Bounds(new Vector3((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), new Vector3(x1 - x0, y1 - y0, z1 - z0));
        }
        internal override object CaptureState() => Tuple.Create(name, m_Vertices, m_Normals, m_Uv, m_SubMeshes.Select(s => s).ToList(), m_IndexFormat);
        internal override void RestoreState(object state)
        {
            var s = (Tuple<string, Vector3[], Vector3[], Vector2[], List<int[]>, Rendering.IndexFormat>)state;
            name = s.Item1; m_Vertices = s.Item2; m_Normals = s.Item3; m_Uv = s.Item4; m_SubMeshes = s.Item5.ToList(); m_IndexFormat = s.Item6;
        }
        internal override Object CloneObject()
        {
            var m = (Mesh)MemberwiseClone();
            m.m_SubMeshes = m_SubMeshes.ToList();
            return m;
        }
    }

    public sealed class MeshFilter : Component // UnityEngine.MeshFilter
    {
        public Mesh sharedMesh { get; set; } // MeshFilter.sharedMesh
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map) => ((MeshFilter)copy).sharedMesh = sharedMesh;
        internal override object CaptureState() => sharedMesh;
        internal override void RestoreState(object state) => sharedMesh = (Mesh)state;
    }

    public class Renderer : Component // UnityEngine.Renderer
    {
        Material[] m_Materials = new Material[0];
        public bool enabled { get; set; } = true; // Renderer.enabled
        public Material sharedMaterial // Renderer.sharedMaterial (the first material)
        {
            get => m_Materials.Length > 0 ? m_Materials[0] : null;
            set { if (m_Materials.Length == 0) m_Materials = new Material[1]; m_Materials[0] = value; }
        }
        public Material[] sharedMaterials { get => (Material[])m_Materials.Clone(); set => m_Materials = (Material[])value.Clone(); } // Renderer.sharedMaterials
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map) { var r = (Renderer)copy; r.m_Materials = (Material[])m_Materials.Clone(); r.enabled = enabled; }
        internal override object CaptureState() => Tuple.Create((Material[])m_Materials.Clone(), enabled);
        internal override void RestoreState(object state) { var s = (Tuple<Material[], bool>)state; m_Materials = s.Item1; enabled = s.Item2; }
    }

    public sealed class MeshRenderer : Renderer { } // UnityEngine.MeshRenderer
    public sealed class SkinnedMeshRenderer : Renderer { public Mesh sharedMesh { get; set; } } // UnityEngine.SkinnedMeshRenderer

    public struct LOD // UnityEngine.LOD (Runtime/Export/Graphics/LOD.bindings.cs)
    {
        public LOD(float screenRelativeTransitionHeight, Renderer[] renderers) // LOD(float, Renderer[])
        {
            this.screenRelativeTransitionHeight = screenRelativeTransitionHeight;
            this.fadeTransitionWidth = 0;
            this.renderers = renderers;
        }
        public float screenRelativeTransitionHeight; // LOD.screenRelativeTransitionHeight
        public float fadeTransitionWidth; // LOD.fadeTransitionWidth
        public Renderer[] renderers; // LOD.renderers
    }

    public class LODGroup : Component // UnityEngine.LODGroup (Runtime/Export/Graphics/LOD.bindings.cs)
    {
        LOD[] m_Lods = new LOD[0];
        public int lodCount => m_Lods.Length; // LODGroup.lodCount
        public bool enabled { get; set; } = true; // LODGroup.enabled
        public LOD[] GetLODs() => m_Lods.Select(l => new LOD(l.screenRelativeTransitionHeight, (Renderer[])l.renderers.Clone()) { fadeTransitionWidth = l.fadeTransitionWidth }).ToArray(); // LODGroup.GetLODs()
        public void SetLODs(LOD[] lods) // LODGroup.SetLODs(LOD[])
        {
            // Transition heights are a descending sequence in [0, 1] (the native SetLODs_Binding
            // refuses others); a stub throws.
            for (int i = 0; i < lods.Length; i++)
                if (lods[i].screenRelativeTransitionHeight < 0 || lods[i].screenRelativeTransitionHeight > 1 || (i > 0 && lods[i].screenRelativeTransitionHeight >= lods[i - 1].screenRelativeTransitionHeight))
                    throw new ArgumentException("LOD screen relative transition heights must be descending values in [0, 1]");
            m_Lods = lods.Select(l => new LOD(l.screenRelativeTransitionHeight, (Renderer[])(l.renderers ?? new Renderer[0]).Clone()) { fadeTransitionWidth = l.fadeTransitionWidth }).ToArray();
        }
        public void RecalculateBounds() { } // LODGroup.RecalculateBounds()
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map)
            => ((LODGroup)copy).m_Lods = m_Lods.Select(l => new LOD(l.screenRelativeTransitionHeight, l.renderers.Select(r => map.TryGetValue(r, out var c) ? (Renderer)c : r).ToArray())).ToArray();
    }

    public static class Debug // UnityEngine.Debug
    {
        public static void Log(object message) => Fake.Logs.Add("Log: " + message); // Debug.Log(object)
        public static void LogWarning(object message) => Fake.Logs.Add("Warning: " + message); // Debug.LogWarning(object)
        public static void LogError(object message) => Fake.Logs.Add("Error: " + message); // Debug.LogError(object)
    }

    public enum DetailRenderMode { GrassBillboard = 0, VertexLit = 1, Grass = 2 } // UnityEngine.DetailRenderMode
    public enum DetailScatterMode { CoverageMode = 0, InstanceCountMode = 1 } // UnityEngine.DetailScatterMode (2022.2+)

    public sealed class TerrainLayer : Object // UnityEngine.TerrainLayer
    {
        public TerrainLayer() { } // TerrainLayer()
        public Texture2D diffuseTexture { get; set; } // TerrainLayer.diffuseTexture
        public Texture2D normalMapTexture { get; set; } // TerrainLayer.normalMapTexture
        public float normalScale { get; set; } = 1f; // TerrainLayer.normalScale
        public Vector2 tileSize { get; set; } = new Vector2(1, 1); // TerrainLayer.tileSize
        public Vector2 tileOffset { get; set; } // TerrainLayer.tileOffset
        public float metallic { get; set; } // TerrainLayer.metallic
        public float smoothness { get; set; } // TerrainLayer.smoothness
        internal override object CaptureState() => MemberwiseClone();
        internal override void RestoreState(object state)
        {
            var s = (TerrainLayer)state;
            name = s.name; diffuseTexture = s.diffuseTexture; normalMapTexture = s.normalMapTexture; normalScale = s.normalScale;
            tileSize = s.tileSize; tileOffset = s.tileOffset; metallic = s.metallic; smoothness = s.smoothness;
        }
    }

    public sealed class TreePrototype // UnityEngine.TreePrototype (Modules/Terrain/Public/TerrainData.bindings.cs)
    {
        public TreePrototype() { } // TreePrototype()
        public TreePrototype(TreePrototype other) { prefab = other.prefab; bendFactor = other.bendFactor; navMeshLod = other.navMeshLod; } // TreePrototype(TreePrototype)
        public GameObject prefab { get; set; } // TreePrototype.prefab
        public float bendFactor { get; set; } // TreePrototype.bendFactor
        public int navMeshLod { get; set; } // TreePrototype.navMeshLod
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

    public sealed class DetailPrototype // UnityEngine.DetailPrototype (Modules/Terrain/Public/TerrainData.bindings.cs)
    {
        public DetailPrototype() { } // DetailPrototype()
        public DetailPrototype(DetailPrototype other) // DetailPrototype(DetailPrototype)
        {
            prototype = other.prototype; prototypeTexture = other.prototypeTexture; minWidth = other.minWidth; maxWidth = other.maxWidth;
            minHeight = other.minHeight; maxHeight = other.maxHeight; noiseSeed = other.noiseSeed; noiseSpread = other.noiseSpread;
            healthyColor = other.healthyColor; dryColor = other.dryColor; renderMode = other.renderMode; usePrototypeMesh = other.usePrototypeMesh;
            useInstancing = other.useInstancing; density = other.density;
        }
        public GameObject prototype { get; set; } // DetailPrototype.prototype
        public Texture2D prototypeTexture { get; set; } // DetailPrototype.prototypeTexture
        public float minWidth { get; set; } = 1f; // DetailPrototype.minWidth
        public float maxWidth { get; set; } = 2f; // DetailPrototype.maxWidth
        public float minHeight { get; set; } = 1f; // DetailPrototype.minHeight
        public float maxHeight { get; set; } = 2f; // DetailPrototype.maxHeight
        public int noiseSeed { get; set; } // DetailPrototype.noiseSeed
        public float noiseSpread { get; set; } = 0.1f; // DetailPrototype.noiseSpread
        public float density { get; set; } = 1f; // DetailPrototype.density
        public Color healthyColor { get; set; } // DetailPrototype.healthyColor
        public Color dryColor { get; set; } // DetailPrototype.dryColor
        public DetailRenderMode renderMode { get; set; } = DetailRenderMode.Grass; // DetailPrototype.renderMode (m_RenderMode = 2)
        public bool usePrototypeMesh { get; set; } // DetailPrototype.usePrototypeMesh
        public bool useInstancing { get; set; } // DetailPrototype.useInstancing (2021.2+)

        // DetailPrototype.Validate(out string) calls the native ValidateDetailPrototype; the stub
        // checks what the Editor's own tools refuse or never make (Modules/TerrainEditor/
        // TerrainWizards.cs: "Detail meshes can't be rendered as billboards"; a mesh detail needs a
        // prefab, a texture detail a texture; the texture wizard sets useInstancing = false).
        public bool Validate(out string errorMessage) // DetailPrototype.Validate(out string)
        {
            errorMessage = "";
            if (usePrototypeMesh && prototype == null) errorMessage = "a mesh detail needs a prototype GameObject";
            else if (usePrototypeMesh && renderMode == DetailRenderMode.GrassBillboard) errorMessage = "Detail meshes can't be rendered as billboards";
            else if (!usePrototypeMesh && prototypeTexture == null) errorMessage = "a texture detail needs a prototype texture";
            else if (!usePrototypeMesh && useInstancing) errorMessage = "only mesh details are instanced";
            return errorMessage.Length == 0;
        }
        public bool Validate() => Validate(out _); // DetailPrototype.Validate()

        // Modules/Terrain/Public/TerrainData.bindings.cs, DetailPrototype.IsModeSupportedByRenderPipeline (internal in Unity).
        internal static bool IsModeSupportedByRenderPipeline(DetailRenderMode renderMode, bool useInstancing, out string errorMessage)
        {
            var rp = Rendering.GraphicsSettings.currentRenderPipeline;
            if (rp != null)
            {
                if (renderMode == DetailRenderMode.GrassBillboard && rp.terrainDetailGrassBillboardShader == null)
                { errorMessage = "The current render pipeline does not support Billboard details. Details will not be rendered."; return false; }
                if (renderMode == DetailRenderMode.VertexLit && !useInstancing && rp.terrainDetailLitShader == null)
                { errorMessage = "The current render pipeline does not support VertexLit details. Details will be rendered using the default shader."; return false; }
                if (renderMode == DetailRenderMode.Grass && rp.terrainDetailGrassShader == null)
                { errorMessage = "The current render pipeline does not support Grass details. Details will be rendered using the default shader without alpha test and animation."; return false; }
            }
            errorMessage = string.Empty;
            return true;
        }
    }

    public sealed class TerrainData : Object // UnityEngine.TerrainData (Modules/Terrain/Public/TerrainData.bindings.cs)
    {
        // Boundary values: the C# reads them from native code (GetBoundaryValue); these are the
        // Editor's ranges (Modules/TerrainEditor/TerrainInspector.cs: detail resolution per patch
        // 8..128) and the documented ones (heightmap <= 4097, alphamap 16..4096).
        internal const int MaxHeightmapResolution = 4097, MinAlphamapResolution = 16, MaxAlphamapResolution = 4096;
        internal const int MinDetailResolutionPerPatch = 8, MaxDetailResolutionPerPatch = 128;

        internal sealed class State
        {
            public int HeightmapResolution = 33, AlphamapResolution = 16;
            public Vector3 Scale = new Vector3(1, 1, 1);
            public float[] Heights = new float[33 * 33];
            public TerrainLayer[] Layers = new TerrainLayer[0];
            public Texture2D[] AlphaTextures = new Texture2D[0];
            public TreePrototype[] TreePrototypes = new TreePrototype[0];
            public TreeInstance[] Trees = new TreeInstance[0];
            public DetailPrototype[] DetailPrototypes = new DetailPrototype[0];
            public List<int[]> DetailLayers = new List<int[]>();
            public int DetailPatchCount, DetailResolutionPerPatch = 8;
            public DetailScatterMode ScatterMode = DetailScatterMode.CoverageMode;

            public State Copy() => new State
            {
                HeightmapResolution = HeightmapResolution, AlphamapResolution = AlphamapResolution, Scale = Scale,
                Heights = (float[])Heights.Clone(), Layers = (TerrainLayer[])Layers.Clone(), AlphaTextures = (Texture2D[])AlphaTextures.Clone(),
                TreePrototypes = TreePrototypes.Select(p => new TreePrototype(p)).ToArray(), Trees = (TreeInstance[])Trees.Clone(),
                DetailPrototypes = DetailPrototypes.Select(p => new DetailPrototype(p)).ToArray(), DetailLayers = DetailLayers.Select(l => (int[])l.Clone()).ToList(),
                DetailPatchCount = DetailPatchCount, DetailResolutionPerPatch = DetailResolutionPerPatch, ScatterMode = ScatterMode,
            };
        }
        internal State m_State = new State();

        public TerrainData() { } // TerrainData()

        // heightmapResolution keeps heightmapScale, so it changes size: set it before size.
        public int heightmapResolution // TerrainData.heightmapResolution (clamped to [0, 4097] in the C# setter)
        {
            get => m_State.HeightmapResolution;
            set
            {
                int r = Math.Min(MaxHeightmapResolution, Math.Max(value, 0));
                m_State.HeightmapResolution = r;
                m_State.Heights = new float[r * r];
            }
        }
        public Vector3 size // TerrainData.size = heightmapScale * (resolution - 1) on x and z
        {
            get { int n = Math.Max(1, m_State.HeightmapResolution - 1); return new Vector3(m_State.Scale.x * n, m_State.Scale.y, m_State.Scale.z * n); }
            set { int n = Math.Max(1, m_State.HeightmapResolution - 1); m_State.Scale = new Vector3(value.x / n, value.y, value.z / n); }
        }
        public void SetHeights(int xBase, int yBase, float[,] heights) // TerrainData.SetHeights(int, int, float[,])
        {
            int r = m_State.HeightmapResolution;
            if (heights == null) throw new NullReferenceException();
            if (xBase + heights.GetLength(1) > r || xBase < 0 || yBase < 0 || yBase + heights.GetLength(0) > r)
                throw new ArgumentException($"X or Y base out of bounds. Setting up to {xBase + heights.GetLength(1)}x{yBase + heights.GetLength(0)} while map size is {r}x{r}");
            for (int y = 0; y < heights.GetLength(0); y++)
                for (int x = 0; x < heights.GetLength(1); x++)
                    m_State.Heights[(yBase + y) * r + xBase + x] = Math.Min(1f, Math.Max(0f, heights[y, x]));
        }
        public float[,] GetHeights(int xBase, int yBase, int width, int height) // TerrainData.GetHeights(int, int, int, int)
        {
            int r = m_State.HeightmapResolution;
            if (xBase < 0 || yBase < 0 || xBase + width < 0 || yBase + height < 0 || xBase + width > r || yBase + height > r)
                throw new ArgumentException("Trying to access out-of-bounds terrain height information.");
            var h = new float[height, width];
            for (int y = 0; y < height; y++)
                for (int x = 0; x < width; x++)
                    h[y, x] = m_State.Heights[(yBase + y) * r + xBase + x];
            return h;
        }

        public int alphamapResolution // TerrainData.alphamapResolution (clamped; resizes and resets the maps)
        {
            get => m_State.AlphamapResolution;
            set
            {
                m_State.AlphamapResolution = Math.Min(MaxAlphamapResolution, Math.Max(value, MinAlphamapResolution));
                foreach (var t in m_State.AlphaTextures) ResetAlphaTexture(t, t == m_State.AlphaTextures[0]);
            }
        }
        public int alphamapLayers => m_State.Layers.Length; // TerrainData.alphamapLayers (native GetSplatCount)
        public int alphamapTextureCount => m_State.AlphaTextures.Length; // TerrainData.alphamapTextureCount
        public Texture2D[] alphamapTextures => (Texture2D[])m_State.AlphaTextures.Clone(); // TerrainData.alphamapTextures
        public TerrainLayer[] terrainLayers // TerrainData.terrainLayers: one RGBA alphamap texture per four layers
        {
            get => (TerrainLayer[])m_State.Layers.Clone();
            set
            {
                bool wasEmpty = m_State.Layers.Length == 0;
                m_State.Layers = (TerrainLayer[])(value ?? new TerrainLayer[0]).Clone();
                int textures = (m_State.Layers.Length + 3) / 4;
                var list = m_State.AlphaTextures.Take(textures).ToList();
                while (list.Count < textures)
                {
                    var t = new Texture2D { name = "SplatAlpha " + list.Count, m_AssetPath = m_AssetPath };
                    ResetAlphaTexture(t, wasEmpty && list.Count == 0);
                    list.Add(t);
                }
                m_State.AlphaTextures = list.ToArray();
            }
        }
        void ResetAlphaTexture(Texture2D t, bool firstLayerFull)
        {
            int a = m_State.AlphamapResolution;
            t.width = t.height = a;
            t.m_Rgba = new float[a * a * 4];
            if (firstLayerFull) for (int i = 0; i < a * a; i++) t.m_Rgba[4 * i] = 1f;
        }
        public void SetAlphamaps(int x, int y, float[,,] map) // TerrainData.SetAlphamaps(int, int, float[,,])
        {
            // The C# setter (TerrainData.bindings.cs) throws when the layer count differs.
            if (map.GetLength(2) != alphamapLayers)
                throw new Exception($"Float array size wrong (layers should be {alphamapLayers})");
            int a = m_State.AlphamapResolution;
            // "TODO: crop the map or throw if outside": the native side writes the part inside.
            for (int row = 0; row < map.GetLength(0); row++)
                for (int col = 0; col < map.GetLength(1); col++)
                {
                    int zz = y + row, xx = x + col;
                    if (zz < 0 || xx < 0 || zz >= a || xx >= a) continue;
                    for (int l = 0; l < map.GetLength(2); l++)
                        m_State.AlphaTextures[l / 4].m_Rgba[(zz * a + xx) * 4 + l % 4] = map[row, col, l];
                }
        }
        public float[,,] GetAlphamaps(int x, int y, int width, int height) // TerrainData.GetAlphamaps(int, int, int, int)
        {
            if (x < 0 || y < 0 || width < 0 || height < 0) throw new ArgumentException("Invalid argument for GetAlphaMaps");
            int a = m_State.AlphamapResolution, n = alphamapLayers;
            var m = new float[height, width, n];
            for (int row = 0; row < height; row++)
                for (int col = 0; col < width; col++)
                    for (int l = 0; l < n; l++)
                        m[row, col, l] = m_State.AlphaTextures[l / 4].m_Rgba[((y + row) * a + x + col) * 4 + l % 4];
            return m;
        }

        public TreePrototype[] treePrototypes // TerrainData.treePrototypes (copies, as the native getter marshals)
        {
            get => m_State.TreePrototypes.Select(p => new TreePrototype(p)).ToArray();
            set => m_State.TreePrototypes = value.Select(p => new TreePrototype(p)).ToArray();
        }
        public void SetTreeInstances(TreeInstance[] instances, bool snapToHeightmap) // TerrainData.SetTreeInstances(TreeInstance[], bool)
        {
            if (instances == null) throw new ArgumentNullException("instances");
            // A stub check: an index past the prototypes is the importer's bug.
            foreach (var t in instances)
                if (t.prototypeIndex < 0 || t.prototypeIndex >= m_State.TreePrototypes.Length)
                    throw new ArgumentException($"tree prototype index {t.prototypeIndex} out of range");
            m_State.Trees = (TreeInstance[])instances.Clone();
        }
        public TreeInstance[] treeInstances { get => (TreeInstance[])m_State.Trees.Clone(); set => SetTreeInstances(value, false); } // TerrainData.treeInstances
        public int treeInstanceCount => m_State.Trees.Length; // TerrainData.treeInstanceCount

        public DetailPrototype[] detailPrototypes // TerrainData.detailPrototypes (copies); the layer count follows
        {
            get => m_State.DetailPrototypes.Select(p => new DetailPrototype(p)).ToArray();
            set
            {
                m_State.DetailPrototypes = value.Select(p => new DetailPrototype(p)).ToArray();
                int d = detailResolution;
                while (m_State.DetailLayers.Count < value.Length) m_State.DetailLayers.Add(new int[d * d]);
                while (m_State.DetailLayers.Count > value.Length) m_State.DetailLayers.RemoveAt(m_State.DetailLayers.Count - 1);
            }
        }
        public void SetDetailResolution(int detailResolution, int resolutionPerPatch) // TerrainData.SetDetailResolution(int, int)
        {
            // TerrainData.bindings.cs: the resolution becomes patchCount * resolutionPerPatch with
            // patchCount = detailResolution / resolutionPerPatch (integer division: 200 -> 128 at
            // 128 per patch); the native side resizes and clears the detail layers (as
            // TerrainInspector.ResampleDetailResolution's "resize (and clear)" says).
            if (detailResolution < 0) { Debug.LogWarning("detailResolution must not be negative."); detailResolution = 0; }
            if (resolutionPerPatch < MinDetailResolutionPerPatch || resolutionPerPatch > MaxDetailResolutionPerPatch)
            {
                Debug.LogWarning($"resolutionPerPatch is clamped to the range of [{MinDetailResolutionPerPatch}, {MaxDetailResolutionPerPatch}].");
                resolutionPerPatch = Math.Min(MaxDetailResolutionPerPatch, Math.Max(resolutionPerPatch, MinDetailResolutionPerPatch));
            }
            m_State.DetailPatchCount = detailResolution / resolutionPerPatch;
            m_State.DetailResolutionPerPatch = resolutionPerPatch;
            int d = this.detailResolution;
            for (int i = 0; i < m_State.DetailLayers.Count; i++) m_State.DetailLayers[i] = new int[d * d];
        }
        public int detailResolution => m_State.DetailPatchCount * m_State.DetailResolutionPerPatch; // TerrainData.detailResolution
        public int detailResolutionPerPatch => m_State.DetailResolutionPerPatch; // TerrainData.detailResolutionPerPatch
        public int detailPatchCount => m_State.DetailPatchCount; // TerrainData.detailPatchCount
        public int detailWidth => detailResolution; // TerrainData.detailWidth
        public int detailHeight => detailResolution; // TerrainData.detailHeight
        public void SetDetailScatterMode(DetailScatterMode scatterMode) => m_State.ScatterMode = scatterMode; // TerrainData.SetDetailScatterMode(DetailScatterMode)
        public DetailScatterMode detailScatterMode => m_State.ScatterMode; // TerrainData.detailScatterMode
        public void SetDetailLayer(int xBase, int yBase, int layer, int[,] details) // TerrainData.SetDetailLayer(int, int, int, int[,])
        {
            if (layer < 0 || layer >= m_State.DetailLayers.Count) throw new ArgumentException($"detail layer {layer} of {m_State.DetailLayers.Count}");
            int d = detailResolution;
            // The native side writes the part inside the detail resolution; the rest is dropped.
            for (int y = 0; y < details.GetLength(0); y++)
                for (int x = 0; x < details.GetLength(1); x++)
                    if (xBase + x < d && yBase + y < d && xBase + x >= 0 && yBase + y >= 0)
                        m_State.DetailLayers[layer][(yBase + y) * d + xBase + x] = Math.Max(0, details[y, x]);
        }
        public int[,] GetDetailLayer(int xBase, int yBase, int width, int height, int layer) // TerrainData.GetDetailLayer(int, int, int, int, int)
        {
            int d = detailResolution;
            var m = new int[height, width];
            for (int y = 0; y < height; y++)
                for (int x = 0; x < width; x++)
                    m[y, x] = m_State.DetailLayers[layer][(yBase + y) * d + xBase + x];
            return m;
        }
        public void RefreshPrototypes() { } // TerrainData.RefreshPrototypes()

        // ---- what the terrain would draw (test-only)

        // Modules/TerrainEditor/Utilities/TerrainEditorUtility.cs: a LOD tree is one whose prefab
        // root has a LODGroup. Modules/TerrainEditor/PaintTools/PaintTreesTool.cs: without one
        // "only MeshRenderer on root GameObject in the trees hierarchy will be used", and it
        // "will not support rotation".
        internal static bool IsLODTreePrototype(GameObject prefab) => prefab != null && prefab.GetComponent<LODGroup>() != null;
        internal Renderer[] RenderedTreeRenderers(int prototypeIndex)
        {
            var prefab = m_State.TreePrototypes[prototypeIndex].prefab;
            if (prefab == null) return new Renderer[0];
            if (IsLODTreePrototype(prefab))
                return prefab.GetComponent<LODGroup>().GetLODs().SelectMany(l => l.renderers).Where(r => r != null).Distinct().ToArray();
            var root = prefab.GetComponent<MeshRenderer>();
            return root == null ? new Renderer[0] : new Renderer[] { root };
        }
        internal float RenderedTreeRotation(int instanceIndex)
        {
            var t = m_State.Trees[instanceIndex];
            return IsLODTreePrototype(m_State.TreePrototypes[t.prototypeIndex].prefab) ? t.rotation : 0f;
        }

        internal override object CaptureState() => Tuple.Create(name, m_State.Copy());
        internal override void RestoreState(object state)
        {
            var s = (Tuple<string, State>)state;
            name = s.Item1;
            m_State = s.Item2.Copy();
        }
    }

    public sealed class Terrain : Behaviour // UnityEngine.Terrain
    {
        public TerrainData terrainData { get; set; } // Terrain.terrainData
        public float treeDistance { get; set; } = 5000f; // Terrain.treeDistance
        public float detailObjectDistance { get; set; } = 80f; // Terrain.detailObjectDistance
        // Terrain.allowAutoConnect, Terrain.groupingID (Modules/Terrain/Public/Terrain.bindings.cs). Their
        // defaults live in native code, not in the C# reference: the stub starts unconnected and
        // ungrouped, so that a test sees the importer set both.
        public bool allowAutoConnect { get; set; }
        public int groupingID { get; set; }
        // Terrain.leftNeighbor/topNeighbor/rightNeighbor/bottomNeighbor, set by SetNeighbors; top is +Z
        // (north), bottom -Z: TerrainUtility.AutoConnect calls SetNeighbors(left (x-1), top (z+1),
        // right (x+1), bottom (z-1)) (Modules/Terrain/Public/TerrainUtility.cs).
        public Terrain leftNeighbor { get; private set; }
        public Terrain topNeighbor { get; private set; }
        public Terrain rightNeighbor { get; private set; }
        public Terrain bottomNeighbor { get; private set; }
        public void SetNeighbors(Terrain left, Terrain top, Terrain right, Terrain bottom) // Terrain.SetNeighbors(Terrain, Terrain, Terrain, Terrain)
        {
            leftNeighbor = left;
            topNeighbor = top;
            rightNeighbor = right;
            bottomNeighbor = bottom;
        }
        public static GameObject CreateTerrainGameObject(TerrainData assignTerrain) // Terrain.CreateTerrainGameObject(TerrainData)
        {
            var go = new GameObject("Terrain");
            go.AddComponent<Terrain>().terrainData = assignTerrain;
            go.AddComponent<TerrainCollider>().terrainData = assignTerrain;
            return go;
        }
        internal override object CaptureState() => Tuple.Create(terrainData, treeDistance, detailObjectDistance, allowAutoConnect, groupingID,
                                                                 new[] { leftNeighbor, topNeighbor, rightNeighbor, bottomNeighbor });
        internal override void RestoreState(object state)
        {
            var s = (Tuple<TerrainData, float, float, bool, int, Terrain[]>)state;
            terrainData = s.Item1; treeDistance = s.Item2; detailObjectDistance = s.Item3; allowAutoConnect = s.Item4; groupingID = s.Item5;
            SetNeighbors(s.Item6[0], s.Item6[1], s.Item6[2], s.Item6[3]);
        }
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map) => RestoreStateOn((Terrain)copy);
        void RestoreStateOn(Terrain t) { t.terrainData = terrainData; t.treeDistance = treeDistance; t.detailObjectDistance = detailObjectDistance; t.allowAutoConnect = allowAutoConnect; t.groupingID = groupingID; }
    }

    public sealed class TerrainCollider : Component // UnityEngine.TerrainCollider
    {
        public TerrainData terrainData { get; set; } // TerrainCollider.terrainData
        internal override object CaptureState() => terrainData;
        internal override void RestoreState(object state) => terrainData = (TerrainData)state;
        internal override void CopyTo(Component copy, Dictionary<Object, Object> map) => ((TerrainCollider)copy).terrainData = terrainData;
    }

    public sealed class GUILayoutOption { } // UnityEngine.GUILayoutOption
    public static class GUILayout // UnityEngine.GUILayout
    {
        public static bool Button(string text, params GUILayoutOption[] options) => false; // GUILayout.Button(string, params GUILayoutOption[])
        public static GUILayoutOption Width(float width) => null; // GUILayout.Width(float)
    }

    /// <summary>The fake engine's state: the scene, the project's shaders and the log.</summary>
    internal static class Fake
    {
        internal static readonly List<GameObject> SceneObjects = new List<GameObject>();
        internal static readonly List<string> Logs = new List<string>();
        internal static readonly Dictionary<string, Shader> Shaders = new Dictionary<string, Shader>();

        /// <summary>The scene's root objects (Scene.GetRootGameObjects()).</summary>
        internal static GameObject[] SceneRoots()
        {
            SceneObjects.RemoveAll(g => g.m_Destroyed);
            return SceneObjects.Where(g => g.m_AssetPath == null && g.transform.m_Parent == null).ToArray();
        }

        internal static GameObject CloneHierarchy(GameObject source, Dictionary<Object, Object> map)
        {
            map = map ?? new Dictionary<Object, Object>();
            var copy = CloneNode(source, map);
            foreach (var kv in map.ToList())
                if (kv.Key is Component c && !(c is Transform)) c.CopyTo((Component)kv.Value, map);
            return copy;
        }

        static GameObject CloneNode(GameObject source, Dictionary<Object, Object> map)
        {
            var copy = new GameObject(source.name) { m_ActiveSelf = source.m_ActiveSelf, layer = source.layer };
            map[source] = copy;
            source.transform.CopyTo(copy.transform, map);
            map[source.transform] = copy.transform;
            foreach (var c in source.m_Components.Where(c => !(c is Transform) && !c.m_Destroyed))
                map[c] = copy.AddComponent(c.GetType());
            foreach (var child in source.transform.m_Children.Where(t => !t.m_Destroyed))
                CloneNode(child.gameObject, map).transform.SetParent(copy.transform, false);
            return copy;
        }

        /// <summary>Marks a hierarchy as part of the asset at `path` (it leaves the scene).</summary>
        internal static void MakePersistent(GameObject root, string path)
        {
            root.m_AssetPath = path;
            foreach (var c in root.m_Components) c.m_AssetPath = path;
            foreach (var child in root.transform.m_Children) MakePersistent(child.gameObject, path);
        }

        /// <summary>Registers a shader of the project (`pipelineTag` "" for built-in shaders).</summary>
        internal static Shader AddShader(string name, string pipelineTag, string mainColor = "_Color", string mainTexture = "_MainTex")
        {
            var s = new Shader { name = name, m_PipelineTag = pipelineTag, m_MainColor = mainColor, m_MainTexture = mainTexture };
            Shaders[name] = s;
            return s;
        }
    }
}

namespace UnityEngine.Rendering
{
    public enum IndexFormat { UInt16 = 0, UInt32 = 1 } // UnityEngine.Rendering.IndexFormat
    public enum BlendMode { Zero = 0, One = 1, DstColor = 2, SrcColor = 3, OneMinusDstColor = 4, SrcAlpha = 5, OneMinusSrcColor = 6, DstAlpha = 7, OneMinusDstAlpha = 8, SrcAlphaSaturate = 9, OneMinusSrcAlpha = 10 } // UnityEngine.Rendering.BlendMode
    public enum RenderQueue { Background = 1000, Geometry = 2000, AlphaTest = 2450, GeometryLast = 2500, Transparent = 3000, Overlay = 4000 } // UnityEngine.Rendering.RenderQueue

    public abstract class RenderPipeline { } // UnityEngine.Rendering.RenderPipeline

    public abstract class RenderPipelineAsset : ScriptableObject // UnityEngine.Rendering.RenderPipelineAsset
    {
        protected abstract RenderPipeline CreatePipeline(); // RenderPipelineAsset.CreatePipeline()
        public virtual Shader terrainDetailLitShader => null; // RenderPipelineAsset.terrainDetailLitShader
        public virtual Shader terrainDetailGrassShader => null; // RenderPipelineAsset.terrainDetailGrassShader
        public virtual Shader terrainDetailGrassBillboardShader => null; // RenderPipelineAsset.terrainDetailGrassBillboardShader
    }

    public static class GraphicsSettings // UnityEngine.Rendering.GraphicsSettings
    {
        public static RenderPipelineAsset defaultRenderPipeline { get; set; } // GraphicsSettings.defaultRenderPipeline (2021.2+)
        public static RenderPipelineAsset currentRenderPipeline => QualitySettings.renderPipeline ?? defaultRenderPipeline; // GraphicsSettings.currentRenderPipeline: the quality level's, else the default
    }
}

namespace UnityEngine
{
    public static class QualitySettings // UnityEngine.QualitySettings
    {
        public static Rendering.RenderPipelineAsset renderPipeline { get; set; } // QualitySettings.renderPipeline
    }
}

namespace UnityEngine.SceneManagement
{
    public struct Scene // UnityEngine.SceneManagement.Scene
    {
        public bool IsValid() => true; // Scene.IsValid()
        public GameObject[] GetRootGameObjects() => Fake.SceneRoots(); // Scene.GetRootGameObjects()
    }

    public static class SceneManager // UnityEngine.SceneManagement.SceneManager
    {
        public static Scene GetActiveScene() => new Scene(); // SceneManager.GetActiveScene()
    }
}

namespace UnityEditor
{
    using UnityEngine;

    [AttributeUsage(AttributeTargets.Method, AllowMultiple = true)]
    public sealed class MenuItem : Attribute // UnityEditor.MenuItem
    {
        public string menuItem; // MenuItem.menuItem
        public MenuItem(string itemName) { menuItem = itemName; } // MenuItem(string)
    }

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

    public enum ImportAssetOptions { Default = 0, ForceUpdate = 1 } // UnityEditor.ImportAssetOptions

    /// <summary>
    /// The project's asset database over the files under the current directory (Unity's
    /// working directory is the project root): files copied in are imported on Refresh or
    /// ImportAsset, native assets (CreateAsset) are written as files too, and an asset keeps
    /// its object when its file is re-imported (references survive, as GUIDs make them do).
    /// </summary>
    public static class AssetDatabase // UnityEditor.AssetDatabase
    {
        internal sealed class Entry
        {
            public Object Main;
            public List<Object> Parts = new List<Object>();
            public long Stamp; // file size and time at import
            public bool Native; // written by CreateAsset / SaveAsPrefabAsset (no re-import from disk)
        }

        internal static readonly Dictionary<string, Entry> s_Assets = new Dictionary<string, Entry>(StringComparer.Ordinal);
        internal static readonly HashSet<string> s_Folders = new HashSet<string>(StringComparer.Ordinal) { "Assets" };
        /// <summary>Importers by file extension (".glb": the test's model of glTFast): path -> main object and sub-objects.</summary>
        internal static readonly Dictionary<string, Func<string, Object[]>> s_Importers = new Dictionary<string, Func<string, Object[]>>(StringComparer.OrdinalIgnoreCase);

        static string Disk(string path) => Path.GetFullPath(path);
        static bool IsAssetPath(string path) => path == "Assets" || path.StartsWith("Assets/", StringComparison.Ordinal);

        public static T LoadAssetAtPath<T>(string assetPath) where T : Object // AssetDatabase.LoadAssetAtPath<T>(string)
        {
            if (!s_Assets.TryGetValue(assetPath, out var e)) return null;
            if (e.Main is T main && !Object.IsNull(main)) return main;
            return e.Parts.OfType<T>().FirstOrDefault(p => !Object.IsNull(p));
        }

        public static string GetAssetPath(Object assetObject) => assetObject == null ? "" : assetObject.m_AssetPath ?? ""; // AssetDatabase.GetAssetPath(Object)
        public static bool Contains(Object obj) => obj != null && obj.m_AssetPath != null; // AssetDatabase.Contains(Object)

        public static void CreateAsset(Object asset, string path) // AssetDatabase.CreateAsset(Object, string)
        {
            if (asset == null) throw new ArgumentNullException(nameof(asset));
            if (asset.m_AssetPath != null) throw new InvalidOperationException($"Couldn't add object to asset file because the {asset.GetType().Name} '{asset.name}' is already an asset at '{asset.m_AssetPath}'.");
            if (!IsAssetPath(path) || path == "Assets") throw new ArgumentException($"Creating asset at path {path} failed: not under Assets/");
            var folder = path.Substring(0, path.LastIndexOf('/'));
            if (!IsValidFolder(folder)) throw new InvalidOperationException($"Creating asset at path {path} failed: folder '{folder}' does not exist");
            // "If an asset already exists at path it will be deleted prior to creating a new asset."
            if (s_Assets.ContainsKey(path)) DeleteAsset(path);
            asset.name = Path.GetFileNameWithoutExtension(path);
            var e = new Entry { Main = asset, Native = true };
            SetPath(asset, path);
            // The terrain's alphamap textures are saved inside the TerrainData asset.
            if (asset is TerrainData td) foreach (var t in td.m_State.AlphaTextures) { SetPath(t, path); e.Parts.Add(t); }
            s_Assets[path] = e;
            WriteNative(path, asset);
        }

        static void SetPath(Object o, string path)
        {
            o.m_AssetPath = path;
            if (o is GameObject go) Fake.MakePersistent(go, path);
        }

        static void WriteNative(string path, Object asset)
        {
            Directory.CreateDirectory(Path.GetDirectoryName(Disk(path)));
            File.WriteAllText(Disk(path), $"%YAML 1.1 stub: {asset.GetType().Name}\n");
            s_Assets[path].Stamp = StampOf(path);
        }

        static long StampOf(string path)
        {
            var fi = new FileInfo(Disk(path));
            return fi.Exists ? fi.Length * 1000003L ^ fi.LastWriteTimeUtc.Ticks : 0;
        }

        public static bool DeleteAsset(string path) // AssetDatabase.DeleteAsset(string): the file or folder and everything in it
        {
            bool found = false;
            foreach (var p in s_Assets.Keys.Where(k => k == path || k.StartsWith(path + "/", StringComparison.Ordinal)).ToList())
            {
                var e = s_Assets[p];
                foreach (var o in new[] { e.Main }.Concat(e.Parts)) if (!Object.IsNull(o)) o.DestroyNow();
                s_Assets.Remove(p);
                AssetImporter.s_Importers.Remove(p);
                found = true;
            }
            foreach (var f in s_Folders.Where(k => k == path || k.StartsWith(path + "/", StringComparison.Ordinal)).ToList())
            {
                s_Folders.Remove(f);
                found = true;
            }
            var disk = Disk(path);
            if (File.Exists(disk)) { File.Delete(disk); found = true; }
            if (Directory.Exists(disk)) { Directory.Delete(disk, true); found = true; }
            return found;
        }

        public static void Refresh() // AssetDatabase.Refresh(): imports new and changed files, forgets removed ones
        {
            var root = Disk("Assets");
            if (!Directory.Exists(root)) return;
            foreach (var dir in Directory.EnumerateDirectories(root, "*", SearchOption.AllDirectories))
                s_Folders.Add(ToAssetPath(dir));
            foreach (var file in Directory.EnumerateFiles(root, "*", SearchOption.AllDirectories).OrderBy(f => f, StringComparer.Ordinal))
            {
                var path = ToAssetPath(file);
                if (path.EndsWith(".meta", StringComparison.Ordinal)) continue;
                if (!s_Assets.TryGetValue(path, out var e) || (!e.Native && e.Stamp != StampOf(path))) ImportFile(path);
            }
            foreach (var p in s_Assets.Keys.Where(k => !File.Exists(Disk(k))).ToList()) DeleteAsset(p);
            foreach (var f in s_Folders.Where(k => k != "Assets" && !Directory.Exists(Disk(k))).ToList()) s_Folders.Remove(f);
        }

        public static void ImportAsset(string path) => ImportAsset(path, ImportAssetOptions.Default); // AssetDatabase.ImportAsset(string)
        public static void ImportAsset(string path, ImportAssetOptions options) // AssetDatabase.ImportAsset(string, ImportAssetOptions)
        {
            if (File.Exists(Disk(path)) && !(s_Assets.TryGetValue(path, out var e) && e.Native)) ImportFile(path);
        }

        static string ToAssetPath(string full)
        {
            var cwd = Path.GetFullPath(".").TrimEnd(Path.DirectorySeparatorChar) + Path.DirectorySeparatorChar;
            return full.Substring(cwd.Length).Replace(Path.DirectorySeparatorChar, '/');
        }

        static void ImportFile(string path)
        {
            var ext = Path.GetExtension(path).ToLowerInvariant();
            Object[] objects;
            if (s_Importers.TryGetValue(ext, out var importer)) objects = importer(path);
            else if (ext == ".png" || ext == ".jpg") objects = new Object[] { new Texture2D() };
            else if (ext == ".json" || ext == ".txt") objects = new Object[] { new TextAsset { m_Text = File.ReadAllText(Disk(path)) } };
            else objects = new Object[] { new Object() };
            objects[0].name = Path.GetFileNameWithoutExtension(path);
            if (s_Assets.TryGetValue(path, out var old) && !Object.IsNull(old.Main) && old.Main.GetType() == objects[0].GetType())
            {
                // A re-import keeps the main object (references to it survive).
                Replace(old.Main, objects[0]);
                objects[0] = old.Main;
            }
            else if (old != null) foreach (var o in new[] { old.Main }.Concat(old.Parts)) if (!Object.IsNull(o)) o.DestroyNow();
            foreach (var o in objects) SetPath(o, path);
            s_Assets[path] = new Entry { Main = objects[0], Parts = objects.Skip(1).ToList(), Stamp = StampOf(path) };
        }

        static void Replace(Object target, Object fresh)
        {
            if (target is GameObject tg && fresh is GameObject fg)
            {
                foreach (var child in tg.transform.m_Children.ToList()) child.gameObject.DestroyNow();
                foreach (var c in tg.m_Components.Where(c => !(c is Transform)).ToList()) c.DestroyNow();
                foreach (var c in fg.m_Components.Where(c => !(c is Transform)).ToList()) { fg.m_Components.Remove(c); c.m_GameObject = tg; tg.m_Components.Add(c); }
                foreach (var child in fg.transform.m_Children.ToList()) child.SetParent(tg.transform, false);
                fg.DestroyNow();
            }
            else if (target is TextAsset ta && fresh is TextAsset tf) ta.m_Text = tf.m_Text;
        }

        public static void SaveAssets() { } // AssetDatabase.SaveAssets()
        public static bool IsValidFolder(string path) => s_Folders.Contains(path) && Directory.Exists(Disk(path)); // AssetDatabase.IsValidFolder(string)
        public static string CreateFolder(string parentFolder, string newFolderName) // AssetDatabase.CreateFolder(string, string)
        {
            if (!IsValidFolder(parentFolder)) return "";
            // Unity makes the name unique ("name 1") when the folder exists.
            var name = newFolderName;
            for (int i = 1; s_Folders.Contains(parentFolder + "/" + name) || Directory.Exists(Disk(parentFolder + "/" + name)) || File.Exists(Disk(parentFolder + "/" + name)); i++)
                name = newFolderName + " " + i;
            Directory.CreateDirectory(Disk(parentFolder + "/" + name));
            s_Folders.Add(parentFolder + "/" + name);
            return Guid.NewGuid().ToString("N");
        }

        // ---- test-only
        internal static string[] AllAssetPaths() => s_Assets.Keys.OrderBy(k => k, StringComparer.Ordinal).ToArray();
        internal static string[] AllFolders() => s_Folders.OrderBy(k => k, StringComparer.Ordinal).ToArray();
        internal static void RegisterNative(string path, Object asset)
        {
            SetPath(asset, path);
            s_Assets[path] = new Entry { Main = asset, Native = true };
            WriteNative(path, asset);
        }
    }

    public class AssetImporter : Object // UnityEditor.AssetImporter
    {
        // Import settings live in the .meta file, so they survive a re-import of the file.
        internal static readonly Dictionary<string, AssetImporter> s_Importers = new Dictionary<string, AssetImporter>(StringComparer.Ordinal);
        internal int m_Reimports;
        public static AssetImporter GetAtPath(string path) // AssetImporter.GetAtPath(string)
        {
            if (!AssetDatabase.s_Assets.ContainsKey(path)) return null;
            if (!s_Importers.TryGetValue(path, out var imp))
            {
                var ext = Path.GetExtension(path).ToLowerInvariant();
                imp = ext == ".png" || ext == ".jpg" ? new TextureImporter() : new AssetImporter();
                imp.assetPath = path;
                s_Importers[path] = imp;
            }
            return imp;
        }
        public string assetPath { get; private set; } // AssetImporter.assetPath
        public void SaveAndReimport() { m_Reimports++; } // AssetImporter.SaveAndReimport()
    }

    public enum TextureImporterType { Default = 0, NormalMap = 1 } // UnityEditor.TextureImporterType

    public sealed class TextureImporter : AssetImporter { public TextureImporterType textureType { get; set; } } // TextureImporter.textureType

    /// <summary>
    /// Undo with groups, as Unity's: each record belongs to the current group;
    /// CollapseUndoOperations merges the groups from an index into one; PerformUndo
    /// reverts the last group. A change to an object that was not recorded is not undone.
    /// </summary>
    public static class Undo // UnityEditor.Undo
    {
        sealed class Record
        {
            public int Group;
            public string Name;
            public Action Revert;
        }

        static readonly List<Record> s_Records = new List<Record>();
        static int s_Group;
        static readonly Dictionary<int, string> s_GroupNames = new Dictionary<int, string>();

        static void Add(string name, Action revert) => s_Records.Add(new Record { Group = s_Group, Name = name, Revert = revert });

        public static void RecordObject(Object objectToUndo, string name) // Undo.RecordObject(Object, string)
        {
            if (Object.IsNull(objectToUndo)) return;
            var state = objectToUndo.CaptureState();
            Add(name, () => objectToUndo.RestoreState(state));
        }
        public static void RecordObjects(Object[] objectsToUndo, string name) { foreach (var o in objectsToUndo) RecordObject(o, name); } // Undo.RecordObjects(Object[], string)
        public static void RegisterCompleteObjectUndo(Object objectToUndo, string name) => RecordObject(objectToUndo, name); // Undo.RegisterCompleteObjectUndo(Object, string)
        public static void RegisterCompleteObjectUndo(Object[] objectsToUndo, string name) => RecordObjects(objectsToUndo, name); // Undo.RegisterCompleteObjectUndo(Object[], string)
        public static void RegisterCreatedObjectUndo(Object objectToUndo, string name) // Undo.RegisterCreatedObjectUndo(Object, string)
            => Add(name, () => { if (!Object.IsNull(objectToUndo)) objectToUndo.DestroyNow(); });
        public static void DestroyObjectImmediate(Object objectToUndo) // Undo.DestroyObjectImmediate(Object)
        {
            if (Object.IsNull(objectToUndo)) return;
            var go = objectToUndo as GameObject;
            var restore = go != null ? Snapshot(go) : null;
            Object.DestroyImmediate(objectToUndo);
            Add("Destroy " + objectToUndo.name, () => { if (restore != null) restore(); else objectToUndo.m_Destroyed = false; });
        }
        // A destroyed hierarchy comes back whole, with its place under its parent.
        static Action Snapshot(GameObject go)
        {
            var parent = go.transform.m_Parent;
            int index = parent == null ? -1 : parent.m_Children.IndexOf(go.transform);
            var nodes = new List<Tuple<GameObject, List<Component>, List<Transform>>>();
            Walk(go, nodes);
            return () =>
            {
                foreach (var n in nodes)
                {
                    n.Item1.m_Destroyed = false;
                    n.Item1.m_Components.Clear();
                    n.Item1.m_Components.AddRange(n.Item2);
                    foreach (var c in n.Item2) c.m_Destroyed = false;
                    n.Item1.transform.m_Children.Clear();
                    n.Item1.transform.m_Children.AddRange(n.Item3);
                    if (!Fake.SceneObjects.Contains(n.Item1)) Fake.SceneObjects.Add(n.Item1);
                }
                if (parent != null && !parent.m_Children.Contains(go.transform)) parent.m_Children.Insert(Math.Min(index, parent.m_Children.Count), go.transform);
            };
        }
        static void Walk(GameObject go, List<Tuple<GameObject, List<Component>, List<Transform>>> nodes)
        {
            nodes.Add(Tuple.Create(go, go.m_Components.ToList(), go.transform.m_Children.ToList()));
            foreach (var child in go.transform.m_Children) Walk(child.gameObject, nodes);
        }
        public static void SetTransformParent(Transform transform, Transform newParent, string name) // Undo.SetTransformParent(Transform, Transform, string)
        {
            RecordObject(transform, name);
            transform.SetParent(newParent, true);
        }
        public static T AddComponent<T>(GameObject gameObject) where T : Component // Undo.AddComponent<T>(GameObject)
        {
            var c = gameObject.AddComponent<T>();
            Add("Add " + typeof(T).Name, () => c.DestroyNow());
            return c;
        }
        public static int GetCurrentGroup() => s_Group; // Undo.GetCurrentGroup()
        public static void IncrementCurrentGroup() { s_Group++; } // Undo.IncrementCurrentGroup()
        public static void SetCurrentGroupName(string name) { s_GroupNames[s_Group] = name; } // Undo.SetCurrentGroupName(string)
        public static string GetCurrentGroupName() => s_GroupNames.TryGetValue(s_Group, out var n) ? n : ""; // Undo.GetCurrentGroupName()
        public static void CollapseUndoOperations(int groupIndex) // Undo.CollapseUndoOperations(int)
        {
            foreach (var r in s_Records.Where(r => r.Group > groupIndex)) r.Group = groupIndex;
        }
        public static void PerformUndo() // Undo.PerformUndo(): reverts the last group, newest record first
        {
            if (s_Records.Count == 0) return;
            int group = s_Records.Max(r => r.Group);
            foreach (var r in s_Records.Where(r => r.Group == group).Reverse().ToList())
            {
                r.Revert();
                s_Records.Remove(r);
            }
        }
        public static void ClearAll() { s_Records.Clear(); } // Undo.ClearAll()

        // ---- test-only
        internal static int[] Groups() => s_Records.Select(r => r.Group).Distinct().OrderBy(g => g).ToArray();
        internal static void Reset() { s_Records.Clear(); s_GroupNames.Clear(); s_Group = 0; }
    }

    public static class PrefabUtility // UnityEditor.PrefabUtility
    {
        public static Object InstantiatePrefab(Object assetComponentOrGameObject) // PrefabUtility.InstantiatePrefab(Object)
        {
            var go = assetComponentOrGameObject as GameObject;
            if (go == null || go.m_AssetPath == null) throw new ArgumentException("InstantiatePrefab takes a prefab asset");
            return Fake.CloneHierarchy(go, null);
        }

        public static GameObject SaveAsPrefabAsset(GameObject instanceRoot, string assetPath) // PrefabUtility.SaveAsPrefabAsset(GameObject, string)
        {
            if (!assetPath.EndsWith(".prefab", StringComparison.Ordinal)) throw new ArgumentException($"Prefab path must end with .prefab: '{assetPath}'");
            var folder = assetPath.Substring(0, Math.Max(0, assetPath.LastIndexOf('/')));
            if (!AssetDatabase.IsValidFolder(folder)) throw new ArgumentException($"Folder '{folder}' does not exist");
            var copy = Fake.CloneHierarchy(instanceRoot, null);
            copy.name = Path.GetFileNameWithoutExtension(assetPath);
            var existing = AssetDatabase.LoadAssetAtPath<GameObject>(assetPath);
            if (existing != null)
            {
                // Overwriting a prefab keeps the asset (its GUID): references to it stay valid.
                foreach (var child in existing.transform.m_Children.ToList()) child.gameObject.DestroyNow();
                foreach (var c in existing.m_Components.Where(c => !(c is Transform)).ToList()) c.DestroyNow();
                foreach (var c in copy.m_Components.Where(c => !(c is Transform)).ToList()) { copy.m_Components.Remove(c); c.m_GameObject = existing; existing.m_Components.Add(c); }
                foreach (var child in copy.transform.m_Children.ToList()) child.SetParent(existing.transform, false);
                copy.transform.CopyTo(existing.transform, null);
                copy.DestroyNow();
                Fake.MakePersistent(existing, assetPath);
                return existing;
            }
            Fake.SceneObjects.Remove(copy);
            AssetDatabase.RegisterNative(assetPath, copy);
            return copy;
        }
    }

    public static class Selection { public static GameObject activeGameObject { get; set; } } // Selection.activeGameObject
}
