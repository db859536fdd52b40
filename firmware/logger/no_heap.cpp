// The logger image has no heap: nothing provides _sbrk, so any malloc or operator new
// fails to link. Virtual destructors still make the compiler emit "deleting destructors"
// that refer to operator delete; these definitions satisfy that reference without
// pulling newlib's allocator in. They are never called (no object is heap-allocated); if
// one ever were, the trap ends in the fault handler and leaves a fault record.
#include <cstddef>

void operator delete(void*) noexcept { __builtin_trap(); }
void operator delete(void*, std::size_t) noexcept { __builtin_trap(); }
