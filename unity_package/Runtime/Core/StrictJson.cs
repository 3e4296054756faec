using System;
using System.Collections.Generic;
using System.IO;
using System.Text;
using Newtonsoft.Json;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// JSON as the Python validator reads it: UTF-8, no duplicate keys, no NaN or
    /// Infinity, bounded size and nesting. Newtonsoft accepts all of those, so the
    /// token stream is checked first.
    /// </summary>
    public static class StrictJson
    {
        public const long MaxBytes = 256L * 1024 * 1024;
        public const int MaxDepth = 64;

        static JsonTextReader Reader(string text) =>
            new JsonTextReader(new StringReader(text)) { FloatParseHandling = FloatParseHandling.Double, DateParseHandling = DateParseHandling.None };

        public static JToken Parse(byte[] data, string file, string code, List<Problem> problems)
        {
            if (data.LongLength > MaxBytes)
            {
                problems.Add(new Problem(ErrorCodes.DeclaredSizeTooLarge, $"JSON document too large ({data.LongLength} bytes)", file));
                return null;
            }
            string text;
            try
            {
                text = new UTF8Encoding(false, true).GetString(data);
            }
            catch (DecoderFallbackException)
            {
                problems.Add(new Problem(code, "not UTF-8", file));
                return null;
            }
            try
            {
                using (var reader = Reader(text))
                {
                    var keys = new Stack<HashSet<string>>();
                    while (reader.Read())
                    {
                        if (reader.Depth > MaxDepth)
                        {
                            problems.Add(new Problem(code, "JSON nested too deeply", file));
                            return null;
                        }
                        switch (reader.TokenType)
                        {
                            case JsonToken.StartObject: keys.Push(new HashSet<string>()); break;
                            case JsonToken.EndObject: keys.Pop(); break;
                            case JsonToken.PropertyName:
                                if (!keys.Peek().Add((string)reader.Value))
                                {
                                    problems.Add(new Problem(code, $"duplicate key '{reader.Value}'", file, reader.Path));
                                    return null;
                                }
                                break;
                            case JsonToken.Float:
                                if (reader.Value is double d && (double.IsNaN(d) || double.IsInfinity(d)))
                                {
                                    problems.Add(new Problem(ErrorCodes.NonFinite, "non-finite number is not JSON", file, reader.Path));
                                    return null;
                                }
                                break;
                        }
                    }
                }
                // Parsed again as read above: strings stay strings (JToken.Parse would turn
                // "2024-05-01T12:00:00" into a Date), numbers with a point stay doubles.
                using (var reader = Reader(text))
                {
                    var token = JToken.ReadFrom(reader);
                    if (reader.Read()) throw new JsonReaderException("additional text after the JSON value");
                    return token;
                }
            }
            catch (JsonException ex)
            {
                problems.Add(new Problem(code, "invalid JSON: " + ex.Message, file));
                return null;
            }
        }
    }
}
