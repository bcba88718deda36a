// Common: code every pass of the folder reads first (Shadertoy's Common tab).

// How bright a colour looks (Rec. 601 weights).
float luma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }
