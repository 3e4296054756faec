using System;
using System.IO;
using System.Runtime.InteropServices;

namespace Sketch2Scene.Core
{
    /// <summary>
    /// What a path is, from stat(2), before it is opened: Mono and Unity report a FIFO,
    /// a device and a socket as a "Normal" file, and opening a FIFO for reading blocks
    /// until a writer comes. Where stat is not available (Windows) every existing
    /// non-folder counts as regular.
    /// </summary>
    public static class FileKind
    {
        const int IfMt = 0xF000, IfIfo = 0x1000, IfChr = 0x2000, IfDir = 0x4000, IfBlk = 0x6000, IfReg = 0x8000, IfSock = 0xC000;

        [DllImport("libc", EntryPoint = "stat", SetLastError = true)]
        static extern int Stat(string path, byte[] buf);

        [DllImport("libc", EntryPoint = "__xstat", SetLastError = true)]
        static extern int XStat(int version, string path, byte[] buf);

        static int modeOffset = -2; // -2: not probed yet; -1: unavailable
        static bool useXStat;

        static bool Call(string path, byte[] buf)
        {
            try { return (useXStat ? XStat(1, path, buf) : Stat(path, buf)) == 0; }
            catch (EntryPointNotFoundException) when (!useXStat) { useXStat = true; return Call(path, buf); }
        }

        static int Mode(byte[] buf, int offset) => BitConverter.ToUInt16(buf, offset);

        /// <summary>
        /// The offset of st_mode differs between C libraries and architectures (24 on
        /// Linux x86-64, 16 on Linux arm64, 4 on macOS): found once from two paths
        /// whose kinds are known, "/" (a folder) and "/dev/null" (a character device).
        /// </summary>
        static int Offset()
        {
            if (modeOffset != -2) return modeOffset;
            modeOffset = -1;
            if (Path.DirectorySeparatorChar != '/') return modeOffset;
            try
            {
                byte[] root = new byte[512], dev = new byte[512];
                if (!Call("/", root) || !Call("/dev/null", dev)) return modeOffset;
                foreach (var off in new[] { 24, 16, 4, 8, 12, 20, 28, 32 })
                    if ((Mode(root, off) & IfMt) == IfDir && (Mode(dev, off) & IfMt) == IfChr)
                    {
                        modeOffset = off;
                        break;
                    }
            }
            catch (Exception e) when (e is DllNotFoundException || e is EntryPointNotFoundException || e is MarshalDirectiveException) { }
            return modeOffset;
        }

        /// <summary>
        /// Null for a regular file (following links, like stat), else what it is: "a
        /// folder", "a FIFO", "a character device", "a block device", "a socket".
        /// Null as well where the system cannot tell (no stat).
        /// </summary>
        public static string NotRegular(string path)
        {
            if (Directory.Exists(path)) return "a folder";
            int off = Offset();
            if (off < 0) return null;
            var buf = new byte[512];
            if (!Call(path, buf)) return null; // missing: the caller reports that
            switch (Mode(buf, off) & IfMt)
            {
                case IfReg: return null;
                case IfDir: return "a folder";
                case IfIfo: return "a FIFO";
                case IfChr: return "a character device";
                case IfBlk: return "a block device";
                case IfSock: return "a socket";
                default: return "not a regular file";
            }
        }
    }
}
