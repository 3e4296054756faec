using System;
using Sketch2Scene.Core;
using UnityEditor;
using UnityEngine;

namespace Sketch2Scene.Editor
{
    /// <summary>Menu item and window "Import Sketch2Scene Bundle".</summary>
    public sealed class ImportWindow : EditorWindow
    {
        string bundleFolder = "";
        string assetFolder = "Assets/Sketch2Scene";

        [MenuItem("Tools/Sketch2Scene/Import Sketch2Scene Bundle...")]
        public static void Open()
        {
            GetWindow<ImportWindow>(false, "Import Sketch2Scene Bundle", true);
        }

        void OnGUI()
        {
            EditorGUILayout.LabelField("Bundle folder (contains manifest.json)");
            EditorGUILayout.BeginHorizontal();
            bundleFolder = EditorGUILayout.TextField(bundleFolder);
            if (GUILayout.Button("Browse", GUILayout.Width(70)))
            {
                var chosen = EditorUtility.OpenFolderPanel("Sketch2Scene bundle", bundleFolder, "");
                if (!string.IsNullOrEmpty(chosen)) bundleFolder = chosen;
            }
            EditorGUILayout.EndHorizontal();
            assetFolder = EditorGUILayout.TextField("Import into", assetFolder);
            if (GUILayout.Button("Validate")) Validate();
            if (GUILayout.Button("Import")) Import();
        }

        void Validate()
        {
            var problems = BundleReader.Validate(bundleFolder);
            foreach (var p in problems) (p.IsError ? (Action<object>)Debug.LogError : Debug.LogWarning)(p.ToString());
            Debug.Log(problems.Count == 0 ? $"{bundleFolder}: valid" : $"{bundleFolder}: {problems.Count} problem(s)");
        }

        void Import()
        {
            try
            {
                var root = TerrainBuilder.Import(bundleFolder, assetFolder,
                    (step, f) => EditorUtility.DisplayProgressBar("Import Sketch2Scene Bundle", step, f));
                Selection.activeGameObject = root;
            }
            catch (BundleException ex)
            {
                foreach (var p in ex.Problems) Debug.LogError(p.ToString());
            }
            catch (UnauthorizedAccessException ex)
            {
                Debug.LogError($"{ErrorCodes.UnsafePath}: {ex.Message}");
            }
            catch (InvalidOperationException ex)
            {
                // e.g. the render pipeline's Lit shader is missing; the import's undo group holds what was done.
                Debug.LogError($"Sketch2Scene import stopped: {ex.Message}");
            }
            finally
            {
                EditorUtility.ClearProgressBar();
            }
        }
    }
}
