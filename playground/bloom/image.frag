// A Shadertoy shader of two passes over the mesh: a folder of image.frag, buffer_a.frag
// and common.frag, as Shadertoy's Image, Buffer A and Common tabs (docs/glsl.md).
// Buffer A keeps a glow of the scene's highlights from frame to frame, so it builds up
// over the first frames and lingers; this image pass adds it to the scene.
//
// Try:  `persist` 0 (no memory: the glow is this frame's alone) or 0.98 (long-lived);
//       hold the mouse button and draw: the light you paint fades at `persist`;
//       R clears the buffer: watch the glow build up again
//       render it: rastertoy render playground/bloom --frames 0-59 -o bloom.gif
//
// rastertoy: --mesh builtin:torus:64 --eye 0,2.1,3.0 --channel0 scene --channel1 buffer_a

// @param glow: f32 = 1.0 range(0, 3)
uniform float glow;

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec3 scene = texture(iChannel0, uv).rgb;
    vec3 halo = texture(iChannel1, uv).rgb;
    fragColor = vec4(scene + glow * halo, 1.0);
}
