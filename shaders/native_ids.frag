#version 450
// native pipeline, fragment shader of the coverage comparison: colour and the triangle id
// (gl_PrimitiveID, which needs the device's geometryShader feature).  Untimed.  The body is
// shaders/native_frag.glsl.
#define NATIVE_IDS
#include "native_frag.glsl"
