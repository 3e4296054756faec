// Command-line tool of the package, for CI pipelines without Python (and for the
// cross-language tests): validates bundles with the same codes as
// `sketch2scene validate`, and prints the reader's summary.
//   mono sketch2scene-tool.exe validate BUNDLE [--json]   exit 0 valid, 1 invalid, 2 usage
//   mono sketch2scene-tool.exe summary BUNDLE             JSON on stdout
//   mono sketch2scene-tool.exe validate-each BUNDLE...     one JSON line per bundle (exit 0; 2 usage)
//   mono sketch2scene-tool.exe parse-json FILE...          one JSON line per file: the first problem's code or null
using System;
using System.Collections.Generic;
using System.Linq;
using Newtonsoft.Json;
using Sketch2Scene.Core;

public static class Sketch2SceneTool
{
    static Dictionary<string, object> Entry(Problem p) =>
        new Dictionary<string, object> { ["code"] = p.Code, ["message"] = p.Message, ["file"] = p.File, ["pointer"] = p.Pointer };

    public static int Main(string[] args)
    {
        if (args.Length < 2 || (args[0] != "validate" && args[0] != "summary" && args[0] != "validate-each" && args[0] != "parse-json"))
        {
            Console.Error.WriteLine("S2S-E901 Usage: sketch2scene-tool (validate BUNDLE [--json] | summary BUNDLE | validate-each BUNDLE... | parse-json FILE...)");
            return 2;
        }
        if (args[0] == "parse-json")
        {
            // The strict JSON reader alone, for comparing it with Python's on odd texts.
            foreach (var file in args.Skip(1))
            {
                var found = new List<Problem>();
                StrictJson.Parse(System.IO.File.ReadAllBytes(file), file, ErrorCodes.ManifestNotJson, found);
                Console.WriteLine(JsonConvert.SerializeObject(new Dictionary<string, object> { ["file"] = file, ["code"] = found.Count > 0 ? found[0].Code : null }));
            }
            return 0;
        }
        if (args[0] == "validate-each")
        {
            // Many bundles in one process, for corpora of broken bundles.
            foreach (var each in args.Skip(1))
            {
                var line = new Dictionary<string, object> { ["bundle"] = each };
                try
                {
                    var found = BundleReader.Validate(each);
                    line["valid"] = !found.Any(p => p.IsError);
                    line["problems"] = found.Select(Entry).ToList();
                }
                catch (Exception ex)
                {
                    // A validator must report, never throw: the caller fails on "crash".
                    line["crash"] = ex.ToString();
                }
                Console.WriteLine(JsonConvert.SerializeObject(line, Formatting.None));
            }
            return 0;
        }
        var root = args[1];
        if (args[0] == "validate")
        {
            var problems = BundleReader.Validate(root);
            var errors = problems.Count(p => p.IsError);
            if (args.Contains("--json"))
            {
                var doc = new Dictionary<string, object>
                {
                    ["valid"] = errors == 0,
                    ["problems"] = problems.Select(Entry).ToList(),
                };
                Console.WriteLine(JsonConvert.SerializeObject(doc, Formatting.Indented));
            }
            else
            {
                foreach (var p in problems) Console.WriteLine(p);
                Console.WriteLine($"{root}: {(errors == 0 ? "valid" : $"INVALID, {errors} error(s)")}");
            }
            return errors == 0 ? 0 : 1;
        }
        try
        {
            Console.WriteLine(JsonConvert.SerializeObject(BundleSummary.Of(BundleReader.Open(root)), Formatting.Indented));
            return 0;
        }
        catch (BundleException ex)
        {
            foreach (var p in ex.Problems) Console.Error.WriteLine(p);
            return 1;
        }
    }
}
