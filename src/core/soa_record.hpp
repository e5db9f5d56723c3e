#pragma once
/// A structure of arrays described once: the list of its per-item arrays (pointers to members), from
/// which packing, unpacking, hashing and the bytes per item all follow. A new per-item array is one
/// entry in the list; the owner checks at compile time that the list covers all its arrays (see
/// particles/outcomes.hpp).
#include <cstddef>
#include <type_traits>

namespace lungdose {

namespace detail {
template <class M>
struct MemberOf;
template <class S, class V>
struct MemberOf<V S::*> {
  using owner = S;
  using type = V;
};
template <auto A, auto B>
constexpr bool same_member() {
  if constexpr (std::is_same_v<decltype(A), decltype(B)>)
    return A == B;
  else
    return false;
}
template <auto A, auto... Rest>
constexpr bool all_distinct() {
  if constexpr (sizeof...(Rest) == 0)
    return true;
  else
    return (!same_member<A, Rest>() && ...) && all_distinct<Rest...>();
}
}  // namespace detail

/// `Fields...`: pointers to the std::vector members that hold one entry per item, in record order.
template <auto... Fields>
struct SoaRecord {
  static_assert(sizeof...(Fields) > 0);
  static_assert(detail::all_distinct<Fields...>(), "an array is listed twice");
  static constexpr std::size_t field_count = sizeof...(Fields);
  /// Bytes of one item: the element sizes of all arrays.
  static constexpr std::size_t item_bytes =
      (sizeof(typename detail::MemberOf<decltype(Fields)>::type::value_type) + ...);
  /// f(array) for every array of `s` (const or not), in record order.
  template <class S, class F>
  static void for_each(S& s, F&& f) {
    (f(s.*Fields), ...);
  }
  /// f(array of a, same array of b) for every array, in record order.
  template <class S, class T, class F>
  static void for_each_pair(S& a, T& b, F&& f) {
    (f(a.*Fields, b.*Fields), ...);
  }
};

}  // namespace lungdose
