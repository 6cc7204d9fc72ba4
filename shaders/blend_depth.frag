#version 460
// The transparent pass's depth round (forward_pass.cpp, build_depth_round): the instance's depth
// only, for the blended round after it. No output: the pipeline masks the colour target.
void main() {}
