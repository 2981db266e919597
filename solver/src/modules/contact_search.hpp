// Candidate contact pairs (modules/contact.hpp) from a uniform grid, with the triangle gather lists.
#pragma once
#include <vector>

#include "state.hpp"

namespace hfdem {

struct ContactList {
  std::vector<idx> node, e0, e1;  // one entry per pair
  std::vector<idx> tri_row;       // per triangle: row in row_begin (3 corners per row), or -1
  std::vector<idx> row_begin;     // 3 * rows + 1: corner ranges into slot
  std::vector<idx> slot;          // offsets into the pair force buffer (6 per pair)
};

/// Pairs of (free-surface or broken-face node, separated face) within `skin` at positions x, y; faces that
/// touched at the start are left to the joints.
ContactList find_contacts(const Model& m, const MechanicsSetup& su, const std::vector<real>& x,
                          const std::vector<real>& y, const std::vector<real>& damage, real skin);

}  // namespace hfdem
