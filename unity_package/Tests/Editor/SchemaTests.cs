using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Text;
using Newtonsoft.Json.Linq;
using NUnit.Framework;
using Sketch2Scene.Core;

namespace Sketch2Scene.Tests
{
    /// <summary>
    /// The JSON Schema interpreter behind the C# validator, the strict JSON reader and
    /// the rules a bundle under Assets/ needs. The full comparison with the Python
    /// validator (every schema rule mutated) is tests/unity_package/test_package_rules.py.
    /// </summary>
    [TestFixture]
    public class SchemaTests
    {
        string dir;

        [SetUp]
        public void SetUp()
        {
            dir = Path.Combine(Path.GetTempPath(), "s2s-schema-" + Guid.NewGuid().ToString("N"));
            Directory.CreateDirectory(dir);
        }

        [TearDown]
        public void TearDown()
        {
            if (Directory.Exists(dir)) Directory.Delete(dir, true);
        }

        static List<SchemaError> Check(string schema, string instance) =>
            new JsonSchema(schema).Validate(StrictJson.Parse(Encoding.UTF8.GetBytes(instance), "x.json", ErrorCodes.ManifestNotJson, new List<Problem>()));

        [Test]
        public void TheEmbeddedSchemasLoad()
        {
            Assert.DoesNotThrow(() => new JsonSchema(BundleSchemas.Manifest));
            Assert.DoesNotThrow(() => new JsonSchema(BundleSchemas.Placements));
        }

        [TestCase("{\"uniqueItems\": true}")]
        [TestCase("{\"properties\": {\"a\": {\"oneOf\": []}}}")]
        [TestCase("{\"$ref\": \"other.json#/x\"}")]
        [TestCase("{\"$ref\": \"#/$defs/missing\"}")]
        public void UnknownKeywordsAndReferencesAreRefused(string schema)
        {
            Assert.Throws<NotSupportedException>(() => new JsonSchema(schema));
        }

        [Test]
        public void IntegersMayBeWrittenWithAPointButBooleansAreNoNumbers()
        {
            const string s = "{\"type\": \"integer\"}";
            Assert.IsEmpty(Check(s, "33"));
            Assert.IsEmpty(Check(s, "33.0"));
            Assert.AreEqual("type", Check(s, "33.5").Single().Keyword);
            Assert.AreEqual("type", Check("{\"type\": \"number\"}", "true").Single().Keyword);
        }

        [Test]
        public void EveryFailingKeywordIsReportedAtItsLocation()
        {
            const string s = "{\"type\": \"object\", \"required\": [\"a\", \"b\"], \"additionalProperties\": false," +
                             " \"properties\": {\"a\": {\"type\": \"string\", \"minLength\": 2, \"pattern\": \"^[a-z]+$\"}}}";
            var errors = Check(s, "{\"a\": \"X\", \"c\": 1}");
            CollectionAssert.AreEquivalent(new[] { "required", "additionalProperties", "minLength", "pattern" }, errors.Select(e => e.Keyword));
            Assert.AreEqual("/a", errors.Single(e => e.Keyword == "pattern").Pointer);
            Assert.AreEqual("/", errors.Single(e => e.Keyword == "required").Pointer);
        }

        [Test]
        public void PatternsSearchAndPropertyNamesReportAtTheObject()
        {
            Assert.IsEmpty(Check("{\"pattern\": \"b\"}", "\"abc\""));
            var e = Check("{\"propertyNames\": {\"pattern\": \"^[a-z]+$\"}}", "{\"ok\": 1, \"../x\": 2}").Single();
            Assert.AreEqual("pattern", e.Keyword);
            Assert.AreEqual("/", e.Pointer);
            Assert.AreEqual("../x", (string)e.Instance);
            Assert.AreEqual(ErrorCodes.UnsafePath, BundleReader.ManifestSchemaCode(e));
        }

        [Test]
        public void LimitsMapToDeclaredSizeTooLarge()
        {
            // maxProperties, as manifest.files' 200,000 entries: a corpus bundle cannot exceed it.
            var e = Check("{\"maxProperties\": 2}", "{\"a\": 1, \"b\": 2, \"c\": 3}").Single();
            Assert.AreEqual("maxProperties", e.Keyword);
            Assert.AreEqual(ErrorCodes.DeclaredSizeTooLarge, BundleReader.ManifestSchemaCode(e));
            Assert.AreEqual(ErrorCodes.SchemaViolation, BundleReader.PlacementsSchemaCode(e));
        }

        [Test]
        public void TheDetailConditionPicksItsBranch()
        {
            var detail = JObject.Parse("{\"$defs\": {}, \"allOf\": [{\"if\": {\"properties\": {\"m\": {\"const\": \"mesh\"}}}, " +
                                       "\"then\": {\"required\": [\"asset\"]}, \"else\": {\"required\": [\"texture\"]}}]}").ToString();
            Assert.AreEqual("'asset' is a required property", Check(detail, "{\"m\": \"mesh\"}").Single().Message);
            Assert.AreEqual("'texture' is a required property", Check(detail, "{\"m\": \"grass\"}").Single().Message);
            Assert.IsEmpty(Check(detail, "{\"m\": \"mesh\", \"asset\": \"a\"}"));
        }

