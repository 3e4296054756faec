// Generated from schemas/*.schema.json by `make unity-meta` (python -m sketch2scene.upm.schemas). Do not edit.
namespace Sketch2Scene.Core
{
    /// <summary>The bundle's JSON Schemas, verbatim; JsonSchema interprets them.</summary>
    public static class BundleSchemas
    {
        /// <summary>schemas/bundle.schema.json</summary>
        public const string Manifest = @"{
  ""$schema"": ""https://json-schema.org/draft/2020-12/schema"",
  ""$id"": ""https://sketch2scene.dev/schemas/bundle/1/manifest.schema.json"",
  ""title"": ""Sketch2Scene bundle manifest, format sketch2scene.bundle/1 (one terrain) or sketch2scene.bundle/1.1 (a tiled world)"",
  ""description"": ""manifest.json at the root of a bundle. World frame = Unity's: X east, Y up, Z north, meters, left-handed. See docs/bundle-format.md."",
  ""type"": ""object"",
  ""required"": [""format"", ""generator"", ""coordinate_system"", ""terrain"", ""details"", ""trees"", ""water"", ""assets"", ""placements"", ""report"", ""files""],
  ""additionalProperties"": false,
  ""properties"": {
    ""format"": {""enum"": [""sketch2scene.bundle/1"", ""sketch2scene.bundle/1.1""], ""description"": ""1: one terrain; 1.1: a world of tiles (terrain.tile_grid and terrain.tiles replace terrain.heightmap and terrain.splatmaps)""},
    ""generator"": {
      ""type"": ""object"",
      ""required"": [""name"", ""version""],
      ""additionalProperties"": false,
      ""properties"": {""name"": {""type"": ""string"", ""minLength"": 1}, ""version"": {""type"": ""string"", ""minLength"": 1}}
    },
    ""coordinate_system"": {
      ""type"": ""object"",
      ""required"": [""handedness"", ""up"", ""north"", ""east"", ""units""],
      ""additionalProperties"": false,
      ""properties"": {
        ""handedness"": {""const"": ""left""}, ""up"": {""const"": ""+Y""}, ""north"": {""const"": ""+Z""},
        ""east"": {""const"": ""+X""}, ""units"": {""const"": ""meters""}
      }
    },
    ""terrain"": {
      ""type"": ""object"",
      ""required"": [""position"", ""size"", ""alphamap_resolution"", ""layers""],
      ""additionalProperties"": false,
      ""properties"": {
        ""position"": {""$ref"": ""#/$defs/vec3"", ""description"": ""world position of the south-west corner at height code 0""},
        ""size"": {
          ""description"": ""x (east) and z (north) extent and the height range y, meters"",
          ""type"": ""array"", ""minItems"": 3, ""maxItems"": 3,
          ""items"": {""type"": ""number"", ""exclusiveMinimum"": 0, ""maximum"": 1000000}
        },
        ""heightmap"": {
          ""type"": ""object"",
          ""required"": [""path"", ""resolution"", ""encoding""],
          ""additionalProperties"": false,
          ""properties"": {
            ""path"": {""$ref"": ""#/$defs/relpath""},
            ""resolution"": {""type"": ""integer"", ""minimum"": 33, ""maximum"": 4097, ""description"": ""R = 2^n + 1""},
            ""encoding"": {""const"": ""r16le""}
          }
        },
        ""heightmap_copies"": {
          ""description"": ""the heightmap again in other encodings, beside the RAW16 (--heightmap-format): png16 = the RAW's codes as a 16-bit grayscale PNG; exr32f = world heights y in meters as a single-channel (R) 32-bit float EXR; both with the top row = north"",
          ""type"": ""array"", ""maxItems"": 2,
          ""items"": {
            ""type"": ""object"",
            ""required"": [""path"", ""encoding"", ""resolution""],
            ""additionalProperties"": false,
            ""properties"": {
              ""path"": {""$ref"": ""#/$defs/relpath""},
              ""encoding"": {""enum"": [""png16"", ""exr32f""]},
              ""resolution"": {""type"": ""integer"", ""minimum"": 33, ""maximum"": 4097, ""description"": ""equal to the heightmap's""}
            }
          }
        },
        ""alphamap_resolution"": {""type"": ""integer"", ""minimum"": 16, ""maximum"": 4096, ""description"": ""power of two""},
        ""splatmaps"": {
          ""type"": ""array"", ""minItems"": 1, ""maxItems"": 8,
          ""items"": {""type"": ""object"", ""required"": [""path""], ""additionalProperties"": false, ""properties"": {""path"": {""$ref"": ""#/$defs/relpath""}}}
        },
        ""layers"": {""type"": ""array"", ""minItems"": 1, ""maxItems"": 32, ""items"": {""$ref"": ""#/$defs/layer""}},
        ""tile_grid"": {
          ""description"": ""format 1.1: the grid of tiles; position and size above are the whole world's, and size y the height range every tile shares"",
          ""type"": ""object"",
          ""required"": [""count"", ""tile_size"", ""heightmap_resolution""],
          ""additionalProperties"": false,
          ""properties"": {
            ""count"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""integer"", ""minimum"": 1, ""maximum"": 256}, ""description"": ""[N, M]: tiles east, tiles north""},
            ""tile_size"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""number"", ""exclusiveMinimum"": 0}, ""description"": ""[size x / N, size z / M], meters""},
            ""heightmap_resolution"": {""type"": ""integer"", ""minimum"": 33, ""maximum"": 4097, ""description"": ""R = 2^n + 1, every tile""}
          }
        },
        ""tiles"": {
          ""description"": ""format 1.1: every tile of the grid once, j-major (j = 0: i = 0..N-1, then j = 1, ...)"",
          ""type"": ""array"", ""minItems"": 1, ""maxItems"": 65536,
          ""items"": {""$ref"": ""#/$defs/tile""}
        }
      }
    },
    ""details"": {""type"": ""array"", ""maxItems"": 64, ""items"": {""$ref"": ""#/$defs/detail""}},
    ""trees"": {
      ""type"": ""object"",
      ""required"": [""prototypes""],
      ""additionalProperties"": false,
      ""properties"": {
        ""prototypes"": {
          ""type"": ""array"", ""maxItems"": 256,
          ""items"": {
            ""type"": ""object"", ""required"": [""id"", ""asset"", ""bend_factor""], ""additionalProperties"": false,
            ""properties"": {""id"": {""$ref"": ""#/$defs/id""}, ""asset"": {""$ref"": ""#/$defs/id""}, ""bend_factor"": {""type"": ""number"", ""minimum"": 0}}
          }
        }
      }
    },
    ""water"": {
      ""type"": ""array"", ""maxItems"": 4096,
      ""items"": {
        ""type"": ""object"", ""required"": [""id"", ""level"", ""outline"", ""color"", ""area_m2""], ""additionalProperties"": false,
        ""properties"": {
          ""id"": {""$ref"": ""#/$defs/id""},
          ""level"": {""type"": ""number"", ""description"": ""world y of the water surface, meters""},
          ""outline"": {""type"": ""array"", ""minItems"": 3, ""maxItems"": 100000, ""items"": {""$ref"": ""#/$defs/vec2""}, ""description"": ""closed polygon [x, z], counter-clockwise seen from above""},
          ""color"": {""$ref"": ""#/$defs/color""},
          ""area_m2"": {""type"": ""number"", ""minimum"": 0}
        }
      }
    },
    ""assets"": {
      ""type"": ""array"", ""maxItems"": 100000,
      ""items"": {
        ""type"": ""object"", ""required"": [""id"", ""path"", ""category"", ""bounds""], ""additionalProperties"": false,
        ""properties"": {
          ""id"": {""$ref"": ""#/$defs/id""},
          ""path"": {""allOf"": [{""$ref"": ""#/$defs/relpath""}, {""pattern"": ""\\.glb$""}]},
          ""category"": {""type"": ""string"", ""minLength"": 1},
          ""bounds"": {
            ""type"": ""object"", ""required"": [""min"", ""max""], ""additionalProperties"": false,
            ""properties"": {""min"": {""$ref"": ""#/$defs/vec3""}, ""max"": {""$ref"": ""#/$defs/vec3""}}
          }
        }
      }
    },
    ""placements"": {""$ref"": ""#/$defs/relpath""},
    ""report"": {""$ref"": ""#/$defs/relpath""},
    ""files"": {
      ""type"": ""object"",
      ""maxProperties"": 200000,
      ""propertyNames"": {""$ref"": ""#/$defs/relpath""},
      ""additionalProperties"": {
        ""type"": ""object"", ""required"": [""sha256"", ""bytes""], ""additionalProperties"": false,
        ""properties"": {
          ""sha256"": {""type"": ""string"", ""pattern"": ""^[0-9a-f]{64}$""},
          ""bytes"": {""type"": ""integer"", ""minimum"": 0, ""maximum"": 17179869184}
        }
      }
    }
  },
  ""allOf"": [
    {
      ""if"": {""required"": [""format""], ""properties"": {""format"": {""const"": ""sketch2scene.bundle/1.1""}}},
      ""then"": {
        ""properties"": {
          ""terrain"": {""required"": [""tile_grid"", ""tiles""], ""properties"": {""heightmap"": false, ""heightmap_copies"": false, ""splatmaps"": false}},
          ""details"": {""items"": {""properties"": {""density"": {""properties"": {""path"": false}}}}}
        }
      },
      ""else"": {
        ""properties"": {
          ""terrain"": {""required"": [""heightmap"", ""splatmaps""], ""properties"": {""tile_grid"": false, ""tiles"": false}},
          ""details"": {""items"": {""properties"": {""density"": {""required"": [""path""]}}}}
        }
      }
    }
  ],
  ""$defs"": {
    ""id"": {""type"": ""string"", ""pattern"": ""^[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}(?!\\n)$""},
    ""relpath"": {
      ""type"": ""string"", ""minLength"": 1, ""maxLength"": 1024,
      ""description"": ""bundle-relative POSIX path; never absolute, never '..', no backslash or drive letter"",
      ""pattern"": ""^(?![/\\\\])(?![A-Za-z]:)(?!.*\\\\)(?!(.*/)?\\.\\.(/|$)).+$""
    },
    ""vec2"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""number""}},
    ""vec3"": {""type"": ""array"", ""minItems"": 3, ""maxItems"": 3, ""items"": {""type"": ""number""}},
    ""color"": {""type"": ""array"", ""minItems"": 3, ""maxItems"": 3, ""items"": {""type"": ""number"", ""minimum"": 0, ""maximum"": 1}, ""description"": ""sRGB 0..1""},
    ""layer"": {
      ""type"": ""object"",
      ""required"": [""name"", ""category"", ""albedo"", ""tile_size"", ""tile_offset"", ""metallic"", ""smoothness""],
      ""additionalProperties"": false,
      ""properties"": {
        ""name"": {""$ref"": ""#/$defs/id""},
        ""category"": {""type"": ""string"", ""minLength"": 1},
        ""albedo"": {""$ref"": ""#/$defs/relpath""},
        ""normal"": {""$ref"": ""#/$defs/relpath""},
        ""normal_scale"": {""type"": ""number""},
        ""tile_size"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""number"", ""exclusiveMinimum"": 0}},
        ""tile_offset"": {""$ref"": ""#/$defs/vec2""},
        ""metallic"": {""type"": ""number"", ""minimum"": 0, ""maximum"": 1},
        ""smoothness"": {""type"": ""number"", ""minimum"": 0, ""maximum"": 1},
        ""mean_color"": {""$ref"": ""#/$defs/color""}
      }
    },
    ""tile"": {
      ""type"": ""object"",
      ""required"": [""index"", ""position"", ""heightmap"", ""splatmaps"", ""details""],
      ""additionalProperties"": false,
      ""properties"": {
        ""index"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""integer"", ""minimum"": 0, ""maximum"": 255}, ""description"": ""[i, j]: i counts east, j north, from 0""},
        ""position"": {""$ref"": ""#/$defs/vec3"", ""description"": ""south-west bottom corner of the tile: terrain.position + [i * tile_size x, 0, j * tile_size z]""},
        ""heightmap"": {
          ""type"": ""object"",
          ""required"": [""path"", ""resolution"", ""encoding""],
          ""additionalProperties"": false,
          ""properties"": {
            ""path"": {""$ref"": ""#/$defs/relpath""},
            ""resolution"": {""type"": ""integer"", ""minimum"": 33, ""maximum"": 4097},
            ""encoding"": {""const"": ""r16le""}
          }
        },
        ""splatmaps"": {
          ""type"": ""array"", ""minItems"": 1, ""maxItems"": 8,
          ""items"": {""type"": ""object"", ""required"": [""path""], ""additionalProperties"": false, ""properties"": {""path"": {""$ref"": ""#/$defs/relpath""}}}
        },
        ""details"": {
          ""type"": ""array"", ""maxItems"": 64,
          ""items"": {""type"": ""object"", ""required"": [""name"", ""path""], ""additionalProperties"": false,
                    ""properties"": {""name"": {""$ref"": ""#/$defs/id""}, ""path"": {""$ref"": ""#/$defs/relpath""}}}
        }
      }
    },
    ""detail"": {
      ""type"": ""object"",
      ""required"": [""name"", ""category"", ""render_mode"", ""density"", ""min_width"", ""max_width"", ""min_height"", ""max_height"", ""healthy_color"", ""dry_color"", ""noise_spread""],
      ""additionalProperties"": false,
      ""properties"": {
        ""name"": {""$ref"": ""#/$defs/id""},
        ""category"": {""type"": ""string"", ""minLength"": 1},
        ""render_mode"": {""enum"": [""grass_billboard"", ""mesh""]},
        ""texture"": {""$ref"": ""#/$defs/relpath""},
        ""asset"": {""$ref"": ""#/$defs/id""},
        ""density"": {
          ""type"": ""object"", ""required"": [""resolution"", ""encoding"", ""max_per_cell""], ""additionalProperties"": false,
          ""properties"": {
            ""path"": {""$ref"": ""#/$defs/relpath"", ""description"": ""format 1 only (1.1: each tile lists its own map)""},
            ""resolution"": {""type"": ""integer"", ""minimum"": 16, ""maximum"": 4096, ""description"": ""format 1.1: per tile""},
            ""encoding"": {""const"": ""u8_instance_count"", ""description"": ""Unity DetailScatterMode.InstanceCountMode: value = instances per cell""},
            ""max_per_cell"": {""type"": ""integer"", ""minimum"": 1, ""maximum"": 255}
          }
        },
        ""min_width"": {""type"": ""number"", ""exclusiveMinimum"": 0},
        ""max_width"": {""type"": ""number"", ""exclusiveMinimum"": 0},
        ""min_height"": {""type"": ""number"", ""exclusiveMinimum"": 0},
        ""max_height"": {""type"": ""number"", ""exclusiveMinimum"": 0},
        ""healthy_color"": {""$ref"": ""#/$defs/color""},
        ""dry_color"": {""$ref"": ""#/$defs/color""},
        ""noise_spread"": {""type"": ""number"", ""minimum"": 0}
      },
      ""allOf"": [
        {""if"": {""properties"": {""render_mode"": {""const"": ""mesh""}}}, ""then"": {""required"": [""asset""]}, ""else"": {""required"": [""texture""]}}
      ]
    }
  }
}
";

        /// <summary>schemas/placements.schema.json</summary>
        public const string Placements = @"{
  ""$schema"": ""https://json-schema.org/draft/2020-12/schema"",
  ""$id"": ""https://sketch2scene.dev/schemas/bundle/1/placements.schema.json"",
  ""title"": ""Sketch2Scene placements, format sketch2scene.placements/1 (1.1 in a tiled world: every entry names its tile)"",
  ""description"": ""placements.json of a bundle: prefab instances and tree instances, world meters, Unity frame."",
  ""type"": ""object"",
  ""required"": [""format"", ""prefabs"", ""trees""],
  ""additionalProperties"": false,
  ""properties"": {
    ""format"": {""enum"": [""sketch2scene.placements/1"", ""sketch2scene.placements/1.1""]},
    ""prefabs"": {
      ""type"": ""array"", ""maxItems"": 1000000,
      ""items"": {
        ""type"": ""object"",
        ""required"": [""id"", ""asset"", ""category"", ""position"", ""rotation"", ""scale"", ""footprint""],
        ""additionalProperties"": false,
        ""properties"": {
          ""id"": {""$ref"": ""#/$defs/id""},
          ""asset"": {""$ref"": ""#/$defs/id""},
          ""category"": {""type"": ""string"", ""minLength"": 1},
          ""position"": {""$ref"": ""#/$defs/vec3""},
          ""rotation"": {""type"": ""array"", ""minItems"": 4, ""maxItems"": 4, ""items"": {""type"": ""number""}, ""description"": ""Unity quaternion x, y, z, w""},
          ""scale"": {""$ref"": ""#/$defs/vec3""},
          ""footprint"": {""type"": ""array"", ""maxItems"": 4096, ""items"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""number""}}},
          ""source"": {""type"": ""string""},
          ""tile"": {""$ref"": ""#/$defs/tile""}
        }
      }
    },
    ""trees"": {
      ""type"": ""array"", ""maxItems"": 10000000,
      ""items"": {
        ""type"": ""object"",
        ""required"": [""prototype"", ""position"", ""width_scale"", ""height_scale"", ""rotation_rad"", ""color""],
        ""additionalProperties"": false,
        ""properties"": {
          ""prototype"": {""$ref"": ""#/$defs/id""},
          ""position"": {""$ref"": ""#/$defs/vec3""},
          ""width_scale"": {""type"": ""number""},
          ""height_scale"": {""type"": ""number""},
          ""rotation_rad"": {""type"": ""number""},
          ""color"": {""type"": ""array"", ""minItems"": 3, ""maxItems"": 3, ""items"": {""type"": ""number"", ""minimum"": 0, ""maximum"": 1}},
          ""tile"": {""$ref"": ""#/$defs/tile""}
        }
      }
    }
  },
  ""allOf"": [
    {
      ""if"": {""required"": [""format""], ""properties"": {""format"": {""const"": ""sketch2scene.placements/1.1""}}},
      ""then"": {""properties"": {""prefabs"": {""items"": {""required"": [""tile""]}}, ""trees"": {""items"": {""required"": [""tile""]}}}},
      ""else"": {""properties"": {""prefabs"": {""items"": {""properties"": {""tile"": false}}}, ""trees"": {""items"": {""properties"": {""tile"": false}}}}}
    }
  ],
  ""$defs"": {
    ""tile"": {""type"": ""array"", ""minItems"": 2, ""maxItems"": 2, ""items"": {""type"": ""integer"", ""minimum"": 0, ""maximum"": 255}, ""description"": ""[i, j] of the tile that holds the instance (format 1.1)""},
    ""id"": {""type"": ""string"", ""pattern"": ""^[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}(?!\\n)$""},
    ""vec3"": {""type"": ""array"", ""minItems"": 3, ""maxItems"": 3, ""items"": {""type"": ""number""}}
  }
}
";
    }
}
