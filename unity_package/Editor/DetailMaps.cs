using System;
using System.Collections.Generic;
using System.Linq;

namespace Sketch2Scene.Editor
{
    /// <summary>
    /// The terrain's one detail resolution for detail layers of any resolutions, and the
    /// density maps resampled to it. TerrainData.SetDetailResolution(res, perPatch) keeps
    /// (res / perPatch) * perPatch cells (200 at 128 per patch -> 128), so the resolution
    /// is chosen as a multiple of the patch size and every map is resampled to it.
    /// </summary>
    public static class DetailMaps
    {
        // Modules/TerrainEditor/TerrainInspector.cs: per patch 8..128, resolution at most 4048.
        public const int MinPerPatch = 8, MaxPerPatch = 128, MaxResolution = 4048;
        // Unity's default per-patch size; smaller patches cull finer, larger draw fewer batches.
        public const int PreferredPerPatch = 32;

        /// <summary>
        /// (resolution, perPatch) for layers of the given resolutions (cells per side): the
        /// largest of them (at most MaxResolution), exact when a patch size in 8..128 divides
        /// it (the one nearest PreferredPerPatch), else rounded up to a multiple of it.
        /// </summary>
        public static void Choose(IEnumerable<int> resolutions, out int resolution, out int perPatch)
        {
            int want = Math.Min(MaxResolution, Math.Max(MinPerPatch, resolutions.DefaultIfEmpty(0).Max()));
            var divisors = Enumerable.Range(MinPerPatch, MaxPerPatch - MinPerPatch + 1).Where(p => want % p == 0).ToList();
            if (divisors.Count > 0)
            {
                perPatch = divisors.OrderBy(p => Math.Abs(p - PreferredPerPatch)).ThenByDescending(p => p).First();
                resolution = want;
                return;
            }
            perPatch = PreferredPerPatch;
            resolution = Math.Min((want + perPatch - 1) / perPatch * perPatch, MaxResolution / perPatch * perPatch);
        }

        /// <summary>
        /// Instance counts [z, x] of a D x D map resampled to T x T cells: each new cell
        /// takes the old cells it overlaps, weighted by the overlapped area, so instances
        /// per square meter stay (Unity's own resampling scales counts by the cell area
        /// ratio too). Whole counts by error diffusion along the rows (serpentine), so a
        /// sparse layer upsampled keeps its instances instead of rounding to zero; at most
        /// maxPerCell (and 255) per cell.
        /// </summary>
        public static int[,] Resample(int[,] counts, int target, int maxPerCell)
        {
            int d = counts.GetLength(0);
            if (counts.GetLength(1) != d) throw new ArgumentException("density maps are square");
            int cap = Math.Min(255, Math.Max(0, maxPerCell));
            var result = new int[target, target];
            if (target == d)
            {
                for (int y = 0; y < d; y++)
                    for (int x = 0; x < d; x++)
                        result[y, x] = Math.Min(cap, Math.Max(0, counts[y, x]));
                return result;
            }
            var weights = Overlaps(d, target);
            double carry = 0;
            for (int ty = 0; ty < target; ty++)
                for (int i = 0; i < target; i++)
                {
                    int tx = ty % 2 == 0 ? i : target - 1 - i;
                    double sum = 0;
                    foreach (var wy in weights[ty])
                        foreach (var wx in weights[tx])
                            sum += counts[wy.Key, wx.Key] * wy.Value * wx.Value;
                    int n = (int)Math.Min(cap, Math.Max(0, Math.Floor(sum + carry + 0.5)));
                    carry = Math.Max(-0.5, Math.Min(0.5, carry + sum - n)); // what a full cell could not take is dropped
                    result[ty, tx] = n;
                }
            return result;
        }

        /// <summary>For each of `target` cells along an axis, the old cells (of `source`) it overlaps and the overlap in old-cell units.</summary>
        static List<KeyValuePair<int, double>>[] Overlaps(int source, int target)
        {
            var w = new List<KeyValuePair<int, double>>[target];
            double step = (double)source / target;
            for (int t = 0; t < target; t++)
            {
                double lo = t * step, hi = (t + 1) * step;
                w[t] = new List<KeyValuePair<int, double>>();
                for (int s = (int)Math.Floor(lo); s < source && s < hi; s++)
                {
                    double overlap = Math.Min(hi, s + 1) - Math.Max(lo, s);
                    if (overlap > 1e-12) w[t].Add(new KeyValuePair<int, double>(s, overlap));
                }
            }
            return w;
        }
    }
}