        [Test]
        public void LayerNamesThatBecomePathsAreRefused()
        {
            var schema = new JsonSchema(BundleSchemas.Manifest);
            TinyBundle.Write(dir, 33, 16, 2);
            var manifest = JObject.Parse(File.ReadAllText(Path.Combine(dir, "manifest.json")));
            Assert.IsEmpty(schema.Validate(manifest).Select(e => e.Message));
            foreach (var bad in new[] { "sub/dir", "a:b*?", "", "grass\n", new string('x', 129) })
            {
                var copy = (JObject)manifest.DeepClone();
                copy["terrain"]["layers"][0]["name"] = bad;
                Assert.AreEqual("pattern", schema.Validate(copy).Single().Keyword, bad);
            }
        }

        [Test]
        public void DateLikeStringsStayStrings()
        {
            var t = StrictJson.Parse(Encoding.UTF8.GetBytes("{\"v\": \"2024-05-01T12:00:00\", \"x\": 1.0}"), "x.json", ErrorCodes.ManifestNotJson, new List<Problem>());
            Assert.AreEqual(JTokenType.String, t["v"].Type);
            Assert.AreEqual("2024-05-01T12:00:00", (string)t["v"]);
            Assert.AreEqual(JTokenType.Float, t["x"].Type);
        }

        [TestCase("{\"x\": 1e400}")]
        [TestCase("{\"x\": -1e400}")]
        public void NumbersBeyondTheDoubleRangeAreNonFinite(string json)
        {
            var problems = new List<Problem>();
            Assert.IsNull(StrictJson.Parse(Encoding.UTF8.GetBytes(json), "x.json", ErrorCodes.ManifestNotJson, problems));
            Assert.AreEqual(ErrorCodes.NonFinite, problems.Single().Code);
            problems.Clear();
            StrictJson.Parse(Encoding.UTF8.GetBytes("{\"x\": 01}"), "x.json", ErrorCodes.ManifestNotJson, problems);
            Assert.AreEqual(ErrorCodes.ManifestNotJson, problems.Single().Code);
        }

        [Test]
        public void ADateLikeGeneratorVersionIsValid()
        {
            TinyBundle.Write(dir, 33, 16, 2);
            TinyBundle.EditManifest(dir, m => m["generator"]["version"] = "2024-05-01T12:00:00");
            Assert.IsEmpty(BundleReader.Validate(dir).Select(p => p.ToString()));
            Assert.AreEqual("2024-05-01T12:00:00", BundleReader.Open(dir).GeneratorVersion);
        }

        [Test]
        public void TheSchemaRunsFirstAndAllItsProblemsAreReported()
        {
            TinyBundle.Write(dir, 33, 16, 2);
            TinyBundle.EditManifest(dir, m =>
            {
                m["terrain"]["layers"][0]["name"] = "sub/dir";
                m["terrain"]["layers"][0]["metallic"] = 7;
                m["terrain"]["layers"][1]["tile_size"] = new JArray(0, 0);
                m["terrain"]["layers"][1]["colour"] = 1;
            });
            var problems = BundleReader.Validate(dir);
            CollectionAssert.AreEquivalent(
                new[] { "/terrain/layers/0/name", "/terrain/layers/0/metallic", "/terrain/layers/1", "/terrain/layers/1/tile_size/0", "/terrain/layers/1/tile_size/1" },
                problems.Select(p => p.Pointer));
            Assert.AreEqual(ErrorCodes.DeclaredSizeTooLarge, problems.Single(p => p.Pointer.EndsWith("metallic")).Code);
            Assert.IsTrue(problems.Where(p => !p.Pointer.EndsWith("metallic")).All(p => p.Code == ErrorCodes.SchemaViolation));
        }

        [Test]
        public void LayerNamesUsedTwiceWithoutCaseAreDuplicates()
        {
            TinyBundle.Write(dir, 33, 16, 2);
            TinyBundle.EditManifest(dir, m => m["terrain"]["layers"][1]["name"] = ((string)m["terrain"]["layers"][0]["name"]).ToUpperInvariant());
            var p = BundleReader.Validate(dir).Single();
            Assert.AreEqual(ErrorCodes.DuplicateId, p.Code);
            Assert.AreEqual("/terrain/layers/1/name", p.Pointer);
        }

        [Test]
        public void MetaFilesUnityWritesAreIgnoredAndNothingElse()
        {
            TinyBundle.Write(dir, 33, 16, 5);
            var entries = Directory.EnumerateFileSystemEntries(dir, "*", SearchOption.AllDirectories).ToList();
            foreach (var e in entries) File.WriteAllText(e + ".meta", "fileFormatVersion: 2\n");
            Assert.Greater(entries.Count, 8);
            Assert.IsEmpty(BundleReader.Validate(dir).Select(p => p.ToString()));
            File.WriteAllText(Path.Combine(dir, "ghost.png.meta"), "fileFormatVersion: 2\n");
            File.WriteAllText(Path.Combine(dir, "textures", "notes.txt"), "x");
            CollectionAssert.AreEquivalent(new[] { "ghost.png.meta", "textures/notes.txt" },
                                           BundleReader.Validate(dir).Where(p => p.Code == ErrorCodes.FileUnlisted).Select(p => p.File));
            Assert.IsFalse(BundleReader.IsUnityMeta("a.png.meta.meta", new[] { "a.png" }, new string[0]));
        }

        [TestCase(0f, 0)]
        [TestCase(1f, 255)]
        [TestCase(1.2f, 255)]
        [TestCase(-0.5f, 0)]
        [TestCase(0.5f, 128)]   // 127.5 -> 128 (to even)
        [TestCase(0.2f, 51)]
        [TestCase(0.999f, 255)] // 254.7: truncation would give 254
        public void ColourBytesAreRoundedAsUnitysColor32(float v, int expected)
        {
            Assert.AreEqual(expected, ColorBytes.FromUnit(v));
        }
    }
}
