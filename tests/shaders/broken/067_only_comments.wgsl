// expect: shaders/scene/toon.wgsl:1:1 missing entry point
// just a comment
// and another
