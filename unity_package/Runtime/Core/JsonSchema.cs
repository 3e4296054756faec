using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Linq;
using System.Text.RegularExpressions;
using Newtonsoft.Json;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>One violation of a JSON Schema keyword at an instance location.</summary>
    public sealed class SchemaError
    {
        /// <summary>The failing keyword ("pattern", "maximum", "required", ...).</summary>
        public readonly string Keyword;
        /// <summary>Instance location: property names (string) and array indices (int).</summary>
        public readonly IReadOnlyList<object> Path;
        /// <summary>The value the keyword rejected (for propertyNames: the property name).</summary>
        public readonly JToken Instance;
        public readonly string Message;

        public SchemaError(string keyword, IReadOnlyList<object> path, JToken instance, string message)
        {
            Keyword = keyword;
            Path = path;
            Instance = instance;
            Message = message;
        }

        /// <summary>The location as a JSON pointer ("/terrain/layers/0/name").</summary>
        public string Pointer => "/" + string.Join("/", Path.Select(p => Convert.ToString(p, CultureInfo.InvariantCulture).Replace("~", "~0").Replace("/", "~1")));
    }

    /// <summary>
    /// The subset of JSON Schema draft 2020-12 that the bundle schemas use, interpreted
    /// as Python's jsonschema does: every keyword of a schema is checked (no stop at the
    /// first failure), keywords apply only to their instance type, integers may be
    /// written 33.0, patterns search (they are not implicitly anchored). A schema that
    /// uses any other keyword is refused when loaded, so a schema change cannot be
    /// silently ignored here.
    /// </summary>
    public sealed class JsonSchema
    {
        static readonly HashSet<string> Annotations = new HashSet<string> { "$schema", "$id", "$comment", "$defs", "title", "description" };
        static readonly HashSet<string> Applied = new HashSet<string>
        {
            "$ref", "type", "const", "enum", "required", "properties", "additionalProperties", "propertyNames", "minProperties",
            "maxProperties", "items", "minItems", "maxItems", "minLength", "maxLength", "pattern", "minimum", "maximum",
            "exclusiveMinimum", "exclusiveMaximum", "allOf", "if", "then", "else",
        };

        readonly JToken root;
        readonly Dictionary<string, Regex> patterns = new Dictionary<string, Regex>();

        public JsonSchema(string text)
        {
            using (var reader = new JsonTextReader(new StringReader(text)) { DateParseHandling = DateParseHandling.None, FloatParseHandling = FloatParseHandling.Double })
                root = JToken.ReadFrom(reader);
            Check(root, "#");
        }

        /// <summary>Every keyword the schema uses, validated recursively (NotSupportedException otherwise).</summary>
        void Check(JToken schema, string where)
        {
            if (schema.Type == JTokenType.Boolean) return;
            if (!(schema is JObject o)) throw new NotSupportedException($"schema at {where} is not an object or boolean");
            foreach (var p in o.Properties())
            {
                var at = where + "/" + p.Name;
                if (!Annotations.Contains(p.Name) && !Applied.Contains(p.Name))
                    throw new NotSupportedException($"JSON Schema keyword '{p.Name}' at {at} is not supported by this validator");
                switch (p.Name)
                {
                    case "$defs":
                    case "properties":
                        foreach (var sub in ((JObject)p.Value).Properties()) Check(sub.Value, at + "/" + sub.Name);
                        break;
                    case "items":
                    case "additionalProperties":
                    case "propertyNames":
                    case "if":
                    case "then":
                    case "else":
                        Check(p.Value, at);
                        break;
                    case "allOf":
                        for (int i = 0; i < ((JArray)p.Value).Count; i++) Check(p.Value[i], at + "/" + i);
                        break;
                    case "$ref":
                        Resolve((string)p.Value);
                        break;
                    case "pattern":
                        Pattern((string)p.Value);
                        break;
                }
            }
        }

        JToken Resolve(string reference)
        {
            if (!reference.StartsWith("#/", StringComparison.Ordinal)) throw new NotSupportedException($"only local $ref are supported: '{reference}'");
            JToken node = root;
            foreach (var raw in reference.Substring(2).Split('/'))
            {
                var key = raw.Replace("~1", "/").Replace("~0", "~");
                node = node is JObject o ? o[key] : null;
                if (node == null) throw new NotSupportedException($"$ref '{reference}' resolves to nothing");
            }
            return node;
        }

        Regex Pattern(string pattern)
        {
            if (!patterns.TryGetValue(pattern, out var regex))
                patterns[pattern] = regex = new Regex(pattern, RegexOptions.CultureInvariant);
            return regex;
        }

        /// <summary>Every violation of the schema by instance, in document order.</summary>
        public List<SchemaError> Validate(JToken instance)
        {
            var errors = new List<SchemaError>();
            Apply(root, instance, new List<object>(), errors);
            return errors;
        }

        public bool IsValid(JToken instance) => Validate(instance).Count == 0;

        static bool IsNumber(JToken t) => t.Type == JTokenType.Integer || t.Type == JTokenType.Float;

        static bool HasType(JToken t, string type)
        {
            switch (type)
            {
                case "object": return t.Type == JTokenType.Object;
                case "array": return t.Type == JTokenType.Array;
                case "string": return t.Type == JTokenType.String;
                case "boolean": return t.Type == JTokenType.Boolean;
                case "null": return t.Type == JTokenType.Null;
                case "number": return IsNumber(t);
                case "integer":
                    if (t.Type == JTokenType.Integer) return true;
                    if (t.Type != JTokenType.Float) return false;
                    var d = (double)t;
                    return !double.IsInfinity(d) && Math.Floor(d) == d;
                default: throw new NotSupportedException($"JSON Schema type '{type}'");
            }
        }

        /// <summary>Equality as jsonschema's: 1 == 1.0, but a boolean is no number.</summary>
        static bool JsonEquals(JToken a, JToken b)
        {
            if (IsNumber(a) && IsNumber(b)) return (double)a == (double)b;
            if (a.Type != b.Type) return false;
            if (a is JArray aa && b is JArray ba) return aa.Count == ba.Count && aa.Zip(ba, JsonEquals).All(x => x);
            if (a is JObject ao && b is JObject bo)
                return ao.Count == bo.Count && ao.Properties().All(p => bo[p.Name] != null && JsonEquals(p.Value, bo[p.Name]));
            return JToken.DeepEquals(a, b);
        }

        /// <summary>Length in code points, as Python's len() counts a string.</summary>
        static int CodePoints(string s)
        {
            int n = 0;
            for (int i = 0; i < s.Length; i++)
                if (!char.IsLowSurrogate(s[i]) || i == 0 || !char.IsHighSurrogate(s[i - 1])) n++;
            return n;
        }

        static string Show(JToken t) => t.Type == JTokenType.String ? "'" + (string)t + "'" : t.ToString(Formatting.None);

        static List<object> At(List<object> path, object step) => new List<object>(path) { step };

        void Apply(JToken schema, JToken x, List<object> path, List<SchemaError> errors)
        {
            if (schema.Type == JTokenType.Boolean)
            {
                if (!(bool)schema) errors.Add(new SchemaError("false", path, x, "False schema does not allow " + Show(x)));
                return;
            }
            var s = (JObject)schema;
            Action<string, string> Fail = (keyword, message) => errors.Add(new SchemaError(keyword, path, x, message));

            var reference = s["$ref"];
            if (reference != null) Apply(Resolve((string)reference), x, path, errors);

            var type = s["type"];
            if (type != null)
            {
                var types = type.Type == JTokenType.Array ? type.Select(t => (string)t).ToList() : new List<string> { (string)type };
                if (!types.Any(t => HasType(x, t))) Fail("type", $"{Show(x)} is not of type {string.Join(", ", types.Select(t => "'" + t + "'"))}");
            }
            var constant = s["const"];
            if (constant != null && !JsonEquals(x, constant)) Fail("const", $"{Show(constant)} was expected");
            var choices = s["enum"] as JArray;
            if (choices != null && !choices.Any(c => JsonEquals(x, c))) Fail("enum", $"{Show(x)} is not one of {choices.ToString(Formatting.None)}");

            if (x.Type == JTokenType.String)
            {
                var str = (string)x;
                if (s["minLength"] != null && CodePoints(str) < (long)s["minLength"]) Fail("minLength", $"{Show(x)} is shorter than {(long)s["minLength"]} characters");
                if (s["maxLength"] != null && CodePoints(str) > (long)s["maxLength"]) Fail("maxLength", $"string of {CodePoints(str)} characters is longer than {(long)s["maxLength"]}");
                if (s["pattern"] != null && !Pattern((string)s["pattern"]).IsMatch(str)) Fail("pattern", $"{Show(x)} does not match '{(string)s["pattern"]}'");
            }

            if (IsNumber(x))
            {
                double v = (double)x;
                if (s["minimum"] != null && v < (double)s["minimum"]) Fail("minimum", $"{Show(x)} is less than the minimum of {s["minimum"]}");
                if (s["maximum"] != null && v > (double)s["maximum"]) Fail("maximum", $"{Show(x)} is greater than the maximum of {s["maximum"]}");
                if (s["exclusiveMinimum"] != null && v <= (double)s["exclusiveMinimum"]) Fail("exclusiveMinimum", $"{Show(x)} is less than or equal to the minimum of {s["exclusiveMinimum"]}");
                if (s["exclusiveMaximum"] != null && v >= (double)s["exclusiveMaximum"]) Fail("exclusiveMaximum", $"{Show(x)} is greater than or equal to the maximum of {s["exclusiveMaximum"]}");
            }

            if (x is JArray a)
            {
                if (s["minItems"] != null && a.Count < (long)s["minItems"]) Fail("minItems", $"array of {a.Count} items should have at least {(long)s["minItems"]}");
                if (s["maxItems"] != null && a.Count > (long)s["maxItems"]) Fail("maxItems", $"array of {a.Count} items is too long (at most {(long)s["maxItems"]})");
                var items = s["items"];
                if (items != null)
                    for (int i = 0; i < a.Count; i++) Apply(items, a[i], At(path, i), errors);
            }

            if (x is JObject o)
            {
                var required = s["required"] as JArray;
                if (required != null)
                    foreach (var name in required.Select(r => (string)r))
                        if (o[name] == null) Fail("required", $"'{name}' is a required property");
                var properties = s["properties"] as JObject;
                if (properties != null)
                    foreach (var p in properties.Properties())
                        if (o[p.Name] != null) Apply(p.Value, o[p.Name], At(path, p.Name), errors);
                var additional = s["additionalProperties"];
                if (additional != null)
                {
                    var extra = o.Properties().Where(p => properties == null || properties[p.Name] == null).ToList();
                    if (additional.Type == JTokenType.Boolean)
                    {
                        if (!(bool)additional && extra.Count > 0)
                            Fail("additionalProperties", $"Additional properties are not allowed ({string.Join(", ", extra.Select(p => "'" + p.Name + "'"))} unexpected)");
                    }
                    else
                        foreach (var p in extra) Apply(additional, p.Value, At(path, p.Name), errors);
                }
                var names = s["propertyNames"];
                if (names != null)
                    foreach (var p in o.Properties())
                    {
                        // jsonschema reports a property name's violations at the object, with the name as the instance.
                        var inner = new List<SchemaError>();
                        Apply(names, new JValue(p.Name), path, inner);
                        errors.AddRange(inner);
                    }
                if (s["minProperties"] != null && o.Count < (long)s["minProperties"]) Fail("minProperties", $"object has fewer than {(long)s["minProperties"]} properties");
                if (s["maxProperties"] != null && o.Count > (long)s["maxProperties"]) Fail("maxProperties", $"object of {o.Count} properties has more than {(long)s["maxProperties"]}");
            }

            var all = s["allOf"] as JArray;
            if (all != null)
                foreach (var sub in all) Apply(sub, x, path, errors);

            var condition = s["if"];
            if (condition != null)
            {
                var probe = new List<SchemaError>();
                Apply(condition, x, path, probe);
                var branch = probe.Count == 0 ? s["then"] : s["else"];
                if (branch != null) Apply(branch, x, path, errors);
            }
        }
    }
}
