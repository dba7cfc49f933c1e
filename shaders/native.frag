#version 450
// native pipeline, fragment shader of the timed baseline: colour only (depth is the pipeline's
// own), as a user's pipeline would write it.  The body is shaders/native_frag.glsl.
#include "native_frag.glsl"
