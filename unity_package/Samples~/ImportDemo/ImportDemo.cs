#if UNITY_EDITOR
using Sketch2Scene.Editor;
using UnityEditor;

// Sample: import a bundle from a fixed folder next to the project with one click.
public static class ImportDemo
{
    /// <summary>The bundle folder, relative to the project folder (where Unity runs).</summary>
    public const string BundleFolder = "../bundles/demo";

    // A '/' in a menu path opens a submenu, so the folder is not part of the item's name.
    [MenuItem("Tools/Sketch2Scene/Samples/Import Demo Bundle")]
    public static void Import()
    {
        try
        {
            TerrainBuilder.Import(BundleFolder, "Assets/Sketch2Scene/Demo",
                (step, f) => EditorUtility.DisplayProgressBar("Sketch2Scene demo", step, f));
        }
        finally
        {
            EditorUtility.ClearProgressBar();
        }
    }
}
#endif
