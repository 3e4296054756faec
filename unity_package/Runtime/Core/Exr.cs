using System;
using System.Text;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// OpenEXR header checks (no pixel decoding): the magic number, a single-part
    /// scanline file, its channel list and data window, read from the attribute list
    /// that follows the version field (name, type name, int32 size, value; an empty
    /// name ends it).
    /// </summary>
    public static class Exr
    {
        const int Magic = 20000630;
        const int TiledFlag = 0x200, DeepFlag = 0x800, MultipartFlag = 0x1000;
        const int PixelTypeFloat = 2;

        /// <summary>Null when `data` is a scanline EXR with exactly one FLOAT channel named
        /// `channel`; else why not. width and height come from its dataWindow.</summary>
        public static string CheckSingleFloatChannel(byte[] data, string channel, out int width, out int height)
        {
            width = height = 0;
            if (data.Length < 8 || BitConverter.ToInt32(data, 0) != Magic) return "not an OpenEXR file (bad magic number)";
            int version = BitConverter.ToInt32(data, 4);
            if ((version & 0xff) != 2) return $"unsupported EXR version {version & 0xff}";
            if ((version & (TiledFlag | DeepFlag | MultipartFlag)) != 0) return "EXR is tiled, deep or multi-part, not one scanline image";
            int pos = 8;
            string[] names = null;
            int[] types = null;
            bool window = false;
            while (true)
            {
                string name = CString(data, ref pos);
                if (name == null) return "EXR header is truncated";
                if (name.Length == 0) break;
                string type = CString(data, ref pos);
                if (type == null || pos + 4 > data.Length) return "EXR header is truncated";
                int size = BitConverter.ToInt32(data, pos);
                pos += 4;
                if (size < 0 || size > data.Length - pos) return $"EXR attribute '{name}' runs past the end of the file";
                if (name == "channels" && type == "chlist")
                {
                    var n = new System.Collections.Generic.List<string>();
                    var t = new System.Collections.Generic.List<int>();
                    int p = pos, end = pos + size;
                    while (p < end && data[p] != 0)
                    {
                        string cn = CString(data, ref p);
                        if (cn == null || p + 16 > end) return "EXR channel list is truncated";
                        n.Add(cn);
                        t.Add(BitConverter.ToInt32(data, p));
                        p += 16; // pixel type, pLinear + 3 reserved, x and y sampling
                    }
                    names = n.ToArray();
                    types = t.ToArray();
                }
                else if (name == "dataWindow" && type == "box2i" && size == 16)
                {
                    long x0 = BitConverter.ToInt32(data, pos), y0 = BitConverter.ToInt32(data, pos + 4);
                    long x1 = BitConverter.ToInt32(data, pos + 8), y1 = BitConverter.ToInt32(data, pos + 12);
                    width = (int)Math.Max(0, Math.Min(int.MaxValue, x1 - x0 + 1));
                    height = (int)Math.Max(0, Math.Min(int.MaxValue, y1 - y0 + 1));
                    window = true;
                }
                pos += size;
            }
            if (names == null || !window) return "EXR header lacks its channels or dataWindow";
            if (names.Length != 1 || names[0] != channel) return $"EXR channels are [{string.Join(", ", names)}], expected a single {channel}";
            if (types[0] != PixelTypeFloat) return $"EXR channel {channel} has pixel type {types[0]}, expected 2 (FLOAT, 32-bit)";
            return null;
        }

        static string CString(byte[] data, ref int pos)
        {
            int start = pos;
            while (pos < data.Length && pos - start < 256 && data[pos] != 0) pos++;
            if (pos >= data.Length || data[pos] != 0) return null;
            var s = Encoding.ASCII.GetString(data, start, pos - start);
            pos++;
            return s;
        }
    }
}
