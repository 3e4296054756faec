#if UNITY_EDITOR
using Sketch2Scene.Editor;
using UnityEditor;

// Sample: import a bundle from a fixed folder next to the project with one click.
public static class ImportDemo
{
    [MenuItem("Tools/Sketch2Scene/Samples/Import ../bundles/demo")]
    public static void Import()
    {
        TerrainBuilder.Import("../bundles/demo", "Assets/Sketch2Scene/Demo",
            (step, f) => EditorUtility.DisplayProgressBar("Sketch2Scene demo", step, f));
        EditorUtility.ClearProgressBar();
    }
}
#endif
