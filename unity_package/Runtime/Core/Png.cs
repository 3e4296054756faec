using System;
using System.IO;
using System.IO.Compression;

namespace Sketch2Scene.Core
{
    /// <summary>A decoded 8-bit PNG: rows top to bottom, channels interleaved.</summary>
    public sealed class PngImage
    {
        public int Width;
        public int Height;
        public int Channels; // 1 gray, 3 RGB, 4 RGBA
        public byte[] Pixels; // Height * Width * Channels
    }

    /// <summary>
    /// Minimal PNG decoder for the bundle's own images (8-bit gray, RGB, RGBA, not
    /// interlaced). The size is checked against a limit before anything is allocated.
    /// Pure C#: the core must not depend on UnityEngine.ImageConversion.
    /// </summary>
    public static class Png
    {
        static readonly byte[] Signature = { 137, 80, 78, 71, 13, 10, 26, 10 };

        public static void ReadHeader(byte[] data, out int width, out int height, out int bitDepth, out int colorType, out int interlace)
        {
            if (data.Length < 33) throw new InvalidDataException("too short for a PNG");
            for (int i = 0; i < 8; i++)
                if (data[i] != Signature[i]) throw new InvalidDataException("not a PNG (bad signature)");
            if (ReadU32(data, 12) != 0x49484452) throw new InvalidDataException("first chunk is not IHDR");
            width = (int)Math.Min(ReadU32(data, 16), int.MaxValue);
            height = (int)Math.Min(ReadU32(data, 20), int.MaxValue);
            bitDepth = data[24];
            colorType = data[25];
            interlace = data[28];
        }

        public static PngImage Decode(byte[] data, long maxPixels)
        {
            int width, height, bitDepth, colorType, interlace;
            ReadHeader(data, out width, out height, out bitDepth, out colorType, out interlace);
            if ((long)width * height > maxPixels || width <= 0 || height <= 0)
                throw new InvalidDataException($"image of {width}x{height} pixels exceeds the limit of {maxPixels}");
            if (bitDepth != 8 || interlace != 0)
                throw new InvalidDataException($"unsupported PNG: bit depth {bitDepth}, interlace {interlace}");
            int channels = colorType == 0 ? 1 : colorType == 2 ? 3 : colorType == 6 ? 4 : colorType == 4 ? 2 : -1;
            if (channels < 0) throw new InvalidDataException($"unsupported PNG color type {colorType}");
            int stride = width * channels;
            var px = Unfilter(data, width, height, channels, stride);
            return new PngImage { Width = width, Height = height, Channels = channels, Pixels = px };
        }

        /// <summary>A 16-bit grayscale PNG (not interlaced) -> samples, rows top to bottom.</summary>
        public static ushort[] DecodeGray16(byte[] data, long maxPixels)
        {
            int width, height, bitDepth, colorType, interlace;
            ReadHeader(data, out width, out height, out bitDepth, out colorType, out interlace);
            if ((long)width * height > maxPixels || width <= 0 || height <= 0)
                throw new InvalidDataException($"image of {width}x{height} pixels exceeds the limit of {maxPixels}");
            if (bitDepth != 16 || colorType != 0 || interlace != 0)
                throw new InvalidDataException($"not 16-bit grayscale: bit depth {bitDepth}, color type {colorType}, interlace {interlace}");
            var bytes = Unfilter(data, width, height, 2, width * 2);
            var px = new ushort[(long)width * height];
            for (long i = 0; i < px.LongLength; i++) px[i] = (ushort)(bytes[2 * i] << 8 | bytes[2 * i + 1]); // PNG is big-endian
            return px;
        }

        /// <summary>The IDAT stream inflated and unfiltered: rows of `stride` bytes, `bpp` bytes per pixel.</summary>
        static byte[] Unfilter(byte[] data, int width, int height, int bpp, int stride)
        {
            var idat = new MemoryStream();
            int pos = 8;
            while (pos + 12 <= data.Length)
            {
                long len = ReadU32(data, pos);
                uint type = ReadU32(data, pos + 4);
                if (len > data.Length - pos - 12) throw new InvalidDataException("truncated PNG chunk");
                if (type == 0x49444154) idat.Write(data, pos + 8, (int)len);
                if (type == 0x49454E44) break;
                pos += 12 + (int)len;
            }
            if (idat.Length < 2) throw new InvalidDataException("PNG has no image data");
            var raw = new byte[(long)(stride + 1) * height];
            idat.Position = 2;
            using (var z = new DeflateStream(idat, CompressionMode.Decompress))
            {
                int read = 0;
                while (read < raw.Length)
                {
                    int n = z.Read(raw, read, raw.Length - read);
                    if (n <= 0) throw new InvalidDataException("PNG image data is truncated");
                    read += n;
                }
            }
            var px = new byte[(long)stride * height];
            for (int y = 0; y < height; y++)
            {
                int filter = raw[(long)y * (stride + 1)];
                long src = (long)y * (stride + 1) + 1, dst = (long)y * stride, prev = dst - stride;
                for (int x = 0; x < stride; x++)
                {
                    int a = x >= bpp ? px[dst + x - bpp] : 0;
                    int b = y > 0 ? px[prev + x] : 0;
                    int c = (x >= bpp && y > 0) ? px[prev + x - bpp] : 0;
                    int v = raw[src + x];
                    switch (filter)
                    {
                        case 0: break;
                        case 1: v += a; break;
                        case 2: v += b; break;
                        case 3: v += (a + b) >> 1; break;
                        case 4: v += Paeth(a, b, c); break;
                        default: throw new InvalidDataException($"bad PNG filter {filter} in row {y}");
                    }
                    px[dst + x] = (byte)v;
                }
            }
            return px;
        }

        static int Paeth(int a, int b, int c)
        {
            int p = a + b - c, pa = Math.Abs(p - a), pb = Math.Abs(p - b), pc = Math.Abs(p - c);
            return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
        }

        static uint ReadU32(byte[] d, int o) => (uint)(d[o] << 24 | d[o + 1] << 16 | d[o + 2] << 8 | d[o + 3]);
    }
}
