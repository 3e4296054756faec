// Generated from compiler/sketch2scene/errors.py by `sketch2scene codes --write`. Do not edit.
using System.Collections.Generic;

namespace Sketch2Scene.Core
{
    /// <summary>Stable error codes shared with the Python compiler and validator.</summary>
    public static class ErrorCodes
    {
        /// <summary>manifest.json is missing or unreadable</summary>
        public const string ManifestMissing = "S2S-E001";
        /// <summary>manifest.json is not UTF-8 JSON, or has duplicate keys</summary>
        public const string ManifestNotJson = "S2S-E002";
        /// <summary>a JSON document does not match its JSON Schema</summary>
        public const string SchemaViolation = "S2S-E003";
        /// <summary>the format string names an unsupported version</summary>
        public const string UnsupportedFormat = "S2S-E004";
        /// <summary>a path is absolute, has '..', a drive letter or a backslash</summary>
        public const string UnsafePath = "S2S-E010";
        /// <summary>a path goes through a symbolic link</summary>
        public const string SymlinkEscape = "S2S-E011";
        /// <summary>a referenced file does not exist</summary>
        public const string FileMissing = "S2S-E012";
        /// <summary>a file is referenced but not listed in manifest.files</summary>
        public const string FileNotListed = "S2S-E013";
        /// <summary>a file's sha256 differs from manifest.files</summary>
        public const string HashMismatch = "S2S-E014";
        /// <summary>a file's byte count differs from manifest.files</summary>
        public const string SizeMismatch = "S2S-E015";
        /// <summary>a file in the bundle folder is not listed in manifest.files</summary>
        public const string FileUnlisted = "S2S-E016";
        /// <summary>a file to be read is a FIFO, device, socket, folder or a link to one; it was not opened</summary>
        public const string NotRegularFile = "S2S-E017";
        /// <summary>a folder is nested deeper, or holds more entries, than the limits</summary>
        public const string FolderTooDeep = "S2S-E018";
        /// <summary>the bundle was rewritten while it was being read, every retry</summary>
        public const string BundleChanged = "S2S-E019";
        /// <summary>heightmap resolution is not 2^n+1 in 33..4097</summary>
        public const string HeightmapResolution = "S2S-E020";
        /// <summary>heightmap RAW size is not resolution^2 * 2 bytes</summary>
        public const string HeightmapByteCount = "S2S-E021";
        /// <summary>terrain size is not positive and finite</summary>
        public const string TerrainSize = "S2S-E022";
        /// <summary>a heightmap copy is not a readable 16-bit grayscale PNG</summary>
        public const string HeightmapPng16 = "S2S-E023";
        /// <summary>a heightmap copy is not a readable single-channel (R) 32-bit float EXR</summary>
        public const string HeightmapExr = "S2S-E024";
        /// <summary>a heightmap copy's size differs from the heightmap resolution</summary>
        public const string HeightmapCopySize = "S2S-E025";
        /// <summary>a heightmap copy's heights differ from the RAW heightmap</summary>
        public const string HeightmapCopyValues = "S2S-E026";
        /// <summary>a heightmap copy encoding is listed twice</summary>
        public const string HeightmapCopyTwice = "S2S-E027";
        /// <summary>a splatmap is not a readable PNG</summary>
        public const string SplatUnreadable = "S2S-E030";
        /// <summary>a splatmap is not alphamap_resolution squared, or that is not a power of two in 16..4096</summary>
        public const string SplatResolution = "S2S-E031";
        /// <summary>a splatmap is not 8-bit RGBA</summary>
        public const string SplatMode = "S2S-E032";
        /// <summary>splat weights do not sum to 255 at a texel</summary>
        public const string SplatSum = "S2S-E033";
        /// <summary>the number of splatmaps is not ceil(layers / 4)</summary>
        public const string SplatCount = "S2S-E034";
        /// <summary>a channel with no layer carries weight</summary>
        public const string SplatUnusedChannel = "S2S-E035";
        /// <summary>a placement lies outside the terrain</summary>
        public const string PlacementOutside = "S2S-E040";
        /// <summary>an id refers to no asset, prototype or layer</summary>
        public const string UnresolvedReference = "S2S-E041";
        /// <summary>an asset is not a parseable glTF 2.0 binary</summary>
        public const string AssetNotGlb = "S2S-E042";
        /// <summary>a glTF asset has no default scene</summary>
        public const string AssetNoScene = "S2S-E043";
        /// <summary>an id is used twice</summary>
        public const string DuplicateId = "S2S-E044";
        /// <summary>a rotation quaternion is not unit length</summary>
        public const string BadRotation = "S2S-E045";
        /// <summary>a scale is not positive</summary>
        public const string BadScale = "S2S-E046";
        /// <summary>a declared size exceeds the limits; nothing was allocated</summary>
        public const string DeclaredSizeTooLarge = "S2S-E050";
        /// <summary>a number is NaN or infinite</summary>
        public const string NonFinite = "S2S-E051";
        /// <summary>a detail density map has the wrong size, mode or values</summary>
        public const string DetailDensity = "S2S-E060";
        /// <summary>a water outline is degenerate or outside the terrain</summary>
        public const string WaterOutline = "S2S-E061";
        /// <summary>a glTF index (accessor, bufferView, buffer, node, mesh, material, texture, image) is out of range</summary>
        public const string GltfIndex = "S2S-E062";
        /// <summary>a glTF accessor or bufferView reaches past its buffer, or its stride is invalid</summary>
        public const string GltfAccessorBounds = "S2S-E063";
        /// <summary>a glTF accessor has an invalid componentType or type for its use</summary>
        public const string GltfComponentType = "S2S-E064";
        /// <summary>the glTF node graph has a cycle, a node with two parents, or is too deep</summary>
        public const string GltfNodeGraph = "S2S-E065";
        /// <summary>a glTF asset has more nodes, meshes, accessors or vertices than the limits</summary>
        public const string GltfTooLarge = "S2S-E066";
        /// <summary>an embedded glTF image is not a PNG or JPEG, or is larger than the limits</summary>
        public const string GltfImage = "S2S-E067";
        /// <summary>two neighbouring tiles' heights differ along their shared edge</summary>
        public const string TileSeam = "S2S-E070";
        /// <summary>a tile of the grid is missing, listed twice, outside the grid, out of order or misplaced</summary>
        public const string TileGrid = "S2S-E071";
        /// <summary>the tiles' heightmap resolutions differ from the grid's, or are not 2^n+1 in 33..4097</summary>
        public const string TileResolution = "S2S-E072";
        /// <summary>a prefab's or tree's tile id disagrees with its position</summary>
        public const string TileAssignment = "S2S-E073";
        /// <summary>a tile folder has no tile.json, or its files differ from the hashes tile.json lists</summary>
        public const string TileIncomplete = "S2S-E074";
        /// <summary>a tile's files do not follow the world's layout (paths, splatmap count, detail layers)</summary>
        public const string TileLayout = "S2S-E075";
        /// <summary>scene.json is missing or unreadable</summary>
        public const string SceneMissing = "S2S-E101";
        /// <summary>scene.json is not UTF-8 JSON, or has duplicate keys</summary>
        public const string SceneNotJson = "S2S-E102";
        /// <summary>a scene.json field is missing or has a wrong value</summary>
        public const string SceneField = "S2S-E103";
        /// <summary>a file named by scene.json does not exist</summary>
        public const string SceneFileMissing = "S2S-E104";
        /// <summary>a file named by scene.json cannot be decoded</summary>
        public const string SceneFileUnreadable = "S2S-E105";
        /// <summary>an image's size differs from the basemap's</summary>
        public const string SceneSizeMismatch = "S2S-E106";
        /// <summary>depth has no valid terrain pixel, or a negative scale</summary>
        public const string DepthInvalid = "S2S-E107";
        /// <summary>a terrain label class is unknown, or a label is out of range</summary>
        public const string UnknownClass = "S2S-E108";
        /// <summary>a path in scene.json leaves the scene folder</summary>
        public const string ScenePathUnsafe = "S2S-E109";
        /// <summary>an input image exceeds the size limits</summary>
        public const string SceneTooLarge = "S2S-E110";
        /// <summary>affine depth could not be calibrated</summary>
        public const string CalibrationFailed = "S2S-E111";
        /// <summary>the texture catalog is missing, malformed or lacks a category</summary>
        public const string TextureCatalog = "S2S-E112";
        /// <summary>an object instance is empty, mis-sized or has an unknown encoding</summary>
        public const string InstanceInvalid = "S2S-E113";
        /// <summary>the asset catalog is missing, malformed, or an asset is not a valid .glb</summary>
        public const string AssetCatalog = "S2S-E114";
        /// <summary>the category map is malformed or names an unknown kind</summary>
        public const string CategoryMap = "S2S-E115";
        /// <summary>no depth calibration cue is strong enough, or the scale is too uncertain to build on (with --strict: any weak estimate)</summary>
        public const string CalibrationWeak = "S2S-E116";
        /// <summary>the depth calibration cues give different scales</summary>
        public const string CalibrationCuesDisagree = "S2S-E117";
        /// <summary>the sketch is not a readable PNG or .npy, or is too large</summary>
        public const string SketchUnreadable = "S2S-E120";
        /// <summary>the legend is malformed or names an unknown category</summary>
        public const string SketchLegend = "S2S-E121";
        /// <summary>a one-hot sketch's channels do not match its category list</summary>
        public const string SketchChannels = "S2S-E122";
        /// <summary>the optional models extra (torch, transformers, OpenCV) is not installed</summary>
        public const string ModelsExtraMissing = "S2S-E130";
        /// <summary>a model folder lacks its config, weights or processor files</summary>
        public const string ModelFiles = "S2S-E131";
        /// <summary>the input image is not a readable picture, or is out of range</summary>
        public const string ImageUnreadable = "S2S-E132";
        /// <summary>an export's output exists and is not an earlier export of that kind</summary>
        public const string ExportOutputExists = "S2S-E140";
        /// <summary>an export size or option is outside what the target engine takes</summary>
        public const string ExportSize = "S2S-E141";
        /// <summary>a system package that make demo/test/bench use is missing and cannot be installed without root</summary>
        public const string SystemToolsMissing = "S2S-E150";
        /// <summary>the viewer's vendored three.js or headless Chromium is not installed</summary>
        public const string ViewerToolMissing = "S2S-E151";
        /// <summary>the viewer page reported an error or its screenshot could not be taken</summary>
        public const string ViewerFailed = "S2S-E152";
        /// <summary>--tiles, --tile-resolution or the world size do not give a valid tile grid</summary>
        public const string TileGridInvalid = "S2S-E160";
        /// <summary>a tile could not be compiled (after the scheduler's retries); nothing was published</summary>
        public const string TileBuildFailed = "S2S-E161";
        /// <summary>the Dask scheduler named by --scheduler could not be reached</summary>
        public const string SchedulerUnreachable = "S2S-E162";
        /// <summary>the tiled and batch builds need dask and distributed, which are not installed</summary>
        public const string DaskMissing = "S2S-E163";
        /// <summary>one or more scenes of a batch failed; the others were written</summary>
        public const string BatchItemFailed = "S2S-E164";
        /// <summary>the scene folders of a world do not tile a grid (size, placement by camera, gaps, overlaps)</summary>
        public const string SceneGridInvalid = "S2S-E165";
        /// <summary>--style names no style preset (sketch2scene styles lists them)</summary>
        public const string StyleUnknown = "S2S-E180";
        /// <summary>--relief is neither a relief level's name nor a multiplier in range</summary>
        public const string ReliefInvalid = "S2S-E181";
        /// <summary>command-line usage error</summary>
        public const string Usage = "S2S-E901";
        /// <summary>the output path exists and is not a bundle</summary>
        public const string OutputExists = "S2S-E902";
        /// <summary>the bundle could not be written</summary>
        public const string WriteFailed = "S2S-E903";
        /// <summary>no space left on the device (or over quota); nothing was published</summary>
        public const string NoSpace = "S2S-E904";
        /// <summary>the file system is read-only; nothing was published</summary>
        public const string ReadOnlyFileSystem = "S2S-E905";
        /// <summary>permission denied reading or writing a path</summary>
        public const string PermissionDenied = "S2S-E906";
        /// <summary>a path is a folder where a file is needed, or a file where a folder is needed</summary>
        public const string WrongKindOfPath = "S2S-E907";
        /// <summary>a path or a name in it is too long for the file system</summary>
        public const string NameTooLong = "S2S-E908";
        /// <summary>a path has a NUL byte, a symbolic-link loop, or cannot be encoded</summary>
        public const string BadPath = "S2S-E909";
        /// <summary>a path named on the command line does not exist</summary>
        public const string PathMissing = "S2S-E910";
        /// <summary>the operating system failed to read or write a path</summary>
        public const string IoError = "S2S-E911";
        /// <summary>a numeric command-line option is NaN, infinite or outside its range</summary>
        public const string OptionNotFinite = "S2S-E912";
        /// <summary>the system ran out of memory, file handles or processes</summary>
        public const string ResourceLimit = "S2S-E913";
        /// <summary>a file in the bundle folder is not listed (warning with --lenient)</summary>
        public const string ExtraFile = "S2S-W001";
        /// <summary>splat weights jump across a tile edge more than inside either tile</summary>
        public const string SplatSeam = "S2S-W070";
        /// <summary>affine depth was calibrated from the geometry</summary>
        public const string AffineCalibrated = "S2S-W101";
        /// <summary>a large share of the terrain was not visible and was filled</summary>
        public const string LargeHoles = "S2S-W102";
        /// <summary>a bad object instance was skipped</summary>
        public const string InstanceSkipped = "S2S-W103";
        /// <summary>an object instance could not be placed (no ground under it)</summary>
        public const string InstanceUnplaced = "S2S-W104";
        /// <summary>the depth scale's uncertainty is above the warning level</summary>
        public const string CalibrationUncertain = "S2S-W105";
        /// <summary>the depth map's per-pixel noise is measurable; it was smoothed before the terrain was built</summary>
        public const string DepthNoisy = "S2S-W107";
        /// <summary>scene.json has a key its format does not know (a typo?); it was ignored</summary>
        public const string SceneKeyUnknown = "S2S-W110";
        /// <summary>inked sketch pixels matched no legend color and were read as blank</summary>
        public const string SketchColorsUnmatched = "S2S-W120";
        /// <summary>a sketch stroke was too small or off the terrain to build</summary>
        public const string SketchStrokeDropped = "S2S-W121";
        /// <summary>closed outlines of an area category were read as filled areas</summary>
        public const string SketchOutlinesFilled = "S2S-W122";
        /// <summary>thin sketch lines were read as outlines or annotations, not areas</summary>
        public const string SketchLinesIgnored = "S2S-W123";
        /// <summary>much of a category's color was too faint or thin to read as areas</summary>
        public const string SketchInkFaint = "S2S-W124";
        /// <summary>the sketch's reading looks implausible (road over much of the page, colour read as nothing)</summary>
        public const string SketchReadingImplausible = "S2S-W125";
        /// <summary>a category drawn in the sketch is missing from the bundle, or one was added</summary>
        public const string SketchCategoryLost = "S2S-W126";
        /// <summary>a legend box drawn on the sketch was read as a key, not as scene content</summary>
        public const string SketchLegendBox = "S2S-W127";
        /// <summary>--deskew found no page in the photo; the picture was read as it is</summary>
        public const string SketchNoPage = "S2S-W128";
        /// <summary>no detector or segmenter was given: the scene has no object instances</summary>
        public const string NoObjectModels = "S2S-W130";
        /// <summary>a detail layer found in a tile but not in the world's layout was left out of that tile</summary>
        public const string TileDetailDropped = "S2S-W160";
        /// <summary>neighbouring scenes of a world disagree along their shared edge; the heights were blended</summary>
        public const string SceneSeamMismatch = "S2S-W161";
        /// <summary>objects a scene of a world places outside its own tile were left out (its neighbour's scene places them)</summary>
        public const string SceneObjectOutsideTile = "S2S-W162";

