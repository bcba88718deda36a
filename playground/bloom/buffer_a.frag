// Buffer A: the glow, kept from frame to frame (feedback: iChannel1 is buffer A itself,
// as it was the frame before). Each frame keeps `persist` of the last glow, spread over
// its neighbours, and adds the scene's bright parts, and light where the mouse is held.
//
// rastertoy: --channel0 scene --channel1 buffer_a

// @param persist: f32 = 0.92 range(0, 0.99)
// @param threshold: f32 = 0.55 range(0, 1)
uniform float persist;
uniform float threshold;

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 px = 1.0 / iResolution.xy;
    vec2 uv = fragCoord * px;
    vec3 spread = vec3(0.0);
    for (int i = -1; i <= 1; i++) {
        for (int j = -1; j <= 1; j++) {
            spread += texture(iChannel1, uv + vec2(i, j) * px * 3.0).rgb;
        }
    }
    spread /= 9.0;
    vec3 scene = texture(iChannel0, uv).rgb;
    vec3 bright = scene * smoothstep(threshold, 1.0, luma(scene));
    float held = iMouse.z > 0.0 ? smoothstep(10.0, 0.0, length(fragCoord - iMouse.xy)) : 0.0;
    fragColor = vec4(spread * persist + bright * (1.0 - persist) * 3.0 + vec3(1.0, 0.6, 0.2) * held, 1.0);
}
