#pragma once
/// @file allocation_counter.hpp
/// Heap-allocation counter for the no-allocation tests: malloc, calloc and realloc are
/// interposed in the test executable (allocation_counter.cpp; glibc's own entry points do the
/// work), so operator new, std containers and Eigen's heap allocations are all counted between
/// startAllocationCount() and stopAllocationCount().

namespace neuromech::test {

/// Resets the count to 0 and starts counting (this thread and any other).
void startAllocationCount();
/// Stops counting; returns the number of allocations since startAllocationCount().
long stopAllocationCount();

}  // namespace neuromech::test
