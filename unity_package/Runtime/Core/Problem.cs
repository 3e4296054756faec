using System.Collections.Generic;
using System.Text;

namespace Sketch2Scene.Core
{
    /// <summary>One problem with its location, as the Python validator reports it.</summary>
    public sealed class Problem
    {
        public readonly string Code;
        public readonly string Message;
        public readonly string File;
        public readonly string Pointer;

        public Problem(string code, string message, string file = null, string pointer = null)
        {
            Code = code;
            Message = message;
            File = file;
            Pointer = pointer;
        }

        public bool IsError => Code.Contains("-E");

        public override string ToString()
        {
            var sb = new StringBuilder();
            if (!string.IsNullOrEmpty(File)) sb.Append(File);
            if (!string.IsNullOrEmpty(Pointer)) sb.Append('#').Append(Pointer);
            if (sb.Length > 0) sb.Append(": ");
            string name;
            ErrorCodes.Names.TryGetValue(Code, out name);
            sb.Append(Code).Append(' ').Append(name).Append(": ").Append(Message);
            return sb.ToString();
        }
    }

    /// <summary>Thrown with every problem found; readers never stop at the first.</summary>
    public sealed class BundleException : System.Exception
    {
        public readonly IReadOnlyList<Problem> Problems;

        public BundleException(IReadOnlyList<Problem> problems) : base(Join(problems))
        {
            Problems = problems;
        }

        static string Join(IReadOnlyList<Problem> problems)
        {
            var parts = new List<string>();
            foreach (var p in problems) parts.Add(p.ToString());
            return string.Join("; ", parts);
        }
    }
}
