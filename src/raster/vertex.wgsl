// Vertex pass: the user's vertex() (or default_vertex) once per vertex.
@compute @workgroup_size(64)
fn rt_vertex_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * RT_DISPATCH_ROW + gid.x;
    if i >= rt_params.vertex_count {
        return;
    }
    let o = vertex(rt_vertex_input(i));
    rt_vertex_out[i] = RtVertexRecord(o.clip_position, vec4<f32>(o.world_position, o.uv.x),
        vec4<f32>(o.normal, o.uv.y), o.color);
}

// What vertex() is given for vertex `i` of the part.
fn rt_vertex_input(i: u32) -> VertexInput {
    let v = rt_vertex_in[i];
    var vin: VertexInput;
    vin.position = v.position.xyz;
    vin.normal = v.normal.xyz;
    vin.uv = v.uv.xy;
    vin.color = v.color;
    // the mesh's index, which a mesh drawn in parts keeps in uv.z (i is the part's)
    vin.index = bitcast<u32>(v.uv.z);
    return vin;
}
