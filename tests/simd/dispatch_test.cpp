// Which kernels run (tessera/cpu.h): the widest level the CPU has, or the one TESSERA_ISA names.
#include <catch2/catch.hpp>

#include <stdexcept>

#include "support/forced_isa.h"
#include "tessera/cpu.h"

using namespace tessera;
using tessera::test::ForcedIsa;

namespace {

Isa widestOfThisCpu() {
    for (Isa isa : {Isa::Avx512, Isa::Avx2, Isa::Sse4, Isa::Neon})
        if (cpuHas(isa)) return isa;
    return Isa::Baseline;
}

}  // namespace

TEST_CASE("selectedIsa: the widest level this CPU has, or the one TESSERA_ISA names", "[isa]") {
    const Isa widest = widestOfThisCpu();
    CHECK(cpuHas(Isa::Baseline));
    {
        ForcedIsa none(nullptr);
        CHECK(selectedIsa() == widest);
    }
    for (Isa isa : {Isa::Avx512, Isa::Avx2, Isa::Sse4, Isa::Neon, Isa::Baseline}) {
        ForcedIsa forced(isaName(isa));
        INFO("TESSERA_ISA=" << isaName(isa));
        const Isa chosen = selectedIsa();
        CHECK(cpuHas(chosen));
        if (cpuHas(isa)) CHECK(chosen == isa);  // a level the CPU has is taken as it is
    }
    SECTION("a level of another processor means the baseline") {
        const bool x86 = cpuHas(Isa::Sse4) || cpuHas(Isa::Avx2);
        ForcedIsa forced(x86 ? "neon" : "avx2");
        if (x86 || cpuHas(Isa::Neon)) CHECK(selectedIsa() == Isa::Baseline);
    }
    SECTION("an unknown name is refused, naming it") {
        ForcedIsa forced("avx1024");
        CHECK_THROWS_WITH(selectedIsa(), Catch::Contains("avx1024") && Catch::Contains("neon or baseline"));
    }
}
