using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Text;
using System.Globalization;
using Newtonsoft.Json;
using Newtonsoft.Json.Linq;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// JSON as the Python validator reads it: UTF-8, RFC 8259 syntax (Newtonsoft also
    /// takes comments, single quotes, octal 01, trailing commas...), no duplicate keys,
    /// no NaN or Infinity and no number beyond the double range, bounded size and
    /// nesting. The text is checked first, then parsed.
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
                problems.Add(new Problem(code, $"JSON document too large ({data.LongLength} bytes)", file));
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
            if (Depth(text) > MaxDepth)
            {
                problems.Add(new Problem(code, "JSON nested too deeply", file));
                return null;
            }
            var syntax = Syntax(text, file, code);
            if (syntax != null)
            {
                problems.Add(syntax);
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

        /// <summary>Deepest bracket nesting outside strings, counted before parsing (as jsonio.py does).</summary>
        static int Depth(string text)
        {
            int depth = 0, best = 0;
            bool inString = false, escape = false;
            foreach (char c in text)
            {
                if (inString)
                {
                    if (escape) escape = false;
                    else if (c == '\\') escape = true;
                    else if (c == '"') inString = false;
                }
                else if (c == '"') inString = true;
                else if (c == '[' || c == '{') best = Math.Max(best, ++depth);
                else if (c == ']' || c == '}') depth--;
            }
            return best;
        }

        /// <summary>
        /// The first problem of text as JSON, in the order Python's json module finds it
        /// (syntax: code; NaN, Infinity or a number beyond the double range: NonFinite;
        /// more than MaxDepth nested brackets: code), or null when it is JSON.
        /// </summary>
        static Problem Syntax(string text, string file, string code)
        {
            int i = 0, n = text.Length;
            var open = new Stack<char>();
            Func<string, Problem> fail = what =>
            {
                int line = 1, col = 1;
                for (int k = 0; k < i && k < n; k++) { if (text[k] == '\n') { line++; col = 1; } else col++; }
                return new Problem(code, $"invalid JSON: {what} at line {line} column {col}", file);
            };
            Action ws = () => { while (i < n && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) i++; };
            Func<string, bool> literal = word =>
            {
                if (string.CompareOrdinal(text, i, word, 0, word.Length) != 0) return false;
                i += word.Length;
                return true;
            };
            Func<Problem> str = () =>
            {
                i++; // opening quote
                while (i < n)
                {
                    char c = text[i];
                    if (c == '"') { i++; return null; }
                    if (c < 0x20) return fail("invalid control character in a string");
                    if (c == '\\')
                    {
                        if (i + 1 >= n) break;
                        char e = text[i + 1];
                        if (e == 'u')
                        {
                            if (i + 6 > n || !text.Substring(i + 2, 4).All(Uri.IsHexDigit)) return fail("invalid \\u escape");
                            i += 6;
                            continue;
                        }
                        if ("\"\\/bfnrt".IndexOf(e) < 0) return fail("invalid escape");
                        i += 2;
                        continue;
                    }
                    i++;
                }
                return fail("unterminated string");
            };
            Func<Problem> number = () =>
            {
                int start = i;
                if (text[i] == '-') i++;
                if (i < n && text[i] == '0') i++;
                else if (i < n && text[i] >= '1' && text[i] <= '9') while (i < n && char.IsDigit(text[i]) && text[i] < 128) i++;
                else return fail("expecting value");
                if (i + 1 < n && text[i] == '.' && text[i + 1] >= '0' && text[i + 1] <= '9')
                {
                    i++;
                    while (i < n && text[i] >= '0' && text[i] <= '9') i++;
                }
                if (i < n && (text[i] == 'e' || text[i] == 'E'))
                {
                    int j = i + 1;
                    if (j < n && (text[j] == '+' || text[j] == '-')) j++;
                    if (j < n && text[j] >= '0' && text[j] <= '9')
                    {
                        i = j;
                        while (i < n && text[i] >= '0' && text[i] <= '9') i++;
                    }
                }
                // Beyond the double range (1e400, or an integer of more than 309 digits) is
                // non-finite, as in Python's reader; .NET Framework's TryParse refuses it,
                // newer runtimes return infinity.
                var lit = text.Substring(start, i - start);
                double d;
                if (!double.TryParse(lit, NumberStyles.Float, CultureInfo.InvariantCulture, out d) || double.IsInfinity(d))
                    return new Problem(ErrorCodes.NonFinite, $"number {(lit.Length > 40 ? lit.Substring(0, 40) + "..." : lit)} is beyond the double range", file);
                return null;
            };
            // One value, then (inside a container) a separator or the container's end.
            while (true)
            {
                ws();
                if (i >= n) return fail("expecting value");
                char c = text[i];
                Problem p = null;
                if (c == '{' || c == '[')
                {
                    open.Push(c);
                    if (open.Count > MaxDepth) return new Problem(code, "JSON nested too deeply", file);
                    i++;
                    ws();
                    if (i < n && text[i] == (c == '{' ? '}' : ']')) { open.Pop(); i++; goto after; }
                    if (c == '[') continue;
                    if (i >= n || text[i] != '"') return fail("expecting property name enclosed in double quotes");
                    if ((p = str()) != null) return p;
                    ws();
                    if (i >= n || text[i] != ':') return fail("expecting ':' delimiter");
                    i++;
                    continue;
                }
                if (c == '"') p = str();
                else if (literal("NaN") || literal("Infinity") || literal("-Infinity")) return new Problem(ErrorCodes.NonFinite, "non-finite number is not JSON", file);
                else if (c == '-' || (c >= '0' && c <= '9')) p = number();
                else if (!(literal("true") || literal("false") || literal("null"))) return fail("expecting value");
                if (p != null) return p;
            after:
                while (true)
                {
                    ws();
                    if (open.Count == 0) return i == n ? null : fail("extra data");
                    if (i >= n) return fail(open.Peek() == '{' ? "expecting ',' delimiter" : "expecting ',' delimiter");
                    char close = open.Peek() == '{' ? '}' : ']';
                    if (text[i] == close) { open.Pop(); i++; continue; }
                    if (text[i] != ',') return fail("expecting ',' delimiter");
                    i++;
                    ws();
                    if (open.Peek() == '{')
                    {
                        if (i >= n || text[i] != '"') return fail("expecting property name enclosed in double quotes");
                        if ((p = str()) != null) return p;
                        ws();
                        if (i >= n || text[i] != ':') return fail("expecting ':' delimiter");
                        i++;
                    }
                    break;
                }
            }
        }
    }
}
