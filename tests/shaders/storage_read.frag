#version 460
// Colours every fragment from the first four words of a read-only storage buffer (word / 255):
// a pipeline that reads storage and writes none, as the renderer's raster passes do.
layout(set = 0, binding = 0, std430) readonly buffer Data { uint data[]; };
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(data[0], data[1], data[2], data[3]) / 255.0; }
