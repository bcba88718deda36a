// A Shadertoy shader as a post-effect over the rasterized mesh. A file with
// `void mainImage(out vec4 fragColor, in vec2 fragCoord)` runs as the image pass, with
// Shadertoy's conventions: fragCoord in pixels from the bottom left, iResolution,
// iTime, iFrame, iMouse, … and iChannel0 the scene the rasterizer drew (the default
// shader's Blinn-Phong), so that an effect from the web runs over a mesh (docs/glsl.md).
//
// Here: the scene split into its colour channels a few pixels apart (a lens's chromatic
// aberration, growing toward the edges), a vignette, and scanlines that drift with time.
//
// Try:  `spread` 0 for none; `lines` 0; the mesh: --mesh builtin:cube
//       render it: --frames 0-59 -o postfx.gif
//
// rastertoy: --mesh builtin:torus:64 --eye 0,2.1,3.0

// @param spread: f32 = 6.0 range(0, 20)
// @param lines: f32 = 1.0 range(0, 1)
uniform float spread;
uniform float lines;

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec2 away = (uv - 0.5) * spread / iResolution.xy * 2.0;
    float r = texture(iChannel0, uv + away).r;
    float g = texture(iChannel0, uv).g;
    float b = texture(iChannel0, uv - away).b;
    float vignette = smoothstep(0.95, 0.35, length(uv - 0.5));
    float scan = 1.0 - lines * 0.15 * (0.5 + 0.5 * sin(fragCoord.y * 1.5 + iTime * 4.0));
    fragColor = vec4(vec3(r, g, b) * vignette * scan, 1.0);
}
