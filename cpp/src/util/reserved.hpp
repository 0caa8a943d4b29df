#pragma once
// The bytes a vector reserves: its capacity, touched or not (World::memory).
#include <cstddef>
#include <vector>

namespace millipede {

template <class T, class A>
std::size_t reserved_bytes(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace millipede
