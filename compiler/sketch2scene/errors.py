"""Stable error codes and the problem record shared by every stage.

The codes are the contract with the C# importer and with users' CI logs: a code is
never reused for another meaning. `schemas/error-codes.json` is generated from
`CODES` (``sketch2scene codes --write``) and a test keeps the two identical.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

# code -> (name, summary). Bundle problems are E0xx, scene-input problems E1xx,
# usage and internal problems E9xx. Warnings are W-codes.
CODES: dict[str, tuple[str, str]] = {
    # --- bundle: manifest and files
    "S2S-E001": ("ManifestMissing", "manifest.json is missing or unreadable"),
    "S2S-E002": ("ManifestNotJson", "manifest.json is not UTF-8 JSON, or has duplicate keys"),
    "S2S-E003": ("SchemaViolation", "a JSON document does not match its JSON Schema"),
    "S2S-E004": ("UnsupportedFormat", "the format string names an unsupported version"),
    "S2S-E010": ("UnsafePath", "a path is absolute, has '..', a drive letter or a backslash"),
    "S2S-E011": ("SymlinkEscape", "a path goes through a symbolic link"),
    "S2S-E012": ("FileMissing", "a referenced file does not exist"),
    "S2S-E013": ("FileNotListed", "a file is referenced but not listed in manifest.files"),
    "S2S-E014": ("HashMismatch", "a file's sha256 differs from manifest.files"),
    "S2S-E015": ("SizeMismatch", "a file's byte count differs from manifest.files"),
    "S2S-E016": ("FileUnlisted", "a file in the bundle folder is not listed in manifest.files"),
    "S2S-E017": ("NotRegularFile", "a file to be read is a FIFO, device, socket, folder or a link to one; it was not opened"),
    "S2S-E018": ("FolderTooDeep", "a folder is nested deeper, or holds more entries, than the limits"),
    "S2S-E019": ("BundleChanged", "the bundle was rewritten while it was being read, every retry"),
    # --- bundle: terrain
    "S2S-E020": ("HeightmapResolution", "heightmap resolution is not 2^n+1 in 33..4097"),
    "S2S-E021": ("HeightmapByteCount", "heightmap RAW size is not resolution^2 * 2 bytes"),
    "S2S-E022": ("TerrainSize", "terrain size is not positive and finite"),
    "S2S-E023": ("HeightmapPng16", "a heightmap copy is not a readable 16-bit grayscale PNG"),
    "S2S-E024": ("HeightmapExr", "a heightmap copy is not a readable single-channel (R) 32-bit float EXR"),
    "S2S-E025": ("HeightmapCopySize", "a heightmap copy's size differs from the heightmap resolution"),
    "S2S-E026": ("HeightmapCopyValues", "a heightmap copy's heights differ from the RAW heightmap"),
    "S2S-E027": ("HeightmapCopyTwice", "a heightmap copy encoding is listed twice"),
    "S2S-E030": ("SplatUnreadable", "a splatmap is not a readable PNG"),
    "S2S-E031": ("SplatResolution", "a splatmap is not alphamap_resolution squared, or that is not a power of two in 16..4096"),
    "S2S-E032": ("SplatMode", "a splatmap is not 8-bit RGBA"),
    "S2S-E033": ("SplatSum", "splat weights do not sum to 255 at a texel"),
    "S2S-E034": ("SplatCount", "the number of splatmaps is not ceil(layers / 4)"),
    "S2S-E035": ("SplatUnusedChannel", "a channel with no layer carries weight"),
    # --- bundle: objects
    "S2S-E040": ("PlacementOutside", "a placement lies outside the terrain"),
    "S2S-E041": ("UnresolvedReference", "an id refers to no asset, prototype or layer"),
    "S2S-E042": ("AssetNotGlb", "an asset is not a parseable glTF 2.0 binary"),
    "S2S-E043": ("AssetNoScene", "a glTF asset has no default scene"),
    "S2S-E044": ("DuplicateId", "an id is used twice"),
    "S2S-E045": ("BadRotation", "a rotation quaternion is not unit length"),
    "S2S-E046": ("BadScale", "a scale is not positive"),
    "S2S-E050": ("DeclaredSizeTooLarge", "a declared size exceeds the limits; nothing was allocated"),
    "S2S-E051": ("NonFinite", "a number is NaN or infinite"),
    "S2S-E060": ("DetailDensity", "a detail density map has the wrong size, mode or values"),
    "S2S-E061": ("WaterOutline", "a water outline is degenerate or outside the terrain"),
    "S2S-E062": ("GltfIndex", "a glTF index (accessor, bufferView, buffer, node, mesh, material, texture, image) is out of range"),
    "S2S-E063": ("GltfAccessorBounds", "a glTF accessor or bufferView reaches past its buffer, or its stride is invalid"),
    "S2S-E064": ("GltfComponentType", "a glTF accessor has an invalid componentType or type for its use"),
    "S2S-E065": ("GltfNodeGraph", "the glTF node graph has a cycle, a node with two parents, or is too deep"),
    "S2S-E066": ("GltfTooLarge", "a glTF asset has more nodes, meshes, accessors or vertices than the limits"),
    "S2S-E067": ("GltfImage", "an embedded glTF image is not a PNG or JPEG, or is larger than the limits"),
    # --- bundle: tiled worlds (format 1.1)
    "S2S-E070": ("TileSeam", "two neighbouring tiles' heights differ along their shared edge"),
    "S2S-E071": ("TileGrid", "a tile of the grid is missing, listed twice, outside the grid, out of order or misplaced"),
    "S2S-E072": ("TileResolution", "the tiles' heightmap resolutions differ from the grid's, or are not 2^n+1 in 33..4097"),
    "S2S-E073": ("TileAssignment", "a prefab's or tree's tile id disagrees with its position"),
    "S2S-E074": ("TileIncomplete", "a tile folder has no tile.json, or its files differ from the hashes tile.json lists"),
    "S2S-E075": ("TileLayout", "a tile's files do not follow the world's layout (paths, splatmap count, detail layers)"),
    # --- scene folder (compiler input)
    "S2S-E101": ("SceneMissing", "scene.json is missing or unreadable"),
    "S2S-E102": ("SceneNotJson", "scene.json is not UTF-8 JSON, or has duplicate keys"),
    "S2S-E103": ("SceneField", "a scene.json field is missing or has a wrong value"),
    "S2S-E104": ("SceneFileMissing", "a file named by scene.json does not exist"),
    "S2S-E105": ("SceneFileUnreadable", "a file named by scene.json cannot be decoded"),
    "S2S-E106": ("SceneSizeMismatch", "an image's size differs from the basemap's"),
    "S2S-E107": ("DepthInvalid", "depth has no valid terrain pixel, or a negative scale"),
    "S2S-E108": ("UnknownClass", "a terrain label class is unknown, or a label is out of range"),
    "S2S-E109": ("ScenePathUnsafe", "a path in scene.json leaves the scene folder"),
    "S2S-E110": ("SceneTooLarge", "an input image exceeds the size limits"),
    "S2S-E111": ("CalibrationFailed", "affine depth could not be calibrated"),
    "S2S-E112": ("TextureCatalog", "the texture catalog is missing, malformed or lacks a category"),
    "S2S-E113": ("InstanceInvalid", "an object instance is empty, mis-sized or has an unknown encoding"),
    "S2S-E114": ("AssetCatalog", "the asset catalog is missing, malformed, or an asset is not a valid .glb"),
    "S2S-E115": ("CategoryMap", "the category map is malformed or names an unknown kind"),
    "S2S-E116": ("CalibrationWeak", "no depth calibration cue is strong enough, or the scale is too uncertain to build on (with --strict: any weak estimate)"),
    "S2S-E117": ("CalibrationCuesDisagree", "the depth calibration cues give different scales"),
    # --- sketch input
    "S2S-E120": ("SketchUnreadable", "the sketch is not a readable PNG or .npy, or is too large"),
    "S2S-E121": ("SketchLegend", "the legend is malformed or names an unknown category"),
    "S2S-E122": ("SketchChannels", "a one-hot sketch's channels do not match its category list"),
    "S2S-E180": ("StyleUnknown", "--style names no style preset (sketch2scene styles lists them)"),
    "S2S-E181": ("ReliefInvalid", "--relief is neither a relief level's name nor a multiplier in range"),
    # --- scene understanding (understand)
    "S2S-E130": ("ModelsExtraMissing", "the optional models extra (torch, transformers, OpenCV) is not installed"),
    "S2S-E131": ("ModelFiles", "a model folder lacks its config, weights or processor files"),
    "S2S-E132": ("ImageUnreadable", "the input image is not a readable picture, or is out of range"),
    # --- set-up, first run and the viewer
    "S2S-E140": ("ExportOutputExists", "an export's output exists and is not an earlier export of that kind"),
    "S2S-E141": ("ExportSize", "an export size or option is outside what the target engine takes"),
    "S2S-E150": ("SystemToolsMissing", "a system package that make demo/test/bench use is missing and cannot be installed without root"),
    "S2S-E151": ("ViewerToolMissing", "the viewer's vendored three.js or headless Chromium is not installed"),
    "S2S-E152": ("ViewerFailed", "the viewer page reported an error or its screenshot could not be taken"),
    "S2S-E160": ("TileGridInvalid", "--tiles, --tile-resolution or the world size do not give a valid tile grid"),
    "S2S-E161": ("TileBuildFailed", "a tile could not be compiled (after the scheduler's retries); nothing was published"),
    "S2S-E162": ("SchedulerUnreachable", "the Dask scheduler named by --scheduler could not be reached"),
    "S2S-E163": ("DaskMissing", "the tiled and batch builds need dask and distributed, which are not installed"),
    "S2S-E164": ("BatchItemFailed", "one or more scenes of a batch failed; the others were written"),
    "S2S-E165": ("SceneGridInvalid", "the scene folders of a world do not tile a grid (size, placement by camera, gaps, overlaps)"),
    # --- usage / internal
    "S2S-E901": ("Usage", "command-line usage error"),
    "S2S-E902": ("OutputExists", "the output path exists and is not a bundle"),
    "S2S-E903": ("WriteFailed", "the bundle could not be written"),
    "S2S-E904": ("NoSpace", "no space left on the device (or over quota); nothing was published"),
    "S2S-E905": ("ReadOnlyFileSystem", "the file system is read-only; nothing was published"),
    "S2S-E906": ("PermissionDenied", "permission denied reading or writing a path"),
    "S2S-E907": ("WrongKindOfPath", "a path is a folder where a file is needed, or a file where a folder is needed"),
    "S2S-E908": ("NameTooLong", "a path or a name in it is too long for the file system"),
    "S2S-E909": ("BadPath", "a path has a NUL byte, a symbolic-link loop, or cannot be encoded"),
    "S2S-E910": ("PathMissing", "a path named on the command line does not exist"),
    "S2S-E911": ("IoError", "the operating system failed to read or write a path"),
    "S2S-E912": ("OptionNotFinite", "a numeric command-line option is NaN, infinite or outside its range"),
    "S2S-E913": ("ResourceLimit", "the system ran out of memory, file handles or processes"),
    # --- warnings
    "S2S-W001": ("ExtraFile", "a file in the bundle folder is not listed (warning with --lenient)"),
    "S2S-W070": ("SplatSeam", "splat weights jump across a tile edge more than inside either tile"),
    "S2S-W101": ("AffineCalibrated", "affine depth was calibrated from the geometry"),
    "S2S-W102": ("LargeHoles", "a large share of the terrain was not visible and was filled"),
    "S2S-W103": ("InstanceSkipped", "a bad object instance was skipped"),
    "S2S-W104": ("InstanceUnplaced", "an object instance could not be placed (no ground under it)"),
    "S2S-W105": ("CalibrationUncertain", "the depth scale's uncertainty is above the warning level"),
    "S2S-W107": ("DepthNoisy", "the depth map's per-pixel noise is measurable; it was smoothed before the terrain was built"),
    "S2S-W110": ("SceneKeyUnknown", "scene.json has a key its format does not know (a typo?); it was ignored"),
    "S2S-W120": ("SketchColorsUnmatched", "inked sketch pixels matched no legend color and were read as blank"),
    "S2S-W121": ("SketchStrokeDropped", "a sketch stroke was too small or off the terrain to build"),
    "S2S-W122": ("SketchOutlinesFilled", "closed outlines of an area category were read as filled areas"),
    "S2S-W123": ("SketchLinesIgnored", "thin sketch lines were read as outlines or annotations, not areas"),
    "S2S-W124": ("SketchInkFaint", "much of a category's color was too faint or thin to read as areas"),
    "S2S-W125": ("SketchReadingImplausible", "the sketch's reading looks implausible (road over much of the page, colour read as nothing)"),
    "S2S-W126": ("SketchCategoryLost", "a category drawn in the sketch is missing from the bundle, or one was added"),
    "S2S-W127": ("SketchLegendBox", "a legend box drawn on the sketch was read as a key, not as scene content"),
    "S2S-W128": ("SketchNoPage", "--deskew found no page in the photo; the picture was read as it is"),
    "S2S-W160": ("TileDetailDropped", "a detail layer found in a tile but not in the world's layout was left out of that tile"),
    "S2S-W161": ("SceneSeamMismatch", "neighbouring scenes of a world disagree along their shared edge; the heights were blended"),
    "S2S-W162": ("SceneObjectOutsideTile", "objects a scene of a world places outside its own tile were left out (its neighbour's scene places them)"),
    "S2S-W130": ("NoObjectModels", "no detector or segmenter was given: the scene has no object instances"),
}


@dataclass(frozen=True)
class Problem:
    """One problem with its location: a file relative to the bundle or scene root,
    a JSON pointer or a pixel, and the actual vs expected values."""

    code: str
    message: str
    file: str | None = None
    pointer: str | None = None
    actual: Any = None
    expected: Any = None

    def __post_init__(self) -> None:
        if self.code not in CODES:
            raise ValueError(f"unregistered error code {self.code}")

    @property
    def is_error(self) -> bool:
        """An error (S2S-E...), not a warning."""
        return "-E" in self.code

    def as_dict(self) -> dict[str, Any]:
        """The JSON record of the problem (code, name, message and what is known of where)."""
        d = {"code": self.code, "name": CODES[self.code][0], "message": self.message}
        for key in ("file", "pointer", "actual", "expected"):
            value = getattr(self, key)
            if value is not None:
                d[key] = value if isinstance(value, (int, float, str, bool, list)) else str(value)
        return d

    def format(self) -> str:
        """One line: `file#pointer: CODE Name: message`, then actual and expected when known."""
        where = self.file or ""
        if self.pointer:
            where += f"#{self.pointer}" if where else self.pointer
        text = f"{self.code} {CODES[self.code][0]}: {self.message}"
        if where:
            text = f"{where}: {text}"
        parts = [f"{k} {v!r}" for k, v in (("actual", self.actual), ("expected", self.expected)) if v is not None]
        if parts:
            text += f" ({', '.join(parts)})"
        return text


class S2SError(Exception):
    """Raised with one or more problems; the CLI prints them and exits 1."""

    def __init__(self, problems: Problem | list[Problem]):
        self.problems = [problems] if isinstance(problems, Problem) else list(problems)
        super().__init__("; ".join(p.format() for p in self.problems))


def fail(code: str, message: str, **where: Any) -> S2SError:
    """Build an S2SError for a single problem (``raise fail(...)``)."""
    return S2SError(Problem(code, message, **where))


def codes_document() -> str:
    """The text of schemas/error-codes.json (sorted, stable)."""
    doc = {
        "$comment": "Generated from compiler/sketch2scene/errors.py by `sketch2scene codes --write`. Do not edit.",
        "codes": [{"code": c, "name": n, "summary": s} for c, (n, s) in sorted(CODES.items())],
    }
    return json.dumps(doc, indent=2, sort_keys=True) + "\n"


def codes_csharp() -> str:
    """The text of unity_package/Runtime/Core/ErrorCodes.cs, the same table for C#."""
    lines = [
        "// Generated from compiler/sketch2scene/errors.py by `sketch2scene codes --write`. Do not edit.",
        "using System.Collections.Generic;",
        "",
        "namespace Sketch2Scene.Core",
        "{",
        "    /// <summary>Stable error codes shared with the Python compiler and validator.</summary>",
        "    public static class ErrorCodes",
        "    {",
    ]
    for code, (name, summary) in sorted(CODES.items()):
        lines.append(f"        /// <summary>{summary}</summary>")
        lines.append(f'        public const string {name} = "{code}";')
    lines += ["", "        public static readonly IReadOnlyDictionary<string, string> Names = new Dictionary<string, string>", "        {"]
    for code, (name, _) in sorted(CODES.items()):
        lines.append(f'            {{"{code}", "{name}"}},')
    lines += ["        };", "    }", "}", ""]
    return "\n".join(lines)


