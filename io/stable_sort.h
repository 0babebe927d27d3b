#pragma once

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <new>
#include <numeric>
#include <utility>
#include <vector>

namespace bodyspace::io {

// std::stable_sort for every element type. libstdc++ 12 (Debian 12) sorts through a temporary
// buffer from plain operator new, which ignores an over-aligned type's alignment: with AVX a
// struct holding an Eigen::Matrix2d or Vector4d is 32-byte aligned, and moving one into that
// buffer faults on an aligned store (it did, in perception's candidate sort). Such elements are
// sorted through their indices instead, with the same order for ties.
template <typename It, typename Less>
void StableSort(It first, It last, Less less) {
  using T = typename std::iterator_traits<It>::value_type;
  if constexpr (alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__) {
    std::stable_sort(first, last, less);
  } else {
    const auto n = static_cast<std::size_t>(std::distance(first, last));
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return less(*std::next(first, static_cast<std::ptrdiff_t>(a)),
                  *std::next(first, static_cast<std::ptrdiff_t>(b)));
    });
    std::vector<T> sorted;  // std::allocator honours the alignment
    sorted.reserve(n);
    for (std::size_t i : order)
      sorted.push_back(std::move(*std::next(first, static_cast<std::ptrdiff_t>(i))));
    std::move(sorted.begin(), sorted.end(), first);
  }
}

}  // namespace bodyspace::io