        public static readonly IReadOnlyDictionary<string, string> Names = new Dictionary<string, string>
        {
            {"S2S-E001", "ManifestMissing"},
            {"S2S-E002", "ManifestNotJson"},
            {"S2S-E003", "SchemaViolation"},
            {"S2S-E004", "UnsupportedFormat"},
            {"S2S-E010", "UnsafePath"},
            {"S2S-E011", "SymlinkEscape"},
            {"S2S-E012", "FileMissing"},
            {"S2S-E013", "FileNotListed"},
            {"S2S-E014", "HashMismatch"},
            {"S2S-E015", "SizeMismatch"},
            {"S2S-E016", "FileUnlisted"},
            {"S2S-E017", "NotRegularFile"},
            {"S2S-E018", "FolderTooDeep"},
            {"S2S-E019", "BundleChanged"},
            {"S2S-E020", "HeightmapResolution"},
            {"S2S-E021", "HeightmapByteCount"},
            {"S2S-E022", "TerrainSize"},
            {"S2S-E023", "HeightmapPng16"},
            {"S2S-E024", "HeightmapExr"},
            {"S2S-E025", "HeightmapCopySize"},
            {"S2S-E026", "HeightmapCopyValues"},
            {"S2S-E027", "HeightmapCopyTwice"},
            {"S2S-E030", "SplatUnreadable"},
            {"S2S-E031", "SplatResolution"},
            {"S2S-E032", "SplatMode"},
            {"S2S-E033", "SplatSum"},
            {"S2S-E034", "SplatCount"},
            {"S2S-E035", "SplatUnusedChannel"},
            {"S2S-E040", "PlacementOutside"},
            {"S2S-E041", "UnresolvedReference"},
            {"S2S-E042", "AssetNotGlb"},
            {"S2S-E043", "AssetNoScene"},
            {"S2S-E044", "DuplicateId"},
            {"S2S-E045", "BadRotation"},
            {"S2S-E046", "BadScale"},
            {"S2S-E050", "DeclaredSizeTooLarge"},
            {"S2S-E051", "NonFinite"},
            {"S2S-E060", "DetailDensity"},
            {"S2S-E061", "WaterOutline"},
            {"S2S-E062", "GltfIndex"},
            {"S2S-E063", "GltfAccessorBounds"},
            {"S2S-E064", "GltfComponentType"},
            {"S2S-E065", "GltfNodeGraph"},
            {"S2S-E066", "GltfTooLarge"},
            {"S2S-E067", "GltfImage"},
            {"S2S-E070", "TileSeam"},
            {"S2S-E071", "TileGrid"},
            {"S2S-E072", "TileResolution"},
            {"S2S-E073", "TileAssignment"},
            {"S2S-E074", "TileIncomplete"},
            {"S2S-E075", "TileLayout"},
            {"S2S-E101", "SceneMissing"},
            {"S2S-E102", "SceneNotJson"},
            {"S2S-E103", "SceneField"},
            {"S2S-E104", "SceneFileMissing"},
            {"S2S-E105", "SceneFileUnreadable"},
            {"S2S-E106", "SceneSizeMismatch"},
            {"S2S-E107", "DepthInvalid"},
            {"S2S-E108", "UnknownClass"},
            {"S2S-E109", "ScenePathUnsafe"},
            {"S2S-E110", "SceneTooLarge"},
            {"S2S-E111", "CalibrationFailed"},
            {"S2S-E112", "TextureCatalog"},
            {"S2S-E113", "InstanceInvalid"},
            {"S2S-E114", "AssetCatalog"},
            {"S2S-E115", "CategoryMap"},
            {"S2S-E116", "CalibrationWeak"},
            {"S2S-E117", "CalibrationCuesDisagree"},
            {"S2S-E120", "SketchUnreadable"},
            {"S2S-E121", "SketchLegend"},
            {"S2S-E122", "SketchChannels"},
            {"S2S-E130", "ModelsExtraMissing"},
            {"S2S-E131", "ModelFiles"},
            {"S2S-E132", "ImageUnreadable"},
            {"S2S-E140", "ExportOutputExists"},
            {"S2S-E141", "ExportSize"},
            {"S2S-E150", "SystemToolsMissing"},
            {"S2S-E151", "ViewerToolMissing"},
            {"S2S-E152", "ViewerFailed"},
            {"S2S-E160", "TileGridInvalid"},
            {"S2S-E161", "TileBuildFailed"},
            {"S2S-E162", "SchedulerUnreachable"},
            {"S2S-E163", "DaskMissing"},
            {"S2S-E164", "BatchItemFailed"},
            {"S2S-E165", "SceneGridInvalid"},
            {"S2S-E180", "StyleUnknown"},
            {"S2S-E181", "ReliefInvalid"},
            {"S2S-E901", "Usage"},
            {"S2S-E902", "OutputExists"},
            {"S2S-E903", "WriteFailed"},
            {"S2S-E904", "NoSpace"},
            {"S2S-E905", "ReadOnlyFileSystem"},
            {"S2S-E906", "PermissionDenied"},
            {"S2S-E907", "WrongKindOfPath"},
            {"S2S-E908", "NameTooLong"},
            {"S2S-E909", "BadPath"},
            {"S2S-E910", "PathMissing"},
            {"S2S-E911", "IoError"},
            {"S2S-E912", "OptionNotFinite"},
            {"S2S-E913", "ResourceLimit"},
            {"S2S-W001", "ExtraFile"},
            {"S2S-W070", "SplatSeam"},
            {"S2S-W101", "AffineCalibrated"},
            {"S2S-W102", "LargeHoles"},
            {"S2S-W103", "InstanceSkipped"},
            {"S2S-W104", "InstanceUnplaced"},
            {"S2S-W105", "CalibrationUncertain"},
            {"S2S-W107", "DepthNoisy"},
            {"S2S-W110", "SceneKeyUnknown"},
            {"S2S-W120", "SketchColorsUnmatched"},
            {"S2S-W121", "SketchStrokeDropped"},
            {"S2S-W122", "SketchOutlinesFilled"},
            {"S2S-W123", "SketchLinesIgnored"},
            {"S2S-W124", "SketchInkFaint"},
            {"S2S-W125", "SketchReadingImplausible"},
            {"S2S-W126", "SketchCategoryLost"},
            {"S2S-W127", "SketchLegendBox"},
            {"S2S-W128", "SketchNoPage"},
            {"S2S-W130", "NoObjectModels"},
            {"S2S-W160", "TileDetailDropped"},
            {"S2S-W161", "SceneSeamMismatch"},
            {"S2S-W162", "SceneObjectOutsideTile"},
        };
    }
}
