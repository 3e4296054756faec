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
        /// </summary>
        public static int[] Triangulate(float[][] pts)
        {
            int n = pts.Length;
            if (n < 3) return new int[0];
            double area = 0;
            for (int i = 0; i < n; i++) area += (double)pts[i][0] * pts[(i + 1) % n][1] - (double)pts[(i + 1) % n][0] * pts[i][1];
            var idx = new List<int>();
            for (int i = 0; i < n; i++) idx.Add(area > 0 ? i : n - 1 - i); // counter-clockwise in x, z
            var tris = new List<int>();
            int guard = 0;
            while (idx.Count > 3 && guard++ < n * n)
            {
                bool clipped = false;
                for (int i = 0; i < idx.Count; i++)
                {
                    int a = idx[(i + idx.Count - 1) % idx.Count], b = idx[i], c = idx[(i + 1) % idx.Count];
                    if (Cross(pts[a], pts[b], pts[c]) <= 0) continue; // reflex corner
                    bool inside = false;
                    foreach (var p in idx)
                        if (p != a && p != b && p != c && InTriangle(pts[p], pts[a], pts[b], pts[c])) { inside = true; break; }
                    if (inside) continue;
                    tris.Add(a); tris.Add(c); tris.Add(b); // clockwise from above
                    idx.RemoveAt(i);
                    clipped = true;
                    break;
                }
                if (!clipped) break; // degenerate input: stop rather than loop
            }
            if (idx.Count == 3) { tris.Add(idx[0]); tris.Add(idx[2]); tris.Add(idx[1]); }
            return tris.ToArray();
        }

        static double Cross(float[] a, float[] b, float[] c) => ((double)b[0] - a[0]) * ((double)c[1] - a[1]) - ((double)b[1] - a[1]) * ((double)c[0] - a[0]);

        static bool InTriangle(float[] p, float[] a, float[] b, float[] c) => Cross(a, b, p) >= 0 && Cross(b, c, p) >= 0 && Cross(c, a, p) >= 0;
    }
}
