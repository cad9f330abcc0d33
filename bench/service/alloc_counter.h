#pragma once
// Counts heap allocations of this process (operator new is replaced in alloc_counter.cc), so
// the in-process benchmarks can report allocations per batch item.
#include <cstdint>

namespace reach::bench {
std::uint64_t allocationCount();
}
