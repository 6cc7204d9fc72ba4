#version 460
// Writes indirect arguments for a later draw or dispatch (conformance_indirect.cpp): the
// push constant's `words` uint values of `values`, from invocation 0.
layout(local_size_x = 1) in;
layout(set = 0, binding = 0, std430) writeonly buffer Args { uint args[]; };
layout(push_constant, std140) uniform Push {
    uvec4 values[3];
    uvec4 words;
} pc;
void main() {
    for (uint i = 0u; i < pc.words.x; ++i) args[i] = pc.values[i / 4u][i % 4u];
}
