using System;
using System.Linq;
using UnityEngine;
using UnityEngine.Rendering;

namespace Sketch2Scene.Editor
{
    public enum RenderPipelineKind { BuiltIn, Universal, HighDefinition }

    /// <summary>
    /// The active render pipeline and materials made with shaders that exist there. A
    /// shader of another pipeline renders magenta (the built-in Standard shader has no
    /// URP or HDRP passes), and an alpha below 1 does nothing on an opaque material, so
    /// each pipeline's Lit shader gets the blend, queue and keywords its own material
    /// editor would set for a transparent surface.
    /// </summary>
    public static class RenderPipelines
    {
        public const string StandardShader = "Standard";
        public const string UniversalLitShader = "Universal Render Pipeline/Lit";
        public const string HighDefinitionLitShader = "HDRP/Lit";

        /// <summary>The pipeline of GraphicsSettings.currentRenderPipeline (the quality level's asset, else the default one).</summary>
        public static RenderPipelineKind Active() => Classify(GraphicsSettings.currentRenderPipeline);

        public static RenderPipelineKind Classify(RenderPipelineAsset asset)
        {
            if (asset == null) return RenderPipelineKind.BuiltIn;
            // By type name: this package references neither pipeline's assemblies.
            var type = asset.GetType().Name;
            if (type == "HDRenderPipelineAsset") return RenderPipelineKind.HighDefinition;
            if (type == "UniversalRenderPipelineAsset") return RenderPipelineKind.Universal;
            Debug.LogWarning($"Sketch2Scene: unknown render pipeline asset '{type}'; using the Universal Render Pipeline's shaders");
            return RenderPipelineKind.Universal;
        }

        /// <summary>Whether terrain billboard details render: Unity's own check (DetailPrototype.IsModeSupportedByRenderPipeline) is that the pipeline has a billboard shader.</summary>
        public static bool SupportsBillboardDetails()
        {
            var rp = GraphicsSettings.currentRenderPipeline;
            return rp == null || rp.terrainDetailGrassBillboardShader != null;
        }

        public static string LitShaderName(RenderPipelineKind kind) =>
            kind == RenderPipelineKind.HighDefinition ? HighDefinitionLitShader : kind == RenderPipelineKind.Universal ? UniversalLitShader : StandardShader;

        /// <summary>The pipeline's Lit shader; throws when the project lacks it.</summary>
        public static Shader LitShader(RenderPipelineKind kind)
        {
            var shader = Shader.Find(LitShaderName(kind));
            if (shader != null) return shader;
            throw new InvalidOperationException($"shader '{LitShaderName(kind)}' not found: is the {kind} render pipeline's package installed?");
        }

        /// <summary>Sets `m` (whose shader is the pipeline's Lit) up as a transparent, smooth surface of `color` (sRGB) and `alpha`.</summary>
        public static void ConfigureWater(Material m, RenderPipelineKind kind, Color color, float alpha, float smoothness)
        {
            var c = new Color(color.r, color.g, color.b, alpha);
            switch (kind)
            {
                case RenderPipelineKind.BuiltIn:
                    // Editor/Mono/Inspector/StandardShaderGUI.cs, BlendMode.Transparent (keeps the
                    // specular highlight on the faded surface).
                    m.SetFloat("_Mode", 3f);
                    m.SetOverrideTag("RenderType", "Transparent");
                    m.SetFloat("_SrcBlend", (float)BlendMode.One);
                    m.SetFloat("_DstBlend", (float)BlendMode.OneMinusSrcAlpha);
                    m.SetFloat("_ZWrite", 0f);
                    m.DisableKeyword("_ALPHATEST_ON");
                    m.DisableKeyword("_ALPHABLEND_ON");
                    m.EnableKeyword("_ALPHAPREMULTIPLY_ON");
                    m.renderQueue = (int)RenderQueue.Transparent;
                    m.SetColor("_Color", c);
                    m.SetFloat("_Glossiness", smoothness);
                    m.SetFloat("_Metallic", 0f);
                    break;
                case RenderPipelineKind.Universal:
                    // URP's BaseShaderGUI.SetupMaterialBlendModeInternal for SurfaceType.Transparent, BlendMode.Alpha.
                    m.SetFloat("_Surface", 1f);
                    m.SetFloat("_Blend", 0f);
                    m.SetOverrideTag("RenderType", "Transparent");
                    m.SetFloat("_SrcBlend", (float)BlendMode.SrcAlpha);
                    m.SetFloat("_DstBlend", (float)BlendMode.OneMinusSrcAlpha);
                    m.SetFloat("_SrcBlendAlpha", (float)BlendMode.One);
                    m.SetFloat("_DstBlendAlpha", (float)BlendMode.OneMinusSrcAlpha);
                    m.SetFloat("_ZWrite", 0f);
                    m.DisableKeyword("_ALPHAPREMULTIPLY_ON");
                    m.DisableKeyword("_ALPHAMODULATE_ON");
                    m.EnableKeyword("_SURFACE_TYPE_TRANSPARENT");
                    m.SetShaderPassEnabled("DepthOnly", false);
                    m.SetFloat("_CastShadows", 0f);
                    m.SetShaderPassEnabled("ShadowCaster", false);
                    m.renderQueue = (int)RenderQueue.Transparent;
                    m.SetColor("_BaseColor", c);
                    m.SetFloat("_Smoothness", smoothness);
                    m.SetFloat("_Metallic", 0f);
                    break;
                default:
                    m.SetFloat("_SurfaceType", 1f);
                    m.SetFloat("_BlendMode", 0f); // alpha
                    m.SetColor("_BaseColor", c);
                    m.SetFloat("_Smoothness", smoothness);
                    m.SetFloat("_Metallic", 0f);
                    ValidateHighDefinition(m, () =>
                    {
                        m.EnableKeyword("_SURFACE_TYPE_TRANSPARENT");
                        m.EnableKeyword("_BLENDMODE_ALPHA");
                        m.SetFloat("_ZWrite", 0f);
                        m.renderQueue = (int)RenderQueue.Transparent;
                    });
                    break;
            }
        }

