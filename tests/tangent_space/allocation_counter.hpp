// Counts every global operator new of the test program that links allocation_counter.cpp.
#pragma once

#include <cstdint>

namespace pa::test {

// Number of global operator new calls so far (all threads).
uint64_t allocation_count();

}  // namespace pa::test
