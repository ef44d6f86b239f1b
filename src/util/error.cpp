#include "util/error.h"

namespace lumina {

InputError::InputError(std::string where, const std::string& message)
    : std::runtime_error(where.empty() ? message : where + ": " + message), where_(std::move(where)) {}

}  // namespace lumina
