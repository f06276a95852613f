#pragma once
// Shared fixture of the GPU tests: one validated context per test program. Every test
// fails on any validation message (synchronization validation included), and the
// context's destruction at the end is checked too, which catches leaked objects.
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "lightwarp/context.hpp"
#include "lightwarp/shader.hpp"
#include "test_seed.hpp"

namespace lw::test {

Context& gpuContext();
// Compiler over shaders/ and tests/shaders/, with a cache private to this test run.
ShaderCompiler& shaderCompiler();
std::filesystem::path sourceDir();
// Fresh temporary folder, removed at exit.
std::filesystem::path makeTempDir(const std::string& prefix);

class GpuTest : public ::testing::Test {
protected:
    Context& context() { return gpuContext(); }
    ShaderCompiler& compiler() { return shaderCompiler(); }
    void SetUp() override;
    void TearDown() override;
};

}  // namespace lw::test
