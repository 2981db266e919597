// Numerical checks shared by the modules: the first entry that is not finite or has blown up.
#pragma once
#include "backend/array.hpp"

namespace hfdem {

/// First index whose value is not finite or exceeds `limit` in magnitude; -1 if none.
template <class B>
idx first_bad_value(B b, Span<const real> v, real limit) {
  const real first = reduce_min(b, v.size, 1e300, HFDEM_LAMBDA(idx i) {
    const real x = v[i];
    return (is_finite(x) && fabs(x) <= limit) ? 1e300 : static_cast<real>(i);
  });
  return first < 1e299 ? static_cast<idx>(first) : -1;
}

}  // namespace hfdem
