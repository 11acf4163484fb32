// SPDX-License-Identifier: MIT
#pragma once
// Counting replacement of the global operator new (alloc_counter.cpp, its own translation unit so
// the compiler does not mix the replaced new/delete with inlined library code). Every C++
// allocation in the test binary passes there; LCM's C core (malloc) is not counted: the claim
// tested is about the bridge's own code and the generated types.
extern bool g_counting;
extern long g_allocations;
