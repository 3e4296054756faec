using System;
using System.Linq;
using NUnit.Framework;
using Sketch2Scene.Core;

namespace Sketch2Scene.Tests
{
    /// <summary>Water outline triangulation (pure core): every triangle faces up, the triangles tile the polygon.</summary>
    [TestFixture]
    public class PolygonTests
    {
        static double Cross(float[] a, float[] b, float[] c) => ((double)b[0] - a[0]) * ((double)c[1] - a[1]) - ((double)b[1] - a[1]) * ((double)c[0] - a[0]);

        static double Area(float[][] pts)
        {
            double s = 0;
            for (int i = 0; i < pts.Length; i++) s += (double)pts[i][0] * pts[(i + 1) % pts.Length][1] - (double)pts[(i + 1) % pts.Length][0] * pts[i][1];
            return Math.Abs(s) / 2;
        }

        static void AssertTiles(float[][] pts)
        {
            var tris = Polygon.Triangulate(pts);
            Assert.AreEqual(3 * (pts.Length - 2), tris.Length);
            double sum = 0;
            for (int i = 0; i < tris.Length; i += 3)
            {
                double c = Cross(pts[tris[i]], pts[tris[i + 1]], pts[tris[i + 2]]);
                Assert.Less(c, 0, "clockwise seen from +Y (x east, z north): Unity's front face up");
                sum += -c / 2;
            }
            Assert.AreEqual(Area(pts), sum, 1e-6 * Area(pts));
        }

        static float[][] Star(int points, double r0, double r1)
        {
            return Enumerable.Range(0, 2 * points).Select(k =>
            {
                double a = Math.PI * k / points, r = k % 2 == 0 ? r1 : r0;
                return new[] { (float)(r * Math.Cos(a)), (float)(r * Math.Sin(a)) };
            }).ToArray();
        }

        [Test]
        public void ConvexOutlineOfTheValidatorsMaximumSize()
        {
            var circle = Enumerable.Range(0, 100000).Select(k => new[] { (float)(500 * Math.Cos(2 * Math.PI * k / 100000)), (float)(500 * Math.Sin(2 * Math.PI * k / 100000)) }).ToArray();
            AssertTiles(circle);
        }

        [Test]
        public void ConcaveOutlinesInEitherOrientation()
        {
            var star = Star(40, 3, 10);
            AssertTiles(star);
            AssertTiles(star.Reverse().ToArray());
            // An L shape with collinear points along its edges.
            AssertTiles(new[] { new[] { 0f, 0f }, new[] { 2f, 0f }, new[] { 4f, 0f }, new[] { 4f, 2f }, new[] { 2f, 2f }, new[] { 2f, 4f }, new[] { 0f, 4f }, new[] { 0f, 2f } });
        }

        [Test]
        public void DenseWigglyOutline()
        {
            // Star-shaped (one radius per angle), so simple: 20,000 points, many of them reflex.
            var rng = new Random(3);
            var pts = Enumerable.Range(0, 20000).Select(k =>
            {
                double a = 2 * Math.PI * k / 20000, r = 100 + 10 * Math.Sin(37 * a) + rng.NextDouble();
                return new[] { (float)(r * Math.Cos(a)), (float)(r * Math.Sin(a)) };
            }).ToArray();
            AssertTiles(pts);
        }

        [Test]
        public void DegenerateInputEnds()
        {
            Assert.IsEmpty(Polygon.Triangulate(new[] { new[] { 0f, 0f }, new[] { 1f, 0f } }));
            Assert.LessOrEqual(Polygon.Triangulate(new[] { new[] { 0f, 0f }, new[] { 1f, 0f }, new[] { 2f, 0f }, new[] { 3f, 0f } }).Length, 6); // collinear: stops
        }
    }
}