        /// <summary>Sets `m` (whose shader is the pipeline's Lit) up as an alpha-clipped, double-sided surface of `texture`, for instanced billboard quads.</summary>
        public static void ConfigureCutout(Material m, RenderPipelineKind kind, Texture2D texture, Color tint)
        {
            m.enableInstancing = true;
            if (kind == RenderPipelineKind.HighDefinition)
            {
                m.SetTexture("_BaseColorMap", texture);
                m.SetColor("_BaseColor", tint);
                m.SetFloat("_AlphaCutoffEnable", 1f);
                m.SetFloat("_AlphaCutoff", 0.5f);
                m.SetFloat("_DoubleSidedEnable", 1f);
                ValidateHighDefinition(m, () =>
                {
                    m.EnableKeyword("_ALPHATEST_ON");
                    m.EnableKeyword("_DOUBLESIDED_ON");
                    m.renderQueue = (int)RenderQueue.AlphaTest;
                });
            }
            else if (kind == RenderPipelineKind.Universal)
            {
                m.SetTexture("_BaseMap", texture);
                m.SetColor("_BaseColor", tint);
                m.SetFloat("_AlphaClip", 1f);
                m.SetFloat("_Cutoff", 0.5f);
                m.SetFloat("_Cull", 0f);
                m.EnableKeyword("_ALPHATEST_ON");
                m.SetOverrideTag("RenderType", "TransparentCutout");
                m.renderQueue = (int)RenderQueue.AlphaTest;
            }
            else
            {
                m.SetTexture("_MainTex", texture);
                m.SetColor("_Color", tint);
                m.SetFloat("_Mode", 1f);
                m.SetFloat("_Cutoff", 0.5f);
                m.EnableKeyword("_ALPHATEST_ON");
                m.SetOverrideTag("RenderType", "TransparentCutout");
                m.renderQueue = (int)RenderQueue.AlphaTest;
            }
        }

        /// <summary>
        /// HDRP derives keywords, blend states and queue from _SurfaceType and friends in
        /// HDMaterial.ValidateMaterial (HDRP 12+, public); called by reflection, as this package
        /// does not reference HDRP. `fallback` sets the essentials where it is missing.
        /// </summary>
        static void ValidateHighDefinition(Material m, Action fallback)
        {
            var hdMaterial = AppDomain.CurrentDomain.GetAssemblies()
                .Select(a => a.GetType("UnityEngine.Rendering.HighDefinition.HDMaterial", false))
                .FirstOrDefault(t => t != null);
            var validate = hdMaterial?.GetMethod("ValidateMaterial", new[] { typeof(Material) });
            if (validate != null)
            {
                validate.Invoke(null, new object[] { m });
                return;
            }
            fallback();
            Debug.LogWarning($"Sketch2Scene: HDMaterial.ValidateMaterial not found; select '{m.name}' in the Inspector once so HDRP sets its keywords");
        }
    }
}
