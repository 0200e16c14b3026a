// libFuzzer harness fuzz_mesh_ply: the body is fuzz_entries.cpp (shared with the regression test).
#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    static const sdfcloth::fuzz::Entry entry = sdfcloth::fuzz::entryFor("fuzz_mesh_ply");
    return entry(data, size);
}
