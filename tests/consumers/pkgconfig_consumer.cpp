// Built by tests/test_embedding.cpp with nothing but `pkg-config --cflags --libs --static
// lightwarp` against an installed prefix: prints the registered node types (every one,
// if the passes archive was linked whole) and where the installed GLSL is found.
#include <cstdio>

#include "lightwarp/node.hpp"
#include "lightwarp/shader.hpp"

int main() {
    for (const lw::NodeTypeInfo* type : lw::NodeRegistry::instance().types()) std::printf("node %s\n", type->type.c_str());
    const lw::ShaderCompiler compiler = lw::ShaderCompiler::fromEnvironment();
    std::printf("shader %s\n", compiler.resolve("lighting.comp").c_str());
}