# errno -> (code, what to do). One table for every command: the CLI turns any OSError
# into one line with its code, the path and a hint, and exits 1.
_OS_ERRORS: dict[str, tuple[str, str]] = {
    "ENOSPC": ("S2S-E904", "free space on that device (or write elsewhere) and run again"),
    "EDQUOT": ("S2S-E904", "free space within your quota (or write elsewhere) and run again"),
    "EFBIG": ("S2S-E904", "the file system cannot hold a file this large; write elsewhere"),
    "EROFS": ("S2S-E905", "write to a folder on a writable file system"),
    "EACCES": ("S2S-E906", "check the permissions of the path and of its parent folder"),
    "EPERM": ("S2S-E906", "check the permissions and attributes of the path and of its parent folder"),
    "EISDIR": ("S2S-E907", "name a file, not a folder"),
    "ENOTDIR": ("S2S-E907", "a component of the path is a file, not a folder"),
    "EEXIST": ("S2S-E907", "the path already exists as something else; choose another path"),
    "ENOTEMPTY": ("S2S-E907", "the folder is not empty; choose another path"),
    "ENAMETOOLONG": ("S2S-E908", "use a shorter path or file name"),
    "ELOOP": ("S2S-E909", "a symbolic link on the path points back to itself; fix or remove it"),
    "ENOENT": ("S2S-E910", "check the path"),
    "ENXIO": ("S2S-E017", "name a regular file"),
    "EMFILE": ("S2S-E913", "raise the open-file limit (ulimit -n) and run again"),
    "ENFILE": ("S2S-E913", "the system is out of file handles; run again later"),
    "ENOMEM": ("S2S-E913", "the system is out of memory; close other programs or use a smaller input"),
    "EXDEV": ("S2S-E911", "the output and its temporary folder must be on one file system"),
}


