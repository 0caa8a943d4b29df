#pragma once
// A count of the heap allocations the test program makes (global operator new, replaced in
// tests/cpp/alloc_count.cpp), for tests that a step allocates nothing.
#include <cstdint>

namespace test_alloc {
// Allocations so far, in every thread.
std::int64_t count();
}  // namespace test_alloc
