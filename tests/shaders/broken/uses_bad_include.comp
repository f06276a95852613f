#version 450
layout(local_size_x = 1) in;
#include "bad_helper.glsl"
void main() { helper(); }
