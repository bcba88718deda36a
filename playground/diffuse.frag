// The lecture notes' diffuse shader, in their GLSL: the surface colour from a texture,
// times Lambert's cosine. rastertoy runs a GLSL fragment file as the mesh's fragment
// stage: `varying` inputs are matched by name to what the rasterizer interpolates
// (uv, norm), `uniform sampler2D` to --tex0, and `lightDir` to the direction from the
// first light to the point (docs/glsl.md).
//
// The notes print line 9 as `kd = texture2D(myTexture, uv);` and line 10 as
// `kd = clamp(…)`: a vec4 does not fit a vec3, and the second line would overwrite the
// colour. Here they read `.rgb` and `kd *=`. Put the notes' lines back to see the error
// rastertoy gives.
//
// Try:  the notes' mesh and texture (the public model "spot", see docs/meshes.md):
//       rastertoy playground/diffuse.frag --mesh $RASTERTOY_MESH_CORPUS/spot/spot_triangulated.obj \
//           --tex0 $RASTERTOY_MESH_CORPUS/spot/spot_texture.png
//
// rastertoy: --mesh builtin:sphere:64 --tex0 builtin:uv-grid

uniform sampler2D myTexture; // the texture
uniform vec3 lightDir;       // the light's direction
varying vec2 uv;
varying vec3 norm;           // the normal

void diffuseShader()
{
    vec3 kd;                                      // the diffuse coefficient
    kd = texture2D(myTexture, uv).rgb;            // the surface colour from the texture
    kd *= clamp(dot(-lightDir, norm), 0.0, 1.0);  // Lambert's shading model
    gl_FragColor = vec4(kd, 1.0);                 // the fragment's colour
}