def os_problem(exc: BaseException, path: Any = None) -> Problem:
    """One Problem for an OSError (or a ValueError about a NUL byte in a path):
    stable code by errno, the path, what to do."""
    import errno as _errno
    import os as _os

    if isinstance(exc, ValueError):  # "embedded null byte" from os.fspath and open()
        return Problem("S2S-E909", "path has a NUL byte or cannot be encoded; rename it", file=_printable(path))
    if isinstance(exc, MemoryError):
        return Problem("S2S-E913", "out of memory; use a smaller input or raise the memory limit", file=_printable(path))
    num = getattr(exc, "errno", None)
    name = _errno.errorcode.get(num, "") if num is not None else ""
    code, hint = _OS_ERRORS.get(name, ("S2S-E911", "check the device and the path, and run again"))
    where = path if path is not None else (getattr(exc, "filename", None) or None)
    other = getattr(exc, "filename2", None)
    reason = getattr(exc, "strerror", None) or (_os.strerror(num) if num else str(exc))
    message = f"{reason}{f' ({name})' if name else ''}; {hint}"
    if other:
        message += f" (also: {_printable(other)})"
    return Problem(code, message, file=_printable(where))


def _printable(path: Any) -> str | None:
    if path is None:
        return None
    if isinstance(path, bytes):
        path = path.decode("utf-8", "backslashreplace")
    text = str(path)
    return text.encode("utf-8", "backslashreplace").decode("utf-8").replace("\x00", "\\0")
