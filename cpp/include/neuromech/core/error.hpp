#pragma once
/// @file error.hpp
/// Error helpers: user input is checked in every build and reported with what was expected and
/// what was found. std::invalid_argument becomes ValueError in Python, std::out_of_range
/// IndexError.
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace neuromech {

/// Builds a message from streamable parts: fail("body '", name, "' has mass ", m).
template <typename... Args>
std::string message(Args&&... args) {
    std::ostringstream os;
    os.precision(15);  // enough to identify a value; prints 0.1 as 0.1
    (os << ... << std::forward<Args>(args));
    return os.str();
}

/// Throws std::invalid_argument with a message built from the parts.
template <typename... Args>
[[noreturn]] void fail(Args&&... args) {
    throw std::invalid_argument(message(std::forward<Args>(args)...));
}

/// Throws std::out_of_range with a message built from the parts.
template <typename... Args>
[[noreturn]] void failIndex(Args&&... args) {
    throw std::out_of_range(message(std::forward<Args>(args)...));
}

/// Checks that a vector argument has the expected size; `what` names it ("q", "u", ...).
inline void checkSize(const char* what, long actual, long expected) {
    if (actual != expected) fail(what, " has size ", actual, " but the model expects ", expected);
}

}  // namespace neuromech
