using System;
using System.Collections.Generic;

namespace Sketch2Scene.Core
{
    /// <summary>Ear-clipping triangulation of simple polygons (water outlines).</summary>
    public static class Polygon
    {
        /// <summary>
        /// Triangle indices for a simple polygon of [x, z] points (either orientation).
        /// Triangles are wound clockwise seen from +Y, Unity's front face for a
        /// surface facing up.
        ///
        /// Only a reflex corner can lie inside an ear, so only reflex corners are tested,
        /// found through a grid over their positions; after each ear the walk skips a
        /// corner, so a lap halves the ring with small triangles. An outline of 100,000
        /// points (the validator's limit) takes about n log n steps, even when float noise
        /// makes half of a dense rim reflex.
        /// </summary>
        public static int[] Triangulate(float[][] pts)
        {
            int n = pts.Length;
            if (n < 3) return new int[0];
            double area = 0;
            for (int i = 0; i < n; i++) area += (double)pts[i][0] * pts[(i + 1) % n][1] - (double)pts[(i + 1) % n][0] * pts[i][1];
            // Corner k of the counter-clockwise (in x, z) ring is point order[k].
            var order = new int[n];
            for (int k = 0; k < n; k++) order[k] = area > 0 ? k : n - 1 - k;
            var prev = new int[n];
            var next = new int[n];
            for (int k = 0; k < n; k++) { prev[k] = (k + n - 1) % n; next[k] = (k + 1) % n; }
            var reflex = new ReflexGrid(pts, order);
            for (int k = 0; k < n; k++) if (!Convex(pts, order, prev[k], k, next[k])) reflex.Add(k);

            var tris = new List<int>(3 * (n - 2));
            int count = n, corner = 0, misses = 0;
            while (count > 3 && misses < count)
            {
                int a = prev[corner], c = next[corner];
                if (!reflex.Contains(corner) && !reflex.AnyInside(a, corner, c))
                {
                    tris.Add(order[a]); tris.Add(order[c]); tris.Add(order[corner]); // clockwise from above
                    next[a] = c;
                    prev[c] = a;
                    count--;
                    foreach (var k in new[] { a, c })
                        if (Convex(pts, order, prev[k], k, next[k])) reflex.Remove(k); else reflex.Add(k);
                    corner = next[c];
                    misses = 0;
                }
                else
                {
                    corner = next[corner];
                    misses++; // a whole lap without an ear: degenerate input, stop rather than loop
                }
            }
            if (count == 3) { tris.Add(order[prev[corner]]); tris.Add(order[next[corner]]); tris.Add(order[corner]); }
            return tris.ToArray();
        }

        static bool Convex(float[][] pts, int[] order, int a, int b, int c) => Cross(pts[order[a]], pts[order[b]], pts[order[c]]) > 0;

        static double Cross(float[] a, float[] b, float[] c) => ((double)b[0] - a[0]) * ((double)c[1] - a[1]) - ((double)b[1] - a[1]) * ((double)c[0] - a[0]);

        static bool InTriangle(float[] p, float[] a, float[] b, float[] c) => Cross(a, b, p) >= 0 && Cross(b, c, p) >= 0 && Cross(c, a, p) >= 0;

        /// <summary>The reflex corners, bucketed by a uniform grid of about n cells over the outline's bounds.</summary>
        sealed class ReflexGrid
        {
            readonly float[][] pts;
            readonly int[] order;
            readonly double x0, z0, cell;
            readonly HashSet<int> all = new HashSet<int>();
            readonly Dictionary<long, List<int>> cells = new Dictionary<long, List<int>>();

            public ReflexGrid(float[][] pts, int[] order)
            {
                this.pts = pts;
                this.order = order;
                double x1 = double.MinValue, z1 = double.MinValue;
                x0 = z0 = double.MaxValue;
                foreach (var p in pts) { x0 = Math.Min(x0, p[0]); z0 = Math.Min(z0, p[1]); x1 = Math.Max(x1, p[0]); z1 = Math.Max(z1, p[1]); }
                cell = Math.Max(Math.Max(x1 - x0, z1 - z0) / Math.Sqrt(pts.Length), 1e-9);
            }

            long Cell(long i, long j) => (i << 32) ^ (j & 0xffffffffL);
            long I(double x) => (long)Math.Floor((x - x0) / cell);
            long J(double z) => (long)Math.Floor((z - z0) / cell);

            public bool Contains(int k) => all.Contains(k);

            public void Add(int k)
            {
                if (!all.Add(k)) return;
                var p = pts[order[k]];
                var key = Cell(I(p[0]), J(p[1]));
                if (!cells.TryGetValue(key, out var list)) cells[key] = list = new List<int>();
                list.Add(k);
            }

            public void Remove(int k)
            {
                if (!all.Remove(k)) return;
                var p = pts[order[k]];
                cells[Cell(I(p[0]), J(p[1]))].Remove(k);
            }

            /// <summary>Whether a reflex corner other than a, b, c lies in the triangle (a, b, c), edges included.</summary>
            public bool AnyInside(int a, int b, int c)
            {
                float[] pa = pts[order[a]], pb = pts[order[b]], pc = pts[order[c]];
                long i0 = I(Math.Min(pa[0], Math.Min(pb[0], pc[0]))), i1 = I(Math.Max(pa[0], Math.Max(pb[0], pc[0])));
                long j0 = J(Math.Min(pa[1], Math.Min(pb[1], pc[1]))), j1 = J(Math.Max(pa[1], Math.Max(pb[1], pc[1])));
                if ((i1 - i0 + 1) * (j1 - j0 + 1) > all.Count)
                {
                    foreach (var k in all)
                        if (k != a && k != b && k != c && InTriangle(pts[order[k]], pa, pb, pc)) return true;
                    return false;
                }
                for (long i = i0; i <= i1; i++)
                    for (long j = j0; j <= j1; j++)
                        if (cells.TryGetValue(Cell(i, j), out var list))
                            foreach (var k in list)
                                if (k != a && k != b && k != c && InTriangle(pts[order[k]], pa, pb, pc)) return true;
                return false;
            }
        }
    }
}
