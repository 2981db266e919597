// One error type for every tool: its message is the one line printed before a non-zero exit.
#pragma once
#include <stdexcept>
#include <string>

namespace hfdem {
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
}  // namespace hfdem
